//! # rbf-net
//!
//! Gaussian radial-basis-function networks `R_hat = Theta_hat^T Y(x)` (paper
//! eq. 19) and the Lyapunov-derived laws that adapt their weights (eqs. 21, 28
//! and the robust family).
//!
//! **Key design decision:** a network is split into a [`Basis`] (evaluates
//! `Y(x)` into a caller's buffer) and weights held as a plain column-major
//! `n_basis x n_outputs` matrix that the caller may own (a controller keeps
//! them inside its flat adaptive-state vector). A [`LearningLaw`] returns the
//! *rate* `d(Theta_hat)/dt`, so the simulator decides how to integrate (at the
//! sample or inside the ODE); its one stepping method,
//! [`LearningLaw::output_and_step`], is the forward-Euler update at the
//! sample fused into the pass that computes the output (AVX when the CPU has
//! it), bit-identical to stepping the rate.
//!
//! **Speed:** [`SeparableGaussian`] (the paper's basis, 132 Gaussians per
//! control sample) detects evenly spaced means at construction and evaluates
//! each input by a recurrence around the nearest mean with short Taylor
//! polynomials instead of one `exp` per Gaussian (two inputs at a time in
//! SSE2 lanes, the x86_64 baseline), staying within `1e-13` relative of the
//! direct formula; inputs equal to `-1`, `0` or `1` (`sgn(qd)`) copy rows
//! cached at construction. Where the CPU has AVX (detected at run time), the
//! paper's basis runs an AVX-compiled copy and the fused output + weight
//! step uses AVX intrinsics; every variant performs the same IEEE operations
//! (no fused multiply-add), so results are bit-identical across CPUs. The
//! `unsafe` code is confined to the SIMD wrappers and these entry points.
//! Evaluation, network output and weight rates never allocate.
//!
//! Parameters are validated at construction ([`RbfError`] names the offending
//! field and value); evaluation is infallible.
//!
//! CONTRACT NOTE (for parallel development): the signatures below are used by
//! `adaptive-ctrl` and `sim`. Implementations may add items but must not
//! change these signatures.
#![deny(missing_docs)]

mod basis;
mod error;
mod law;
mod net;
mod simd;
mod step;

pub use basis::{AnyBasis, Basis, JointGaussian, SeparableGaussian};
pub use error::RbfError;
pub use law::{
    AnyLaw, DeadZone, EModification, Gradient, LearningLaw, LearningRate, Projection,
    SigmaModification,
};
pub use net::{RbfNet, frobenius_norm, network_output};
