//! # adaptive-ctrl
//!
//! Model-free adaptive tracking controllers for robot manipulators: the
//! filtered error (paper eq. 4), PD, the adaptive sliding gain (eq. 22) and
//! the composite RBF-network controller of eqs. 13, 14, 19, 28, its
//! decentralized composition and the paper's configuration ([`paper`]).
//!
//! **Key design decision:** a [`Controller`] is a pure function of time,
//! measurement, reference and its adaptive state: it writes the torque and the
//! *rate* of its adaptive state. The adaptive state is one flat `&[f64]` with
//! a documented layout, owned by the caller, so a simulator can integrate it
//! at the sample ([`Controller::evaluate_and_step`], forward Euler) or inside
//! the ODE with the plant (continuous time). This crate deliberately does not
//! depend on `robot-model`: the controller knows no model.
//!
//! The pieces:
//! - [`filtered_error`] (eq. 4), [`sgn`] with `sgn(0) = 0`;
//! - [`SlidingGainLaw`] (eq. 22) with an optional boundary layer
//!   ([`SwitchFn`]);
//! - [`NnAdaptive`]: `u = -Theta_hat^T Y(x) - K e_f - eps_hat sgn(e_f)` on a
//!   set of joints, generic over the basis and the learning law (static
//!   dispatch; [`rbf_net::AnyBasis`] / [`rbf_net::AnyLaw`] for run-time
//!   choice); without network and sliding law it is plain PD;
//! - [`Decentralized`]: sub-controllers on disjoint joint sets as one
//!   controller (the paper's NN1 + NN2);
//! - [`paper`]: the paper's controller and its baselines with the paper's
//!   gains.
//!
//! The composite law is written once, as per-joint formulas that
//! `NnAdaptive` applies around its own network. Where every part of a
//! `Decentralized` is an `NnAdaptive` whose network `rbf_net::accel` can
//! fuse, its sampled step applies the same formulas around all the networks
//! in one accelerated call, with the same bits.
//!
//! Notation, the Lyapunov argument and the sampled-data stability limit are
//! written out in `docs/theory/`.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod composite;
mod controller;
mod decentralized;
mod error;
mod filtered;
mod fused;
mod input;
mod nn;
pub mod paper;
mod sliding;

pub use controller::{AdaptiveSummary, Controller, Measurement, Reference, Sample, euler_step};
pub use decentralized::{Decentralized, JointController};
pub use error::CtrlError;
pub use filtered::{filtered_error, filtered_error_scalar, sgn};
pub use input::NetworkInput;
pub use nn::{NetworkSpec, NnAdaptive};
pub use sliding::{SlidingGainLaw, SwitchFn};
