//! PD with gravity compensation.

use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference, filtered_error_scalar};
use robot_model::RobotDynamics;

use crate::ModelCtrlError;
use crate::gains::checked;

/// `u = -K e_f + G(q)`, with the filtered error `e_f = edot + Lambda e` of
/// the adaptive controllers (`adaptive_ctrl::filtered_error`) and the
/// model's gravity at the measured position.
///
/// With the exact gravity a constant reference is reached with no offset
/// (plain PD leaves `e = G / (K Lambda)`); a moving one still lags by what
/// the inertial and Coriolis terms need.
#[derive(Debug, Clone)]
pub struct PdGravity<R> {
    model: R,
    lambda: Vec<f64>,
    k: Vec<f64>,
}

impl<R: RobotDynamics> PdGravity<R> {
    /// The law on `model` with `lambda` (1/s) and `k` (N s/m or N m s/rad),
    /// one per joint, finite and > 0.
    pub fn new(model: R, lambda: &[f64], k: &[f64]) -> Result<Self, ModelCtrlError> {
        let n = model.dof();
        Ok(Self {
            lambda: checked("lambda", lambda, n)?,
            k: checked("k", k, n)?,
            model,
        })
    }

    /// The model the law believes.
    pub fn model(&self) -> &R {
        &self.model
    }
}

impl<R: RobotDynamics> Controller for PdGravity<R> {
    fn dof(&self) -> usize {
        self.k.len()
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
        self.model.gravity(meas.q, torque_out);
        for (i, u) in torque_out.iter_mut().enumerate() {
            let e = meas.q[i] - reference.q[i];
            let edot = meas.qd[i] - reference.qd[i];
            *u -= self.k[i] * filtered_error_scalar(e, edot, self.lambda[i]);
        }
    }
    fn n_summaries(&self) -> usize {
        0
    }
    fn summarize(&self, _state: &[f64], _out: &mut [AdaptiveSummary]) {}
}
