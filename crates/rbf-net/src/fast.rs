//! The fast evaluation of an evenly spaced input of a
//! [`SeparableGaussian`](crate::SeparableGaussian): two exponentials per
//! input, then about one multiplication per Gaussian.
//!
//! For means `c_j = c_0 + j h` (`j = 0..n`), one width (`a = 1/(2 s^2)`, the
//! direct formula's `-neg_a`) and `v = x - c_0`:
//!
//! ```text
//! y_j = exp(-a (v - j h)^2) = A B^j g_j,
//! A = exp(-a v^2),  B = exp(2 a h v),  g_j = exp(-a h^2 j^2) (precomputed)
//! ```
//!
//! `A` and `B` come from [`exp_kernel`] (range reduction by `ln 2`, Taylor
//! polynomial of degree 12 by Estrin's scheme, with fused multiply-adds). The
//! powers are formed four lanes at a time, exactly as the AVX2 code does:
//! `P_0 = [A, A B, A B^2, B (A B^2)]`, `P_v = P_0 b_(4v)` with `b_(4v)` the
//! power `B^(4v)` by squarings (`b_4 = (B B)(B B)`, `b_8 = b_4 b_4`, ...), and
//! `y_(4v+l) = P_v[l] g_(4v+l)`. The portable code performs the same IEEE
//! operations in the same order (`f64::mul_add` is the fused multiply-add),
//! so both give the same bits on every CPU (tested).
//!
//! # When it applies, and its accuracy
//!
//! At construction (see [`FastInput::detect`]): at most [`MAX_FAST_N`]
//! Gaussians, one width, evenly spaced means whose exact deviation from
//! `c_0 + j h` moves no exponent by more than `1e-14`, and a grid no wider
//! than the Gaussians allow, `a h^2 (n-1)^2 <= 25` (span up to about `7 s`;
//! the paper: `100/18`). At evaluation: `a v^2 <= 16` (the paper:
//! `-22 < x < 12`); other inputs (and NaN, infinities) take the caller's
//! other path.
//!
//! Relative error against the exact Gaussian, in units of `u = 2^-53`, with
//! `V = 16`, `G = 25`: the rounding of `v` and of the exponents of `A` and
//! `B` (`2 a |v| |x - c_j| + 2 a v^2 + 4 a h |v| j <= 4 V + 6 sqrt(V G)`),
//! the kernels (about 2 each, `B` counted `j` times), the squarings and
//! products (`j + 3`), `g_j` (`2 G + 1`): at most `4V + 6 sqrt(VG) + 2G +
//! 3 (n-1) + 6 <= 337 u = 3.7e-14` for `n <= 32`. The direct formula itself
//! is within `4 a (x - c_j)^2 u + 1 ulp <= 325 u` of the exact value here, and
//! the means' deviation adds at most `1e-14`: below `9e-14` in all, inside the
//! `1e-13` the property tests check (observed on the paper basis: `1.1e-14`).

/// Most Gaussians per input on the fast path (eight vectors of four).
pub(crate) const MAX_FAST_N: usize = 32;
/// Bound `V` on `a v^2` at evaluation (module docs).
const V_BOUND: f64 = 16.0;
/// Bound `G` on `a h^2 (n-1)^2` at construction (module docs).
const G_BOUND: f64 = 25.0;
/// Largest accepted perturbation of an exponent by the means' deviation
/// from the progression `c_0 + j h`.
const MEAN_DEVIATION_TOL: f64 = 1e-14;

const LOG2E: f64 = core::f64::consts::LOG2_E;
/// `ln 2` split so that `k LN2_HI` is exact for `|k| < 2^20` (fdlibm's split).
const LN2_HI: f64 = 0.693_147_180_369_123_8; // 0x3fe62e42fee00000
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10; // 0x3dea39ef35793c76
/// `2^52 + 2^51`: adding and subtracting it rounds to the nearest integer
/// (ties to even); the integer then sits in the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
// `1 / k!` (successive division); the kernel uses `k = 0..=12`.
use crate::basis::INV_FACT;

/// `exp(t)` for `|t| <= 100` (what the fast path feeds it), within about
/// 2 ulp: `t = k ln 2 + r` with `k = round(t / ln 2)` (`|r| <= 0.347`), the
/// Taylor polynomial of degree 12 in `r` (truncation below `2.4e-16`
/// relative) by Estrin's scheme, then `2^k` added to the exponent bits.
/// The scalar twin of the AVX2 lanes: the same operations in the same order.
#[inline(always)]
pub(crate) fn exp_kernel(t: f64) -> f64 {
    let kk = t * LOG2E + ROUND_MAGIC;
    let k = kk - ROUND_MAGIC;
    let r = (-k).mul_add(LN2_HI, t);
    let r = (-k).mul_add(LN2_LO, r);
    let f = &INV_FACT;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = f[1].mul_add(r, f[0]);
    let p23 = f[3].mul_add(r, f[2]);
    let p45 = f[5].mul_add(r, f[4]);
    let p67 = f[7].mul_add(r, f[6]);
    let p89 = f[9].mul_add(r, f[8]);
    let p1011 = f[11].mul_add(r, f[10]);
    let q0 = p23.mul_add(r2, p01);
    let q1 = p67.mul_add(r2, p45);
    let q2 = p1011.mul_add(r2, p89);
    let s0 = q1.mul_add(r4, q0);
    let s1 = f[12].mul_add(r4, q2);
    let p = s1.mul_add(r8, s0);
    f64::from_bits(p.to_bits().wrapping_add(kk.to_bits() << 52))
}

/// `(B^4, B^8, ..., B^28)` as the AVX2 code forms them (index `v - 1` holds
/// `b_(4v)`), from `b2 = B B`.
#[inline(always)]
fn powers4(b2: f64) -> [f64; 7] {
    let b4 = b2 * b2;
    let b8 = b4 * b4;
    let b12 = b8 * b4;
    let b16 = b8 * b8;
    [b4, b8, b12, b16, b16 * b4, b16 * b8, b16 * b12]
}

/// Fast-path data of one evenly spaced input.
#[derive(Debug, Clone)]
pub(crate) struct FastInput {
    /// First mean `c_0`.
    pub(crate) c0: f64,
    /// `-a = -(1/(2 s^2))`, the direct formula's factor.
    pub(crate) neg_a: f64,
    /// `2 a h`, so that `B = exp(two_a_h v)`.
    pub(crate) two_a_h: f64,
    /// Largest `|v|` accepted at evaluation (`a v^2 <= V`).
    pub(crate) v_max: f64,
    /// Number of Gaussians `n`.
    pub(crate) n: usize,
    /// `g_j`, padded with zeros to a multiple of four.
    pub(crate) g: Vec<f64>,
}

impl FastInput {
    /// The fast-path data if the input qualifies (module docs), else `None`.
    /// `neg_a` is the direct formula's `-(1/(2 s^2))` of the (single) width.
    pub(crate) fn detect(means: &[f64], widths: &[f64], neg_a: f64) -> Option<Self> {
        let n = means.len();
        if !(2..=MAX_FAST_N).contains(&n) {
            return None;
        }
        if widths.iter().any(|w| w.to_bits() != widths[0].to_bits()) {
            return None;
        }
        let c0 = means[0];
        let h = (means[n - 1] - c0) / (n - 1) as f64;
        let a = -neg_a;
        let span = h * (n - 1) as f64;
        if !(h.is_finite() && h > 0.0 && a.is_finite() && a * span * span <= G_BOUND) {
            return None;
        }
        let v_max = (V_BOUND / a).sqrt();
        // Exact deviation of each mean from c_0 + j h; it moves exponent j by
        // about 2 a |x - c_j| |dev| with |x - c_j| <= v_max + span.
        let dev = (0..n)
            .map(|j| crate::basis::exact_residual(c0, j as f64, h, means[j]).abs())
            .fold(0.0f64, f64::max);
        if 2.0 * a * (v_max + span) * dev > MEAN_DEVIATION_TOL || dev.is_nan() {
            return None;
        }
        let mut g = vec![0.0; n.div_ceil(4) * 4];
        for (j, gj) in g.iter_mut().take(n).enumerate() {
            let jh = j as f64 * h;
            *gj = libm::exp(jh * jh * neg_a);
        }
        Some(FastInput {
            c0,
            neg_a,
            two_a_h: -2.0 * neg_a * h,
            v_max,
            n,
            g,
        })
    }

    /// `(a v^2 argument, B argument)` for `v = x - c_0`, or `None` when `x`
    /// is outside the accepted range (or not finite).
    #[inline(always)]
    pub(crate) fn arguments(&self, x: f64) -> Option<(f64, f64)> {
        let v = x - self.c0;
        // Also false for NaN.
        if v.abs() <= self.v_max {
            Some((v * v * self.neg_a, v * self.two_a_h))
        } else {
            None
        }
    }

    /// The row `y_j = A B^j g_j` (module docs) into `out` (length `n`), from
    /// `A = exp_kernel(t_a)` and `B = exp_kernel(t_b)`. Portable code.
    #[inline(always)]
    pub(crate) fn row(&self, a: f64, b: f64, out: &mut [f64]) {
        let out = &mut out[..self.n];
        let b2 = b * b;
        let ab2 = a * b2;
        let p0 = [a, b * a, ab2, b * ab2];
        let q = powers4(b2);
        for (v, (o, g)) in out.chunks_mut(4).zip(self.g.chunks_exact(4)).enumerate() {
            for (l, oj) in o.iter_mut().enumerate() {
                let p = if v == 0 { p0[l] } else { p0[l] * q[v - 1] };
                *oj = p * g[l];
            }
        }
    }
}

/// Store mask of the last vector of a row of `n >= 1` (`-1` for the lanes
/// that hold Gaussians `< n`).
pub(crate) fn tail_mask(n: usize) -> [i64; 4] {
    core::array::from_fn(|l| if (n - 1) / 4 * 4 + l < n { -1 } else { 0 })
}

/// Lane parameters of four consecutive inputs (a lane without fast-path data
/// has `v_max = -1`, so its gate always fails).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Group {
    pub(crate) c0: [f64; 4],
    pub(crate) neg_a: [f64; 4],
    pub(crate) two_a_h: [f64; 4],
    pub(crate) v_max: [f64; 4],
}

impl Group {
    /// Parameters of up to four inputs.
    pub(crate) fn new(inputs: &[Option<&FastInput>]) -> Self {
        let mut g = Group {
            c0: [0.0; 4],
            neg_a: [-0.5; 4],
            two_a_h: [0.0; 4],
            v_max: [-1.0; 4],
        };
        for (l, f) in inputs.iter().enumerate().take(4) {
            if let Some(f) = f {
                g.c0[l] = f.c0;
                g.neg_a[l] = f.neg_a;
                g.two_a_h[l] = f.two_a_h;
                g.v_max[l] = f.v_max;
            }
        }
        g
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    //! The AVX2 + FMA lanes: four inputs' kernels per vector, four
    //! Gaussians of a row per vector (same operations as the portable code).
    use core::arch::x86_64::{
        __m256d, _CMP_EQ_OQ, _CMP_LE_OQ, _mm_set_pd, _mm256_add_epi64, _mm256_add_pd,
        _mm256_andnot_pd, _mm256_blend_pd, _mm256_broadcast_sd, _mm256_castpd_si256,
        _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_fmadd_pd, _mm256_fnmadd_pd, _mm256_loadu_pd,
        _mm256_loadu_si256, _mm256_maskstore_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd,
        _mm256_set_m128d, _mm256_set1_pd, _mm256_setzero_pd, _mm256_slli_epi64, _mm256_storeu_pd,
        _mm256_sub_pd,
    };

    use super::{FastInput, Group, INV_FACT, LN2_HI, LN2_LO, LOG2E, ROUND_MAGIC};

    /// [`super::exp_kernel`] on four lanes.
    #[inline(always)]
    fn exp4(t: __m256d) -> __m256d {
        // SAFETY (whole function): value-only intrinsics; the caller's
        // `target_feature` (AVX2, FMA) covers them.
        unsafe {
            let kk = _mm256_add_pd(
                _mm256_mul_pd(t, _mm256_set1_pd(LOG2E)),
                _mm256_set1_pd(ROUND_MAGIC),
            );
            let k = _mm256_sub_pd(kk, _mm256_set1_pd(ROUND_MAGIC));
            let r = _mm256_fnmadd_pd(k, _mm256_set1_pd(LN2_HI), t);
            let r = _mm256_fnmadd_pd(k, _mm256_set1_pd(LN2_LO), r);
            let f = |i: usize| _mm256_set1_pd(INV_FACT[i]);
            let r2 = _mm256_mul_pd(r, r);
            let r4 = _mm256_mul_pd(r2, r2);
            let r8 = _mm256_mul_pd(r4, r4);
            let p01 = _mm256_fmadd_pd(f(1), r, f(0));
            let p23 = _mm256_fmadd_pd(f(3), r, f(2));
            let p45 = _mm256_fmadd_pd(f(5), r, f(4));
            let p67 = _mm256_fmadd_pd(f(7), r, f(6));
            let p89 = _mm256_fmadd_pd(f(9), r, f(8));
            let p1011 = _mm256_fmadd_pd(f(11), r, f(10));
            let q0 = _mm256_fmadd_pd(p23, r2, p01);
            let q1 = _mm256_fmadd_pd(p67, r2, p45);
            let q2 = _mm256_fmadd_pd(p1011, r2, p89);
            let s0 = _mm256_fmadd_pd(q1, r4, q0);
            let s1 = _mm256_fmadd_pd(f(12), r4, q2);
            let p = _mm256_fmadd_pd(s1, r8, s0);
            let e = _mm256_slli_epi64(_mm256_castpd_si256(kk), 52);
            _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(p), e))
        }
    }

    /// Kernels of one group: `(A, B, gate bits, cached-value bits)` for the
    /// inputs `x[0..4]` (lanes past the end of `x` are 0: cached, never used).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(crate) unsafe fn kernels(g: &Group, x: &[f64]) -> ([f64; 4], [f64; 4], u32, u32) {
        let mut a = [0.0; 4];
        let mut b = [0.0; 4];
        let ld = |i: usize| x.get(i).copied().unwrap_or(0.0);
        // SAFETY: value intrinsics; loads and stores on 4-element arrays.
        unsafe {
            // Built from scalars: the inputs were usually just stored one by
            // one, and a 256-bit load of them would stall on forwarding.
            let x = _mm256_set_m128d(_mm_set_pd(ld(3), ld(2)), _mm_set_pd(ld(1), ld(0)));
            let (av, bv, gate, cached) = kernels_v(g, x);
            _mm256_storeu_pd(a.as_mut_ptr(), av);
            _mm256_storeu_pd(b.as_mut_ptr(), bv);
            (a, b, gate, cached)
        }
    }

    /// [`kernels`] on a vector of four inputs: `(A, B, gate bits,
    /// cached-value bits)` (bit `l` of the gate: lane `l` is inside the fast
    /// path's range; of the cached bits: `x_l` is -1, 0 or 1).
    ///
    /// # Safety
    /// Only inlined into functions that enable AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn kernels_v(g: &Group, x: __m256d) -> (__m256d, __m256d, u32, u32) {
        // SAFETY: value intrinsics (the caller's target features) and loads
        // of the group's four-element arrays.
        unsafe {
            let v = _mm256_sub_pd(x, _mm256_loadu_pd(g.c0.as_ptr()));
            let abs_v = _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
            let gate = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(
                abs_v,
                _mm256_loadu_pd(g.v_max.as_ptr()),
            )) as u32;
            let abs_x = _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
            let cached = _mm256_movemask_pd(_mm256_or_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(x, _mm256_setzero_pd()),
                _mm256_cmp_pd::<_CMP_EQ_OQ>(abs_x, _mm256_set1_pd(1.0)),
            )) as u32;
            let ta = _mm256_mul_pd(_mm256_mul_pd(v, v), _mm256_loadu_pd(g.neg_a.as_ptr()));
            let tb = _mm256_mul_pd(v, _mm256_loadu_pd(g.two_a_h.as_ptr()));
            (exp4(ta), exp4(tb), gate, cached)
        }
    }

    /// Store vector `v` of a row of `NV` vectors at `out`: whole for
    /// `v < NV - 1`, through the row's `tail` mask for the last one.
    ///
    /// # Safety
    /// The CPU must support AVX; `out` is valid for the writes of vector `v`
    /// (the last one: only its lanes whose `tail` entry is `-1`).
    #[inline(always)]
    unsafe fn store_vec<const NV: usize>(out: *mut f64, v: usize, tail: &[i64; 4], y: __m256d) {
        // SAFETY: forwarded from the caller.
        unsafe {
            if v + 1 < NV {
                _mm256_storeu_pd(out.add(4 * v), y);
            } else {
                _mm256_maskstore_pd(out.add(4 * v), _mm256_loadu_si256(tail.as_ptr().cast()), y);
            }
        }
    }

    /// Copy a row of `NV` vectors from `src` to `out` at raw pointers
    /// (`tail`: the row's [`super::tail_mask`]).
    ///
    /// # Safety
    /// The CPU must support AVX2; `src` is valid for `4 NV` reads; `out` for
    /// writes of the `4 (NV - 1)` elements before the last vector and of
    /// that vector's lanes whose `tail` entry is `-1`; nothing else accesses
    /// those elements meanwhile.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) unsafe fn copy_nv<const NV: usize>(src: *const f64, tail: &[i64; 4], out: *mut f64) {
        // SAFETY: exactly the accesses the caller vouches for.
        unsafe {
            for v in 0..NV {
                let y = _mm256_loadu_pd(src.add(4 * v));
                store_vec::<NV>(out, v, tail, y);
            }
        }
    }

    /// [`FastInput::row`] with AVX2: the same products, four lanes at a time;
    /// the last vector is written through the row's tail mask.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(crate) unsafe fn row(f: &FastInput, a: f64, b: f64, out: &mut [f64]) {
        // SAFETY (every arm): the caller guarantees AVX2 and FMA.
        unsafe {
            match f.g.len() / 4 {
                1 => row_nv::<1>(f, a, b, out),
                2 => row_nv::<2>(f, a, b, out),
                3 => row_nv::<3>(f, a, b, out),
                4 => row_nv::<4>(f, a, b, out),
                5 => row_nv::<5>(f, a, b, out),
                6 => row_nv::<6>(f, a, b, out),
                7 => row_nv::<7>(f, a, b, out),
                _ => row_nv::<8>(f, a, b, out),
            }
        }
    }

    /// [`row`] for `NV = ceil(n/4)` vectors (straight-line code), on
    /// slices.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA; `f.g.len() == 4 NV`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn row_nv<const NV: usize>(f: &FastInput, a: f64, b: f64, out: &mut [f64]) {
        let n = f.n;
        let out = &mut out[..n];
        assert!(f.g.len() == 4 * NV && 4 * NV >= n && 4 * NV < n + 4);
        let tail = super::tail_mask(n);
        // SAFETY: `g` holds `4 NV` values (asserted); `out` holds `n`, of which
        // the full vectors write `4 (NV - 1) < n` and the tail mask the rest.
        unsafe { row_raw::<NV>(f.g.as_ptr(), &tail, a, b, out.as_mut_ptr()) }
    }

    /// The row `y_j = A B^j g_j` (see [`FastInput::row`]) for `NV` vectors at
    /// raw pointers: `g` the padded `g_j`, `tail` the row's
    /// [`super::tail_mask`].
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA; `g` is valid for `4 NV` reads;
    /// `out` as in [`copy_nv`].
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(crate) unsafe fn row_raw<const NV: usize>(
        g: *const f64,
        tail: &[i64; 4],
        a: f64,
        b: f64,
        out: *mut f64,
    ) {
        // SAFETY: value intrinsics, and exactly the accesses the caller vouches
        // for.
        unsafe {
            let y = row_vecs::<NV>(g, _mm256_broadcast_sd(&a), _mm256_broadcast_sd(&b));
            for (v, &yv) in y.iter().enumerate() {
                store_vec::<NV>(out, v, tail, yv);
            }
        }
    }

    /// The `NV` vectors of the row `y_j = A B^j g_j` (see [`FastInput::row`])
    /// from `A` and `B` in every lane (`av`, `bv`) and the padded `g_j` at
    /// `g`. The lanes past the row's end are `P 0 = 0` for finite `P`.
    ///
    /// # Safety
    /// Only inlined into functions that enable AVX2 and FMA; `g` is valid
    /// for `4 NV` reads.
    #[inline(always)]
    pub(crate) unsafe fn row_vecs<const NV: usize>(
        g: *const f64,
        av: __m256d,
        bv: __m256d,
    ) -> [__m256d; NV] {
        // SAFETY: value intrinsics, and the `4 NV` reads the caller vouches
        // for.
        unsafe {
            let b2 = _mm256_mul_pd(bv, bv);
            let ab2 = _mm256_mul_pd(av, b2);
            let t1 = _mm256_blend_pd::<0b1010>(_mm256_set1_pd(1.0), bv);
            let t2 = _mm256_blend_pd::<0b1100>(av, ab2);
            // [A, B A, A B^2, B (A B^2)] (1 * A and 1 * A B^2 are exact).
            let p0 = _mm256_mul_pd(t1, t2);
            let b4 = _mm256_mul_pd(b2, b2);
            let b8 = _mm256_mul_pd(b4, b4);
            let b16 = _mm256_mul_pd(b8, b8);
            // A loop, not `array::from_fn`: a closure would not inherit the
            // caller's target features, and the intrinsics would not inline.
            let mut y = [p0; NV];
            for (v, yv) in y.iter_mut().enumerate() {
                // b_(4v) as in `super::powers4`.
                let p = match v {
                    0 => p0,
                    1 => _mm256_mul_pd(p0, b4),
                    2 => _mm256_mul_pd(p0, b8),
                    3 => _mm256_mul_pd(p0, _mm256_mul_pd(b8, b4)),
                    4 => _mm256_mul_pd(p0, b16),
                    5 => _mm256_mul_pd(p0, _mm256_mul_pd(b16, b4)),
                    6 => _mm256_mul_pd(p0, _mm256_mul_pd(b16, b8)),
                    _ => _mm256_mul_pd(p0, _mm256_mul_pd(b16, _mm256_mul_pd(b8, b4))),
                };
                *yv = _mm256_mul_pd(p, _mm256_loadu_pd(g.add(4 * v)));
            }
            y
        }
    }
}
