//! The controller trait.

/// Measured joint state (possibly noisy), length `dof` each.
#[derive(Debug, Clone, Copy)]
pub struct Measurement<'a> {
    /// Joint positions `q` (m or rad).
    pub q: &'a [f64],
    /// Joint velocities `qd` (m/s or rad/s).
    pub qd: &'a [f64],
}

/// Joint-space reference, length `dof` each.
#[derive(Debug, Clone, Copy)]
pub struct Reference<'a> {
    /// Desired positions `q_d`.
    pub q: &'a [f64],
    /// Desired velocities `qd_d`.
    pub qd: &'a [f64],
    /// Desired accelerations `qdd_d`.
    pub qdd: &'a [f64],
}

/// What a logger shows of one adaptive sub-controller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AdaptiveSummary {
    /// Sliding-gain estimate `eps_hat` (0 when the controller has none).
    pub eps_hat: f64,
    /// Frobenius norm `|Theta_hat|_F` of the network weights (0 without a network).
    pub weight_norm: f64,
}

/// A tracking controller with an adaptive state (DESIGN.md principle 4).
///
/// `evaluate` writes the torque `u` (length `dof`) and `d(state)/dt`
/// (length `state_len`) for the current time, measurement, reference and
/// adaptive state; it must not allocate and must not fail (gains are
/// validated at construction). `&mut self` only grants access to scratch
/// buffers: the output is a pure function of the arguments.
pub trait Controller {
    /// Number of joints the controller drives.
    fn dof(&self) -> usize;
    /// Length of the flat adaptive-state vector.
    fn state_len(&self) -> usize;
    /// Write the initial adaptive state (length `state_len`).
    fn init_state(&self, out: &mut [f64]);
    /// Torque and adaptive-state rate; see the trait docs.
    fn evaluate(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    );
    /// Map the state back onto its constraint set after a discrete step
    /// (e.g. weight projection). Default: nothing. Must not allocate.
    fn project_state(&self, state: &mut [f64]) {
        let _ = state;
    }
    /// One sample of a sampled-data loop with forward-Euler adaptation:
    /// write the torque for `state` (as [`evaluate`](Self::evaluate)), then
    /// replace `state` by `state + ts * d(state)/dt` (element-wise, rate for
    /// the state on entry) and apply [`project_state`](Self::project_state).
    ///
    /// The default does exactly that, with `rate_scratch` (length
    /// `state_len`, contents on return unspecified) holding the rate.
    /// Implementations may fuse the passes (the NN controller steps its
    /// weights in the same pass that computes its output) but must give the
    /// same torque bits as the default and the same state up to the rounding
    /// of the Euler step ([`NnAdaptive`](crate::NnAdaptive) steps its weights
    /// by `rbf_net::LearningLaw::output_and_step`, a factored form of the
    /// same step). Must not allocate.
    #[allow(clippy::too_many_arguments)]
    fn evaluate_and_step(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        ts: f64,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        self.evaluate(t, meas, reference, state, torque_out, rate_scratch);
        euler_step(ts, rate_scratch, state);
        self.project_state(state);
    }
    /// Number of adaptive sub-controllers reported by [`summarize`](Self::summarize).
    fn n_summaries(&self) -> usize;
    /// Write one [`AdaptiveSummary`] per sub-controller (length `n_summaries`).
    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]);
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn state_len(&self) -> usize {
        (**self).state_len()
    }
    fn init_state(&self, out: &mut [f64]) {
        (**self).init_state(out)
    }
    fn evaluate(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    ) {
        (**self).evaluate(t, meas, reference, state, torque_out, state_rate_out)
    }
    fn project_state(&self, state: &mut [f64]) {
        (**self).project_state(state)
    }
    fn evaluate_and_step(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        ts: f64,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        (**self).evaluate_and_step(t, meas, reference, ts, state, torque_out, rate_scratch)
    }
    fn n_summaries(&self) -> usize {
        (**self).n_summaries()
    }
    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]) {
        (**self).summarize(state, out)
    }
}

/// Forward Euler on a flat state: `state[i] += ts * rate[i]` (the update of
/// [`Controller::evaluate_and_step`]'s default).
#[inline]
pub fn euler_step(ts: f64, rate: &[f64], state: &mut [f64]) {
    debug_assert_eq!(rate.len(), state.len());
    for (s, &r) in state.iter_mut().zip(rate) {
        *s += ts * r;
    }
}
