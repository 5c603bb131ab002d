//! Errors of a run of the tool.

use sim::SimError;

use crate::estimate::{Estimate, Limits};

/// Why [`run_scenario`](crate::run_scenario) did not run or finish a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario was refused, a file could not be written, or the run
    /// failed (a refused reference point).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The run is above the limits; nothing was written.
    #[error(
        "refusing to run `{name}`: {estimate}, above the limits ({limits}); \
         pass --allow-large to run it anyway"
    )]
    TooLarge {
        /// The scenario's name.
        name: String,
        /// What the run would cost.
        estimate: Estimate,
        /// The limits it exceeds.
        limits: Limits,
    },
}

impl From<sim::ScenarioError> for RunError {
    fn from(e: sim::ScenarioError) -> Self {
        Self::Sim(e.into())
    }
}
