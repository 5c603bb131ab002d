//! The simulation loops: sampled-data (the paper) and continuous-time.
//!
//! **Sampled-data** ([`SampledLoop`], [`run_sampled`]), `docs/paper-scenario.md`
//! "Time discretization", at sample `k`, `t_k = k Ts` (computed as `k as f64 * ts`,
//! never accumulated):
//!
//! 1. check the plant state `q_k, qd_k` (non-finite or `|.| > divergence_limit` = diverged);
//! 2. measure: `q_k, qd_k` plus noise if any;
//! 3. reference `q_d, qd_d, qdd_d, p_d` at `t_k`;
//! 4. `controller.evaluate` -> `u_k` and the adaptive-state rate; saturate `u_k`;
//! 5. check `u_k` and, when the recorder wants them for this sample
//!    ([`Recorder::wants_summaries`]), the adaptive summaries (of the state
//!    that produced `u_k`, taken before step 4); a non-finite weight or gain
//!    always shows in `u_k`, since every Gaussian is positive;
//! 6. record the sample (summaries *before* the update);
//! 7. `state += Ts * rate` (forward Euler), `controller.project_state(state)`;
//! 8. integrate the plant over `[t_k, t_k + Ts]` with `u_k` held: `substeps`
//!    steps of `Ts / substeps` of the chosen integrator.
//!
//! Steps 4 and 7 are one call, [`Controller::evaluate_and_step`], which the
//! NN controller fuses into a single pass over its weights (same bits as the
//! two steps apart). So when sample `k` diverges at step 5, the adaptive
//! state in the outcome is the one after sample `k`'s update.
//!
//! Steps 2 and 3 are independent (the reference depends on `t_k` alone);
//! the loop computes 3 first, so a refused reference point ends the run
//! before that sample's noise is drawn.
//!
//! After `k = N - 1` the plant is at `t_N = N Ts`; its state and the final
//! summaries (of the state after the last update) are checked once more.
//!
//! [`SampledLoop::run_pipelined`] runs the same loop on two threads: steps
//! 3 and 6 (the reference, which depends on `t_k` alone, and the recording,
//! which feeds nothing back) on a worker, the rest on the calling thread,
//! with the same records, outcome and errors ([`pipelined`]).
//!
//! **Continuous-time** ([`ContinuousLoop`], [`run_continuous`]): the ODE state
//! is `[q, qd, adaptive state]` and the controller is evaluated inside the
//! right-hand side (the torque is a continuous function of time, saturation
//! applied); `project_state` after every integrator step; samples are
//! recorded at `t_k = k Ts` with `u_k = u(t_k)`. Measurement noise, if any, is
//! drawn at `t_k` and held over the sample interval.
//!
//! A divergence stops the run with `Ok(RunOutcome { status: Diverged {..} })`
//! after recording every valid sample (sample `k` itself is not recorded);
//! only a recorder's failure or a refused reference point is an `Err`. All
//! buffers are allocated in the constructors; a step never allocates.

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference, Sample};
use robot_model::{Kinematics, RobotDynamics};

use crate::SimError;
use crate::integrate::{AnyIntegrator, Integrator, IntegratorKind, OdeSystem};
use crate::plant::{Noise, NoiseSource, Plant, PlantOde, check_len};
use crate::record::{Recorder, SampleRecord};
use crate::trajectory::Trajectory;

pub mod pipelined;
pub use pipelined::Pipeline;

/// Timing and stopping parameters of a run. `Default` is the paper scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// Controller sample period `Ts` (s). Default `1e-4` (10 kHz): at 1 kHz the
    /// swing loop with `K = 100`, `I ~ 0.03 kg m^2` is unstable (`Ts K / I > 2`).
    pub ts: f64,
    /// Plant integrator steps per sample (`>= 1`). Default 1 (the paper scenario).
    pub substeps: usize,
    /// Number of samples `N` (`>= 1`); the run ends at `t_N = N Ts`. Default
    /// 600,000 (60 s at 10 kHz).
    pub n_samples: u64,
    /// Plant integrator. Default RK4 (the paper scenario).
    pub integrator: IntegratorKind,
    /// Any `|q_i|`, `|qd_i|`, `|u_i|`, `eps_hat` or `|Theta_hat|_F` above this
    /// (or non-finite) means the run diverged. Default `1e6`: six orders of
    /// magnitude above every quantity of the paper run (|u| < 30, |q| < 2),
    /// yet far below overflow.
    pub divergence_limit: f64,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self::paper()
    }
}

impl LoopConfig {
    /// The paper scenario: `Ts = 1e-4` s, one RK4 step per sample, 600,000 samples.
    pub fn paper() -> Self {
        Self {
            ts: 1e-4,
            substeps: 1,
            n_samples: 600_000,
            integrator: IntegratorKind::Rk4,
            divergence_limit: 1e6,
        }
    }

    /// The end time `t_N = N Ts` (s).
    pub fn duration(&self) -> f64 {
        self.n_samples as f64 * self.ts
    }

    /// Check every field (`ts` finite and `> 0`, `substeps >= 1`,
    /// `n_samples >= 1`, `divergence_limit > 0`, not NaN).
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.ts > 0.0 && self.ts.is_finite()) {
            return Err(SimError::InvalidParameter {
                field: "ts",
                value: self.ts,
                reason: "must be finite and > 0",
            });
        }
        if self.substeps == 0 {
            return Err(SimError::InvalidCount {
                field: "substeps",
                value: 0,
                reason: "must be >= 1",
            });
        }
        if self.n_samples == 0 {
            return Err(SimError::InvalidCount {
                field: "n_samples",
                value: 0,
                reason: "must be >= 1",
            });
        }
        if self.divergence_limit.is_nan() || self.divergence_limit <= 0.0 {
            return Err(SimError::InvalidParameter {
                field: "divergence_limit",
                value: self.divergence_limit,
                reason: "must be > 0",
            });
        }
        Ok(())
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// All `N` samples were run.
    Completed,
    /// A quantity became non-finite or exceeded the divergence limit.
    Diverged {
        /// The sample at which it was detected (`N` if at the final state).
        k: u64,
        /// `t_k` (s).
        t: f64,
        /// Which quantity and its value, e.g. `"qd[1] = inf"`.
        reason: String,
    },
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Completed or diverged.
    pub status: RunStatus,
    /// Number of samples recorded.
    pub samples_run: u64,
    /// Time of the final plant state (s): `N Ts` when completed.
    pub t_end: f64,
    /// Plant positions at `t_end` (the paper reports `q` at `t = 60 s`).
    pub q: Vec<f64>,
    /// Plant velocities at `t_end`.
    pub qd: Vec<f64>,
    /// Adaptive state after the last update.
    pub state: Vec<f64>,
    /// Summaries of `state` (final `eps_hat`, `|Theta_hat|_F` per sub-controller).
    pub summaries: Vec<AdaptiveSummary>,
}

/// What a call of `step` did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepResult {
    /// One sample was run and recorded; more remain.
    Sampled,
    /// The run is over (completed or diverged): see `status()`.
    Finished,
}

/// Per-sample buffers shared by both loops.
struct Buffers {
    q_meas: Vec<f64>,
    qd_meas: Vec<f64>,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    p: Vec<f64>,
    p_d: Vec<f64>,
    u: Vec<f64>,
    summaries: Vec<AdaptiveSummary>,
}

impl Buffers {
    fn new(dof: usize, task_dim: usize, n_summaries: usize) -> Self {
        Self {
            q_meas: vec![0.0; dof],
            qd_meas: vec![0.0; dof],
            q_d: vec![0.0; dof],
            qd_d: vec![0.0; dof],
            qdd_d: vec![0.0; dof],
            p: vec![0.0; task_dim],
            p_d: vec![0.0; task_dim],
            u: vec![0.0; dof],
            summaries: vec![AdaptiveSummary::default(); n_summaries],
        }
    }
}

/// Check the dimensions shared by both loops and return `(dof, task_dim)`.
fn check_setup<R, C, T>(
    plant: &Plant<R>,
    controller: &C,
    trajectory: &T,
    noise: Option<&Noise>,
    q0: &[f64],
    qd0: &[f64],
    cfg: &LoopConfig,
) -> Result<(usize, usize), SimError>
where
    R: RobotDynamics + Kinematics,
    C: Controller,
    T: Trajectory,
{
    cfg.validate()?;
    let dof = plant.dof();
    let task_dim = plant.robot().task_dim();
    check_len("controller.dof", dof, controller.dof())?;
    check_len("trajectory.dof", dof, trajectory.dof())?;
    check_len("trajectory.task_dim", task_dim, trajectory.task_dim())?;
    check_len("q0", dof, q0.len())?;
    check_len("qd0", dof, qd0.len())?;
    for (field, v) in [("q0", q0), ("qd0", qd0)] {
        for &x in v {
            if !x.is_finite() {
                return Err(SimError::InvalidParameter {
                    field,
                    value: x,
                    reason: "must be finite",
                });
            }
        }
    }
    if let Some(n) = noise {
        n.validate(dof)?;
    }
    Ok((dof, task_dim))
}

/// `Some(reason)` when a value of `v` is non-finite or above `limit` in
/// magnitude (the first such value). Allocates only when it reports. The
/// test is one pass without branches; only a failed check looks for the
/// value to report.
#[inline]
fn check_vec(name: &str, v: &[f64], limit: f64) -> Option<String> {
    let bad = v
        .iter()
        .fold(false, |bad, &x| bad | out_of_bounds(x, limit));
    if bad { report(name, v, limit) } else { None }
}

/// Non-finite (NaN, or infinite as `inf > limit`) or above `limit` in
/// magnitude, without a branch.
#[inline(always)]
fn out_of_bounds(x: f64, limit: f64) -> bool {
    x.is_nan() | (x.abs() > limit)
}

#[cold]
#[inline(never)]
fn report(name: &str, v: &[f64], limit: f64) -> Option<String> {
    let (i, x) = v
        .iter()
        .enumerate()
        .find(|&(_, &x)| out_of_bounds(x, limit))?;
    Some(format!(
        "{name}[{i}] = {x} (non-finite or |.| > divergence_limit = {limit})"
    ))
}

#[inline]
fn check_summaries(s: &[AdaptiveSummary], limit: f64) -> Option<String> {
    for (i, a) in s.iter().enumerate() {
        if a.eps_hat.is_nan() || a.eps_hat.abs() > limit {
            return Some(format!(
                "eps_hat of sub-controller {i} = {} (non-finite or |.| > divergence_limit = {limit})",
                a.eps_hat
            ));
        }
        if a.weight_norm.is_nan() || a.weight_norm.abs() > limit {
            return Some(format!(
                "|Theta_hat|_F of sub-controller {i} = {} (non-finite or |.| > divergence_limit = {limit})",
                a.weight_norm
            ));
        }
    }
    None
}

/// The sampled-data loop with every buffer preallocated; [`step`](Self::step)
/// runs one sample (see the module docs for the order) without allocating.
pub struct SampledLoop<'a, R, C, T> {
    ode: PlantOde<'a, R>,
    controller: &'a mut C,
    trajectory: &'a T,
    noise: Option<NoiseSource>,
    integrator: AnyIntegrator,
    cfg: LoopConfig,
    dof: usize,
    /// Plant state `[q, qd]`.
    x: Vec<f64>,
    state: Vec<f64>,
    rate: Vec<f64>,
    buf: Buffers,
    k: u64,
    status: Option<RunStatus>,
    samples_run: u64,
    record_summaries: bool,
}

impl<'a, R, C, T> SampledLoop<'a, R, C, T>
where
    R: RobotDynamics + Kinematics,
    C: Controller,
    T: Trajectory,
{
    /// Validate the setup and allocate every buffer; the plant starts at
    /// `(q0, qd0)` at `t = 0`, the adaptive state at `controller.init_state`.
    pub fn new(
        plant: &'a Plant<R>,
        controller: &'a mut C,
        trajectory: &'a T,
        noise: Option<&Noise>,
        q0: &[f64],
        qd0: &[f64],
        cfg: &LoopConfig,
    ) -> Result<Self, SimError> {
        let (dof, task_dim) = check_setup(plant, controller, trajectory, noise, q0, qd0, cfg)?;
        let noise = noise.map(|n| NoiseSource::new(n, dof)).transpose()?;
        let mut x = Vec::with_capacity(2 * dof);
        x.extend_from_slice(q0);
        x.extend_from_slice(qd0);
        let mut state = vec![0.0; controller.state_len()];
        controller.init_state(&mut state);
        let rate = vec![0.0; state.len()];
        let buf = Buffers::new(dof, task_dim, controller.n_summaries());
        Ok(Self {
            ode: PlantOde::new(plant),
            controller,
            trajectory,
            noise,
            integrator: cfg.integrator.build(2 * dof),
            cfg: cfg.clone(),
            dof,
            x,
            state,
            rate,
            buf,
            k: 0,
            status: None,
            samples_run: 0,
            record_summaries: true,
        })
    }

    /// Index of the next sample.
    pub fn k(&self) -> u64 {
        self.k
    }
    /// Current plant positions.
    pub fn q(&self) -> &[f64] {
        &self.x[..self.dof]
    }
    /// Current plant velocities.
    pub fn qd(&self) -> &[f64] {
        &self.x[self.dof..]
    }
    /// Current adaptive state.
    pub fn state(&self) -> &[f64] {
        &self.state
    }
    /// `None` while running, then how the run ended.
    pub fn status(&self) -> Option<&RunStatus> {
        self.status.as_ref()
    }

    /// Whether every sample computes the adaptive summaries for the record
    /// (default `true`). A recorder that ignores them (e.g.
    /// [`MetricsRecorder`](crate::metrics::MetricsRecorder), which takes the
    /// final ones from the outcome) can switch this off to save the Frobenius
    /// norms of every sample; recorders then receive an empty `summaries`
    /// slice, and the divergence check of the adaptive state rests on the
    /// torque (a non-finite state gives a non-finite `u`). The final
    /// summaries in the outcome are always computed.
    pub fn set_record_summaries(&mut self, on: bool) {
        self.record_summaries = on;
    }

    fn diverge(&mut self, t: f64, reason: String) -> StepResult {
        self.status = Some(RunStatus::Diverged {
            k: self.k,
            t,
            reason,
        });
        StepResult::Finished
    }

    /// Run sample `k` (module docs, steps 1-8) and hand it to `recorder`.
    /// Returns [`StepResult::Finished`] once the run is over (then does
    /// nothing more). Does not allocate (except the reason of a divergence).
    pub fn step<Rec: Recorder + ?Sized>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<StepResult, SimError> {
        if self.status.is_some() {
            return Ok(StepResult::Finished);
        }
        let k = self.k;
        let t = k as f64 * self.cfg.ts;
        if k == self.cfg.n_samples {
            return Ok(self.finish(t));
        }
        // 1. plant state.
        if let Some(r) = self.check_state() {
            return Ok(self.diverge(t, r));
        }
        // 3. reference (into the loop's own buffers).
        let b = &mut self.buf;
        self.trajectory
            .sample(t, &mut b.q_d, &mut b.qd_d, &mut b.qdd_d, &mut b.p_d)?;
        let want = self.record_summaries && recorder.wants_summaries(k, self.cfg.n_samples);
        // 2, 4, 5, 7.
        if let Some(r) = self.control(t, None, want) {
            return Ok(self.diverge(t, r));
        }
        // 6. record.
        let n = self.dof;
        let b = &mut self.buf;
        let q = &self.x[..n];
        let plant = self.ode.plant();
        plant.robot_at(t).forward_kinematics(q, &mut b.p);
        recorder.record(&SampleRecord {
            k,
            n_samples: self.cfg.n_samples,
            t,
            q,
            qd: &self.x[n..],
            q_d: &b.q_d,
            qd_d: &b.qd_d,
            p: &b.p,
            p_d: &b.p_d,
            u: &self.ode.u,
            summaries: if want { &b.summaries } else { &[] },
        })?;
        self.samples_run += 1;
        // 8.
        self.advance_plant(t);
        Ok(StepResult::Sampled)
    }

    /// At `k = N`: check the final plant state and the final adaptive
    /// summaries, and end the run.
    fn finish(&mut self, t: f64) -> StepResult {
        let n = self.dof;
        let limit = self.cfg.divergence_limit;
        // Samples whose recorder wanted no summaries had the adaptive state
        // checked only through u_k.
        self.controller
            .summarize(&self.state, &mut self.buf.summaries);
        if let Some(r) = check_vec("q", &self.x[..n], limit)
            .or_else(|| check_vec("qd", &self.x[n..], limit))
            .or_else(|| check_summaries(&self.buf.summaries, limit))
        {
            return self.diverge(t, r);
        }
        self.status = Some(RunStatus::Completed);
        StepResult::Finished
    }

    /// Step 1: `Some(reason)` when the plant state `q_k, qd_k` diverged.
    #[inline]
    fn check_state(&self) -> Option<String> {
        let limit = self.cfg.divergence_limit;
        let (q, qd) = self.x.split_at(self.dof);
        check_vec("q", q, limit).or_else(|| check_vec("qd", qd, limit))
    }

    /// Steps 2, 4, 5 and 7 at `t_k`, given the reference (`None`: the loop's
    /// own buffers, filled by step 3): measure, compute `u_k` into the
    /// plant's held input and the adaptive summaries (when `want`, into
    /// `buf.summaries`, before the update), take the adaptive step, and check
    /// `u_k` and the summaries. `Some(reason)` on a divergence.
    #[inline(always)]
    fn control(&mut self, t: f64, reference: Option<Reference<'_>>, want: bool) -> Option<String> {
        let limit = self.cfg.divergence_limit;
        let (q, qd) = self.x.split_at(self.dof);
        let b = &mut self.buf;
        // 2. measurement (without noise, the state itself: no copy).
        let meas = match &mut self.noise {
            Some(src) => {
                src.measure(q, qd, &mut b.q_meas, &mut b.qd_meas);
                Measurement {
                    q: &b.q_meas,
                    qd: &b.qd_meas,
                }
            }
            None => Measurement { q, qd },
        };
        let reference = reference.unwrap_or(Reference {
            q: &b.q_d,
            qd: &b.qd_d,
            qdd: &b.qdd_d,
        });
        // Summaries of the state that produces u_k, taken before the update.
        let summaries: &[AdaptiveSummary] = if want {
            self.controller.summarize(&self.state, &mut b.summaries);
            &b.summaries
        } else {
            &[]
        };
        // 4 and 7. control: the torque goes straight into the plant's held
        // input; the adaptive state takes its forward-Euler step (and
        // projection) in the same call (the torque bit-identical to evaluate).
        let plant = self.ode.plant();
        let u = &mut self.ode.u;
        let sample = Sample {
            t,
            ts: self.cfg.ts,
            meas,
            reference,
        };
        self.controller
            .evaluate_and_step(&sample, &mut self.state, u, &mut self.rate);
        plant.saturate(u);
        // 5. torque and adaptive state.
        check_vec("u", u, limit).or_else(|| check_summaries(summaries, limit))
    }

    /// Step 8: integrate the plant over `[t_k, t_k + Ts]` with `u_k` held
    /// (already in `self.ode.u`), and move on to sample `k + 1`.
    #[inline(always)]
    fn advance_plant(&mut self, t: f64) {
        let ts = self.cfg.ts;
        let substeps = self.cfg.substeps;
        if substeps == 1 {
            self.ode.begin_step(t);
            self.integrator.step(&mut self.ode, t, ts, &mut self.x);
        } else {
            let h = ts / substeps as f64;
            for j in 0..substeps {
                let tj = t + j as f64 * h;
                self.ode.begin_step(tj);
                self.integrator.step(&mut self.ode, tj, h, &mut self.x);
            }
        }
        self.k += 1;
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
        self.controller
            .summarize(&self.state, &mut self.buf.summaries);
        let status = self.status.unwrap_or(RunStatus::Completed);
        let t_end = match &status {
            RunStatus::Diverged { t, .. } => *t,
            RunStatus::Completed => self.k as f64 * self.cfg.ts,
        };
        RunOutcome {
            status,
            samples_run: self.samples_run,
            t_end,
            q: self.x[..self.dof].to_vec(),
            qd: self.x[self.dof..].to_vec(),
            state: self.state,
            summaries: self.buf.summaries,
        }
    }
}

/// Run the sampled-data loop (module docs) from `(q0, qd0)` for
/// `cfg.n_samples` samples, handing every sample to `recorder`.
#[allow(clippy::too_many_arguments)]
pub fn run_sampled<R, C, T, Rec>(
    plant: &Plant<R>,
    controller: &mut C,
    trajectory: &T,
    noise: Option<&Noise>,
    q0: &[f64],
    qd0: &[f64],
    cfg: &LoopConfig,
    recorder: &mut Rec,
) -> Result<RunOutcome, SimError>
where
    R: RobotDynamics + Kinematics,
    C: Controller,
    T: Trajectory,
    Rec: Recorder,
{
    SampledLoop::new(plant, controller, trajectory, noise, q0, qd0, cfg)?.run(recorder)
}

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
    R: RobotDynamics + Kinematics,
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
    R: RobotDynamics + Kinematics,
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
    cfg: LoopConfig,
    /// `[q, qd, adaptive state]`.
    x: Vec<f64>,
    rate: Vec<f64>,
    zeros: Vec<f64>,
    k: u64,
    status: Option<RunStatus>,
    samples_run: u64,
}

impl<'a, R, C, T> ContinuousLoop<'a, R, C, T>
where
    R: RobotDynamics + Kinematics,
    C: Controller,
    T: Trajectory,
{
    /// Validate the setup and allocate every buffer.
    pub fn new(
        plant: &'a Plant<R>,
        controller: &'a mut C,
        trajectory: &'a T,
        noise: Option<&Noise>,
        q0: &[f64],
        qd0: &[f64],
        cfg: &LoopConfig,
    ) -> Result<Self, SimError> {
        let (dof, task_dim) = check_setup(plant, controller, trajectory, noise, q0, qd0, cfg)?;
        let noise = noise.map(|n| NoiseSource::new(n, dof)).transpose()?;
        let state_len = controller.state_len();
        let mut x = vec![0.0; 2 * dof + state_len];
        x[..dof].copy_from_slice(q0);
        x[dof..2 * dof].copy_from_slice(qd0);
        controller.init_state(&mut x[2 * dof..]);
        let buf = Buffers::new(dof, task_dim, controller.n_summaries());
        let dim = x.len();
        Ok(Self {
            ode: ClosedLoopOde {
                plant: PlantOde::new(plant),
                controller,
                trajectory,
                dof,
                state_len,
                noise_q: vec![0.0; dof],
                noise_qd: vec![0.0; dof],
                buf,
                error: None,
            },
            noise,
            integrator: cfg.integrator.build(dim),
            cfg: cfg.clone(),
            x,
            rate: vec![0.0; state_len],
            zeros: vec![0.0; dof],
            k: 0,
            status: None,
            samples_run: 0,
        })
    }

    /// Index of the next sample.
    pub fn k(&self) -> u64 {
        self.k
    }
    /// `None` while running, then how the run ended.
    pub fn status(&self) -> Option<&RunStatus> {
        self.status.as_ref()
    }

    fn diverge(&mut self, t: f64, reason: String) -> StepResult {
        self.status = Some(RunStatus::Diverged {
            k: self.k,
            t,
            reason,
        });
        StepResult::Finished
    }

    /// Record sample `k` and integrate the closed loop over `[t_k, t_k + Ts]`.
    pub fn step<Rec: Recorder + ?Sized>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<StepResult, SimError> {
        if self.status.is_some() {
            return Ok(StepResult::Finished);
        }
        let n = self.ode.dof;
        let limit = self.cfg.divergence_limit;
        let k = self.k;
        let t = k as f64 * self.cfg.ts;
        if let Some(r) = check_vec("q", &self.x[..n], limit)
            .or_else(|| check_vec("qd", &self.x[n..2 * n], limit))
        {
            return Ok(self.diverge(t, r));
        }
        if k == self.cfg.n_samples {
            self.ode
                .controller
                .summarize(&self.x[2 * n..], &mut self.ode.buf.summaries);
            if let Some(r) = check_summaries(&self.ode.buf.summaries, limit) {
                return Ok(self.diverge(t, r));
            }
            self.status = Some(RunStatus::Completed);
            return Ok(StepResult::Finished);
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
            return Ok(self.diverge(t, r));
        }
        let b = &mut self.ode.buf;
        let (q, rest) = self.x.split_at(n);
        let qd = &rest[..n];
        self.ode
            .plant
            .plant()
            .robot_at(t)
            .forward_kinematics(q, &mut b.p);
        recorder.record(&SampleRecord {
            k,
            n_samples: self.cfg.n_samples,
            t,
            q,
            qd,
            q_d: &b.q_d,
            qd_d: &b.qd_d,
            p: &b.p,
            p_d: &b.p_d,
            u: &b.u,
            summaries: if want { &b.summaries } else { &[] },
        })?;
        self.samples_run += 1;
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
        self.k += 1;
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
        self.ode
            .controller
            .summarize(&self.x[2 * n..], &mut self.ode.buf.summaries);
        let status = self.status.unwrap_or(RunStatus::Completed);
        let t_end = match &status {
            RunStatus::Diverged { t, .. } => *t,
            RunStatus::Completed => self.k as f64 * self.cfg.ts,
        };
        RunOutcome {
            status,
            samples_run: self.samples_run,
            t_end,
            q: self.x[..n].to_vec(),
            qd: self.x[n..2 * n].to_vec(),
            state: self.x[2 * n..].to_vec(),
            summaries: self.ode.buf.summaries,
        }
    }
}

/// Run the continuous-time loop (module docs); same arguments as [`run_sampled`].
#[allow(clippy::too_many_arguments)]
pub fn run_continuous<R, C, T, Rec>(
    plant: &Plant<R>,
    controller: &mut C,
    trajectory: &T,
    noise: Option<&Noise>,
    q0: &[f64],
    qd0: &[f64],
    cfg: &LoopConfig,
    recorder: &mut Rec,
) -> Result<RunOutcome, SimError>
where
    R: RobotDynamics + Kinematics,
    C: Controller,
    T: Trajectory,
    Rec: Recorder,
{
    ContinuousLoop::new(plant, controller, trajectory, noise, q0, qd0, cfg)?.run(recorder)
}
