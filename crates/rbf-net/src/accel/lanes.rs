//! Four `f64` lanes, the one vocabulary of every kernel: written once over
//! [`Lanes`], each kernel is compiled for [`Portable`] (`[f64; 4]`, any
//! CPU) and, on x86-64, for [`Avx2`] (`pulp`'s AVX2 + FMA token).
//!
//! Every operation is one IEEE operation per lane (`mul_add` a fused
//! multiply-add with one rounding), so the two compilations give the same
//! bits. The width is four in both: a wider dispatch would change the
//! summation order of the kernels, and so the bits.

/// A four-lane `f64` instruction set. Implementors are zero-sized tokens
/// (a value proves that the CPU has the instructions).
pub(crate) trait Lanes: Copy {
    /// Four lanes.
    type V: Copy;
    /// `v` in every lane.
    fn splat(self, v: f64) -> Self::V;
    /// Lane `l` is `a[l]`.
    fn set(self, a: [f64; 4]) -> Self::V;
    /// The lanes in order.
    fn to_array(self, v: Self::V) -> [f64; 4];
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a - b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c` with one rounding.
    fn mul_add(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `c - a * b` with one rounding (`mul_add(-a, b, c)`).
    fn neg_mul_add(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// Lane `l` from `b` where bit `l` of `MASK` is set, else from `a`.
    fn blend<const MASK: i32>(self, a: Self::V, b: Self::V) -> Self::V;
    /// Bit `l` set where `|a_l| <= b_l` (false for NaN).
    fn abs_le(self, a: Self::V, b: Self::V) -> u32;
    /// The integer sum of the bit patterns `p + (k << 52)`: `p 2^k` for the
    /// integer `k` held in the low mantissa bits of `kk` (no overflow
    /// check; the exponential kernel's last step).
    fn add_exponent(self, p: Self::V, kk: Self::V) -> Self::V;

    /// The four values at `s`.
    #[inline(always)]
    fn load(self, s: &[f64]) -> Self::V {
        let a: &[f64; 4] = s[..4].try_into().expect("four lanes");
        self.set(*a)
    }
    /// Write the four lanes to `s`.
    #[inline(always)]
    fn store(self, v: Self::V, s: &mut [f64]) {
        s[..4].copy_from_slice(&self.to_array(v));
    }
}

/// The portable lanes: `[f64; 4]`, `f64::mul_add` for the fused
/// multiply-add (a correctly rounded library call on a CPU without FMA).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type V = [f64; 4];
    #[inline(always)]
    fn splat(self, v: f64) -> [f64; 4] {
        [v; 4]
    }
    #[inline(always)]
    fn set(self, a: [f64; 4]) -> [f64; 4] {
        a
    }
    #[inline(always)]
    fn to_array(self, v: [f64; 4]) -> [f64; 4] {
        v
    }
    #[inline(always)]
    fn add(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
    }
    #[inline(always)]
    fn sub(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
    }
    #[inline(always)]
    fn mul(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
    }
    #[inline(always)]
    fn mul_add(self, a: [f64; 4], b: [f64; 4], c: [f64; 4]) -> [f64; 4] {
        [
            a[0].mul_add(b[0], c[0]),
            a[1].mul_add(b[1], c[1]),
            a[2].mul_add(b[2], c[2]),
            a[3].mul_add(b[3], c[3]),
        ]
    }
    #[inline(always)]
    fn neg_mul_add(self, a: [f64; 4], b: [f64; 4], c: [f64; 4]) -> [f64; 4] {
        [
            (-a[0]).mul_add(b[0], c[0]),
            (-a[1]).mul_add(b[1], c[1]),
            (-a[2]).mul_add(b[2], c[2]),
            (-a[3]).mul_add(b[3], c[3]),
        ]
    }
    #[inline(always)]
    fn blend<const MASK: i32>(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        let pick = |l: usize| if MASK >> l & 1 == 1 { b[l] } else { a[l] };
        [pick(0), pick(1), pick(2), pick(3)]
    }
    #[inline(always)]
    fn abs_le(self, a: [f64; 4], b: [f64; 4]) -> u32 {
        let bit = |l: usize| u32::from(a[l].abs() <= b[l]) << l;
        bit(0) | bit(1) | bit(2) | bit(3)
    }
    #[inline(always)]
    fn add_exponent(self, p: [f64; 4], kk: [f64; 4]) -> [f64; 4] {
        let one = |l: usize| f64::from_bits(p[l].to_bits().wrapping_add(kk[l].to_bits() << 52));
        [one(0), one(1), one(2), one(3)]
    }
}

/// One lane: scalar `f64`, `f64::mul_add` for the fused multiply-add (the
/// same operation as one lane of [`Portable`] or [`Avx2`]), for the rows
/// of a pass past its last whole vector and for strided views.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scalar;

impl Lanes for Scalar {
    type V = f64;
    #[inline(always)]
    fn splat(self, v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn set(self, a: [f64; 4]) -> f64 {
        a[0]
    }
    #[inline(always)]
    fn to_array(self, v: f64) -> [f64; 4] {
        [v; 4]
    }
    #[inline(always)]
    fn add(self, a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
    #[inline(always)]
    fn neg_mul_add(self, a: f64, b: f64, c: f64) -> f64 {
        (-a).mul_add(b, c)
    }
    #[inline(always)]
    fn blend<const MASK: i32>(self, a: f64, b: f64) -> f64 {
        if MASK & 1 == 1 { b } else { a }
    }
    #[inline(always)]
    fn abs_le(self, a: f64, b: f64) -> u32 {
        u32::from(a.abs() <= b)
    }
    #[inline(always)]
    fn add_exponent(self, p: f64, kk: f64) -> f64 {
        f64::from_bits(p.to_bits().wrapping_add(kk.to_bits() << 52))
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use core::arch::x86_64::{__m256d, _CMP_LE_OQ};
    use pulp::x86::V3;

    use super::Lanes;

    /// AVX2 + FMA lanes: `pulp`'s V3 token, whose value proves the CPU has
    /// them. Its operations compile to vector instructions only inside
    /// [`V3::vectorize`], where the kernels run.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx2(pub(crate) V3);

    impl Lanes for Avx2 {
        type V = __m256d;
        #[inline(always)]
        fn splat(self, v: f64) -> __m256d {
            self.0.avx._mm256_set1_pd(v)
        }
        #[inline(always)]
        fn set(self, a: [f64; 4]) -> __m256d {
            pulp::cast(a)
        }
        #[inline(always)]
        fn to_array(self, v: __m256d) -> [f64; 4] {
            pulp::cast(v)
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.avx._mm256_add_pd(a, b)
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.avx._mm256_sub_pd(a, b)
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.avx._mm256_mul_pd(a, b)
        }
        #[inline(always)]
        fn mul_add(self, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            self.0.fma._mm256_fmadd_pd(a, b, c)
        }
        #[inline(always)]
        fn neg_mul_add(self, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            self.0.fma._mm256_fnmadd_pd(a, b, c)
        }
        #[inline(always)]
        fn blend<const MASK: i32>(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.avx._mm256_blend_pd::<MASK>(a, b)
        }
        #[inline(always)]
        fn abs_le(self, a: __m256d, b: __m256d) -> u32 {
            let avx = self.0.avx;
            let abs = avx._mm256_andnot_pd(avx._mm256_set1_pd(-0.0), a);
            avx._mm256_movemask_pd(avx._mm256_cmp_pd::<_CMP_LE_OQ>(abs, b)) as u32
        }
        #[inline(always)]
        fn add_exponent(self, p: __m256d, kk: __m256d) -> __m256d {
            let (avx, avx2) = (self.0.avx, self.0.avx2);
            let e = avx2._mm256_slli_epi64::<52>(avx._mm256_castpd_si256(kk));
            avx._mm256_castsi256_pd(avx2._mm256_add_epi64(avx._mm256_castpd_si256(p), e))
        }
    }
}
