//! Summary metrics of a run, accumulated over every sample.
//!
//! `docs/paper-scenario.md` "Conventions of the reported quantities" and "What a run reports", exactly:
//!
//! - errors `e = q - q_d` (joints) and `p - p_d` (task axes); RMS
//!   `sqrt(mean_k e_k^2)` and `max_k |e_k|` over all samples `k = 0..N-1`
//!   and over the window `k >= window_start_k` (the last 10 s by default:
//!   `window_start_k = N - round(10 s / Ts)`);
//! - `max_abs_u = max_k |u_k|`; effort `Ts sum_k u_k^2` (exact for a held torque);
//! - chattering `mean_{k=1..N-1} |u_k - u_{k-1}|` (divisor `N - 1`, the number
//!   of differences); the window variant averages the differences
//!   `|u_k - u_{k-1}|` over the samples `k` of the window with `k >= 1` (the
//!   first one reaches back to `u_{k-1}` just before the window), divisor
//!   their number;
//! - final `eps_hat` and `|Theta_hat|_F` per sub-controller (after the last
//!   update) and `q` at `t_N`, both taken from the [`RunOutcome`].
//!
//! **Summation:** plain `f64` accumulation, deliberately. Each sum has at most
//! `N` non-negative terms, so its relative rounding error is at most
//! `(N - 1) u` with `u = 2^-53`: `6.7e-11` for the 600,000-sample paper run,
//! an order of magnitude inside the `1e-9` agreement the reference values
//! require (and typically `sqrt(N) u ~ 1e-13`). The window has its own
//! accumulators (never a difference of two sums, which would cancel).
//! If a run diverged, every mean is over the samples actually recorded.

use serde::Serialize;

use crate::SimError;
use crate::record::{Recorder, SampleRecord};
use crate::runner::{RunOutcome, RunStatus};

/// The default length of the final window (s), `docs/paper-scenario.md`.
pub const DEFAULT_WINDOW_S: f64 = 10.0;

/// First sample of the last-`window_s` window: `N - round(window_s / Ts)`,
/// or 0 if the run is shorter than the window.
pub fn window_start_k(n_samples: u64, ts: f64, window_s: f64) -> u64 {
    let len = (window_s / ts).round();
    if len.is_finite() && len >= 0.0 {
        n_samples.saturating_sub(len as u64)
    } else {
        0
    }
}

/// The accumulators of one joint.
#[derive(Debug, Clone, Copy, Default)]
struct JointAcc {
    /// `sum e^2`, whole run and window.
    sq: f64,
    sq_w: f64,
    /// `max |e|`, whole run and window.
    max: f64,
    max_w: f64,
    /// `sum u^2` and `max |u|`.
    u_sq: f64,
    u_max: f64,
    /// `sum |u_k - u_{k-1}|`, whole run and window.
    chat: f64,
    chat_w: f64,
    /// `u_{k-1}`.
    u_prev: f64,
}

/// The accumulators of one task axis.
#[derive(Debug, Clone, Copy, Default)]
struct AxisAcc {
    /// `sum e^2`, whole run and window.
    sq: f64,
    sq_w: f64,
    /// `max |e|`, whole run and window.
    max: f64,
    max_w: f64,
}

/// Accumulates [`Metrics`] from every sample; a [`Recorder`]. Never allocates
/// after construction. The accumulators of a joint (or an axis) sit
/// together, so one sample walks each array once, without index checks.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    n_samples: u64,
    window_start_k: u64,
    ts: f64,
    count: u64,
    count_w: u64,
    diffs: u64,
    diffs_w: u64,
    joints: Vec<JointAcc>,
    axes: Vec<AxisAcc>,
}

impl MetricsRecorder {
    /// A recorder for a run of `n_samples` samples of period `ts` (s) on a
    /// robot with `dof` joints and a `task_dim`-dimensional task space; the
    /// window is `k >= window_start_k` (see [`window_start_k`]).
    pub fn new(dof: usize, task_dim: usize, n_samples: u64, window_start_k: u64, ts: f64) -> Self {
        Self {
            n_samples,
            window_start_k,
            ts,
            count: 0,
            count_w: 0,
            diffs: 0,
            diffs_w: 0,
            joints: vec![JointAcc::default(); dof],
            axes: vec![AxisAcc::default(); task_dim],
        }
    }

    /// As [`new`](Self::new) with the window the last `window_s` seconds
    /// ([`DEFAULT_WINDOW_S`] = 10 s in the paper).
    pub fn with_window(
        dof: usize,
        task_dim: usize,
        n_samples: u64,
        ts: f64,
        window_s: f64,
    ) -> Self {
        Self::new(
            dof,
            task_dim,
            n_samples,
            window_start_k(n_samples, ts, window_s),
            ts,
        )
    }

    /// First sample of the window.
    pub fn window_start(&self) -> u64 {
        self.window_start_k
    }

    /// The metrics, with the final adaptive summaries and state from `outcome`.
    pub fn finish(self, outcome: &RunOutcome) -> Metrics {
        let rms = |s: f64, n: u64| if n > 0 { (s / n as f64).sqrt() } else { 0.0 };
        let mean = |s: f64, n: u64| if n > 0 { s / n as f64 } else { 0.0 };
        let joint = |f: &dyn Fn(&JointAcc) -> f64| self.joints.iter().map(f).collect();
        let axis = |f: &dyn Fn(&AxisAcc) -> f64| self.axes.iter().map(f).collect();
        let (completed, diverged_reason) = match &outcome.status {
            RunStatus::Completed => (true, None),
            RunStatus::Diverged { reason, .. } => (false, Some(reason.clone())),
            RunStatus::Interrupted { .. } => (false, None),
        };
        Metrics {
            completed,
            diverged_reason,
            samples: self.count,
            n_samples: self.n_samples,
            ts: self.ts,
            t_end: outcome.t_end,
            window_start_k: self.window_start_k,
            window_samples: self.count_w,
            joint_rms: joint(&|a| rms(a.sq, self.count)),
            joint_max_abs: joint(&|a| a.max),
            joint_rms_window: joint(&|a| rms(a.sq_w, self.count_w)),
            joint_max_abs_window: joint(&|a| a.max_w),
            task_rms: axis(&|a| rms(a.sq, self.count)),
            task_max_abs: axis(&|a| a.max),
            task_rms_window: axis(&|a| rms(a.sq_w, self.count_w)),
            task_max_abs_window: axis(&|a| a.max_w),
            max_abs_u: joint(&|a| a.u_max),
            effort: joint(&|a| a.u_sq * self.ts),
            chattering: joint(&|a| mean(a.chat, self.diffs)),
            chattering_window: joint(&|a| mean(a.chat_w, self.diffs_w)),
            eps_hat_final: outcome.summaries.iter().map(|s| s.eps_hat).collect(),
            weight_norm_final: outcome.summaries.iter().map(|s| s.weight_norm).collect(),
            q_final: outcome.q.clone(),
            qd_final: outcome.qd.clone(),
        }
    }

    /// One sample's accumulation, `IN_W`: the sample lies in the window,
    /// `DIFF`: it has a predecessor (`k >= 1`, chattering).
    #[inline(always)]
    fn accumulate<const IN_W: bool, const DIFF: bool>(&mut self, s: &SampleRecord<'_>) {
        for (((a, &q), &q_d), &u) in self.joints.iter_mut().zip(s.q).zip(s.q_d).zip(s.u) {
            let e = q - q_d;
            let e2 = e * e;
            let ea = e.abs();
            a.sq += e2;
            a.max = a.max.max(ea);
            a.u_sq += u * u;
            a.u_max = a.u_max.max(u.abs());
            if IN_W {
                a.sq_w += e2;
                a.max_w = a.max_w.max(ea);
            }
            if DIFF {
                let du = (u - a.u_prev).abs();
                a.chat += du;
                if IN_W {
                    a.chat_w += du;
                }
            }
            a.u_prev = u;
        }
        for ((a, &p), &p_d) in self.axes.iter_mut().zip(s.p).zip(s.p_d) {
            let e = p - p_d;
            let e2 = e * e;
            let ea = e.abs();
            a.sq += e2;
            a.max = a.max.max(ea);
            if IN_W {
                a.sq_w += e2;
                a.max_w = a.max_w.max(ea);
            }
        }
        if DIFF {
            self.diffs += 1;
            if IN_W {
                self.diffs_w += 1;
            }
        }
        self.count += 1;
        if IN_W {
            self.count_w += 1;
        }
    }
}

impl Recorder for MetricsRecorder {
    /// Metrics use only the final summaries, from the run's outcome.
    fn wants_summaries(&self, _k: u64, _n_samples: u64) -> bool {
        false
    }

    /// Errors: [`SimError::DimensionMismatch`] if a slice of the record does
    /// not have the recorder's `dof` (`q`, `q_d`, `u`) or `task_dim` (`p`,
    /// `p_d`) entries; nothing is accumulated then.
    #[inline]
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        let (dof, td) = (self.joints.len(), self.axes.len());
        for (field, expected, got) in [
            ("q", dof, s.q.len()),
            ("q_d", dof, s.q_d.len()),
            ("u", dof, s.u.len()),
            ("p", td, s.p.len()),
            ("p_d", td, s.p_d.len()),
        ] {
            if got != expected {
                return Err(SimError::DimensionMismatch {
                    field,
                    expected,
                    got,
                });
            }
        }
        match (s.k >= self.window_start_k, self.count > 0) {
            (false, true) => self.accumulate::<false, true>(s),
            (true, true) => self.accumulate::<true, true>(s),
            (false, false) => self.accumulate::<false, false>(s),
            (true, false) => self.accumulate::<true, false>(s),
        }
        Ok(())
    }
}

/// Summary metrics of one run. Per-joint vectors are in joint order (the
/// robot's [`joints`](robot_model::RobotDynamics::joints)), per-axis vectors
/// in the order of the run's task space (empty without one), per-controller
/// vectors in sub-controller order (paper: NN1, NN2). Units: m or rad for
/// errors, N or N m for torques.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// All `N` samples ran.
    pub completed: bool,
    /// Why the run stopped early, if it did.
    pub diverged_reason: Option<String>,
    /// Samples recorded (the divisor of the whole-run means).
    pub samples: u64,
    /// Samples planned (`N`).
    pub n_samples: u64,
    /// Sample period `Ts` (s).
    pub ts: f64,
    /// Time of the final state (s).
    pub t_end: f64,
    /// First sample of the window.
    pub window_start_k: u64,
    /// Samples in the window.
    pub window_samples: u64,
    /// RMS joint error `sqrt(mean (q - q_d)^2)`, whole run.
    pub joint_rms: Vec<f64>,
    /// Max `|q - q_d|`, whole run.
    pub joint_max_abs: Vec<f64>,
    /// RMS joint error over the window.
    pub joint_rms_window: Vec<f64>,
    /// Max `|q - q_d|` over the window.
    pub joint_max_abs_window: Vec<f64>,
    /// RMS task-space error `sqrt(mean (p - p_d)^2)` per axis, whole run.
    pub task_rms: Vec<f64>,
    /// Max `|p - p_d|` per axis, whole run.
    pub task_max_abs: Vec<f64>,
    /// RMS task-space error over the window.
    pub task_rms_window: Vec<f64>,
    /// Max `|p - p_d|` over the window.
    pub task_max_abs_window: Vec<f64>,
    /// Max `|u|` per joint.
    pub max_abs_u: Vec<f64>,
    /// Control effort `Ts sum_k u_k^2` per joint (N^2 s or N^2 m^2 s).
    pub effort: Vec<f64>,
    /// Chattering `mean_{k=1..N-1} |u_k - u_{k-1}|` per joint (per sample).
    pub chattering: Vec<f64>,
    /// Chattering over the window (differences with `k` in the window, `k >= 1`).
    pub chattering_window: Vec<f64>,
    /// Final `eps_hat` per sub-controller (after the last update).
    pub eps_hat_final: Vec<f64>,
    /// Final `|Theta_hat|_F` per sub-controller (after the last update).
    pub weight_norm_final: Vec<f64>,
    /// Joint positions at `t_end`.
    pub q_final: Vec<f64>,
    /// Joint velocities at `t_end`.
    pub qd_final: Vec<f64>,
}
