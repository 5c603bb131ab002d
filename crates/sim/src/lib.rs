//! # sim
//!
//! Sampled-data and continuous-time simulation of adaptive robot controllers:
//! integrators, plants, trajectories, the loops, metrics, records, and the
//! scenarios (schema, validation, build) that wire the other crates
//! together. The outputs of a run and the `sim` tool are the `sim-cli`
//! crate.
//!
//! **Key design decision:** a pure rate function (the plant's `d/dt` of its
//! state, a controller's adaptive-state rate) is kept apart from the stepping
//! that integrates it; the runner owns every buffer, sized once, so one
//! sample (controller + plant step) never allocates. What a run produces
//! leaves through a [`Recorder`], so the library writes no file.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

pub mod error;
pub mod headline;
pub mod integrate;
pub mod metrics;
pub mod plant;
pub mod record;
pub mod registry;
pub mod rng;
pub mod robot;
pub mod runner;
pub mod scenario;
pub mod sweep;
pub mod trajectory;

pub use error::SimError;
pub use record::{Recorder, SampleRecord};
pub use scenario::{Scenario, ScenarioError};
