//! # sim
//!
//! Sampled-data and continuous-time simulation of adaptive robot controllers:
//! integrators, plants, trajectories, runners, metrics, scenarios and outputs.
//! The only crate that does I/O and wires the others together.
//!
//! **Key design decision:** a pure rate function (the plant's `d/dt` of its
//! state, a controller's adaptive-state rate) is kept apart from the stepping
//! that integrates it; the runner owns every buffer, sized once, so one
//! sample (controller + plant step) never allocates.
//!
//! CONTRACT NOTE (for parallel development): `record.rs` is fixed; the core
//! modules (integrate, plant, trajectory, runner, metrics, rng, robot, error)
//! and the I/O modules (scenario, registry, output, cli) are developed side by side.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

// Core (simulation).
pub mod error;
pub mod integrate;
pub mod metrics;
pub mod plant;
pub mod record;
pub mod rng;
pub mod robot;
pub mod runner;
pub mod trajectory;

// I/O (scenarios, outputs, CLI support).
pub mod output;
pub mod registry;
pub mod scenario;

pub use error::SimError;
pub use record::{Recorder, SampleRecord};

// I/O re-exports (scenarios, outputs).
pub use output::{RunOptions, RunReport, run_scenario};
pub use scenario::{Scenario, ScenarioError};
