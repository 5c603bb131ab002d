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
//!    ([`Recorder::wants_summaries`](crate::Recorder::wants_summaries)), the adaptive summaries (of the state
//!    that produced `u_k`, taken before step 4); a non-finite weight or gain
//!    always shows in `u_k`, since every Gaussian is positive;
//! 6. record the sample (summaries *before* the update);
//! 7. `state += Ts * rate` (forward Euler), `controller.project_state(state)`;
//! 8. integrate the plant over `[t_k, t_k + Ts]` with `u_k` held: `substeps`
//!    steps of `Ts / substeps` of the chosen integrator.
//!
//! Steps 4 and 7 are one call, [`Controller::evaluate_and_step`](adaptive_ctrl::Controller::evaluate_and_step), which the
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

use crate::SimError;
use crate::integrate::IntegratorKind;

mod checks;
mod continuous;
pub mod pipelined;
mod sampled;
mod setup;
mod task_space;

pub use continuous::{ContinuousLoop, run_continuous};
pub use pipelined::Pipeline;
pub use sampled::{SampledLoop, run_sampled};
pub use setup::Setup;
pub use task_space::TaskSpace;

use adaptive_ctrl::AdaptiveSummary;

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
    /// The stop flag of the loop was raised (e.g. by Ctrl-C): the run ended
    /// before sample `k`, after recording samples `0..k`.
    Interrupted {
        /// The first sample not run.
        k: u64,
        /// `t_k` (s), the time of the final plant state.
        t: f64,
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
