//! The table's rows: what each measures and the criterion benchmark that
//! does, and the folder criterion writes it to.

use std::path::PathBuf;

/// Simulated seconds of the paper run (`LoopConfig::paper()` and
/// `scenarios/paper.toml`: 600,000 samples of 0.1 ms).
const PAPER_SECONDS: f64 = 60.0;

/// What a row shows of its benchmark's median.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    /// The median time.
    Time,
    /// Simulated seconds per wall second of a run of `sim_seconds`.
    RealTimeFactor { sim_seconds: f64 },
}

/// One table row: what it measures and the criterion benchmark that does.
#[derive(Debug, Clone, Copy)]
pub(super) struct Row {
    pub(super) what: &'static str,
    /// Criterion's group (the whole id of a `bench_function` on `Criterion`).
    group: &'static str,
    /// The function of a `benchmark_group`, if any.
    function: Option<&'static str>,
    pub(super) kind: Kind,
}

impl Row {
    const fn time(what: &'static str, group: &'static str, function: Option<&'static str>) -> Self {
        Self {
            what,
            group,
            function,
            kind: Kind::Time,
        }
    }

    const fn factor(what: &'static str, group: &'static str, function: &'static str) -> Self {
        Self {
            what,
            group,
            function: Some(function),
            kind: Kind::RealTimeFactor {
                sim_seconds: PAPER_SECONDS,
            },
        }
    }

    /// The id criterion prints.
    pub(super) fn id(&self) -> String {
        match self.function {
            Some(f) => format!("{}/{f}", self.group),
            None => self.group.to_owned(),
        }
    }

    /// The folder under `target/criterion`: criterion replaces `/` (and a
    /// few other characters) inside a group or function name with `_`.
    pub(super) fn dir(&self) -> PathBuf {
        let mut dir = PathBuf::from(filename_safe(self.group));
        if let Some(f) = self.function {
            dir.push(filename_safe(f));
        }
        dir
    }
}

/// Criterion's `make_filename_safe` (0.8), without the length limit our ids
/// stay far below.
fn filename_safe(name: &str) -> String {
    name.replace(['?', '"', '/', '\\', '*', '<', '>', ':', '|', '^'], "_")
}

/// The table, top to bottom. Existing ids only: saved baselines refer to them.
pub(super) const ROWS: &[Row] = &[
    Row::time(
        "NN1 basis, 8 inputs x 11 (gamma, psi)",
        "basis/nn1_paper_8x11",
        None,
    ),
    Row::time("NN2 basis, 4 inputs x 11 (z)", "basis/nn2_paper_4x11", None),
    Row::time(
        "controller step (evaluate_and_step)",
        "paper_sampled_step_any",
        None,
    ),
    Row::time("RK4 plant step", "part/rk4_plant_step", None),
    Row::time(
        "one sample (reference, controller, plant, metrics)",
        "sample/paper_nn_metrics",
        None,
    ),
    Row::time(
        "one sample on the UR5e (controller, plant)",
        "sample/ur5e_nn_step",
        None,
    ),
    Row::time(
        "60 s paper loop, one thread",
        "run",
        Some("paper_60s_metrics"),
    ),
    Row::time(
        "60 s paper loop, two threads (pipelined)",
        "run",
        Some("paper_60s_metrics_pipelined"),
    ),
    Row::time(
        "sim run paper, end to end (every output)",
        "io",
        Some("run_paper_end_to_end"),
    ),
    Row::time(
        "sweep of 8 short runs, 1 thread (the 2-thread speed-up is the ratio)",
        "sweep",
        Some("threads-1"),
    ),
    Row::time(
        "sweep of 8 short runs, 2 threads",
        "sweep",
        Some("threads-2"),
    ),
    Row::factor(
        "real-time factor, 60 s loop on one thread",
        "run",
        "paper_60s_metrics",
    ),
    Row::factor(
        "real-time factor, 60 s loop on two threads",
        "run",
        "paper_60s_metrics_pipelined",
    ),
    Row::factor(
        "real-time factor, sim run paper end to end",
        "io",
        "run_paper_end_to_end",
    ),
];

// Rows for the tests of this module and of its siblings.
#[cfg(test)]
pub(super) const SAMPLE: Row = Row::time("one sample", "sample/paper_nn_metrics", None);
#[cfg(test)]
pub(super) const LOOP: Row = Row::time("loop", "run", Some("paper_60s_metrics"));
#[cfg(test)]
pub(super) const LOOP_RTF: Row = Row::factor("rtf", "run", "paper_60s_metrics");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_find_criterion_folders() {
        assert_eq!(SAMPLE.id(), "sample/paper_nn_metrics");
        assert_eq!(SAMPLE.dir(), PathBuf::from("sample_paper_nn_metrics"));
        assert_eq!(LOOP.id(), "run/paper_60s_metrics");
        assert_eq!(LOOP.dir(), PathBuf::from("run/paper_60s_metrics"));
        assert_eq!(
            filename_safe("basis/joint_grid_3d_11^3"),
            "basis_joint_grid_3d_11_3"
        );
    }
}
