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
//! sample fused into the pass that computes the output (AVX2 + FMA when the
//! CPU has them): for the leakage laws the step is taken in factored form,
//! `Theta (1 - ts eta c) + (ts eta e_f^T) Y` (fused multiply-adds), equal to
//! stepping the rate up to rounding.
//!
//! **Speed:** [`SeparableGaussian`] (the paper's basis, 132 Gaussians per
//! control sample) detects evenly spaced means at construction and evaluates
//! each such input from two exponentials, `y_j = A B^j g_j` with `g_j`
//! precomputed, instead of one `exp` per Gaussian, staying within `1e-13`
//! relative of the direct formula; inputs equal to `-1`, `0` or `1`
//! (`sgn(qd)`) copy rows cached at construction (with the bits the
//! evaluation would compute). Where the CPU has AVX2 and
//! FMA (detected at run time) the kernels of four inputs share a vector and
//! rows are formed four Gaussians at a time, and the weight passes (output,
//! output + rate, output + Euler step) run on AVX2 + FMA lanes, two output
//! columns at a time. [`FusedNets`] does the basis rows, outputs and Euler
//! steps of several networks in one call with the rows kept in registers
//! (a sampled controller's hot path; `Y` written and read back through
//! memory cannot be forwarded from the store buffer). Every variant performs the same
//! IEEE operations as its portable twin (fused multiply-adds through
//! `f64::mul_add`), so results are bit-identical across CPUs (tested;
//! [`set_vector_kernels`] turns the vector kernels off, to compare). The
//! `unsafe` code is confined to these SIMD kernels and their entry points.
//! Evaluation, network output and weight rates never allocate.
//!
//! Parameters are validated at construction ([`RbfError`] names the offending
//! field and value); evaluation is infallible.
//!
//! CONTRACT NOTE (for parallel development): the signatures below are used by
//! `adaptive-ctrl` and `sim`. Implementations may add items but must not
//! change these signatures.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod basis;
mod error;
mod fast;
mod fused;
mod kernels;
mod law;
mod net;
mod step;

pub use basis::{AnyBasis, Basis, JointGaussian, SeparableGaussian};
pub use error::RbfError;
pub use fused::{FUSED_PER_INPUT, FusedNet, FusedNets};
pub use kernels::{set_vector_kernels, vector_kernels};
pub use law::{
    AnyLaw, DeadZone, EModification, Gradient, Leakage, LearningLaw, LearningRate, Projection,
    ScalarLeakage, SigmaModification,
};
pub use net::{RbfNet, frobenius_norm, network_output};
