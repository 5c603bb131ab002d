//! Which compilation of the hot kernels runs: the AVX2 + FMA one where the
//! CPU has both (the default), or the portable one.
//!
//! Both compilations perform the same IEEE operations in the same order, so
//! they give the same bits. The kernels are tested against each other one
//! by one in this crate; this switch lets a whole simulation be run both
//! ways and compared (`sim run --portable`, and `sim`'s tests), and lets the
//! portable speed be measured. It changes speed, never a result.

use core::sync::atomic::{AtomicBool, Ordering};

/// Whether the vector kernels may run (where the CPU has them).
static VECTOR_ALLOWED: AtomicBool = AtomicBool::new(true);

/// Allow (the default) or forbid the AVX2 + FMA kernels, for the whole
/// process, from the next basis evaluation or weight pass on.
pub fn set_vector_kernels(allowed: bool) {
    VECTOR_ALLOWED.store(allowed, Ordering::Relaxed);
}

/// Whether the AVX2 + FMA kernels run: allowed by
/// [`set_vector_kernels`] and supported by this CPU.
pub fn vector_kernels() -> bool {
    vector_allowed() && cpu_has_avx2_fma()
}

/// The switch alone (one relaxed load; the kernels' entry points read it
/// per call, next to their cached CPU check).
#[inline]
pub(crate) fn vector_allowed() -> bool {
    VECTOR_ALLOWED.load(Ordering::Relaxed)
}

/// Whether this CPU has AVX2 and FMA (std caches the detection).
#[inline]
pub(crate) fn cpu_has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    // Law: the switch forbids the vector kernels and allows them back; with
    // them allowed, they run exactly where the CPU has AVX2 and FMA.
    // (Flipping it while other tests run is harmless: both give the same bits.)
    use super::*;

    #[test]
    fn switch_turns_the_vector_kernels_off_and_back_on() {
        set_vector_kernels(false);
        assert!(!vector_kernels());
        set_vector_kernels(true);
        assert_eq!(vector_kernels(), cpu_has_avx2_fma());
    }
}
