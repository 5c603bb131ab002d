//! # sim
//!
//! Simulation of adaptive robot controllers (filled by the sim issue).
#![deny(missing_docs)]
