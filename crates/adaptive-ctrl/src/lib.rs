//! # adaptive-ctrl
//!
//! Model-free adaptive tracking controllers for robot manipulators: the
//! filtered error (paper eq. 4), PD, the adaptive sliding gain (eq. 22) and
//! the composite RBF-network controller of eqs. 13, 14, 19, 28, plus its
//! decentralized composition.
//!
//! **Key design decision:** a [`Controller`] is a pure function of time,
//! measurement, reference and its adaptive state: it writes the torque and the
//! *rate* of its adaptive state and never steps anything itself. The adaptive
//! state is one flat `&[f64]` with a documented layout, owned by the caller,
//! so a simulator can integrate it at the sample (sampled-data) or inside the
//! ODE with the plant (continuous time). This crate deliberately does not
//! depend on `robot-model`: the controller knows no model.
//!
//! CONTRACT NOTE (for parallel development): the signatures below are used by
//! `sim`. Implementations may add items but must not change these signatures.
#![deny(missing_docs)]

mod controller;

pub use controller::{AdaptiveSummary, Controller, Measurement, Reference};
