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

/// One sample of a sampled-data loop: what the controller sees at `t_k`,
/// and the period `Ts` its adaptive state is stepped over.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Time `t_k` (s).
    pub t: f64,
    /// Sampling period `Ts` (s).
    pub ts: f64,
    /// The measured joint state at `t_k`.
    pub meas: Measurement<'a>,
    /// The reference at `t_k`.
    pub reference: Reference<'a>,
}

/// What a logger shows of one adaptive sub-controller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AdaptiveSummary {
    /// Sliding-gain estimate `eps_hat` (0 when the controller has none).
    pub eps_hat: f64,
    /// Frobenius norm `|Theta_hat|_F` of the network weights (0 without a network).
    pub weight_norm: f64,
}

/// A tracking controller with an adaptive state.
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
    /// write the torque for `state` (as [`evaluate`](Self::evaluate) at
    /// `sample.t`), then replace `state` by `state + Ts * d(state)/dt`
    /// (element-wise, the rate for the state on entry) and apply
    /// [`project_state`](Self::project_state).
    ///
    /// The default does exactly that, with `rate_scratch` (length
    /// `state_len`, contents on return unspecified) holding the rate. An
    /// implementation may take the step its own way (the NN controller
    /// steps its weights as `rbf_net::output_and_step` does, within a few
    /// ulp of this) but must give the torque of `evaluate`. Must not
    /// allocate.
    fn evaluate_and_step(
        &mut self,
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        let Sample {
            t,
            ts,
            meas,
            reference,
        } = *sample;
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
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        (**self).evaluate_and_step(sample, state, torque_out, rate_scratch)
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
