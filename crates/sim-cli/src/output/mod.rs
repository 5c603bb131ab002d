//! Run outputs: time-series CSV, `summary.json`, the resolved
//! `scenario.toml`, SVG figures and an offline `index.html`.
//!
//! [`run_scenario`] resolves and validates a [`Scenario`], runs it and writes
//! everything into one folder (default `out/<name>`). Every file is written
//! atomically (a temporary file in the same folder, then a rename).
//!
//! ## `timeseries.csv`
//!
//! One header line, then one row per logged sample: every
//! `sim.log_every`-th sample (`k mod log_every == 0`; 100 = 10 ms for the
//! paper) plus the last sample `k = N - 1`. Rows are written as the run goes;
//! after a divergence the file holds the complete, finite rows up to then.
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
//! `scenario`, `description`, `crate_version`, `status` (`"completed"` or
//! `"diverged"`), `diverged` (`{k, t, reason}` or `null`), `wall_time_s`,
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
pub mod timeseries;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use atomic::write_atomic;
use figures::{FigureMeta, write_figures};
use robot_model::RobotDynamics;
use sim::SimError;
use sim::metrics::{Metrics, MetricsRecorder};
use sim::runner::{Pipeline, RunOutcome, RunStatus};
use sim::scenario::Scenario;
use timeseries::{Columns, CsvRecorder, SeriesRecorder};

/// The crate version written into outputs.
pub const CRATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// At most this many rows are kept in memory for the figures (the paper run
/// logs 6,001).
pub const FIGURE_ROWS: usize = 20_000;

/// What to write besides the time series, summary and scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder; `None` = `out/<scenario name>`.
    pub out_dir: Option<PathBuf>,
    /// Draw the SVG figures. Default true.
    pub figures: bool,
    /// Write `index.html`. Default true.
    pub html: bool,
    /// Run the sampled loop's references and recording on a second thread
    /// ([`Built::run_pipelined`](sim::scenario::Built::run_pipelined)); `None`:
    /// one thread. Every output is the same either way, but for the wall
    /// times. Default: [`Pipeline::default`] when the machine offers two
    /// threads or more ([`std::thread::available_parallelism`]), else `None`
    /// (on one core the two threads would take turns, more slowly).
    pub pipeline: Option<Pipeline>,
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
    /// Wall-clock time of the simulation loop alone (s).
    pub wall_time_s: f64,
    /// Wall-clock time of everything, outputs included (s).
    pub total_time_s: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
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

impl RunReport {
    /// Whether all samples ran.
    pub fn completed(&self) -> bool {
        matches!(self.outcome.status, RunStatus::Completed)
    }

    /// A plain-text table of the main metrics (what the CLI prints).
    pub fn summary_table(&self) -> String {
        let m = &self.metrics;
        let mut s = String::new();
        let status = match &self.outcome.status {
            RunStatus::Completed => "completed".to_string(),
            RunStatus::Diverged { k, t, reason } => {
                format!("DIVERGED at k = {k} (t = {t} s): {reason}")
            }
        };
        let _ = writeln!(
            s,
            "scenario {}: {status}; {} samples, t_end = {} s, simulation {:.3} s wall",
            self.name, m.samples, m.t_end, self.wall_time_s
        );
        let _ = writeln!(
            s,
            "\n{:<8} {:>13} {:>13} {:>13} {:>11} {:>12} {:>13}",
            "joint", "RMS e", "RMS e last", "max |e|", "max |u|", "chattering", "q(t_end)"
        );
        for (j, name) in self.joint_names.iter().enumerate() {
            let get = |v: &[f64]| v.get(j).copied().unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "{:<8} {:>13.4e} {:>13.4e} {:>13.4e} {:>11.4} {:>12.4e} {:>13.9}   ({}, {})",
                name,
                get(&m.joint_rms),
                get(&m.joint_rms_window),
                get(&m.joint_max_abs),
                get(&m.max_abs_u),
                get(&m.chattering),
                get(&m.q_final),
                self.joint_units.get(j).map_or("", String::as_str),
                self.torque_units.get(j).map_or("", String::as_str),
            );
        }
        let _ = writeln!(
            s,
            "\n{:<8} {:>13} {:>13} {:>13}",
            "axis", "RMS e", "RMS e last", "max |e|"
        );
        for (a, name) in self.axis_names.iter().enumerate() {
            let get = |v: &[f64]| v.get(a).copied().unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "{:<8} {:>13.4e} {:>13.4e} {:>13.4e}   (m)",
                name,
                get(&m.task_rms),
                get(&m.task_rms_window),
                get(&m.task_max_abs)
            );
        }
        let _ = writeln!(
            s,
            "\n{:<10} {:>16} {:>16}",
            "controller", "eps_hat final", "|Theta|_F final"
        );
        for (c, name) in self.controller_names.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:<10} {:>16.10e} {:>16.10e}",
                name,
                m.eps_hat_final.get(c).copied().unwrap_or(f64::NAN),
                m.weight_norm_final.get(c).copied().unwrap_or(f64::NAN)
            );
        }
        let _ = writeln!(
            s,
            "\n(\"last\" = the window t >= {} s)\noutputs: {}",
            m.window_start_k as f64 * m.ts,
            self.out_dir.display()
        );
        s
    }
}

#[derive(Serialize)]
struct DivergedJson<'a> {
    k: u64,
    t: f64,
    reason: &'a str,
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    scenario: &'a str,
    description: &'a str,
    crate_version: &'static str,
    status: &'static str,
    diverged: Option<DivergedJson<'a>>,
    wall_time_s: f64,
    joint_names: &'a [String],
    axis_names: &'a [String],
    controller_names: &'a [String],
    timeseries_rows: u64,
    files: Vec<String>,
    metrics: &'a Metrics,
}

/// Resolve, validate and run `scenario`, writing every output (module docs).
///
/// Errors: an invalid scenario ([`SimError::Scenario`]) before anything is
/// written; an I/O failure. A divergence is not an error: the report says so
/// and the outputs describe the run up to it.
pub fn run_scenario(scenario: &Scenario, opts: &RunOptions) -> Result<RunReport, SimError> {
    let start = Instant::now();
    let resolved = scenario.resolved()?;
    let mut built = resolved.build()?;
    let out_dir = opts
        .out_dir
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&built.name));
    std::fs::create_dir_all(&out_dir)?;

    let n = built.n_samples();
    let ts = built.loop_cfg.ts;
    let window_start_t = built.window_start_k as f64 * ts;
    let meta = FigureMeta::new(
        &built.name,
        built.plant.robot().joints(),
        built.axis_names(),
        &built.part_names,
        window_start_t,
    );
    let columns = Columns::new(
        &meta.joints.iter().map(String::as_str).collect::<Vec<_>>(),
        &meta.axes.iter().map(String::as_str).collect::<Vec<_>>(),
        &meta.controllers,
    );
    let (dof, task_dim) = (meta.joints.len(), meta.axes.len());

    let mut csv = CsvRecorder::create(
        &out_dir.join("timeseries.csv"),
        columns.clone(),
        built.log_every,
    )?;
    let mut series = SeriesRecorder::new(columns, built.log_every, FIGURE_ROWS);
    let mut metrics = MetricsRecorder::new(dof, task_dim, n, built.window_start_k, ts);
    let loop_start = Instant::now();
    let outcome = {
        let mut rec = (&mut metrics, (&mut csv, &mut series));
        match &opts.pipeline {
            Some(p) => built.run_pipelined(&mut rec, p)?,
            None => built.run(&mut rec)?,
        }
    };
    let wall_time_s = loop_start.elapsed().as_secs_f64();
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
        wall_time_s,
        total_time_s: 0.0,
        files,
        joint_names: meta.joints,
        axis_names: meta.axes,
        controller_names: meta.controllers,
        joint_units: meta.joint_units,
        torque_units: meta.torque_units,
    };
    if opts.html {
        let html = index_html(&report, &resolved.description);
        report
            .files
            .push(write_atomic(&out_dir.join("index.html"), html.as_bytes())?);
    }
    report.files.push(out_dir.join("summary.json"));
    let json = summary_json(&report, &resolved.description, rows)?;
    write_atomic(&out_dir.join("summary.json"), json.as_bytes())?;
    report.total_time_s = start.elapsed().as_secs_f64();
    Ok(report)
}

fn file_names(report: &RunReport) -> Vec<String> {
    report
        .files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect()
}

fn summary_json(report: &RunReport, description: &str, rows: u64) -> Result<String, SimError> {
    let (status, diverged) = match &report.outcome.status {
        RunStatus::Completed => ("completed", None),
        RunStatus::Diverged { k, t, reason } => (
            "diverged",
            Some(DivergedJson {
                k: *k,
                t: *t,
                reason,
            }),
        ),
    };
    let json = SummaryJson {
        scenario: &report.name,
        description,
        crate_version: CRATE_VERSION,
        status,
        diverged,
        wall_time_s: report.wall_time_s,
        joint_names: &report.joint_names,
        axis_names: &report.axis_names,
        controller_names: &report.controller_names,
        timeseries_rows: rows,
        files: file_names(report),
        metrics: &report.metrics,
    };
    let mut text =
        serde_json::to_string_pretty(&json).map_err(|e| SimError::Io(std::io::Error::other(e)))?;
    text.push('\n');
    Ok(text)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6e}")
    } else {
        format!("{v}")
    }
}

/// The offline report page: status, metrics tables, every figure.
fn index_html(report: &RunReport, description: &str) -> String {
    let m = &report.metrics;
    let mut h = String::new();
    let name = escape(&report.name);
    let status = match &report.outcome.status {
        RunStatus::Completed => "<span class=\"ok\">completed</span>".to_string(),
        RunStatus::Diverged { k, t, reason } => format!(
            "<span class=\"bad\">diverged</span> at k = {k} (t = {t} s): {}",
            escape(reason)
        ),
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sim: {name}</title>\n<style>\n\
body {{ font-family: sans-serif; margin: 2em; max-width: 1100px; }}\n\
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em 0; }}\n\
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; font-variant-numeric: tabular-nums; }}\n\
th:first-child, td:first-child {{ text-align: left; }}\n\
img {{ max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }}\n\
.ok {{ color: #087; font-weight: bold; }} .bad {{ color: #c30; font-weight: bold; }}\n\
</style>\n</head>\n<body>\n<h1>Scenario <code>{name}</code></h1>\n<p>{}</p>\n\
<p>Status: {status}. {} of {} samples (Ts = {} s), t_end = {} s; simulation {:.3} s wall; sim {CRATE_VERSION}.</p>\n\
<p>Files: <a href=\"timeseries.csv\">timeseries.csv</a>, <a href=\"summary.json\">summary.json</a>, \
<a href=\"scenario.toml\">scenario.toml</a> (re-run with <code>sim run scenario.toml</code>).</p>\n",
        escape(description),
        m.samples,
        m.n_samples,
        m.ts,
        m.t_end,
        report.wall_time_s
    );
    let window_t = m.window_start_k as f64 * m.ts;
    let _ = write!(
        h,
        "<h2>Joints</h2>\n<table>\n<tr><th>joint</th><th>RMS e</th><th>RMS e (t &ge; {window_t} s)</th><th>max |e|</th>\
<th>max |e| (t &ge; {window_t} s)</th><th>max |u|</th><th>effort &Sigma;u&sup2;Ts</th><th>chattering</th>\
<th>chattering (t &ge; {window_t} s)</th><th>q(t_end)</th></tr>\n"
    );
    for (j, n) in report.joint_names.iter().enumerate() {
        let g = |v: &[f64]| cell(v.get(j).copied().unwrap_or(f64::NAN));
        let _ = writeln!(
            h,
            "<tr><td>{} ({}; u in {})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(n),
            escape(report.joint_units.get(j).map_or("", String::as_str)),
            escape(report.torque_units.get(j).map_or("", String::as_str)),
            g(&m.joint_rms),
            g(&m.joint_rms_window),
            g(&m.joint_max_abs),
            g(&m.joint_max_abs_window),
            g(&m.max_abs_u),
            g(&m.effort),
            g(&m.chattering),
            g(&m.chattering_window),
            g(&m.q_final),
        );
    }
    let _ = write!(
        h,
        "</table>\n<h2>Task space</h2>\n<table>\n<tr><th>axis (m)</th><th>RMS e</th><th>RMS e (t &ge; {window_t} s)</th>\
<th>max |e|</th><th>max |e| (t &ge; {window_t} s)</th></tr>\n"
    );
    for (a, n) in report.axis_names.iter().enumerate() {
        let g = |v: &[f64]| cell(v.get(a).copied().unwrap_or(f64::NAN));
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(n),
            g(&m.task_rms),
            g(&m.task_rms_window),
            g(&m.task_max_abs),
            g(&m.task_max_abs_window),
        );
    }
    let _ = write!(
        h,
        "</table>\n<h2>Adaptation</h2>\n<table>\n<tr><th>controller</th><th>eps_hat final</th><th>|Theta_hat|_F final</th></tr>\n"
    );
    for (c, n) in report.controller_names.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(n),
            cell(m.eps_hat_final.get(c).copied().unwrap_or(f64::NAN)),
            cell(m.weight_norm_final.get(c).copied().unwrap_or(f64::NAN)),
        );
    }
    h.push_str("</table>\n<h2>Figures</h2>\n");
    for f in file_names(report).iter().filter(|f| f.ends_with(".svg")) {
        let _ = writeln!(h, "<p><img src=\"{0}\" alt=\"{0}\"></p>", escape(f));
    }
    h.push_str("</body>\n</html>\n");
    h
}
