//! The composite law, written once: the filtered error (eq. 4), the
//! network input (eq. 11, [`NetworkInput`]), the torque (eqs. 13, 14) and
//! the sliding gain's Euler step (eq. 22), each as the formula of one joint.
//!
//! [`NnAdaptive`](crate::NnAdaptive) applies them to its own joints around
//! its own network ([`Composite`]); the fused step of
//! [`Decentralized`](crate::Decentralized) applies them to every part's
//! joints around all the networks at once. Both call these functions, so
//! the law is the same in both.

use crate::controller::{Measurement, Reference};
use crate::filtered::filtered_error_scalar;
use crate::input::NetworkInput;
use crate::sliding::{SlidingGainLaw, SwitchFn};

/// One joint's filtered error `e_f = edot + lambda e`, `e = q - q_d`,
/// `edot = qd - qd_d` (eqs. 3, 4).
#[inline(always)]
pub(crate) fn filtered_error(lambda: f64, q: f64, qd: f64, q_d: f64, qd_d: f64) -> f64 {
    filtered_error_scalar(q - q_d, qd - qd_d, lambda)
}

/// One joint's torque `u = -K e_f - r - eps_hat switch(e_f)` (eqs. 13,
/// 14): `r` the network's output for the joint (`None` without a network),
/// `sliding` the estimate `eps_hat` and the switching function (`None`
/// without a sliding law).
#[inline(always)]
pub(crate) fn torque(k: f64, e_f: f64, r: Option<f64>, sliding: Option<(f64, SwitchFn)>) -> f64 {
    let mut u = -k * e_f;
    if let Some(r) = r {
        u -= r;
    }
    if let Some((eps_hat, switch)) = sliding {
        u -= eps_hat * switch.eval(e_f);
    }
    u
}

/// `eps_hat` after one forward-Euler step of eq. 22 over `ts`, for
/// `l1 = |e_f|_1`.
#[inline(always)]
pub(crate) fn eps_step(law: &SlidingGainLaw, l1: f64, eps_hat: f64, ts: f64) -> f64 {
    eps_hat + ts * law.rate(l1, eps_hat)
}

/// The gains of one sub-controller on its joints.
#[derive(Debug, Clone)]
pub(crate) struct Composite {
    /// The joints it drives (indices into the `dof`-long vectors).
    pub(crate) joints: Vec<usize>,
    /// `Lambda` (1/s), one entry per joint.
    pub(crate) lambda: Vec<f64>,
    /// `K`, one entry per joint.
    pub(crate) k: Vec<f64>,
    /// The sliding gain law, if any.
    pub(crate) sliding: Option<SlidingGainLaw>,
    /// How the network input is built, if there is a network.
    pub(crate) input: Option<NetworkInput>,
}

impl Composite {
    /// Every joint's filtered error into `e_f` and, with a network, its
    /// input into `x`. Returns `|e_f|_1` (summed in joint order from 0).
    #[inline(always)]
    pub(crate) fn errors(
        &self,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        e_f: &mut [f64],
        x: &mut [f64],
    ) -> f64 {
        let m = self.joints.len();
        let mut l1 = 0.0;
        for (i, ((&j, &lambda), e_f)) in self.joints.iter().zip(&self.lambda).zip(e_f).enumerate() {
            let ef = filtered_error(
                lambda,
                meas.q[j],
                meas.qd[j],
                reference.q[j],
                reference.qd[j],
            );
            *e_f = ef;
            l1 += ef.abs();
            if let Some(input) = self.input {
                input.write_joint(m, i, j, meas, reference, x);
            }
        }
        l1
    }

    /// Every joint's torque into `torque_out` (`r` the network's outputs,
    /// `eps_hat` the sliding gain; each used only where there is a network
    /// or a sliding law); other entries are left as they are.
    #[inline(always)]
    pub(crate) fn torques(&self, e_f: &[f64], r: &[f64], eps_hat: f64, torque_out: &mut [f64]) {
        let network = self.input.is_some();
        let sliding = self.sliding.as_ref().map(|s| (eps_hat, s.switch()));
        for (i, ((&j, &k), &ef)) in self.joints.iter().zip(&self.k).zip(e_f).enumerate() {
            let r = if network { Some(r[i]) } else { None };
            torque_out[j] = torque(k, ef, r, sliding);
        }
    }
}
