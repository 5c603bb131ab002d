//! The sampled-data loop (module docs of [`runner`](super), steps 1-8).

use std::sync::atomic::AtomicBool;

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference, Sample};
use robot_model::RobotDynamics;

use super::checks::{check_summaries, check_vec};
use super::setup::{Buffers, Progress, Setup, Start};
use super::task_space::TaskRecords;
use super::{LoopConfig, RunOutcome, RunStatus, StepResult};
use crate::SimError;
use crate::integrate::{AnyIntegrator, Integrator};
use crate::plant::{NoiseSource, PlantOde};
use crate::record::{Recorder, SampleRecord};
use crate::trajectory::Trajectory;

/// The sampled-data loop with every buffer preallocated; [`step`](Self::step)
/// runs one sample (see the module docs for the order) without allocating.
///
/// ```
/// use adaptive_ctrl::paper::{PaperVariant, controller};
/// use robot_model::{CylindricalParams, CylindricalRobot};
/// use sim::metrics::MetricsRecorder;
/// use sim::plant::Plant;
/// use sim::runner::{LoopConfig, SampledLoop, Setup, StepResult};
/// use sim::trajectory::{JointSinusoids, SumOfSinusoids};
///
/// // The paper robot under the PD baseline, holding q = [0.3, 0.7, 0.1]
/// // from 1 cm, 0.1 rad and 1 cm away, for 1,000 samples of 0.1 ms.
/// let plant = Plant::ideal(CylindricalRobot::new(CylindricalParams::paper())?)?;
/// let hold = JointSinusoids::new([0.3, 0.7, 0.1].map(SumOfSinusoids::constant).to_vec())?;
/// let setup = Setup::new(&plant, &hold, &[0.31, 0.8, 0.11], &[0.0; 3]);
/// let mut pd = controller(PaperVariant::Pd)?;
/// let cfg = LoopConfig { n_samples: 1_000, ..LoopConfig::paper() };
/// let mut metrics = MetricsRecorder::with_window(3, 0, cfg.n_samples, cfg.ts, 0.01);
/// let mut lp = SampledLoop::new(&setup, &mut pd, &cfg)?;
/// while lp.step(&mut metrics)? == StepResult::Sampled {}
/// let m = metrics.finish(&lp.into_outcome());
/// assert!(m.completed);
/// // In the last 10 ms every joint error is below its initial one.
/// for (last, first) in m.joint_max_abs_window.iter().zip([0.01, 0.1, 0.01]) {
///     assert!(*last < first);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct SampledLoop<'a, R, C, T> {
    pub(super) ode: PlantOde<'a, R>,
    pub(super) controller: &'a mut C,
    pub(super) trajectory: &'a T,
    pub(super) noise: Option<NoiseSource>,
    pub(super) integrator: AnyIntegrator,
    pub(super) task: TaskRecords<R>,
    pub(super) cfg: LoopConfig,
    pub(super) dof: usize,
    /// Plant state `[q, qd]`.
    pub(super) x: Vec<f64>,
    pub(super) state: Vec<f64>,
    pub(super) rate: Vec<f64>,
    pub(super) buf: Buffers,
    pub(super) progress: Progress<'a>,
    pub(super) record_summaries: bool,
}

impl<'a, R, C, T> SampledLoop<'a, R, C, T>
where
    R: RobotDynamics,
    C: Controller,
    T: Trajectory,
{
    /// Validate `setup` against `controller` and `cfg` and allocate every
    /// buffer; the plant starts at `(q0, qd0)` at `t = 0`, the adaptive
    /// state at `controller.init_state`.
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
        let x = [setup.q0, setup.qd0].concat();
        let mut state = vec![0.0; controller.state_len()];
        controller.init_state(&mut state);
        let rate = vec![0.0; state.len()];
        Ok(Self {
            ode: PlantOde::new(setup.plant),
            controller,
            trajectory: setup.trajectory,
            noise,
            integrator: cfg.integrator.build(2 * dof),
            task,
            cfg: cfg.clone(),
            dof,
            x,
            state,
            rate,
            buf,
            progress: Progress::default(),
            record_summaries: true,
        })
    }

    /// Index of the next sample.
    pub fn k(&self) -> u64 {
        self.progress.k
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
        self.progress.status.as_ref()
    }

    /// End the run, with [`RunStatus::Interrupted`], before the first sample
    /// at which `flag` is found raised (it is read once per sample).
    pub fn stop_when(&mut self, flag: &'a AtomicBool) {
        self.progress.stop = Some(flag);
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

    /// Run sample `k` (module docs, steps 1-8) and hand it to `recorder`.
    /// Returns [`StepResult::Finished`] once the run is over (then does
    /// nothing more). Does not allocate (except the reason of a divergence).
    pub fn step<Rec: Recorder + ?Sized>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<StepResult, SimError> {
        if self.progress.status.is_some() {
            return Ok(StepResult::Finished);
        }
        let k = self.progress.k;
        let t = k as f64 * self.cfg.ts;
        if k == self.cfg.n_samples {
            return Ok(self.finish(t));
        }
        if self.progress.stop_requested() {
            return Ok(self.progress.interrupt(t));
        }
        // 1. plant state.
        if let Some(r) = self.check_state() {
            return Ok(self.progress.diverge(t, r));
        }
        // 3. reference (into the loop's own buffers).
        let b = &mut self.buf;
        self.trajectory
            .sample(t, &mut b.q_d, &mut b.qd_d, &mut b.qdd_d, &mut b.p_d)?;
        let want = self.record_summaries && recorder.wants_summaries(k, self.cfg.n_samples);
        // 2, 4, 5, 7.
        if let Some(r) = self.control(t, None, want) {
            return Ok(self.progress.diverge(t, r));
        }
        // 6. record.
        let n = self.dof;
        let b = &mut self.buf;
        let q = &self.x[..n];
        let plant = self.ode.plant();
        self.task.p(plant, t, q, &mut b.p);
        let p_d = self.task.p_d(plant, &b.q_d, &b.p_d, &mut b.p_d_mapped);
        recorder.record(&SampleRecord {
            k,
            n_samples: self.cfg.n_samples,
            t,
            q,
            qd: &self.x[n..],
            q_d: &b.q_d,
            qd_d: &b.qd_d,
            p: &b.p,
            p_d,
            u: &self.ode.u,
            summaries: if want { &b.summaries } else { &[] },
        })?;
        self.progress.samples_run += 1;
        // 8.
        self.advance_plant(t);
        Ok(StepResult::Sampled)
    }

    /// At `k = N`: check the final plant state and the final adaptive
    /// summaries, and end the run.
    pub(super) fn finish(&mut self, t: f64) -> StepResult {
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
            return self.progress.diverge(t, r);
        }
        self.progress.complete()
    }

    /// Step 1: `Some(reason)` when the plant state `q_k, qd_k` diverged.
    #[inline]
    pub(super) fn check_state(&self) -> Option<String> {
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
    pub(super) fn control(
        &mut self,
        t: f64,
        reference: Option<Reference<'_>>,
        want: bool,
    ) -> Option<String> {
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
    pub(super) fn advance_plant(&mut self, t: f64) {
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
        self.progress.k += 1;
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
        self.progress
            .outcome(self.cfg.ts, &self.x, self.state, self.buf.summaries)
    }
}

/// Run the sampled-data loop (module docs) of `setup` for `cfg.n_samples`
/// samples, handing every sample to `recorder`.
pub fn run_sampled<R, C, T, Rec>(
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
    SampledLoop::new(setup, controller, cfg)?.run(recorder)
}
