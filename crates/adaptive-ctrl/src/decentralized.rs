//! Decentralized composition: independent sub-controllers on disjoint joint
//! sets behind one [`Controller`] (the paper's Section IV: NN1 on reach and
//! swing, NN2 on stroke).

use std::ops::Range;

use crate::controller::{AdaptiveSummary, Controller, Measurement, Reference, Sample};
use crate::error::CtrlError;
use crate::fused::{FusedPart, FusedStep, Sealed};

/// A [`Controller`] that drives only a subset of the robot's joints and
/// leaves the other torque entries untouched.
pub trait JointController: Controller {
    /// The joints (indices into the `dof`-long vectors) this controller
    /// writes the torque of. Distinct, each `< dof`.
    fn joints(&self) -> &[usize];
    /// The fused step's hook ([`Decentralized`]): this part described for
    /// it, its state starting at `state_at` of the whole state. Only this
    /// crate can name its argument, so a controller of another crate keeps
    /// the default and runs its own `evaluate_and_step`.
    #[doc(hidden)]
    fn fused_part(&self, _: Sealed, state_at: usize) -> Option<FusedPart<'_>> {
        let _ = state_at;
        None
    }
}

impl<C: JointController + ?Sized> JointController for Box<C> {
    fn joints(&self) -> &[usize] {
        (**self).joints()
    }
    fn fused_part(&self, seal: Sealed, state_at: usize) -> Option<FusedPart<'_>> {
        (**self).fused_part(seal, state_at)
    }
}

/// Sub-controllers on disjoint joint sets, run as one controller.
///
/// Each part sees the full measurement and reference but writes the torque
/// of its own joints only; joints that no part covers get **zero torque**.
/// The parts do not communicate: each adapts on its own filtered error.
///
/// # State layout
///
/// The flat state is the concatenation of the parts' states, in the order of
/// the parts (part `i` at [`part_state_range`](Self::part_state_range)`(i)`);
/// the summaries are the concatenation of the parts' summaries, likewise.
///
/// `evaluate` (unfused) zeroes the torque, then lets each part write its
/// joints; it does not allocate (beyond what the parts do, which for [`NnAdaptive`](crate::NnAdaptive) is nothing).
///
/// # The fused step
///
/// Where every part is an [`NnAdaptive`](crate::NnAdaptive) whose network
/// [`rbf_net::accel::FusedNets`] takes (the paper's two do),
/// `evaluate_and_step` and `evaluate` run all the networks in one call
/// between the parts' own laws: the same operations in the same order, so
/// the same bits, faster. Where the fused networks decline (vector kernels
/// off, an input outside their range) the parts run one by one.
/// [`set_fused`](Self::set_fused) turns it off and on, to compare.
///
/// ```
/// use adaptive_ctrl::{Controller, Decentralized, Measurement, NnAdaptive, Reference};
/// use rbf_net::{AnyBasis, AnyLaw};
///
/// // Two PD parts (no network, no sliding term) on joints 0 and 1 of a
/// // 2-joint robot: K = 10 and K = 20, Lambda = 1.
/// let pd = |joint: usize, k: f64| {
///     NnAdaptive::<AnyBasis, AnyLaw>::new(2, vec![joint], vec![1.0], vec![k], None, None)
/// };
/// let mut c = Decentralized::new(2, vec![pd(0, 10.0)?, pd(1, 20.0)?])?;
/// let mut u = [0.0; 2];
/// // Both joints 0.1 behind in position: e_f = Lambda e = -0.1 each.
/// let meas = Measurement { q: &[0.0, 0.0], qd: &[0.0, 0.0] };
/// let reference = Reference { q: &[0.1, 0.1], qd: &[0.0; 2], qdd: &[0.0; 2] };
/// c.evaluate(0.0, meas, reference, &[], &mut u, &mut []);
/// assert!((u[0] - 1.0).abs() < 1e-15 && (u[1] - 2.0).abs() < 1e-15);
/// # Ok::<(), adaptive_ctrl::CtrlError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Decentralized<C> {
    dof: usize,
    parts: Vec<C>,
    /// `state_offsets[i]..state_offsets[i + 1]` is part `i`'s state.
    state_offsets: Vec<usize>,
    /// `summary_offsets[i]..summary_offsets[i + 1]` are part `i`'s summaries.
    summary_offsets: Vec<usize>,
    /// Union of the parts' joints, in part order.
    joints: Vec<usize>,
    /// The fused step and evaluation, if every part qualifies (type docs).
    pub(crate) fused: Option<FusedStep>,
}

impl<C: JointController> Decentralized<C> {
    /// Combine `parts` into one controller for a `dof`-joint robot.
    ///
    /// Every part must have `dof` joints ([`CtrlError::DofMismatch`]), drive
    /// joints `< dof` ([`CtrlError::JointOutOfRange`]) and share no joint with
    /// another part ([`CtrlError::OverlappingJoints`]). An empty `parts` list
    /// is allowed (zero torque, empty state).
    pub fn new(dof: usize, parts: Vec<C>) -> Result<Self, CtrlError> {
        let mut owner: Vec<Option<usize>> = vec![None; dof];
        let mut joints = Vec::new();
        for (p, part) in parts.iter().enumerate() {
            if part.dof() != dof {
                return Err(CtrlError::DofMismatch {
                    field: "parts",
                    part: p,
                    expected: dof,
                    actual: part.dof(),
                });
            }
            for &j in part.joints() {
                if j >= dof {
                    return Err(CtrlError::JointOutOfRange {
                        field: "parts",
                        joint: j,
                        dof,
                    });
                }
                match owner[j] {
                    Some(first) => {
                        return Err(CtrlError::OverlappingJoints {
                            field: "parts",
                            joint: j,
                            first,
                            second: p,
                        });
                    }
                    None => owner[j] = Some(p),
                }
                joints.push(j);
            }
        }
        let mut state_offsets = Vec::with_capacity(parts.len() + 1);
        let mut summary_offsets = Vec::with_capacity(parts.len() + 1);
        let (mut s, mut n) = (0, 0);
        state_offsets.push(0);
        summary_offsets.push(0);
        for part in &parts {
            s += part.state_len();
            n += part.n_summaries();
            state_offsets.push(s);
            summary_offsets.push(n);
        }
        let mut c = Self {
            dof,
            parts,
            state_offsets,
            summary_offsets,
            joints,
            fused: None,
        };
        c.set_fused(true);
        Ok(c)
    }

    /// Use the fused step where the parts allow it (`true`, the default), or
    /// always run the parts one by one (`false`). Both give the same bits.
    pub fn set_fused(&mut self, allowed: bool) {
        self.fused = if allowed {
            let parts: Option<Vec<FusedPart<'_>>> = self
                .parts
                .iter()
                .zip(&self.state_offsets)
                .map(|(p, &at)| p.fused_part(Sealed, at))
                .collect();
            parts.and_then(|p| FusedStep::new(self.dof, &p))
        } else {
            None
        };
    }

    /// Whether `evaluate_and_step` and `evaluate` take the fused step (type
    /// docs), where the vector kernels run and the inputs are in range.
    pub fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// The sub-controllers, in order.
    pub fn parts(&self) -> &[C] {
        &self.parts
    }
    /// Mutable access to the sub-controllers (e.g. to evaluate one alone).
    /// This turns the fused step off, since the parts may be changed;
    /// [`set_fused`](Self::set_fused)`(true)` builds it again from them.
    pub fn parts_mut(&mut self) -> &mut [C] {
        self.fused = None;
        &mut self.parts
    }
    /// Where part `i`'s state lives in the flat state.
    pub fn part_state_range(&self, i: usize) -> Range<usize> {
        self.state_offsets[i]..self.state_offsets[i + 1]
    }
    /// Part `i`'s slice of a flat state.
    pub fn part_state<'a>(&self, i: usize, state: &'a [f64]) -> &'a [f64] {
        &state[self.part_state_range(i)]
    }
    /// Part `i`'s mutable slice of a flat state.
    pub fn part_state_mut<'a>(&self, i: usize, state: &'a mut [f64]) -> &'a mut [f64] {
        &mut state[self.part_state_range(i)]
    }
    /// Where part `i`'s summaries live in the output of
    /// [`summarize`](Controller::summarize).
    pub fn part_summary_range(&self, i: usize) -> Range<usize> {
        self.summary_offsets[i]..self.summary_offsets[i + 1]
    }
}

impl<C: JointController> Decentralized<C> {
    /// `evaluate` part by part (out of line: the fused path's code stays
    /// small).
    #[inline(never)]
    fn evaluate_parts(
        &mut self,
        t: f64,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        state_rate_out: &mut [f64],
    ) {
        torque_out.fill(0.0);
        for (i, part) in self.parts.iter_mut().enumerate() {
            let r = self.state_offsets[i]..self.state_offsets[i + 1];
            part.evaluate(
                t,
                meas,
                reference,
                &state[r.clone()],
                torque_out,
                &mut state_rate_out[r],
            );
        }
    }

    /// `evaluate_and_step` part by part (out of line, as `evaluate_parts`).
    #[inline(never)]
    fn step_parts(
        &mut self,
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        torque_out.fill(0.0);
        for (i, part) in self.parts.iter_mut().enumerate() {
            let r = self.state_offsets[i]..self.state_offsets[i + 1];
            part.evaluate_and_step(
                sample,
                &mut state[r.clone()],
                torque_out,
                &mut rate_scratch[r],
            );
        }
    }
}

impl<C: JointController> Controller for Decentralized<C> {
    fn dof(&self) -> usize {
        self.dof
    }

    fn state_len(&self) -> usize {
        self.state_offsets[self.parts.len()]
    }

    fn init_state(&self, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.state_len());
        for (i, part) in self.parts.iter().enumerate() {
            let r = self.state_offsets[i]..self.state_offsets[i + 1];
            part.init_state(&mut out[r]);
        }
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
        debug_assert_eq!(torque_out.len(), self.dof);
        debug_assert_eq!(state.len(), self.state_len());
        debug_assert_eq!(state_rate_out.len(), self.state_len());
        if let Some(f) = &mut self.fused
            && f.evaluate(meas, reference, state, torque_out, state_rate_out)
        {
            return;
        }
        self.evaluate_parts(t, meas, reference, state, torque_out, state_rate_out);
    }

    fn evaluate_and_step(
        &mut self,
        sample: &Sample<'_>,
        state: &mut [f64],
        torque_out: &mut [f64],
        rate_scratch: &mut [f64],
    ) {
        debug_assert_eq!(torque_out.len(), self.dof);
        debug_assert_eq!(state.len(), self.state_len());
        debug_assert_eq!(rate_scratch.len(), self.state_len());
        if let Some(f) = &mut self.fused
            && f.step(sample.meas, sample.reference, sample.ts, state, torque_out)
        {
            return;
        }
        self.step_parts(sample, state, torque_out, rate_scratch);
    }

    fn project_state(&self, state: &mut [f64]) {
        for (i, part) in self.parts.iter().enumerate() {
            let r = self.state_offsets[i]..self.state_offsets[i + 1];
            part.project_state(&mut state[r]);
        }
    }

    fn n_summaries(&self) -> usize {
        self.summary_offsets[self.parts.len()]
    }

    fn summarize(&self, state: &[f64], out: &mut [AdaptiveSummary]) {
        debug_assert_eq!(out.len(), self.n_summaries());
        for (i, part) in self.parts.iter().enumerate() {
            let r = self.state_offsets[i]..self.state_offsets[i + 1];
            let o = self.summary_offsets[i]..self.summary_offsets[i + 1];
            part.summarize(&state[r], &mut out[o]);
        }
    }
}

impl<C: JointController> JointController for Decentralized<C> {
    fn joints(&self) -> &[usize] {
        &self.joints
    }
}
