//! The headline result of one run: how it ended and a fixed list of named
//! metrics, the unit of comparisons and Monte Carlo sweeps.
//!
//! [`evaluate`] resolves, validates and runs a scenario on the calling
//! thread with only a [`MetricsRecorder`] (no file, no second thread), so
//! many runs can share a thread pool. An invalid scenario is not an error
//! here but a result with [`CaseStatus::Invalid`] and the reason, so that a
//! study of many cases reports it as one failed case.
//!
//! The metrics, in this order (`J` every joint name):
//! `rms_J`, `max_J` (joint error over the run), `rms_last_J`, `max_last_J`
//! (over the final window, the last 10 s by default), `max_u_J`,
//! `effort_J` (`Ts sum u^2`), `chat_J` (mean `|u_k - u_{k-1}|`), then the
//! totals `rms` (`sqrt(sum_J rms_J^2)`, the RMS of the error vector's norm),
//! `rms_last`, `max_u` (over joints), `effort` and `chat` (sums over joints).
//! Units are the joints' (m or rad; N or N m).

use std::sync::atomic::AtomicBool;

use robot_model::RobotDynamics;
use serde::Serialize;

use crate::metrics::{Metrics, MetricsRecorder};
use crate::runner::RunStatus;
use crate::scenario::{RunControl, Scenario};

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseStatus {
    /// Every sample ran.
    Completed,
    /// A quantity became non-finite or passed the divergence limit.
    Diverged,
    /// The scenario was refused before the first step.
    Invalid,
    /// The stop flag was raised before the end.
    Interrupted,
    /// The run stopped with an error (a reference point the kinematics
    /// refuse, a recorder's failure).
    Failed,
}

impl CaseStatus {
    /// The word written in tables and files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged => "diverged",
            Self::Invalid => "invalid",
            Self::Interrupted => "interrupted",
            Self::Failed => "failed",
        }
    }

    /// Parse [`as_str`](Self::as_str)'s word.
    pub fn parse(word: &str) -> Option<Self> {
        [
            Self::Completed,
            Self::Diverged,
            Self::Invalid,
            Self::Interrupted,
            Self::Failed,
        ]
        .into_iter()
        .find(|s| s.as_str() == word)
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Headline {
    /// How it ended.
    pub status: CaseStatus,
    /// Why it did not complete (divergence, refusal), if it did not.
    pub reason: Option<String>,
    /// The robot's joint names (empty when the scenario was refused before
    /// the robot was built).
    pub joint_names: Vec<String>,
    /// Simulated time reached (s).
    pub t_end: f64,
    /// The named metrics in the module's order; empty when invalid.
    pub values: Vec<(String, f64)>,
}

impl Headline {
    /// A refused case.
    pub fn invalid(reason: impl Into<String>) -> Self {
        Self {
            status: CaseStatus::Invalid,
            reason: Some(reason.into()),
            joint_names: Vec::new(),
            t_end: 0.0,
            values: Vec::new(),
        }
    }

    /// The headline of finished `metrics` of a robot with `joint_names`.
    pub fn from_metrics(metrics: &Metrics, status: &RunStatus, joint_names: Vec<String>) -> Self {
        let (status, reason) = match status {
            RunStatus::Completed => (CaseStatus::Completed, None),
            RunStatus::Diverged { k, t, reason } => (
                CaseStatus::Diverged,
                Some(format!("diverged at k = {k}, t = {t} s: {reason}")),
            ),
            RunStatus::Interrupted { k, t } => (
                CaseStatus::Interrupted,
                Some(format!("interrupted at k = {k}, t = {t} s")),
            ),
        };
        let values = metric_values(metrics, &joint_names);
        Self {
            status,
            reason,
            joint_names,
            t_end: metrics.t_end,
            values,
        }
    }

    /// The value of metric `name`, if present.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }
}

/// The metric names of a robot with `joint_names`, in the module's order.
pub fn metric_names(joint_names: &[String]) -> Vec<String> {
    let mut names = Vec::with_capacity(7 * joint_names.len() + 5);
    for prefix in PER_JOINT {
        names.extend(joint_names.iter().map(|j| format!("{prefix}_{j}")));
    }
    names.extend(TOTALS.iter().map(|s| s.to_string()));
    names
}

const PER_JOINT: [&str; 7] = [
    "rms", "max", "rms_last", "max_last", "max_u", "effort", "chat",
];
const TOTALS: [&str; 5] = ["rms", "rms_last", "max_u", "effort", "chat"];

fn metric_values(m: &Metrics, joint_names: &[String]) -> Vec<(String, f64)> {
    let per_joint: [&[f64]; 7] = [
        &m.joint_rms,
        &m.joint_max_abs,
        &m.joint_rms_window,
        &m.joint_max_abs_window,
        &m.max_abs_u,
        &m.effort,
        &m.chattering,
    ];
    let norm = |v: &[f64]| libm::sqrt(v.iter().map(|x| x * x).sum::<f64>());
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let totals = [
        norm(&m.joint_rms),
        norm(&m.joint_rms_window),
        max(&m.max_abs_u),
        sum(&m.effort),
        sum(&m.chattering),
    ];
    let names = metric_names(joint_names);
    let values = per_joint
        .iter()
        .flat_map(|v| v.iter().copied())
        .chain(totals);
    names.into_iter().zip(values).collect()
}

/// Resolve, validate and run `scenario` on this thread, recording only the
/// metrics; end early, as interrupted, once `stop` is raised.
pub fn evaluate(scenario: &Scenario, stop: Option<&AtomicBool>) -> Headline {
    let mut built = match scenario.resolved().and_then(|r| r.build()) {
        Ok(b) => b,
        Err(e) => return Headline::invalid(e.to_string()),
    };
    let joint_names: Vec<String> = built
        .plant
        .robot()
        .joints()
        .iter()
        .map(|j| j.name().to_string())
        .collect();
    let mut metrics = MetricsRecorder::new(
        joint_names.len(),
        built.axis_names().len(),
        built.n_samples(),
        built.window_start_k,
        built.loop_cfg.ts,
    );
    let control = RunControl {
        pipeline: None,
        stop,
    };
    match built.run_with(&mut metrics, &control) {
        Ok(outcome) => {
            let m = metrics.finish(&outcome);
            Headline::from_metrics(&m, &outcome.status, joint_names)
        }
        Err(e) => Headline {
            status: CaseStatus::Failed,
            reason: Some(e.to_string()),
            joint_names,
            t_end: 0.0,
            values: Vec::new(),
        },
    }
}
