//! `sim compare`: every (scenario, controller) pair, run in parallel, and one
//! table of their headline metrics.
//!
//! A pair is a scenario with its controller replaced by one of the paper's
//! variants ([`VariantName::ALL`], through [`Scenario::with_controller`]);
//! a scenario whose own controller is written out as explicit
//! sub-controllers (no `variant`, some parts) is also run as written, under
//! the controller name [`AS_WRITTEN`]. Every variant applies to every robot:
//! a pair the validator refuses is a row with status `invalid` and the
//! reason, a run that diverges a row with status `diverged`.
//!
//! Each pair is one [`evaluate`] call (the run on the calling thread with
//! only the metrics recorded); [`run`] spreads the pairs over a local rayon
//! pool and returns the rows in the pairs' order, so the outputs are the
//! same bytes whatever the number of threads. Once the stop flag is raised,
//! the runs under way end as interrupted and no new pair starts.
//!
//! [`write()`] writes, into one folder (default `out/compare`), each file
//! atomically:
//!
//! | file | content |
//! |---|---|
//! | `compare.md` | the Markdown table ([`markdown`]), as printed |
//! | `compare.csv` | one row per pair, one column per named metric ([`csv()`]) |
//! | `compare.json` | one object per pair, every field ([`json`]) |
//! | `compare.svg` | grouped bars of `rms_last` and `chat` ([`figure`]) |
//! | `index.html` | the table, the figure and the reasons, offline |
//!
//! The metrics are [`sim::headline`]'s: per joint `J` `rms_J`, `max_J`,
//! `rms_last_J`, `max_last_J`, `max_u_J`, `effort_J`, `chat_J`, and the
//! totals `rms`, `rms_last`, `max_u`, `effort`, `chat`. Numbers have 4
//! significant digits in the Markdown and HTML tables and Rust's shortest
//! round-trip form in the CSV and JSON files.

pub mod figure;
mod html;
pub mod table;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;
use sim::headline::{CaseStatus, Headline, evaluate, metric_names};
use sim::scenario::{Scenario, ScenarioError, VariantName};
use sim::{SimError, registry};

use crate::output::atomic::{create_dir, write_atomic};

pub use table::{csv, json, markdown};

/// The controller name of a scenario run with its own, explicit
/// sub-controllers.
pub const AS_WRITTEN: &str = "as-written";

/// The default output folder.
pub const DEFAULT_OUT: &str = "out/compare";

/// What can stop a comparison before or while it runs.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A controller name that is neither a variant nor [`AS_WRITTEN`].
    #[error("unknown controller `{name}` (known: {known})")]
    UnknownController {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
    /// A scenario that cannot be loaded (unknown name, unreadable or
    /// malformed file).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The thread pool could not be started.
    #[error("cannot start {jobs} worker threads: {reason}")]
    Pool {
        /// The threads asked for.
        jobs: usize,
        /// The pool's message.
        reason: String,
    },
    /// Writing an output failed (the error names the file).
    #[error(transparent)]
    Io(#[from] SimError),
}

/// The controller of a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Controller {
    /// The scenario with its controller replaced by this variant.
    Variant(VariantName),
    /// The scenario's own explicit sub-controllers ([`AS_WRITTEN`]).
    AsWritten,
}

impl Controller {
    /// Every controller, in table order: [`VariantName::ALL`], then
    /// [`AS_WRITTEN`].
    pub fn all() -> Vec<Self> {
        VariantName::ALL
            .into_iter()
            .map(Self::Variant)
            .chain([Self::AsWritten])
            .collect()
    }

    /// The name in tables, files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Variant(v) => v.as_str(),
            Self::AsWritten => AS_WRITTEN,
        }
    }

    /// The controller called `name`.
    pub fn parse(name: &str) -> Result<Self, CompareError> {
        if name == AS_WRITTEN {
            return Ok(Self::AsWritten);
        }
        // The list of variants is the enum's; only its parse is trusted.
        name.parse::<VariantName>().map(Self::Variant).map_err(|_| {
            CompareError::UnknownController {
                name: name.to_string(),
                known: Self::all()
                    .iter()
                    .map(|c| c.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            }
        })
    }

    /// Whether this controller gives a pair for `scenario`: every variant
    /// does; [`AsWritten`](Self::AsWritten) only for a scenario with
    /// explicit sub-controllers ([`has_own_controller`]).
    pub fn applies_to(self, scenario: &Scenario) -> bool {
        match self {
            Self::Variant(_) => true,
            Self::AsWritten => has_own_controller(scenario),
        }
    }
}

/// Parse controller names (repeats kept once, in the order first given).
pub fn parse_controllers<S: AsRef<str>>(names: &[S]) -> Result<Vec<Controller>, CompareError> {
    let mut out = Vec::new();
    for n in names {
        let c = Controller::parse(n.as_ref().trim())?;
        if !out.contains(&c) {
            out.push(c);
        }
    }
    Ok(out)
}

/// Whether `scenario`'s controller is explicit sub-controllers rather than
/// a variant (or the default), so that running it as written differs from
/// every variant.
pub fn has_own_controller(scenario: &Scenario) -> bool {
    scenario.controller.variant.is_none() && !scenario.controller.parts.is_empty()
}

/// The scenarios named (built-in names or scenario files, repeats kept
/// once); with none, every built-in scenario in [`registry::BUILT_INS`]
/// order.
pub fn load_scenarios<S: AsRef<str>>(names: &[S]) -> Result<Vec<Scenario>, CompareError> {
    if names.is_empty() {
        return registry::BUILT_INS
            .iter()
            .map(|b| registry::scenario(b.name).map_err(CompareError::from))
            .collect();
    }
    let mut seen: Vec<&str> = Vec::new();
    let mut out = Vec::new();
    for n in names {
        let n = n.as_ref();
        if seen.contains(&n) {
            continue;
        }
        seen.push(n);
        out.push(registry::load(n)?);
    }
    Ok(out)
}

/// One (scenario, controller) pair, ready to run.
#[derive(Debug, Clone)]
pub struct Pair {
    /// The scenario's name ([`Scenario::display_name`]).
    pub scenario_name: String,
    /// The controller.
    pub controller: Controller,
    /// The scenario to run: the controller replaced (unless as written)
    /// and the duration applied.
    pub scenario: Scenario,
}

/// The pairs of `scenarios` x `controllers`, scenario-major in the orders
/// given, leaving out the controllers that do not apply
/// ([`Controller::applies_to`]); `duration` (s), when given, replaces every
/// run's length ([`Scenario::with_duration`]).
pub fn pairs(
    scenarios: &[Scenario],
    controllers: &[Controller],
    duration: Option<f64>,
) -> Vec<Pair> {
    let mut out = Vec::new();
    for s in scenarios {
        for &c in controllers.iter().filter(|c| c.applies_to(s)) {
            let mut scenario = match c {
                Controller::Variant(v) => s.clone().with_controller(v),
                Controller::AsWritten => s.clone(),
            };
            if let Some(d) = duration {
                scenario = scenario.with_duration(d);
            }
            out.push(Pair {
                scenario_name: s.display_name().to_string(),
                controller: c,
                scenario,
            });
        }
    }
    out
}

/// The result of one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The scenario's name.
    pub scenario: String,
    /// The controller's name.
    pub controller: String,
    /// How the run ended and its metrics.
    pub headline: Headline,
}

/// The rows of a comparison, in the pairs' order.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One row per pair that ran (every pair, unless interrupted).
    pub rows: Vec<Row>,
    /// The number of pairs planned.
    pub planned: usize,
}

impl Comparison {
    /// Whether some pair was interrupted or never started.
    pub fn interrupted(&self) -> bool {
        self.rows.len() < self.planned
            || self
                .rows
                .iter()
                .any(|r| r.headline.status == CaseStatus::Interrupted)
    }

    /// The metric names of every row's robot, each once, in the order first
    /// seen ([`metric_names`]): the CSV's metric columns.
    pub fn metric_columns(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            for n in metric_names(&r.headline.joint_names) {
                if !out.contains(&n) {
                    out.push(n);
                }
            }
        }
        out
    }

    /// How many rows were interrupted while running.
    pub fn interrupted_rows(&self) -> usize {
        self.rows
            .iter()
            .filter(|r| r.headline.status == CaseStatus::Interrupted)
            .count()
    }

    /// The row of `scenario` under `controller`, if it ran.
    pub fn row(&self, scenario: &str, controller: &str) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.scenario == scenario && r.controller == controller)
    }
}

/// Run every pair on a local pool of `jobs` threads (at least one), each
/// pair single-threaded ([`evaluate`]); `on_done` is called, from the worker
/// thread, as each pair finishes, with its wall time. Once `stop` is raised
/// the runs under way end as interrupted and the pairs not started are left
/// out. The rows come back in the pairs' order whatever `jobs` is.
pub fn run(
    pairs: &[Pair],
    jobs: usize,
    stop: Option<&AtomicBool>,
    on_done: &(dyn Fn(&Row, Duration) + Sync),
) -> Result<Comparison, CompareError> {
    let jobs = jobs.max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("compare-{i}"))
        .build()
        .map_err(|e| CompareError::Pool {
            jobs,
            reason: e.to_string(),
        })?;
    let results: Vec<Option<Row>> = pool.install(|| {
        pairs
            .par_iter()
            // One pair per task: runs differ in length by orders of
            // magnitude, so the threads take pairs one at a time.
            .with_max_len(1)
            .map(|p| {
                if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                    return None;
                }
                let started = Instant::now();
                let row = Row {
                    scenario: p.scenario_name.clone(),
                    controller: p.controller.name().to_string(),
                    headline: evaluate(&p.scenario, stop),
                };
                on_done(&row, started.elapsed());
                Some(row)
            })
            .collect()
    });
    Ok(Comparison {
        rows: results.into_iter().flatten().collect(),
        planned: pairs.len(),
    })
}

/// Write every output of `comparison` into `dir` (created if needed; the
/// module docs list the files), each atomically; returns the files written.
pub fn write(comparison: &Comparison, dir: &Path) -> Result<Vec<PathBuf>, CompareError> {
    create_dir(dir)?;
    let md = markdown(comparison);
    let svg = figure::svg(comparison)?;
    let files = [
        ("compare.md", md.clone()),
        ("compare.csv", csv(comparison)?),
        ("compare.json", json(comparison)),
        ("compare.svg", svg),
        ("index.html", html::index_html(comparison)),
    ];
    let mut written = Vec::with_capacity(files.len());
    for (name, text) in files {
        written.push(write_atomic(&dir.join(name), text.as_bytes())?);
    }
    Ok(written)
}
