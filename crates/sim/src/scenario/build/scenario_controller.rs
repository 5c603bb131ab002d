//! The controller a scenario builds: the adaptive family or a model-based
//! baseline, one type for the runner.

use adaptive_ctrl::{
    AdaptiveSummary, Controller, Decentralized, Measurement, NnAdaptive, Reference, Sample,
};
use model_ctrl::{ComputedTorque, PdGravity};
use rbf_net::{AnyBasis, AnyLaw};
use robot_model::MassScaled;

use crate::robot::AnyRobot;

/// Decentralized adaptive sub-controllers with run-time chosen basis and law.
pub type AdaptiveController = Decentralized<NnAdaptive<AnyBasis, AnyLaw>>;

/// Every controller a scenario can name, dispatched by `match` (the runner
/// stays statically typed; each arm forwards to the controller's own
/// methods, the adaptive family's fused sampled step included).
// The adaptive controller, the one whose sample is timed, stays inline
// rather than behind a box; a run holds one value of this enum.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ScenarioController {
    /// The paper's family: PD, sliding gain, RBF network, per joint group.
    Adaptive(AdaptiveController),
    /// Computed torque on the scenario's robot model (mass-scaled).
    ComputedTorque(ComputedTorque<MassScaled<AnyRobot>>),
    /// PD + gravity compensation on the same model.
    PdGravity(PdGravity<MassScaled<AnyRobot>>),
}

macro_rules! each {
    ($self:ident, $c:ident => $e:expr) => {
        match $self {
            ScenarioController::Adaptive($c) => $e,
            ScenarioController::ComputedTorque($c) => $e,
            ScenarioController::PdGravity($c) => $e,
        }
    };
}

impl ScenarioController {
    /// The adaptive controller, if this is one.
    pub fn adaptive(&self) -> Option<&AdaptiveController> {
        match self {
            Self::Adaptive(c) => Some(c),
            _ => None,
        }
    }
}

impl Controller for ScenarioController {
    #[inline]
    fn dof(&self) -> usize {
        each!(self, c => c.dof())
    }
    #[inline]
    fn state_len(&self) -> usize {
        each!(self, c => c.state_len())
    }
    fn init_state(&self, out: &mut [f64]) {
        each!(self, c => c.init_state(out))
    }
    #[inline]
    fn evaluate(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    ) {
        each!(self, c => c.evaluate(t, meas, reference, state, torque_out, state_rate_out))
    }
    #[inline]
    fn project_state(&self, state: &mut [f64]) {
        each!(self, c => c.project_state(state))
    }
    #[inline]
    fn evaluate_and_step(
        &mut self,
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        each!(self, c => c.evaluate_and_step(sample, state, torque_out, rate_scratch))
    }
    #[inline]
    fn n_summaries(&self) -> usize {
        each!(self, c => c.n_summaries())
    }
    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]) {
        each!(self, c => c.summarize(state, out))
    }
}
