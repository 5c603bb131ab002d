//! The composite PD + sliding + RBF-network controller (paper eqs. 13, 14,
//! 19, 22, 28) on a set of joints.

use std::ops::Range;

use faer::{MatMut, MatRef};
use rbf_net::accel::FusedNet;
use rbf_net::{Basis, LearningLaw, frobenius_norm, network_output, output_and_step};

use crate::composite::{Composite, eps_step};
use crate::controller::{AdaptiveSummary, Controller, Measurement, Reference, Sample};
use crate::decentralized::JointController;
use crate::error::CtrlError;
use crate::fused::{FusedPart, Sealed};
use crate::input::NetworkInput;
use crate::sliding::SlidingGainLaw;

/// The network part of an [`NnAdaptive`] controller: a basis, its learning
/// law, the input map and the initial weights.
///
/// The network has one output per controlled joint, so its weight matrix
/// `Theta_hat` is `basis.n_basis() x joints.len()`.
#[derive(Debug, Clone)]
pub struct NetworkSpec<B, L> {
    /// The basis `Y(x)` (paper eq. 18-19).
    pub basis: B,
    /// The weight adaptation law, e.g. the e-modification of eq. 28.
    pub law: L,
    /// How `x` is built from reference and measurement (paper eq. 11).
    pub input: NetworkInput,
    /// Every initial weight `Theta_hat(0)_ij` (unit of torque per unit of
    /// basis output). Paper: 0 ("all the initial weights ... equal to zero").
    pub theta_init: f64,
}

/// Validated network plus its scratch buffers.
#[derive(Debug, Clone)]
struct Network<B, L> {
    spec: NetworkSpec<B, L>,
    n_basis: usize,
    /// Scratch: network input `x` (n_inputs).
    x: Vec<f64>,
    /// Scratch: basis vector `Y(x)` (n_basis).
    y: Vec<f64>,
    /// Scratch: network output `R_hat = Theta_hat^T Y` (n_outputs).
    r_hat: Vec<f64>,
    /// Scratch: the weights' rate for the general sampled step
    /// (`n_basis x n_outputs`, column-major).
    rate: Vec<f64>,
}

/// The composite adaptive controller of paper eqs. 13, 14 and 19 on a set of
/// joints of a `dof`-joint robot:
///
/// `u_j = -(Theta_hat^T Y(x))_j - K_j e_f,j - eps_hat switch(e_f,j)`
///
/// for each of its joints `j`, with `e_f = edot + Lambda e` (eq. 4) over its
/// own joints only. Adaptive state and its rates:
/// - `Theta_hat' = law.weight_rate(Y, e_f, Theta_hat)`, e.g. eq. 28
///   `eta Y e_f^T - delta |e_f| eta Theta_hat`;
/// - `eps_hat' = eta_eps (|e_f|_1 + sigma (eps_0 - eps_hat))` (eq. 22);
///
/// where the norms are those of this controller's own `e_f`.
///
/// Either part is optional: without a network `R_hat = 0`, without a sliding
/// law `eps_hat = 0`; with neither it is the plain PD law `u = -K e_f`.
///
/// # State layout
///
/// The flat adaptive state (length [`state_len`](Controller::state_len)) is
///
/// | range | content |
/// |---|---|
/// | `0 .. n_basis * n_out` (if network) | `Theta_hat`, column-major `n_basis x n_out` (column `i` = weights of output `i`, i.e. of `joints[i]`) |
/// | next 1 (if sliding) | `eps_hat` |
///
/// with `n_out = joints.len()`; see [`weights_range`](Self::weights_range)
/// and [`eps_index`](Self::eps_index).
///
/// `evaluate` writes the torque only at this controller's joints; every other
/// entry of `torque_out` is left untouched. All scratch is allocated in
/// [`new`](Self::new); `evaluate` never allocates.
///
/// ```
/// use adaptive_ctrl::{Controller, Measurement, NetworkInput, NetworkSpec, NnAdaptive, Reference};
/// use rbf_net::{Basis, GradientLaw, LearningRate, SeparableGaussian};
///
/// // One joint: Lambda = 5, K = 10, no sliding term, a network on the
/// // paper's four inputs (q_d, qd_d, qdd_d, sgn qd), 3 Gaussians each.
/// let basis = SeparableGaussian::uniform_grid(4, -1.0, 1.0, 3, 1.0)?;
/// let law = GradientLaw::e_modification(LearningRate::Scalar(0.109), 0.01)?;
/// let network = NetworkSpec { basis: basis.clone(), law, input: NetworkInput::Paper, theta_init: 0.0 };
/// let mut c = NnAdaptive::new(1, vec![0], vec![5.0], vec![10.0], None, Some(network))?;
/// assert_eq!(c.state_len(), 12); // Theta_hat: 12 basis functions x 1 output
///
/// // On the reference in position, 0.1 too fast: e_f = 0.1.
/// let (mut u, mut rate) = ([0.0], vec![0.0; 12]);
/// let meas = Measurement { q: &[0.0], qd: &[0.1] };
/// let reference = Reference { q: &[0.0], qd: &[0.0], qdd: &[0.0] };
/// c.evaluate(0.0, meas, reference, &vec![0.0; 12], &mut u, &mut rate);
/// assert!((u[0] + 1.0).abs() < 1e-15); // zero weights: u = -K e_f
/// // The weights learn along Y e_f: rate = eta Y(x) e_f, x = [0, 0, 0, 1].
/// let mut y = vec![0.0; 12];
/// basis.eval(&[0.0, 0.0, 0.0, 1.0], &mut y);
/// for (r, y) in rate.iter().zip(&y) {
///     assert!((r - 0.109 * y * 0.1).abs() < 1e-15);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct NnAdaptive<B, L> {
    dof: usize,
    /// Joints, gains and sliding law: the law around the network.
    law: Composite,
    network: Option<Network<B, L>>,
    /// Scratch: filtered error of the own joints.
    e_f: Vec<f64>,
}

fn positive_finite(field: &'static str, values: &[f64], expected: usize) -> Result<(), CtrlError> {
    if values.len() != expected {
        return Err(CtrlError::LengthMismatch {
            field,
            expected,
            actual: values.len(),
        });
    }
    for &v in values {
        if !(v > 0.0 && v.is_finite()) {
            return Err(CtrlError::InvalidParameter {
                field,
                value: v,
                reason: "every entry must be positive and finite",
            });
        }
    }
    Ok(())
}

/// Check a joint set: non-empty, every index `< dof`, no repeats.
pub(crate) fn check_joints(joints: &[usize], dof: usize) -> Result<(), CtrlError> {
    if joints.is_empty() {
        return Err(CtrlError::EmptyJoints { field: "joints" });
    }
    for (i, &j) in joints.iter().enumerate() {
        if j >= dof {
            return Err(CtrlError::JointOutOfRange {
                field: "joints",
                joint: j,
                dof,
            });
        }
        if joints[..i].contains(&j) {
            return Err(CtrlError::DuplicateJoint {
                field: "joints",
                joint: j,
            });
        }
    }
    Ok(())
}

impl<B: Basis, L: LearningLaw> NnAdaptive<B, L> {
    /// A controller on `joints` (indices into the `dof`-long vectors, each
    /// `< dof`, no repeats, at least one) with diagonal gains `lambda`
    /// (`Lambda`, 1/s, eq. 4) and `k` (`K`, N s/m or N m s/rad, eq. 14), one
    /// positive finite entry per joint, an optional sliding gain law (eq. 22)
    /// and an optional network (eqs. 19, 28).
    ///
    /// Checks that the basis takes as many inputs as `network.input`
    /// produces for `joints.len()` joints, that the law fits the basis
    /// (`law.check_dims(n_basis)`) and that `theta_init` is finite.
    pub fn new(
        dof: usize,
        joints: Vec<usize>,
        lambda: Vec<f64>,
        k: Vec<f64>,
        sliding: Option<SlidingGainLaw>,
        network: Option<NetworkSpec<B, L>>,
    ) -> Result<Self, CtrlError> {
        check_joints(&joints, dof)?;
        let m = joints.len();
        positive_finite("lambda", &lambda, m)?;
        positive_finite("k", &k, m)?;
        let network = match network {
            None => None,
            Some(spec) => {
                let n_in = spec.input.n_inputs(m);
                if spec.basis.n_inputs() != n_in {
                    return Err(CtrlError::InputMismatch {
                        field: "basis.n_inputs",
                        expected: n_in,
                        actual: spec.basis.n_inputs(),
                    });
                }
                let n_basis = spec.basis.n_basis();
                spec.law.check_dims(n_basis)?;
                if !spec.theta_init.is_finite() {
                    return Err(CtrlError::InvalidParameter {
                        field: "theta_init",
                        value: spec.theta_init,
                        reason: "must be finite",
                    });
                }
                Some(Network {
                    spec,
                    n_basis,
                    x: vec![0.0; n_in],
                    y: vec![0.0; n_basis],
                    r_hat: vec![0.0; m],
                    rate: vec![0.0; n_basis * m],
                })
            }
        };
        let input = network.as_ref().map(|n| n.spec.input);
        Ok(Self {
            dof,
            law: Composite {
                joints,
                lambda,
                k,
                sliding,
                input,
            },
            network,
            e_f: vec![0.0; m],
        })
    }

    /// Diagonal of `Lambda` (eq. 4), one entry per own joint.
    pub fn lambda(&self) -> &[f64] {
        &self.law.lambda
    }
    /// Diagonal of `K` (eq. 14), one entry per own joint.
    pub fn k(&self) -> &[f64] {
        &self.law.k
    }
    /// The sliding gain law, if any.
    pub fn sliding(&self) -> Option<&SlidingGainLaw> {
        self.law.sliding.as_ref()
    }
    /// The network specification, if any.
    pub fn network(&self) -> Option<&NetworkSpec<B, L>> {
        self.network.as_ref().map(|n| &n.spec)
    }
    /// Number of basis functions (0 without a network).
    pub fn n_basis(&self) -> usize {
        self.network.as_ref().map_or(0, |n| n.n_basis)
    }
    /// Number of network outputs (= number of own joints).
    pub fn n_outputs(&self) -> usize {
        self.law.joints.len()
    }
    /// Where `Theta_hat` lives in the flat state (`None` without a network).
    pub fn weights_range(&self) -> Option<Range<usize>> {
        self.network
            .as_ref()
            .map(|n| 0..n.n_basis * self.law.joints.len())
    }
    /// Where `eps_hat` lives in the flat state (`None` without a sliding law).
    pub fn eps_index(&self) -> Option<usize> {
        self.law.sliding.as_ref().map(|_| self.n_weights())
    }
    fn n_weights(&self) -> usize {
        self.network
            .as_ref()
            .map_or(0, |n| n.n_basis * self.law.joints.len())
    }
    /// View of `Theta_hat` (`n_basis x n_outputs`) inside a flat state of
    /// this controller (`None` without a network).
    pub fn weights<'a>(&self, state: &'a [f64]) -> Option<MatRef<'a, f64>> {
        let n = self.network.as_ref()?;
        let len = n.n_basis * self.law.joints.len();
        Some(MatRef::from_column_major_slice(
            &state[..len],
            n.n_basis,
            self.law.joints.len(),
        ))
    }
    /// Mutable view of `Theta_hat` inside a flat state (`None` without a network).
    pub fn weights_mut<'a>(&self, state: &'a mut [f64]) -> Option<MatMut<'a, f64>> {
        let n = self.network.as_ref()?;
        let len = n.n_basis * self.law.joints.len();
        Some(MatMut::from_column_major_slice_mut(
            &mut state[..len],
            n.n_basis,
            self.law.joints.len(),
        ))
    }
    /// `eps_hat` inside a flat state (`None` without a sliding law).
    pub fn eps_hat(&self, state: &[f64]) -> Option<f64> {
        self.eps_index().map(|i| state[i])
    }

    /// The slice lengths the controller relies on (debug builds).
    #[inline(always)]
    fn debug_check(
        &self,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state_len: usize,
        torque_len: usize,
    ) {
        debug_assert_eq!(meas.q.len(), self.dof);
        debug_assert_eq!(meas.qd.len(), self.dof);
        debug_assert_eq!(reference.q.len(), self.dof);
        debug_assert_eq!(reference.qd.len(), self.dof);
        debug_assert_eq!(reference.qdd.len(), self.dof);
        debug_assert_eq!(torque_len, self.dof);
        debug_assert_eq!(state_len, self.state_len());
    }
}

impl<B: Basis, L: LearningLaw> Controller for NnAdaptive<B, L> {
    fn dof(&self) -> usize {
        self.dof
    }

    fn state_len(&self) -> usize {
        self.n_weights() + usize::from(self.law.sliding.is_some())
    }

    fn init_state(&self, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.state_len());
        let nw = self.n_weights();
        if let Some(n) = &self.network {
            out[..nw].fill(n.spec.theta_init);
        }
        if let Some(s) = &self.law.sliding {
            out[nw] = s.eps_init();
        }
    }

    fn evaluate(
        &mut self,
        _t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    ) {
        self.debug_check(meas, reference, state.len(), torque_out.len());
        debug_assert_eq!(state_rate_out.len(), self.state_len());
        let nw = self.n_weights();
        let Self {
            law, network, e_f, ..
        } = self;
        let x = network.as_mut().map_or(&mut [][..], |n| &mut n.x[..]);
        let l1 = law.errors(meas, reference, e_f, x);
        let (state_w, state_eps) = state.split_at(nw);
        let (rate_w, rate_eps) = state_rate_out.split_at_mut(nw);
        // The network: R_hat = Theta_hat^T Y(x) (eq. 19) and Theta_hat'.
        let r: &[f64] = match network {
            Some(n) => {
                n.spec.basis.eval(&n.x, &mut n.y);
                let m = e_f.len();
                let w = MatRef::from_column_major_slice(state_w, n.n_basis, m);
                network_output(w, &n.y, &mut n.r_hat);
                let rate = MatMut::from_column_major_slice_mut(rate_w, n.n_basis, m);
                n.spec.law.weight_rate(&n.y, e_f, w, rate);
                &n.r_hat
            }
            None => &[],
        };
        let eps_hat = state_eps.first().copied().unwrap_or(0.0);
        law.torques(e_f, r, eps_hat, torque_out);
        // eps_hat' by eq. 22.
        if let (Some(s), Some(out)) = (&law.sliding, rate_eps.first_mut()) {
            *out = s.rate(l1, eps_hat);
        }
    }

    /// The torque of `evaluate`; the network's weights stepped by
    /// [`rbf_net::output_and_step`], `eps_hat` by `eps_hat + ts * rate`.
    /// `rate_scratch` is not used.
    fn evaluate_and_step(
        &mut self,
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        _rate_scratch: &mut [f64],
    ) {
        let (meas, reference, ts) = (sample.meas, sample.reference, sample.ts);
        self.debug_check(meas, reference, state.len(), torque_out.len());
        let nw = self.n_weights();
        let Self {
            law, network, e_f, ..
        } = self;
        let x = network.as_mut().map_or(&mut [][..], |n| &mut n.x[..]);
        let l1 = law.errors(meas, reference, e_f, x);
        let (state_w, state_eps) = state.split_at_mut(nw);
        let r: &[f64] = match network {
            Some(n) => {
                n.spec.basis.eval(&n.x, &mut n.y);
                let m = e_f.len();
                let w = MatMut::from_column_major_slice_mut(state_w, n.n_basis, m);
                let rate = MatMut::from_column_major_slice_mut(&mut n.rate, n.n_basis, m);
                output_and_step(&n.spec.law, &n.y, e_f, ts, w, &mut n.r_hat, rate);
                &n.r_hat
            }
            None => &[],
        };
        match (&law.sliding, state_eps.first_mut()) {
            (Some(s), Some(eps_hat)) => {
                law.torques(e_f, r, *eps_hat, torque_out);
                *eps_hat = eps_step(s, l1, *eps_hat, ts);
            }
            _ => law.torques(e_f, r, 0.0, torque_out),
        }
    }

    fn project_state(&self, state: &mut [f64]) {
        if let (Some(n), Some(w)) = (&self.network, self.weights_mut(state)) {
            n.spec.law.project(w);
        }
    }

    fn n_summaries(&self) -> usize {
        1
    }

    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]) {
        debug_assert_eq!(out.len(), 1);
        out[0] = AdaptiveSummary {
            eps_hat: self.eps_hat(state).unwrap_or(0.0),
            weight_norm: self.weights(state).map_or(0.0, frobenius_norm),
        };
    }
}

impl<B: Basis, L: LearningLaw> JointController for NnAdaptive<B, L> {
    fn joints(&self) -> &[usize] {
        &self.law.joints
    }

    fn fused_part(&self, _: Sealed, state_at: usize) -> Option<FusedPart<'_>> {
        let n = self.network.as_ref()?;
        let net = FusedNet::new(&n.spec.basis, &n.spec.law, self.law.joints.len(), state_at)?;
        Some(FusedPart {
            law: &self.law,
            net,
            eps_at: self.eps_index().map(|i| state_at + i),
        })
    }
}
