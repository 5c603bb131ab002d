//! Monte Carlo studies: one base scenario, many cases of randomly drawn
//! values, each run under one or more controllers.
//!
//! A study file (TOML, `docs/sweeps.md`) names a base scenario, a case
//! count, a master seed, optionally the controllers to compare, fixed
//! overrides (`[set]`) and the distributions of varied values
//! (`[[vary]]`, each a dotted path as `--set` takes it). [`Study`] parses
//! and validates it (every path tried on the base scenario before any case
//! runs; refusals are [`SweepError`]s naming the field), [`cases`] fixes
//! each case's seed and draws from the master seed and the case index
//! alone, [`Study::run_case`] runs one row (a case under one controller)
//! through [`headline::evaluate`](crate::headline::evaluate), and [`stats`]
//! summarizes rows. The library writes no file: `sim-cli`'s `sim sweep`
//! runs the rows in parallel and writes the journal and the tables.
//!
//! A row depends on the study, the case index and the controller alone, so
//! a study's rows are the same bits whatever the thread count, the
//! sharding or the order the rows run in.

pub mod cases;
pub mod dist;
mod error;
pub mod spec;
pub mod stats;

use std::sync::atomic::AtomicBool;

pub use cases::{CaseDraw, Shard, case_seed, noise_seed};
pub use dist::{Dist, Sample};
pub use error::SweepError;
pub use spec::{AS_WRITTEN, ControllerChoice, MAX_CASES, Study, Vary};
pub use stats::{ControllerSummary, MetricStats, StatusCounts, summarize};

use crate::headline::{self, CaseStatus, Headline};

/// The result of one case under one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseRow {
    /// The case index.
    pub case: u64,
    /// The controller's index in [`Study::controllers`].
    pub controller: usize,
    /// The case seed.
    pub seed: u64,
    /// The drawn values as table cells ([`Sample::cell`]), one per
    /// `[[vary]]` entry.
    pub values: Vec<String>,
    /// How the run ended.
    pub status: CaseStatus,
    /// Why it did not complete.
    pub reason: Option<String>,
    /// The named metrics ([`headline`]'s order); empty when invalid.
    pub metrics: Vec<(String, f64)>,
}

impl CaseRow {
    /// The value of metric `name`, if present.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|(n, _)| n == name)
            .map(|&(_, v)| v)
    }

    /// The sort key of a study's rows: (case, controller).
    pub fn key(&self) -> (u64, usize) {
        (self.case, self.controller)
    }
}

impl Study {
    /// Run case `index` under controller `controller` (an index into
    /// [`controllers`](Self::controllers)) on this thread; end early, as
    /// [`CaseStatus::Interrupted`], once `stop` is raised. A scenario that
    /// the drawn values make unparsable or invalid is an
    /// [`CaseStatus::Invalid`] row with the reason.
    pub fn run_case(&self, index: u64, controller: usize, stop: Option<&AtomicBool>) -> CaseRow {
        let draw = self.draw(index);
        let headline = match self.controllers().get(controller) {
            Some(c) => match self.case_scenario(&draw, c) {
                Ok(s) => headline::evaluate(&s, stop),
                Err(e) => Headline::invalid(e.to_string()),
            },
            None => Headline::invalid(format!("no controller number {controller}")),
        };
        CaseRow {
            case: index,
            controller,
            seed: draw.seed,
            values: draw.values.iter().map(Sample::cell).collect(),
            status: headline.status,
            reason: headline.reason,
            metrics: headline.values,
        }
    }
}
