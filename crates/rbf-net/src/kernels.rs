//! Which compilation of the hot kernels runs: the AVX2 + FMA one where the
//! CPU has both (the default), or the portable one.
//!
//! Both compilations perform the same IEEE operations in the same order, so
//! they give the same bits. The kernels are tested against each other one
//! by one in this crate; this switch lets a whole simulation be run both
//! ways and compared (`sim run --portable`, and `sim`'s tests), and lets the
//! portable speed be measured. It changes speed, never a result.
//!
//! The choice (allowed, and supported by the CPU) is one atomic byte, so a
//! kernel's entry point pays one relaxed load and a compare for it.

use core::sync::atomic::{AtomicU8, Ordering};

/// Not decided yet: the first kernel call decides (vector if the CPU can).
const UNDECIDED: u8 = 0;
/// The AVX2 + FMA kernels run. Stored only after checking the CPU, which
/// the `unsafe` calls of the vector kernels rely on.
const VECTOR: u8 = 1;
/// The portable kernels run.
const PORTABLE: u8 = 2;

static CHOICE: AtomicU8 = AtomicU8::new(UNDECIDED);

/// Allow (the default) or forbid the AVX2 + FMA kernels, for the whole
/// process, from the next basis evaluation or weight pass on.
pub fn set_vector_kernels(allowed: bool) {
    CHOICE.store(decide(allowed), Ordering::Relaxed);
}

/// Whether the AVX2 + FMA kernels run: allowed by [`set_vector_kernels`]
/// (the default) and supported by this CPU. The kernels' entry points call
/// it; `true` only if this CPU has AVX2 and FMA, which their `unsafe` calls
/// rely on.
#[inline]
pub fn vector_kernels() -> bool {
    match CHOICE.load(Ordering::Relaxed) {
        VECTOR => true,
        PORTABLE => false,
        _ => first_use(),
    }
}

/// The default choice, made once (a concurrent [`set_vector_kernels`] wins).
#[cold]
#[inline(never)]
fn first_use() -> bool {
    let _ = CHOICE.compare_exchange(
        UNDECIDED,
        decide(true),
        Ordering::Relaxed,
        Ordering::Relaxed,
    );
    CHOICE.load(Ordering::Relaxed) == VECTOR
}

/// The choice for `allowed` on this CPU.
fn decide(allowed: bool) -> u8 {
    if allowed && cpu_has_avx2_fma() {
        VECTOR
    } else {
        PORTABLE
    }
}

/// Whether this CPU has AVX2 and FMA (std caches the detection).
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
