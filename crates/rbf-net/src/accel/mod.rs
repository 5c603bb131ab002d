//! The accelerated path: the same mathematics as the plain modules, faster.
//!
//! **What it accelerates.**
//! - [`SeparableGaussian`](crate::SeparableGaussian)'s evaluation: an
//!   evenly spaced input's row from two exponentials and about one
//!   multiplication per Gaussian (`row`), four inputs' exponentials per
//!   vector.
//! - The weight passes: [`network_output`](crate::network_output) four rows
//!   per vector, and the sampled update of a [`GradientLaw`](crate::GradientLaw)
//!   (output and factored Euler step in one pass over the weights, `pass`).
//! - [`FusedNets`]: several networks' rows, outputs and steps (or rates) in
//!   one call with the rows kept in registers (`fused`).
//!
//! **Error bounds against the plain code.** The row is within `1e-13`
//! relative of the direct formula (derived in `row`); the network output
//! has the plain code's bits (same operations, same association); the
//! factored step is within `4 eps (|t| + ts eta_i (|y_i e_j| + c |t|))` of
//! the plain Euler step `t + ts * rate` of each weight `t`; [`FusedNets`]
//! has the bits of the general path it replaces (the basis's row, the
//! output, the factored step or the rate).
//!
//! **One source, two compilations.** Every kernel is written once over the
//! four-lane vocabulary of `lanes::Lanes` and compiled for portable
//! `[f64; 4]` lanes and, where the CPU has them, for AVX2 + FMA (`pulp`'s
//! V3 token, chosen at run time). Each lane operation is one IEEE operation,
//! so both give the same bits on every CPU; [`set_vector_kernels`] turns
//! the vector compilation off for the whole process, to compare.
//!
//! **How it is tested.** Unit tests here run both compilations side by side
//! on the same inputs, bit for bit (the evaluation, the passes against a
//! reference written out from `pass`'s docs), and the exponential against
//! `libm`. Against the plain modules: `tests/accel.rs` the row against
//! `SeparableGaussian::eval_direct` over the whole range the row accepts
//! and past its edges; `tests/sampled_update.rs` the output against the
//! plain element-by-element sum (bit for bit) and the factored step against
//! the Euler step of `weight_rate` (within its bound); `tests/fused_nets.rs`
//! [`FusedNets`] against the general path (bit for bit). The tests that
//! need the vector compilation are skipped, saying so, on a CPU without
//! AVX2 + FMA.
//!
//! This is the only module of the crate that uses `unsafe`,
//! `#[target_feature]` or `core::arch`.

mod exp;
mod fused;
mod lanes;
pub(crate) mod pass;
mod row;
pub(crate) mod separable;

pub use fused::{FUSED_PER_INPUT, FusedNet, FusedNets};

use core::sync::atomic::{AtomicBool, Ordering};

/// The argument type of the traits' acceleration hooks: it cannot be
/// named outside this crate, so only this crate calls or overrides them.
pub(crate) mod seal {
    /// See the module docs.
    #[derive(Debug, Clone, Copy)]
    pub struct Sealed;
}

/// Whether the vector compilation may run ([`set_vector_kernels`]).
static VECTOR_ALLOWED: AtomicBool = AtomicBool::new(true);

/// Allow (the default) or forbid the AVX2 + FMA compilation of every
/// kernel, for the whole process, from the next call on. Both compilations
/// give the same bits, so it is safe to flip at any time; it changes speed,
/// never a result.
pub fn set_vector_kernels(allowed: bool) {
    VECTOR_ALLOWED.store(allowed, Ordering::Relaxed);
}

/// Whether the AVX2 + FMA compilation runs: allowed by
/// [`set_vector_kernels`] (the default) and supported by this CPU.
pub fn vector_kernels() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        vector_lanes().is_some()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The AVX2 + FMA token, if the vector compilation runs (one relaxed load
/// each for the switch and `pulp`'s cached detection).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn vector_lanes() -> Option<pulp::x86::V3> {
    if VECTOR_ALLOWED.load(Ordering::Relaxed) {
        pulp::x86::V3::try_new()
    } else {
        None
    }
}

/// A kernel written once over the lanes: [`dispatch`] compiles its `run`
/// for the portable lanes and, inside `pulp`'s vectorized function, for
/// AVX2 + FMA. A struct rather than a closure, so that `run` (which must be
/// `#[inline(always)]`) becomes the vectorized function's body: a
/// closure's body is a function of its own, compiled without the vector
/// instructions.
pub(crate) trait Kernel {
    /// What the kernel returns.
    type Output;
    /// The kernel in the lanes `s`.
    fn run<S: lanes::Lanes>(self, s: S) -> Self::Output;
}

/// Run `k` in the vector lanes where [`vector_kernels`] allows them, else in
/// the portable ones; the same bits either way.
#[inline(always)]
pub(crate) fn dispatch<K: Kernel>(k: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = vector_lanes() {
        return simd.vectorize(InAvx2(simd, k));
    }
    k.run(lanes::Portable)
}

/// `k` run in the AVX2 + FMA lanes, as `pulp` vectorizes it.
#[cfg(target_arch = "x86_64")]
struct InAvx2<K>(pulp::x86::V3, K);

#[cfg(target_arch = "x86_64")]
impl<K: Kernel> pulp::NullaryFnOnce for InAvx2<K> {
    type Output = K::Output;
    #[inline(always)]
    fn call(self) -> K::Output {
        self.1.run(lanes::Avx2(self.0))
    }
}

/// Whether input `input` of `basis` takes the evenly spaced row where its
/// value allows (evenly spaced means, one width, at most 32 Gaussians, a
/// grid no wider than about `7 s`); `false` also past the last input. For
/// tests and diagnostics: the other inputs take the direct formula.
pub fn takes_row(basis: &crate::SeparableGaussian, input: usize) -> bool {
    basis.rows().is_fast(input)
}

#[cfg(test)]
mod tests {
    //! Law checked: the switch forbids the vector compilation and allows it
    //! back; allowed, it runs exactly where the CPU has AVX2 and FMA.
    //! (Flipping it while other tests run is harmless: both compilations
    //! give the same bits.)
    use super::*;

    #[test]
    fn the_switch_turns_the_vector_compilation_off_and_back_on() {
        set_vector_kernels(false);
        assert!(!vector_kernels());
        set_vector_kernels(true);
        assert_eq!(vector_kernels(), cfg!(vector_cpu));
    }
}
