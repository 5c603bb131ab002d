//! The exponential of the accelerated path, four lanes at a time.
//!
//! `exp(t)` for `|t| <= 40` (what the evenly spaced row feeds it):
//! `t = k ln 2 + r` with `k = round(t / ln 2)`, so `|r| <= 0.347`; the
//! Taylor polynomial of degree 12 in `r` (truncation below `2.4e-16`
//! relative) by Estrin's scheme with fused multiply-adds; then `2^k` added
//! to the exponent bits. Within 4 ulp of `libm::exp` there (tested).

use super::lanes::Lanes;

const LOG2E: f64 = core::f64::consts::LOG2_E;
/// `ln 2` split so that `k LN2_HI` is exact for `|k| < 2^20` (fdlibm's split).
const LN2_HI: f64 = 0.693_147_180_369_123_8; // 0x3fe62e42fee00000
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10; // 0x3dea39ef35793c76
/// `2^52 + 2^51`: adding and subtracting it rounds to the nearest integer
/// (ties to even), which then sits in the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `1 / j!` for `j = 0..=12` (successive division).
const INV_FACT: [f64; 13] = {
    let mut t = [1.0f64; 13];
    let mut j = 1;
    while j < 13 {
        t[j] = t[j - 1] / j as f64;
        j += 1;
    }
    t
};

/// `exp(t)` in every lane (module docs).
#[inline(always)]
pub(crate) fn exp<S: Lanes>(s: S, t: S::V) -> S::V {
    // No closures here: this runs inlined into `pulp`'s vectorized
    // functions, and a closure's body would be a function of its own.
    let kk = s.add(s.mul(t, s.splat(LOG2E)), s.splat(ROUND_MAGIC));
    let k = s.sub(kk, s.splat(ROUND_MAGIC));
    let r = s.neg_mul_add(k, s.splat(LN2_HI), t);
    let r = s.neg_mul_add(k, s.splat(LN2_LO), r);
    let f = INV_FACT;
    let r2 = s.mul(r, r);
    let r4 = s.mul(r2, r2);
    let r8 = s.mul(r4, r4);
    let p01 = s.mul_add(s.splat(f[1]), r, s.splat(f[0]));
    let p23 = s.mul_add(s.splat(f[3]), r, s.splat(f[2]));
    let p45 = s.mul_add(s.splat(f[5]), r, s.splat(f[4]));
    let p67 = s.mul_add(s.splat(f[7]), r, s.splat(f[6]));
    let p89 = s.mul_add(s.splat(f[9]), r, s.splat(f[8]));
    let p1011 = s.mul_add(s.splat(f[11]), r, s.splat(f[10]));
    let q0 = s.mul_add(p23, r2, p01);
    let q1 = s.mul_add(p67, r2, p45);
    let q2 = s.mul_add(p1011, r2, p89);
    let s0 = s.mul_add(q1, r4, q0);
    let s1 = s.mul_add(s.splat(f[12]), r4, q2);
    let p = s.mul_add(s1, r8, s0);
    s.add_exponent(p, kk)
}

#[cfg(test)]
mod tests {
    //! Law checked: the kernel is within 4 ulp of `libm::exp` over the
    //! range it is fed and a little past it.
    use super::*;
    use crate::accel::lanes::Portable;

    #[test]
    fn within_four_ulp_of_libm() {
        let mut worst = 0.0f64;
        let mut at = 0.0;
        for i in 0..2_000_001 {
            let t = -41.0 + 41.0 * (i as f64) / 1_000_000.0;
            let got = Portable.to_array(exp(Portable, Portable.splat(t)))[2];
            let want = libm::exp(t);
            let ulp = (want.to_bits() as i64 - got.to_bits() as i64).unsigned_abs();
            if ulp as f64 > worst {
                worst = ulp as f64;
                at = t;
            }
        }
        assert!(worst <= 4.0, "worst {worst} ulp at {at}");
    }
}
