//! Computed torque (inverse-dynamics control).

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference};
use robot_model::{DynamicsWorkspace, RobotDynamics};

use crate::ModelCtrlError;
use crate::gains::checked;

/// `u = M(q) v + h(q, qd) + G(q) + F(q, qd)` with
/// `v = qdd_d - Kv (qd - qd_d) - Kp (q - q_d)`, the model's inverse
/// dynamics at the measured state.
///
/// With the exact model and no disturbance the closed loop is
/// `edd + Kv edot + Kp e = 0` per joint (critically damped at
/// `Kp = w^2`, `Kv = 2 w`); with a model error it is not, and the error
/// shows in the tracking.
#[derive(Debug, Clone)]
pub struct ComputedTorque<R> {
    model: R,
    kp: Vec<f64>,
    kv: Vec<f64>,
    v: Vec<f64>,
    ws: DynamicsWorkspace,
}

impl<R: RobotDynamics> ComputedTorque<R> {
    /// The law on `model` with position gains `kp` (1/s^2) and velocity
    /// gains `kv` (1/s), one per joint, finite and > 0.
    pub fn new(model: R, kp: &[f64], kv: &[f64]) -> Result<Self, ModelCtrlError> {
        let n = model.dof();
        let kp = checked("kp", kp, n)?;
        let kv = checked("kv", kv, n)?;
        Ok(Self {
            ws: DynamicsWorkspace::new(n),
            v: vec![0.0; n],
            model,
            kp,
            kv,
        })
    }

    /// The model the law believes.
    pub fn model(&self) -> &R {
        &self.model
    }
}

impl<R: RobotDynamics> Controller for ComputedTorque<R> {
    fn dof(&self) -> usize {
        self.kp.len()
    }
    fn state_len(&self) -> usize {
        0
    }
    fn init_state(&self, _out: &mut [f64]) {}
    fn evaluate(
        &mut self,
        _t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        _state: &[f64],
        torque_out: &mut [f64],
        _state_rate_out: &mut [f64],
    ) {
        for i in 0..self.v.len() {
            let e = meas.q[i] - reference.q[i];
            let edot = meas.qd[i] - reference.qd[i];
            self.v[i] = reference.qdd[i] - self.kv[i] * edot - self.kp[i] * e;
        }
        self.model
            .inverse_dynamics(meas.q, meas.qd, &self.v, &mut self.ws, torque_out);
    }
    fn n_summaries(&self) -> usize {
        0
    }
    fn summarize(&self, _state: &[f64], _out: &mut [AdaptiveSummary]) {}
}
