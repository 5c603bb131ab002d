//! The continuous-time loop (module docs of [`runner`](super)): the
//! controller inside the right-hand side of one closed-loop ODE.

use std::sync::atomic::AtomicBool;

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference};
use robot_model::RobotDynamics;

use super::checks::{check_summaries, check_vec};
use super::setup::{Buffers, Progress, Setup, Start};
use super::task_space::TaskRecords;
use super::{LoopConfig, RunOutcome, RunStatus, StepResult};
use crate::SimError;
use crate::integrate::{AnyIntegrator, Integrator, OdeSystem};
use crate::plant::{NoiseSource, PlantOde};
use crate::record::{Recorder, SampleRecord};
use crate::trajectory::Trajectory;

/// The closed loop as one ODE: state `[q, qd, adaptive state]`.
struct ClosedLoopOde<'a, R, C, T> {
    plant: PlantOde<'a, R>,
    controller: &'a mut C,
    trajectory: &'a T,
    dof: usize,
    state_len: usize,
    /// Measurement noise held over the sample interval.
    noise_q: Vec<f64>,
    noise_qd: Vec<f64>,
    buf: Buffers,
    /// The first refused reference point inside the RHS.
    error: Option<SimError>,
}

impl<R, C, T> ClosedLoopOde<'_, R, C, T>
where
    R: RobotDynamics,
    C: Controller,
    T: Trajectory,
{
    /// Torque (saturated) and adaptive rate at `(t, x)`; the rate goes to `rate_out`.
    /// Returns `Err` if the reference point is refused.
    fn control(&mut self, t: f64, x: &[f64], rate_out: &mut [f64]) -> Result<(), SimError> {
        let n = self.dof;
        let b = &mut self.buf;
        for i in 0..n {
            b.q_meas[i] = x[i] + self.noise_q[i];
            b.qd_meas[i] = x[n + i] + self.noise_qd[i];
        }
        self.trajectory
            .sample(t, &mut b.q_d, &mut b.qd_d, &mut b.qdd_d, &mut b.p_d)?;
        self.controller.evaluate(
            t,
            Measurement {
                q: &b.q_meas,
                qd: &b.qd_meas,
            },
            Reference {
                q: &b.q_d,
                qd: &b.qd_d,
                qdd: &b.qdd_d,
            },
            &x[2 * n..],
            &mut b.u,
            rate_out,
        );
        self.plant.plant().saturate(&mut b.u);
        Ok(())
    }
}

impl<R, C, T> OdeSystem for ClosedLoopOde<'_, R, C, T>
where
    R: RobotDynamics,
    C: Controller,
    T: Trajectory,
{
    fn dim(&self) -> usize {
        2 * self.dof + self.state_len
    }

    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let n = self.dof;
        let (dq, rest) = dxdt.split_at_mut(n);
        let (dqd, drate) = rest.split_at_mut(n);
        if let Err(e) = self.control(t, x, drate) {
            if self.error.is_none() {
                self.error = Some(e);
            }
            dxdt.fill(0.0);
            return;
        }
        dq.copy_from_slice(&x[n..2 * n]);
        let u = std::mem::take(&mut self.buf.u);
        self.plant.acceleration(t, &x[..n], &x[n..2 * n], &u, dqd);
        self.buf.u = u;
    }
}

/// The continuous-time loop (module docs) with every buffer preallocated.
pub struct ContinuousLoop<'a, R, C, T> {
    ode: ClosedLoopOde<'a, R, C, T>,
    noise: Option<NoiseSource>,
    integrator: AnyIntegrator,
    task: TaskRecords<R>,
    cfg: LoopConfig,
    /// `[q, qd, adaptive state]`.
    x: Vec<f64>,
    rate: Vec<f64>,
    zeros: Vec<f64>,
    progress: Progress<'a>,
}

impl<'a, R, C, T> ContinuousLoop<'a, R, C, T>
where
    R: RobotDynamics,
    C: Controller,
    T: Trajectory,
{
    /// Validate `setup` against `controller` and `cfg` and allocate every
    /// buffer (as [`SampledLoop::new`](super::SampledLoop::new)).
    pub fn new(
        setup: &Setup<'a, R, T>,
        controller: &'a mut C,
        cfg: &LoopConfig,
    ) -> Result<Self, SimError> {
        let Start {
            dof,
            noise,
            task,
            buf,
        } = setup.start(controller, cfg)?;
        let state_len = controller.state_len();
        let mut x = [setup.q0, setup.qd0, &vec![0.0; state_len]].concat();
        controller.init_state(&mut x[2 * dof..]);
        let dim = x.len();
        Ok(Self {
            ode: ClosedLoopOde {
                plant: PlantOde::new(setup.plant),
                controller,
                trajectory: setup.trajectory,
                dof,
                state_len,
                noise_q: vec![0.0; dof],
                noise_qd: vec![0.0; dof],
                buf,
                error: None,
            },
            noise,
            integrator: cfg.integrator.build(dim),
            task,
            cfg: cfg.clone(),
            x,
            rate: vec![0.0; state_len],
            zeros: vec![0.0; dof],
            progress: Progress::default(),
        })
    }

    /// Index of the next sample.
    pub fn k(&self) -> u64 {
        self.progress.k
    }
    /// `None` while running, then how the run ended.
    pub fn status(&self) -> Option<&RunStatus> {
        self.progress.status.as_ref()
    }

    /// End the run, with [`RunStatus::Interrupted`], before the first sample
    /// at which `flag` is found raised (it is read once per sample).
    pub fn stop_when(&mut self, flag: &'a AtomicBool) {
        self.progress.stop = Some(flag);
    }

    /// Record sample `k` and integrate the closed loop over `[t_k, t_k + Ts]`.
    pub fn step<Rec: Recorder + ?Sized>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<StepResult, SimError> {
        if self.progress.status.is_some() {
            return Ok(StepResult::Finished);
        }
        let n = self.ode.dof;
        let limit = self.cfg.divergence_limit;
        let k = self.progress.k;
        let t = k as f64 * self.cfg.ts;
        if let Some(r) = check_vec("q", &self.x[..n], limit)
            .or_else(|| check_vec("qd", &self.x[n..2 * n], limit))
        {
            return Ok(self.progress.diverge(t, r));
        }
        if k == self.cfg.n_samples {
            self.ode
                .controller
                .summarize(&self.x[2 * n..], &mut self.ode.buf.summaries);
            if let Some(r) = check_summaries(&self.ode.buf.summaries, limit) {
                return Ok(self.progress.diverge(t, r));
            }
            return Ok(self.progress.complete());
        }
        if self.progress.stop_requested() {
            return Ok(self.progress.interrupt(t));
        }
        // Noise drawn at t_k, held over the interval.
        if let Some(src) = &mut self.noise {
            src.measure(
                &self.zeros,
                &self.zeros,
                &mut self.ode.noise_q,
                &mut self.ode.noise_qd,
            );
        }
        self.ode.control(t, &self.x, &mut self.rate)?;
        let want = recorder.wants_summaries(k, self.cfg.n_samples);
        if want {
            self.ode
                .controller
                .summarize(&self.x[2 * n..], &mut self.ode.buf.summaries);
        }
        let b = &self.ode.buf;
        let summaries: &[AdaptiveSummary] = if want { &b.summaries } else { &[] };
        if let Some(r) = check_vec("u", &b.u, limit).or_else(|| check_summaries(summaries, limit)) {
            return Ok(self.progress.diverge(t, r));
        }
        let b = &mut self.ode.buf;
        let (q, rest) = self.x.split_at(n);
        let qd = &rest[..n];
        let plant = self.ode.plant.plant();
        self.task.p(plant, t, q, &mut b.p);
        let p_d = self.task.p_d(plant, &b.q_d, &b.p_d, &mut b.p_d_mapped);
        recorder.record(&SampleRecord {
            k,
            n_samples: self.cfg.n_samples,
            t,
            q,
            qd,
            q_d: &b.q_d,
            qd_d: &b.qd_d,
            p: &b.p,
            p_d,
            u: &b.u,
            summaries: if want { &b.summaries } else { &[] },
        })?;
        self.progress.samples_run += 1;
        let ts = self.cfg.ts;
        let h = ts / self.cfg.substeps as f64;
        for j in 0..self.cfg.substeps {
            let tj = t + j as f64 * h;
            self.ode.plant.begin_step(tj);
            self.integrator.step(&mut self.ode, tj, h, &mut self.x);
            if let Some(e) = self.ode.error.take() {
                return Err(e);
            }
            self.ode.controller.project_state(&mut self.x[2 * n..]);
        }
        self.progress.k += 1;
        Ok(StepResult::Sampled)
    }

    /// Run to the end and return the outcome.
    pub fn run<Rec: Recorder + ?Sized>(
        mut self,
        recorder: &mut Rec,
    ) -> Result<RunOutcome, SimError> {
        while self.step(recorder)? == StepResult::Sampled {}
        Ok(self.into_outcome())
    }

    /// The outcome so far (final summaries of the current adaptive state).
    pub fn into_outcome(mut self) -> RunOutcome {
        let n = self.ode.dof;
        let state = self.x.split_off(2 * n);
        self.ode
            .controller
            .summarize(&state, &mut self.ode.buf.summaries);
        self.progress
            .outcome(self.cfg.ts, &self.x, state, self.ode.buf.summaries)
    }
}

/// Run the continuous-time loop (module docs); same arguments as
/// [`run_sampled`](super::run_sampled).
pub fn run_continuous<R, C, T, Rec>(
    setup: &Setup<'_, R, T>,
    controller: &mut C,
    cfg: &LoopConfig,
    recorder: &mut Rec,
) -> Result<RunOutcome, SimError>
where
    R: RobotDynamics,
    C: Controller,
    T: Trajectory,
    Rec: Recorder + ?Sized,
{
    ContinuousLoop::new(setup, controller, cfg)?.run(recorder)
}
