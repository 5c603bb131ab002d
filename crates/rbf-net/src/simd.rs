//! A two-lane `f64` vector for the basis evaluation.
//!
//! On `x86_64` it wraps SSE2 (part of the architecture's baseline, so no
//! run-time detection is needed); elsewhere it is a plain `[f64; 2]` with the
//! same IEEE semantics, so both give bit-identical results (no fused
//! multiply-add is ever used). LLVM does not vectorize the array form well
//! enough for this hot loop, hence the intrinsics.

#[cfg(target_arch = "x86_64")]
mod imp {
    use core::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_andnot_pd, _mm_castpd_si128, _mm_cmpeq_pd, _mm_cvtsd_f64,
        _mm_cvtsi128_si64, _mm_loadu_pd, _mm_max_pd, _mm_min_pd, _mm_movemask_pd, _mm_mul_pd,
        _mm_or_pd, _mm_set_pd, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_sub_pd,
        _mm_unpackhi_pd,
    };

    /// Two `f64` lanes (`lo`, `hi`).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F2(__m128d);

    // SAFETY (every `unsafe` block below): SSE2 is enabled on every x86_64
    // target (it is part of the baseline ABI); the intrinsics operate on
    // values, except `load`/`store`, which first check that the slice holds
    // the two `f64` they touch (unaligned access is allowed).
    impl F2 {
        /// `[s[0], s[1]]`.
        #[inline(always)]
        pub(crate) fn load(s: &[f64]) -> Self {
            assert!(s.len() >= 2);
            F2(unsafe { _mm_loadu_pd(s.as_ptr()) })
        }
        /// `s[0] = lo; s[1] = hi`.
        #[inline(always)]
        pub(crate) fn store(self, s: &mut [f64]) {
            assert!(s.len() >= 2);
            unsafe { _mm_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        pub(crate) fn splat(v: f64) -> Self {
            F2(unsafe { _mm_set1_pd(v) })
        }
        #[inline(always)]
        pub(crate) fn new(lo: f64, hi: f64) -> Self {
            F2(unsafe { _mm_set_pd(hi, lo) })
        }
        #[inline(always)]
        pub(crate) fn lo(self) -> f64 {
            unsafe { _mm_cvtsd_f64(self.0) }
        }
        #[inline(always)]
        pub(crate) fn hi(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
        }
        /// The bits of the low lane (`f64::to_bits`).
        #[inline(always)]
        pub(crate) fn lo_bits(self) -> u64 {
            unsafe { _mm_cvtsi128_si64(_mm_castpd_si128(self.0)) as u64 }
        }
        /// The bits of the high lane.
        #[inline(always)]
        pub(crate) fn hi_bits(self) -> u64 {
            unsafe { _mm_cvtsi128_si64(_mm_castpd_si128(_mm_unpackhi_pd(self.0, self.0))) as u64 }
        }
        /// Lane-wise `if a > b { a } else { b }` (so `b` when `a` is NaN).
        #[inline(always)]
        pub(crate) fn max(self, b: Self) -> Self {
            F2(unsafe { _mm_max_pd(self.0, b.0) })
        }
        /// Bit `l` set iff lane `l` is `-1`, `0` (either sign) or `1`
        /// (the values of `sgn`); NaN never matches.
        #[inline(always)]
        pub(crate) fn sgn_value_mask(self) -> u32 {
            unsafe {
                let abs = _mm_andnot_pd(_mm_set1_pd(-0.0), self.0);
                let zero = _mm_cmpeq_pd(self.0, _mm_setzero_pd());
                let one = _mm_cmpeq_pd(abs, _mm_set1_pd(1.0));
                _mm_movemask_pd(_mm_or_pd(zero, one)) as u32
            }
        }
        /// Lane-wise `if a < b { a } else { b }` (so `b` when `a` is NaN).
        #[inline(always)]
        pub(crate) fn min(self, b: Self) -> Self {
            F2(unsafe { _mm_min_pd(self.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn add(self, b: Self) -> Self {
            F2(unsafe { _mm_add_pd(self.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn sub(self, b: Self) -> Self {
            F2(unsafe { _mm_sub_pd(self.0, b.0) })
        }
        #[inline(always)]
        pub(crate) fn mul(self, b: Self) -> Self {
            F2(unsafe { _mm_mul_pd(self.0, b.0) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    /// Two `f64` lanes (`lo`, `hi`).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F2([f64; 2]);

    impl F2 {
        #[inline(always)]
        pub(crate) fn splat(v: f64) -> Self {
            F2([v, v])
        }
        #[inline(always)]
        pub(crate) fn new(lo: f64, hi: f64) -> Self {
            F2([lo, hi])
        }
        #[inline(always)]
        pub(crate) fn lo(self) -> f64 {
            self.0[0]
        }
        #[inline(always)]
        pub(crate) fn hi(self) -> f64 {
            self.0[1]
        }
        #[inline(always)]
        pub(crate) fn lo_bits(self) -> u64 {
            self.0[0].to_bits()
        }
        #[inline(always)]
        pub(crate) fn hi_bits(self) -> u64 {
            self.0[1].to_bits()
        }
        #[inline(always)]
        pub(crate) fn load(s: &[f64]) -> Self {
            F2([s[0], s[1]])
        }
        #[inline(always)]
        pub(crate) fn store(self, s: &mut [f64]) {
            s[0] = self.0[0];
            s[1] = self.0[1];
        }
        #[inline(always)]
        pub(crate) fn sgn_value_mask(self) -> u32 {
            let c = |x: f64| u32::from(x == 0.0 || x.abs() == 1.0);
            c(self.0[0]) | (c(self.0[1]) << 1)
        }
        #[inline(always)]
        pub(crate) fn max(self, b: Self) -> Self {
            let m = |a: f64, b: f64| if a > b { a } else { b };
            F2([m(self.0[0], b.0[0]), m(self.0[1], b.0[1])])
        }
        #[inline(always)]
        pub(crate) fn min(self, b: Self) -> Self {
            let m = |a: f64, b: f64| if a < b { a } else { b };
            F2([m(self.0[0], b.0[0]), m(self.0[1], b.0[1])])
        }
        #[inline(always)]
        pub(crate) fn add(self, b: Self) -> Self {
            F2([self.0[0] + b.0[0], self.0[1] + b.0[1]])
        }
        #[inline(always)]
        pub(crate) fn sub(self, b: Self) -> Self {
            F2([self.0[0] - b.0[0], self.0[1] - b.0[1]])
        }
        #[inline(always)]
        pub(crate) fn mul(self, b: Self) -> Self {
            F2([self.0[0] * b.0[0], self.0[1] * b.0[1]])
        }
    }
}

pub(crate) use imp::F2;
