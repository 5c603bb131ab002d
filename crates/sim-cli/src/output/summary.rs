//! The run's summary: the table the CLI prints and `summary.json`.

use std::fmt::Write as _;

use serde::Serialize;

use super::{CRATE_VERSION, RunReport};
use sim::SimError;
use sim::metrics::Metrics;
use sim::runner::RunStatus;

impl RunReport {
    /// A plain-text table of the main metrics (what the CLI prints).
    pub fn summary_table(&self) -> String {
        let m = &self.metrics;
        let mut s = String::new();
        let status = match &self.outcome.status {
            RunStatus::Completed => "completed".to_string(),
            RunStatus::Diverged { k, t, reason } => {
                format!("DIVERGED at k = {k} (t = {t} s): {reason}")
            }
            RunStatus::Interrupted { k, t } => format!("INTERRUPTED at k = {k} (t = {t} s)"),
        };
        let _ = writeln!(
            s,
            "scenario {}: {status}; {} samples, t_end = {} s, simulation {:.3} s wall",
            self.name, m.samples, m.t_end, self.wall_time_s
        );
        // The name column fits the longest joint or axis name (8 at least).
        let w = self
            .joint_names
            .iter()
            .chain(&self.axis_names)
            .map(|n| n.chars().count())
            .fold(8, usize::max);
        let _ = writeln!(
            s,
            "\n{:<w$} {:>13} {:>13} {:>13} {:>11} {:>12} {:>13}",
            "joint", "RMS e", "RMS e last", "max |e|", "max |u|", "chattering", "q(t_end)"
        );
        for (j, name) in self.joint_names.iter().enumerate() {
            let get = |v: &[f64]| v.get(j).copied().unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "{:<w$} {:>13.4e} {:>13.4e} {:>13.4e} {:>11.4} {:>12.4e} {:>13.9}   ({}, {})",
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
            "\n{:<w$} {:>13} {:>13} {:>13}",
            "axis", "RMS e", "RMS e last", "max |e|"
        );
        for (a, name) in self.axis_names.iter().enumerate() {
            let get = |v: &[f64]| v.get(a).copied().unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "{:<w$} {:>13.4e} {:>13.4e} {:>13.4e}   (m)",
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
struct InterruptedJson {
    k: u64,
    t: f64,
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    scenario: &'a str,
    description: &'a str,
    crate_version: &'static str,
    status: &'static str,
    diverged: Option<DivergedJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    interrupted: Option<InterruptedJson>,
    wall_time_s: f64,
    joint_names: &'a [String],
    axis_names: &'a [String],
    controller_names: &'a [String],
    timeseries_rows: u64,
    files: &'a [String],
    metrics: &'a Metrics,
}

/// What `summary.json` says about one run, for a caller that ran the
/// scenario through the library (e.g. with recorders of its own) and wants
/// the same document without a [`RunReport`]: [`to_json`](Self::to_json)
/// is the text [`run_scenario`](super::run_scenario) writes, given the same
/// values.
#[derive(Debug, Clone, Copy)]
pub struct RunSummary<'a> {
    /// The scenario's name (`Built::name`).
    pub scenario: &'a str,
    /// The scenario's description.
    pub description: &'a str,
    /// How the run ended.
    pub status: &'a RunStatus,
    /// Wall-clock time of the simulation loop (s).
    pub wall_time_s: f64,
    /// Joint names (index the per-joint metrics).
    pub joint_names: &'a [String],
    /// Task-axis names (index the per-axis metrics).
    pub axis_names: &'a [String],
    /// Sub-controller names (index the per-controller metrics).
    pub controller_names: &'a [String],
    /// Rows of `timeseries.csv` (the logged samples whose values are all finite).
    pub timeseries_rows: u64,
    /// Names of the files written (empty when none was).
    pub files: &'a [String],
    /// The run's metrics.
    pub metrics: &'a Metrics,
}

impl RunSummary<'_> {
    /// The `summary.json` document (module docs of [`output`](super)),
    /// pretty-printed, with a final newline.
    pub fn to_json(&self) -> Result<String, SimError> {
        let (status, diverged, interrupted) = match self.status {
            RunStatus::Completed => ("completed", None, None),
            RunStatus::Diverged { k, t, reason } => (
                "diverged",
                Some(DivergedJson {
                    k: *k,
                    t: *t,
                    reason,
                }),
                None,
            ),
            RunStatus::Interrupted { k, t } => {
                ("interrupted", None, Some(InterruptedJson { k: *k, t: *t }))
            }
        };
        let json = SummaryJson {
            scenario: self.scenario,
            description: self.description,
            crate_version: CRATE_VERSION,
            status,
            diverged,
            interrupted,
            wall_time_s: self.wall_time_s,
            joint_names: self.joint_names,
            axis_names: self.axis_names,
            controller_names: self.controller_names,
            timeseries_rows: self.timeseries_rows,
            files: self.files,
            metrics: self.metrics,
        };
        let mut text = serde_json::to_string_pretty(&json)
            .map_err(|e| SimError::Io(std::io::Error::other(e)))?;
        text.push('\n');
        Ok(text)
    }
}

pub(super) fn file_names(report: &RunReport) -> Vec<String> {
    report
        .files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect()
}

pub(super) fn summary_json(
    report: &RunReport,
    description: &str,
    rows: u64,
) -> Result<String, SimError> {
    RunSummary {
        scenario: &report.name,
        description,
        status: &report.outcome.status,
        wall_time_s: report.wall_time_s,
        joint_names: &report.joint_names,
        axis_names: &report.axis_names,
        controller_names: &report.controller_names,
        timeseries_rows: rows,
        files: &file_names(report),
        metrics: &report.metrics,
    }
    .to_json()
}
