//! A run: the scenario's loop with the metrics recorder and a recorder of
//! the logged samples as arrays, with or without the CLI's output folder.
//!
//! Without `out`, the scenario runs through the library exactly as
//! `sim_cli::Prepared::run` runs it (the same loop, the same pipeline, a
//! [`MetricsRecorder`] with the same window), and `summary.json`'s document
//! comes from `sim-cli`'s [`RunSummary`] (its `files` empty: none was
//! written). With `out`, it is `sim-cli`'s own run
//! ([`Prepared::run_recording`](sim_cli::Prepared::run_recording)) that writes
//! the folder, with the array recorder beside the CLI's recorders, and the
//! document is the `summary.json` written there: one run, the arrays and the
//! files of the same samples.
//!
//! The loop runs on the calling thread with the GIL released (the
//! two-thread loop's worker beside it, as in `sim run`). Ctrl-C (SIGINT)
//! meanwhile raises the loop's stop flag, and the run ends, as in `sim
//! run`, at the next sample with the status `"interrupted"` (the outputs
//! and arrays up to there complete); the KeyboardInterrupt it also is to
//! Python is then dropped, unless it came after the run had ended.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use numpy::PyArray1;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use robot_model::RobotDynamics;
use signal_hook::consts::SIGINT;
use sim::SimError;
use sim::metrics::MetricsRecorder;
use sim::record::{Recorder, SampleRecord};
use sim::runner::RunStatus;
use sim::scenario::{Built, RunControl};
use sim_cli::output::RunSummary;
use sim_cli::output::timeseries::{Columns, is_logged};
use sim_cli::{RunOptions, prepare};

use crate::convert::array2;
use crate::errors::{ScenarioError, run_error, scenario_error, sim_error};
use crate::scenario::load;

/// The largest memory the logged samples of a run may take as arrays
/// (bytes); a run that would need more is refused before its first step
/// (raise `sim.log_every`).
const MAX_ARRAY_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// Run `work` on this thread with the GIL released, `stop` raised by
/// SIGINT meanwhile; then let Python handle its pending signals. Returns
/// `work`'s result and the exception a signal handler raised, if any
/// (KeyboardInterrupt for Ctrl-C).
///
/// The SIGINT action (signal-hook's) is chained to the handler in place,
/// Python's, which so still records the signal; it is removed once `work`
/// returns. Should it not be installed, the run just cannot be
/// interrupted (Python raises KeyboardInterrupt after it).
pub(crate) fn run_interruptible<T: Send>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    let action = signal_hook::flag::register(SIGINT, Arc::clone(stop)).ok();
    let result = py.detach(work);
    if let Some(id) = action {
        signal_hook::low_level::unregister(id);
    }
    (result, py.check_signals().err())
}

/// The logged samples of a run, one growing buffer per quantity (row-major
/// within a quantity): the rows of `timeseries.csv`, every `log_every`-th
/// sample and the last, those whose values are all finite.
pub(crate) struct ArrayRecorder {
    columns: Columns,
    row: Vec<f64>,
    log_every: u64,
    parts: usize,
    rows: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    p: Vec<f64>,
    p_d: Vec<f64>,
    u: Vec<f64>,
    eps_hat: Vec<f64>,
    weight_norm: Vec<f64>,
}

/// The joint, axis and sub-controller names of a built scenario.
pub(crate) fn names(built: &Built) -> (Vec<String>, Vec<String>, Vec<String>) {
    (
        built
            .plant
            .robot()
            .joints()
            .iter()
            .map(|j| j.name().to_string())
            .collect(),
        built.axis_names().iter().map(|a| a.to_string()).collect(),
        built.part_names.clone(),
    )
}

impl ArrayRecorder {
    /// The recorder of `built`'s logged rows (with `timeseries.csv`'s columns).
    pub(crate) fn new(built: &Built) -> Self {
        let (joints, axes, parts) = names(built);
        let j: Vec<&str> = joints.iter().map(String::as_str).collect();
        let a: Vec<&str> = axes.iter().map(String::as_str).collect();
        let columns = Columns::new(&j, &a, &parts);
        Self {
            row: vec![0.0; columns.len()],
            columns,
            log_every: built.log_every,
            parts: parts.len(),
            rows: 0,
            t: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            q_d: Vec::new(),
            qd_d: Vec::new(),
            p: Vec::new(),
            p_d: Vec::new(),
            u: Vec::new(),
            eps_hat: Vec::new(),
            weight_norm: Vec::new(),
        }
    }

    /// The rows a run of `built` logs at most, and their bytes.
    fn expected(built: &Built, columns: usize) -> (f64, f64) {
        let rows = (built.n_samples() / built.log_every.max(1)) as f64 + 2.0;
        (rows, rows * columns as f64 * 8.0)
    }

    /// The arrays, into `d` (`t` of shape `(N,)`, the others `(N, width)`).
    fn into_dict(self, d: &Bound<'_, PyDict>) -> PyResult<()> {
        let py = d.py();
        let n = self.rows;
        let (dof, task, parts) = (self.columns.dof(), self.columns.task_dim(), self.parts);
        d.set_item("t", PyArray1::from_vec(py, self.t))?;
        for (key, data, width) in [
            ("q", self.q, dof),
            ("qd", self.qd, dof),
            ("q_d", self.q_d, dof),
            ("qd_d", self.qd_d, dof),
            ("u", self.u, dof),
            ("p", self.p, task),
            ("p_d", self.p_d, task),
            ("eps_hat", self.eps_hat, parts),
            ("weight_norm", self.weight_norm, parts),
        ] {
            d.set_item(key, array2(py, n, width, data)?)?;
        }
        Ok(())
    }
}

impl Recorder for ArrayRecorder {
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        is_logged(k, n_samples, self.log_every)
    }

    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        // The CSV's rule: a logged sample, every value finite.
        if !is_logged(s.k, s.n_samples, self.log_every) || !self.columns.fill(s, &mut self.row) {
            return Ok(());
        }
        self.rows += 1;
        self.t.push(s.t);
        self.q.extend_from_slice(s.q);
        self.qd.extend_from_slice(s.qd);
        self.q_d.extend_from_slice(s.q_d);
        self.qd_d.extend_from_slice(s.qd_d);
        self.p.extend_from_slice(s.p);
        self.p_d.extend_from_slice(s.p_d);
        self.u.extend_from_slice(s.u);
        self.eps_hat.extend(s.summaries.iter().map(|x| x.eps_hat));
        self.weight_norm
            .extend(s.summaries.iter().map(|x| x.weight_norm));
        Ok(())
    }
}

/// The status word of `summary.json`.
fn status_word(status: &RunStatus) -> &'static str {
    match status {
        RunStatus::Completed => "completed",
        RunStatus::Diverged { .. } => "diverged",
        RunStatus::Interrupted { .. } => "interrupted",
    }
}

/// A run that a signal handler's exception stopped: a KeyboardInterrupt
/// that ended the run is its `"interrupted"` status; one that came too late
/// to (the run had finished), and any other exception, is raised.
fn after_signal(raised: Option<PyErr>, status: &RunStatus, py: Python<'_>) -> PyResult<()> {
    match raised {
        Some(e)
            if !e.is_instance_of::<PyKeyboardInterrupt>(py)
                || !matches!(status, RunStatus::Interrupted { .. }) =>
        {
            Err(e)
        }
        _ => Ok(()),
    }
}

/// Refuse a run whose logged samples would not fit in [`MAX_ARRAY_BYTES`].
fn check_memory(built: &Built, columns: usize) -> PyResult<usize> {
    let (rows, bytes) = ArrayRecorder::expected(built, columns);
    if bytes > MAX_ARRAY_BYTES {
        return Err(ScenarioError::new_err(format!(
            "refusing to run `{}`: its {rows} logged samples would take {:.1} GB of memory (at most {:.1} GB); raise sim.log_every",
            built.name,
            bytes / 1e9,
            MAX_ARRAY_BYTES / 1e9
        )));
    }
    Ok(rows as usize)
}

/// Run a scenario (see `nnrobot.run`): returns a dict with `status`,
/// `summary_json` (the text of `summary.json`), the arrays `t`, `q`, `qd`,
/// `q_d`, `qd_d`, `u`, `p`, `p_d`, `eps_hat`, `weight_norm`, the name lists
/// `joint_names`, `axis_names`, `controller_names`, and `out` (the folder
/// written, or None).
#[pyfunction]
#[pyo3(signature = (scenario, *, controller=None, duration=None, set=None, out=None, allow_large=false))]
pub(crate) fn run_raw<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: Option<&str>,
    duration: Option<f64>,
    set: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    allow_large: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = load(scenario, controller, duration, set)?;
    let stop = Arc::new(AtomicBool::new(false));
    let d = PyDict::new(py);
    let pipeline = RunOptions::default().pipeline;
    let (status, text, recorder, names) = match out {
        Some(dir) => {
            let opts = RunOptions {
                out_dir: Some(dir.clone()),
                pipeline,
                limits: if allow_large {
                    None
                } else {
                    RunOptions::default().limits
                },
                stop: Some(Arc::clone(&stop)),
                ..RunOptions::default()
            };
            let prepared = prepare(&s, &opts).map_err(|e| match e {
                sim_cli::RunError::TooLarge { .. } => {
                    ScenarioError::new_err(format!("{e} (nnrobot.run: allow_large=True)"))
                }
                other => run_error(&other),
            })?;
            let mut rec = ArrayRecorder::new(prepared.built());
            let rows = check_memory(prepared.built(), rec.columns.len())?;
            rec.t.reserve(rows);
            let names = names(prepared.built());
            let (report, raised) =
                run_interruptible(py, &stop, || prepared.run_recording(&opts, &mut rec));
            let report = report.map_err(|e| run_error(&e))?;
            after_signal(raised, &report.outcome.status, py)?;
            let path = report.out_dir.join("summary.json");
            let text = std::fs::read_to_string(&path).map_err(|e| {
                PyOSError::new_err(format!("cannot read `{}`: {e}", path.display()))
            })?;
            d.set_item("out", report.out_dir.clone())?;
            (status_word(&report.outcome.status), text, rec, names)
        }
        None => {
            let resolved = s.resolved().map_err(|e| scenario_error(&e))?;
            let mut built = resolved.build().map_err(|e| scenario_error(&e))?;
            let mut rec = ArrayRecorder::new(&built);
            let rows = check_memory(&built, rec.columns.len())?;
            rec.t.reserve(rows);
            let names = names(&built);
            let (dof, axes) = (names.0.len(), names.1.len());
            let mut metrics = MetricsRecorder::new(
                dof,
                axes,
                built.n_samples(),
                built.window_start_k,
                built.loop_cfg.ts,
            );
            let ((outcome, wall), raised) = run_interruptible(py, &stop, || {
                let control = RunControl {
                    pipeline,
                    stop: Some(&stop),
                };
                let started = Instant::now();
                let outcome = built.run_with(&mut (&mut metrics, &mut rec), &control);
                (outcome, started.elapsed().as_secs_f64())
            });
            let outcome = outcome.map_err(|e| sim_error(&e))?;
            after_signal(raised, &outcome.status, py)?;
            let metrics = metrics.finish(&outcome);
            let text = RunSummary {
                scenario: &built.name,
                description: &resolved.description,
                status: &outcome.status,
                wall_time_s: wall,
                joint_names: &names.0,
                axis_names: &names.1,
                controller_names: &names.2,
                timeseries_rows: rec.rows as u64,
                files: &[],
                metrics: &metrics,
            }
            .to_json()
            .map_err(|e| sim_error(&e))?;
            d.set_item("out", py.None())?;
            (status_word(&outcome.status), text, rec, names)
        }
    };
    let (joints, axes, parts) = names;
    d.set_item("status", status)?;
    d.set_item("summary_json", text)?;
    d.set_item("joint_names", joints)?;
    d.set_item("axis_names", axes)?;
    d.set_item("controller_names", parts)?;
    recorder.into_dict(&d)?;
    Ok(d)
}
