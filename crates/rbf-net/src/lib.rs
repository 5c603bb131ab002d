//! # rbf-net
//!
//! Gaussian radial-basis-function networks `R_hat = Theta_hat^T Y(x)` (paper
//! eq. 19) and the Lyapunov-derived laws that adapt their weights (eqs. 21,
//! 28 and the robust family).
//!
//! **Key design decision:** a network is split into a [`Basis`] (evaluates
//! `Y(x)` into a caller's buffer) and weights held as a plain column-major
//! `n_basis x n_outputs` matrix that the caller may own (a controller keeps
//! them inside its flat adaptive-state vector). A [`LearningLaw`] returns the
//! *rate* `d(Theta_hat)/dt`, so the simulator decides how to integrate: at
//! the sample ([`output_and_step`], forward Euler) or inside the ODE.
//!
//! The modules [`basis`](Basis), [`network_output`] and the laws are the
//! mathematics in plain scalar code, the reference. An accelerated path with
//! the same results (bit for bit, or within bounds it states) lives in
//! [`accel`]: the paper's basis from two exponentials per input, the weight
//! passes in AVX2 + FMA lanes where the CPU has them, and several networks
//! fused into one call ([`accel::FusedNets`]).
//!
//! Parameters are validated at construction ([`RbfError`] names the
//! offending field and value); evaluation is infallible and does not
//! allocate.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

pub mod accel;
mod basis;
mod error;
mod law;
mod net;

/// The faer of the traits' matrix views, so that a law or basis written
/// elsewhere needs no faer dependency of its own.
pub use faer;

pub use basis::{AnyBasis, Basis, JointGaussian, SeparableGaussian};
pub use error::RbfError;
pub use law::{
    AnyLaw, DeadZone, GradientLaw, Leakage, LearningLaw, LearningRate, Projection, output_and_step,
};
pub use net::{RbfNet, frobenius_norm, network_output};
