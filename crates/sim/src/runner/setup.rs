//! What a run simulates ([`Setup`]), validated once, and what both loops
//! build from it: buffers, the noise source and the progress of the run.

use std::sync::atomic::{AtomicBool, Ordering};

use adaptive_ctrl::{AdaptiveSummary, Controller};
use robot_model::RobotDynamics;

use super::task_space::{TaskRecords, TaskSpace};
use super::{LoopConfig, RunOutcome, RunStatus, StepResult};
use crate::SimError;
use crate::plant::{Noise, NoiseSource, Plant, check_len};
use crate::trajectory::Trajectory;

/// What a run simulates: the plant, the reference, the initial state and,
/// optionally, measurement noise and a task space for the records.
///
/// The loops ([`SampledLoop`](super::SampledLoop),
/// [`ContinuousLoop`](super::ContinuousLoop)) validate it against the
/// controller and the [`LoopConfig`] before the first sample.
#[derive(Debug)]
pub struct Setup<'a, R, T> {
    pub(super) plant: &'a Plant<R>,
    pub(super) trajectory: &'a T,
    pub(super) q0: &'a [f64],
    pub(super) qd0: &'a [f64],
    pub(super) noise: Option<&'a Noise>,
    pub(super) task_space: Option<TaskSpace<R>>,
}

impl<'a, R: RobotDynamics, T: Trajectory> Setup<'a, R, T> {
    /// `plant` follows `trajectory` from `q = q0`, `qd = qd0` at `t = 0`,
    /// measured exactly, with joint quantities only in the records.
    pub fn new(plant: &'a Plant<R>, trajectory: &'a T, q0: &'a [f64], qd0: &'a [f64]) -> Self {
        Self {
            plant,
            trajectory,
            q0,
            qd0,
            noise: None,
            task_space: None,
        }
    }

    /// Measure with this noise (`None`: exactly).
    pub fn with_noise(mut self, noise: Option<&'a Noise>) -> Self {
        self.noise = noise;
        self
    }

    /// Record the task-space point `p` and its reference `p_d` of this space.
    pub fn with_task_space(mut self, space: TaskSpace<R>) -> Self {
        self.task_space = Some(space);
        self
    }

    /// The task space of the records, if any.
    pub fn task_space(&self) -> Option<&TaskSpace<R>> {
        self.task_space.as_ref()
    }

    /// Check every dimension and initial value against `controller` and
    /// `cfg`; returns the number of joints.
    pub(super) fn check<C: Controller>(
        &self,
        controller: &C,
        cfg: &LoopConfig,
    ) -> Result<usize, SimError> {
        cfg.validate()?;
        let dof = self.plant.dof();
        check_len("controller.dof", dof, controller.dof())?;
        check_len("trajectory.dof", dof, self.trajectory.dof())?;
        let reference_dim = self.trajectory.task_dim();
        if let Some(space) = &self.task_space
            && reference_dim > 0
        {
            check_len("trajectory.task_dim", space.dim(), reference_dim)?;
        }
        check_len("q0", dof, self.q0.len())?;
        check_len("qd0", dof, self.qd0.len())?;
        for (field, v) in [("q0", self.q0), ("qd0", self.qd0)] {
            if let Some(&x) = v.iter().find(|x| !x.is_finite()) {
                return Err(SimError::InvalidParameter {
                    field,
                    value: x,
                    reason: "must be finite",
                });
            }
        }
        if let Some(n) = self.noise {
            n.validate(dof)?;
        }
        Ok(dof)
    }

    /// Everything a loop builds from a checked setup.
    pub(super) fn start<C: Controller>(
        &self,
        controller: &C,
        cfg: &LoopConfig,
    ) -> Result<Start<R>, SimError> {
        let dof = self.check(controller, cfg)?;
        let noise = self.noise.map(|n| NoiseSource::new(n, dof)).transpose()?;
        let task = TaskRecords::new(self.task_space.clone(), self.trajectory.task_dim());
        let buf = Buffers::new(
            dof,
            self.trajectory.task_dim(),
            task.dim(),
            controller.n_summaries(),
        );
        Ok(Start {
            dof,
            noise,
            task,
            buf,
        })
    }
}

/// What [`Setup::start`] gives a loop.
pub(super) struct Start<R> {
    pub(super) dof: usize,
    pub(super) noise: Option<NoiseSource>,
    pub(super) task: TaskRecords<R>,
    pub(super) buf: Buffers,
}

/// Per-sample buffers shared by both loops.
pub(super) struct Buffers {
    pub(super) q_meas: Vec<f64>,
    pub(super) qd_meas: Vec<f64>,
    pub(super) q_d: Vec<f64>,
    pub(super) qd_d: Vec<f64>,
    pub(super) qdd_d: Vec<f64>,
    /// The reference's own `p_d` (length: its task dimension).
    pub(super) p_d: Vec<f64>,
    /// The recorded `p` and, for a joint-space reference, `p_d` (length:
    /// the run's task dimension).
    pub(super) p: Vec<f64>,
    pub(super) p_d_mapped: Vec<f64>,
    pub(super) u: Vec<f64>,
    pub(super) summaries: Vec<AdaptiveSummary>,
}

impl Buffers {
    fn new(dof: usize, reference_dim: usize, task_dim: usize, n_summaries: usize) -> Self {
        Self {
            q_meas: vec![0.0; dof],
            qd_meas: vec![0.0; dof],
            q_d: vec![0.0; dof],
            qd_d: vec![0.0; dof],
            qdd_d: vec![0.0; dof],
            p_d: vec![0.0; reference_dim],
            p: vec![0.0; task_dim],
            p_d_mapped: vec![0.0; task_dim],
            u: vec![0.0; dof],
            summaries: vec![AdaptiveSummary::default(); n_summaries],
        }
    }
}

/// How far a run is: the next sample, how it ended, how many were
/// recorded, and the flag that stops it.
#[derive(Debug, Default)]
pub(super) struct Progress<'a> {
    pub(super) k: u64,
    pub(super) status: Option<RunStatus>,
    pub(super) samples_run: u64,
    pub(super) stop: Option<&'a AtomicBool>,
}

impl Progress<'_> {
    /// Whether the stop flag is raised (one relaxed load per sample).
    #[inline(always)]
    pub(super) fn stop_requested(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// End the run before sample `k`, at time `t`, on request.
    pub(super) fn interrupt(&mut self, t: f64) -> StepResult {
        self.status = Some(RunStatus::Interrupted { k: self.k, t });
        StepResult::Finished
    }

    /// End the run at sample `k`, time `t`, for `reason`.
    pub(super) fn diverge(&mut self, t: f64, reason: String) -> StepResult {
        self.status = Some(RunStatus::Diverged {
            k: self.k,
            t,
            reason,
        });
        StepResult::Finished
    }

    /// End the run after its last sample.
    pub(super) fn complete(&mut self) -> StepResult {
        self.status = Some(RunStatus::Completed);
        StepResult::Finished
    }

    /// The outcome of a run at this point, given its final values.
    pub(super) fn outcome(
        self,
        ts: f64,
        x: &[f64],
        state: Vec<f64>,
        summaries: Vec<AdaptiveSummary>,
    ) -> RunOutcome {
        let status = self.status.unwrap_or(RunStatus::Completed);
        let t_end = match &status {
            RunStatus::Diverged { t, .. } | RunStatus::Interrupted { t, .. } => *t,
            RunStatus::Completed => self.k as f64 * ts,
        };
        let (q, qd) = x.split_at(x.len() / 2);
        RunOutcome {
            status,
            samples_run: self.samples_run,
            t_end,
            q: q.to_vec(),
            qd: qd.to_vec(),
            state,
            summaries,
        }
    }
}
