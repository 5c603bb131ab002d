//! Run outputs: time-series CSV, `summary.json`, the resolved
//! `scenario.toml`, SVG figures and an offline `index.html`.
//!
//! [`run_scenario`] resolves and validates a [`Scenario`], estimates it
//! ([`Estimate`]: refused above the [`Limits`], before anything is written),
//! runs it and writes everything into one folder (default `out/<name>`).
//! Every file is written atomically (a temporary file in the same folder,
//! then a rename), also when the run diverges or is interrupted: the
//! outputs then describe the run up to where it stopped.
//!
//! ## `timeseries.csv`
//!
//! One header line, then one row per logged sample: every
//! `sim.log_every`-th sample (`k mod log_every == 0`; 100 = 10 ms for the
//! paper) plus the last sample `k = N - 1`. Rows are written as the run goes;
//! after a divergence or an interruption the file holds the complete, finite
//! rows up to then.
//! With joint names `J` (`gamma, psi, z` or `q1, q2`), task-axis names `A`
//! (`x, y, z` or `x, y`) and sub-controller names `C` (`nn1, nn2`):
//!
//! | columns | meaning | unit |
//! |---|---|---|
//! | `t` | `t_k = k Ts` | s |
//! | `q_J` | joint positions | m or rad |
//! | `qd_J` | joint velocities | m/s or rad/s |
//! | `q_d_J`, `qd_d_J` | reference positions and velocities | as above |
//! | `A` | task-space position `p = f(q)` (forward kinematics) | m |
//! | `A_d` | desired task-space position `p_d` | m |
//! | `e_J` | joint errors `e = q - q_d` (eq. 3) | m or rad |
//! | `e_p_A` | task-space errors `p - p_d` | m |
//! | `u_J` | torque `u_k` held over the sample | N or N m |
//! | `eps_hat_C` | sliding gain estimate that produced `u_k` (before the update) | N or N m |
//! | `theta_norm_C` | `|Theta_hat|_F` that produced `u_k` (before the update) | - |
//!
//! Numbers are written in Rust's shortest round-trip form (they parse back
//! to the same `f64`).
//!
//! ## `summary.json`
//!
//! `scenario`, `description`, `crate_version`, `status` (`"completed"`,
//! `"diverged"` or `"interrupted"`), `diverged` (`{k, t, reason}` or
//! `null`), `interrupted` (`{k, t}`, only when interrupted), `wall_time_s`,
//! the name lists `joint_names`, `axis_names`, `controller_names` that index
//! the per-joint / per-axis / per-controller vectors of `metrics` (the core's
//! [`Metrics`]), `timeseries_rows` and `files`.
//!
//! ## `scenario.toml`
//!
//! The resolved scenario (every default explicit) with the crate version in
//! a comment: `sim run <folder>/scenario.toml` repeats the run with
//! bit-identical time series and metrics.

pub mod atomic;
pub mod figures;
mod html;
mod summary;
pub mod timeseries;

pub use summary::RunSummary;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use atomic::{create_dir, write_atomic};
use figures::{FigureMeta, write_figures};
use robot_model::RobotDynamics;
use sim::Recorder;
use sim::metrics::{Metrics, MetricsRecorder};
use sim::record::NullRecorder;
use sim::runner::{Pipeline, RunOutcome, RunStatus};
use sim::scenario::{Built, RunControl, Scenario};
use timeseries::{Columns, CsvRecorder, SeriesRecorder};

use crate::RunError;
use crate::estimate::{Estimate, Limits};
use crate::progress::{ProgressBarThread, ProgressCounter};

/// The crate version written into outputs.
pub const CRATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// At most this many rows are kept in memory for the figures (the paper run
/// logs 6,001).
pub const FIGURE_ROWS: usize = 20_000;

/// A run longer than this (s, estimated) shows a progress bar.
pub const PROGRESS_AFTER_S: f64 = 2.0;

/// When a run shows a progress bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProgressMode {
    /// Never.
    #[default]
    Never,
    /// When the run is estimated to take more than [`PROGRESS_AFTER_S`].
    Auto,
    /// For every run.
    Always,
}

/// How to run, and what to write besides the time series, summary and scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder; `None` = `out/<scenario name>`.
    pub out_dir: Option<PathBuf>,
    /// Draw the SVG figures. Default true.
    pub figures: bool,
    /// Write `index.html`. Default true.
    pub html: bool,
    /// Run the sampled loop's references and recording on a second thread
    /// ([`Built::run_with`]); `None`: one thread. Every output is the same
    /// either way, but for the wall times. Default: [`Pipeline::default`]
    /// when the machine offers two threads or more
    /// ([`std::thread::available_parallelism`]), else `None` (on one core
    /// the two threads would take turns, more slowly).
    pub pipeline: Option<Pipeline>,
    /// Refuse runs above these limits (`None`: any size). Default
    /// [`Limits::default`].
    pub limits: Option<Limits>,
    /// When to show a progress bar on stderr (never drawn when stderr is not
    /// a terminal). Default [`ProgressMode::Never`].
    pub progress: ProgressMode,
    /// End the run, as interrupted, once this flag is raised (e.g. by
    /// SIGINT). Default `None`.
    pub stop: Option<Arc<AtomicBool>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out_dir: None,
            figures: true,
            html: true,
            pipeline: std::thread::available_parallelism()
                .is_ok_and(|n| n.get() >= 2)
                .then(Pipeline::default),
            limits: Some(Limits::default()),
            progress: ProgressMode::Never,
            stop: None,
        }
    }
}

/// The result of [`run_scenario`].
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Scenario name.
    pub name: String,
    /// Where the outputs went.
    pub out_dir: PathBuf,
    /// How the run ended, final state.
    pub outcome: RunOutcome,
    /// Every summary metric.
    pub metrics: Metrics,
    /// What the run was estimated to cost before it started.
    pub estimate: Estimate,
    /// Wall-clock time of the simulation loop alone (s).
    pub wall_time_s: f64,
    /// Wall-clock time of everything, outputs included (s).
    pub total_time_s: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The robot, in a few words.
    pub robot: String,
    /// Joint names (index the per-joint metrics).
    pub joint_names: Vec<String>,
    /// Task-axis names (index the per-axis metrics).
    pub axis_names: Vec<String>,
    /// Sub-controller names (index the per-controller metrics).
    pub controller_names: Vec<String>,
    /// Unit of each joint coordinate.
    pub joint_units: Vec<String>,
    /// Unit of each joint torque.
    pub torque_units: Vec<String>,
}

/// A scenario resolved, built and estimated, not yet run ([`prepare`]).
#[derive(Debug)]
pub struct Prepared {
    resolved: Scenario,
    built: Built,
    meta: FigureMeta,
    columns: Columns,
    estimate: Estimate,
    started: Instant,
}

/// Resolve, validate and estimate `scenario` (module docs); nothing is
/// written.
///
/// Errors: an invalid scenario ([`SimError::Scenario`](sim::SimError::Scenario));
/// a run above `opts.limits` ([`RunError::TooLarge`]).
pub fn prepare(scenario: &Scenario, opts: &RunOptions) -> Result<Prepared, RunError> {
    let started = Instant::now();
    let resolved = scenario.resolved()?;
    let built = resolved.build()?;
    let meta = FigureMeta::new(
        &built.name,
        built.plant.robot().joints(),
        built.axis_names(),
        &built.part_names,
        built.window_start_k as f64 * built.loop_cfg.ts,
    );
    let columns = Columns::new(
        &meta.joints.iter().map(String::as_str).collect::<Vec<_>>(),
        &meta.axes.iter().map(String::as_str).collect::<Vec<_>>(),
        &meta.controllers,
    );
    let estimate = Estimate::of(&resolved, &columns)?;
    if let Some(limits) = opts.limits
        && estimate.exceeds(&limits)
    {
        return Err(RunError::TooLarge {
            name: built.name.clone(),
            estimate,
            limits,
        });
    }
    Ok(Prepared {
        resolved,
        built,
        meta,
        columns,
        estimate,
        started,
    })
}

impl Prepared {
    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.built.name
    }

    /// What the run will cost.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// The built scenario that [`run`](Self::run) will run (its names,
    /// timing and parts, e.g. for a recorder of
    /// [`run_recording`](Self::run_recording)).
    pub fn built(&self) -> &Built {
        &self.built
    }

    /// Run the scenario and write every output (module docs).
    ///
    /// Errors: an I/O failure, which names the file and the operation
    /// ([`SimError::File`](sim::SimError::File)). A divergence or an
    /// interruption is not an error: the report says so and the outputs
    /// describe the run up to it.
    pub fn run(self, opts: &RunOptions) -> Result<RunReport, RunError> {
        self.run_recording(opts, &mut NullRecorder)
    }

    /// [`run`](Self::run), handing every sample also to `extra` (after the
    /// recorders of the outputs, on the same thread as they): a caller's
    /// own record of the run whose files are written, e.g. the arrays of
    /// the Python bindings. `extra` changes nothing in the outputs (but the
    /// wall time); it sees every sample the loop runs, so also the rows of
    /// `timeseries.csv`.
    pub fn run_recording<Rec: Recorder + Send>(
        self,
        opts: &RunOptions,
        extra: &mut Rec,
    ) -> Result<RunReport, RunError> {
        let Self {
            resolved,
            mut built,
            meta,
            columns,
            estimate,
            started,
        } = self;
        let out_dir = opts
            .out_dir
            .clone()
            .unwrap_or_else(|| Path::new("out").join(&built.name));
        create_dir(&out_dir)?;
        let n = built.n_samples();
        let ts = built.loop_cfg.ts;

        let mut csv = CsvRecorder::create(
            &out_dir.join("timeseries.csv"),
            columns.clone(),
            built.log_every,
        )?;
        let mut series = SeriesRecorder::new(columns, built.log_every, FIGURE_ROWS);
        let mut metrics = MetricsRecorder::new(
            meta.joints.len(),
            meta.axes.len(),
            n,
            built.window_start_k,
            ts,
        );
        let counter = ProgressCounter::default();
        let bar = match opts.progress {
            ProgressMode::Never => false,
            ProgressMode::Auto => estimate.wall_s > PROGRESS_AFTER_S,
            ProgressMode::Always => true,
        }
        .then(|| ProgressBarThread::spawn(counter.clone(), n, ts));
        let control = RunControl {
            pipeline: opts.pipeline,
            stop: opts.stop.as_deref(),
        };
        let loop_start = Instant::now();
        let outcome = {
            let mut rec = (&mut metrics, (&mut csv, (&mut series, (counter, extra))));
            built.run_with(&mut rec, &control)
        };
        let wall_time_s = loop_start.elapsed().as_secs_f64();
        if let Some(bar) = bar {
            bar.finish();
        }
        let outcome = outcome?;
        let rows = csv.rows();
        let mut files = vec![csv.commit()?];
        let metrics = metrics.finish(&outcome);

        let mut toml = format!(
            "# Resolved scenario `{}`, written by sim {CRATE_VERSION}.\n# Repeat this run exactly with: sim run <this file>\n",
            built.name
        );
        toml.push_str(&resolved.to_toml_string()?);
        files.push(write_atomic(
            &out_dir.join("scenario.toml"),
            toml.as_bytes(),
        )?);

        if opts.figures {
            files.extend(write_figures(&out_dir, &series, &meta)?);
        }

        let mut report = RunReport {
            name: built.name.clone(),
            out_dir: out_dir.clone(),
            outcome,
            metrics,
            estimate,
            wall_time_s,
            total_time_s: 0.0,
            files,
            robot: built.plant.robot().description(),
            joint_names: meta.joints,
            axis_names: meta.axes,
            controller_names: meta.controllers,
            joint_units: meta.joint_units,
            torque_units: meta.torque_units,
        };
        if opts.html {
            let html = html::index_html(&report, &resolved.description);
            report
                .files
                .push(write_atomic(&out_dir.join("index.html"), html.as_bytes())?);
        }
        report.files.push(out_dir.join("summary.json"));
        let json = summary::summary_json(&report, &resolved.description, rows)?;
        write_atomic(&out_dir.join("summary.json"), json.as_bytes())?;
        report.total_time_s = started.elapsed().as_secs_f64();
        Ok(report)
    }
}

/// [`prepare`] and [`Prepared::run`] in one call.
pub fn run_scenario(scenario: &Scenario, opts: &RunOptions) -> Result<RunReport, RunError> {
    prepare(scenario, opts)?.run(opts)
}

impl RunReport {
    /// Whether all samples ran.
    pub fn completed(&self) -> bool {
        matches!(self.outcome.status, RunStatus::Completed)
    }

    /// Whether the run was interrupted.
    pub fn interrupted(&self) -> bool {
        matches!(self.outcome.status, RunStatus::Interrupted { .. })
    }
}
