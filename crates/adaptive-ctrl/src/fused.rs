//! The fused sampled step and continuous-time evaluation of a
//! [`Decentralized`](crate::Decentralized) controller: the composite law
//! of every part's joints (`crate::composite`) around all the networks in
//! one call of [`rbf_net::accel::FusedNets`].
//!
//! A part offers itself through `JointController`'s hidden hook
//! (`NnAdaptive` does when `FusedNets` takes its network); if every part
//! does, `Decentralized` builds a [`FusedStep`]. It applies the parts' own
//! per-joint formulas, in the parts' order, so it gives the bits of the
//! parts run one by one (tested); where the fused networks decline (vector
//! kernels off, an input outside their range) it returns having changed
//! nothing in the state or the rates, and the parts run one by one.
//!
//! The plan is one flat list of all parts' joints, and plan and scratch
//! are fixed-size arrays inside the struct: the step reads them at constant
//! offsets from one pointer, and the masked indices need no bounds checks.

use rbf_net::accel::{FusedNet, FusedNets};

use crate::composite::{Composite, eps_step, filtered_error, torque};
use crate::controller::{Measurement, Reference};
use crate::input::NetworkInput;
use crate::sliding::{SlidingGainLaw, SwitchFn};

/// The argument type of `JointController`'s hidden hook: it cannot be named
/// outside this crate, so only this crate calls or overrides the hook.
#[derive(Debug, Clone, Copy)]
pub struct Sealed;

/// A part of a [`Decentralized`](crate::Decentralized) controller described
/// for the fused step: its law, its network, where its `eps_hat` is.
#[derive(Debug, Clone, Copy)]
pub struct FusedPart<'a> {
    pub(crate) law: &'a Composite,
    pub(crate) net: FusedNet<'a>,
    /// Index of its `eps_hat` in the whole state, if it has a sliding law.
    pub(crate) eps_at: Option<usize>,
}

/// Most joints the fused step drives: [`FusedNets`] takes at most 32
/// inputs, and the paper's input has four per joint.
const MAX_JOINTS: usize = 8;
/// Capacity of the network input scratch. A power of two: slots are used
/// as `slot % MAX_INPUTS`, which is the slot itself (every slot is below
/// the plan's input count, checked in `new`) and spares the bounds check.
const MAX_INPUTS: usize = 4 * MAX_JOINTS;

/// One joint of the flat plan (all parts' joints, part by part, each part's
/// in its own order; joint `i` of the plan has its filtered error and
/// network output at `e_f[i]` and `r[i]`).
#[derive(Debug, Clone, Copy, Default)]
struct JointPlan {
    /// The joint.
    j: usize,
    lambda: f64,
    k: f64,
    /// Its part (used as `part % MAX_JOINTS`, like the slots), and whether
    /// it is the part's first joint (`|e_f|_1` restarts from 0 there).
    part: usize,
    first: bool,
    /// Its part's switching function and the index of its `eps_hat` in the
    /// whole state, if the part has a sliding law.
    sliding: Option<(SwitchFn, usize)>,
    /// Where its network input values go in `x`.
    slots: [usize; 4],
}

/// The fused sampled step and evaluation of a whole decentralized controller
/// (module docs).
#[derive(Debug, Clone)]
pub(crate) struct FusedStep {
    nets: FusedNets,
    /// Joints in the plan (`1..=MAX_JOINTS`), parts and network inputs.
    n_joints: usize,
    n_parts: usize,
    n_inputs: usize,
    joints: [JointPlan; MAX_JOINTS],
    /// Per part: its sliding law and where its `eps_hat` is.
    sliding: [Option<(SlidingGainLaw, usize)>; MAX_JOINTS],
    /// The network input map (the same for every part).
    input: NetworkInput,
    /// Every joint of the robot is driven by a part (no zeroing needed).
    covers_all: bool,
    /// Joint `i` of the plan is joint `i` of the robot (the paper's case).
    in_order: bool,
    /// Scratch: every part's network input, filtered error, network output
    /// and (per part) `|e_f|_1`.
    x: [f64; MAX_INPUTS],
    e_f: [f64; MAX_JOINTS],
    r: [f64; MAX_JOINTS],
    l1: [f64; MAX_JOINTS],
}

impl FusedStep {
    /// The plan for `parts` of a `dof`-joint controller, or `None` if the
    /// fused networks do not take them.
    pub(crate) fn new(dof: usize, parts: &[FusedPart<'_>]) -> Option<Self> {
        if parts.is_empty() || parts.len() > MAX_JOINTS {
            return None;
        }
        let input = parts[0].law.input?;
        let mut joints = [JointPlan::default(); MAX_JOINTS];
        let mut sliding = [None; MAX_JOINTS];
        let (mut x_at, mut e_at) = (0, 0);
        for (part, p) in parts.iter().enumerate() {
            let law = p.law;
            let m = law.joints.len();
            if m == 0 || e_at + m > MAX_JOINTS || law.input != Some(input) {
                return None;
            }
            let eps = match (&law.sliding, p.eps_at) {
                (Some(s), Some(at)) => Some((*s, at)),
                (None, None) => None,
                _ => return None,
            };
            for (i, ((&j, &lambda), &k)) in
                law.joints.iter().zip(&law.lambda).zip(&law.k).enumerate()
            {
                joints[e_at + i] = JointPlan {
                    j,
                    lambda,
                    k,
                    part,
                    first: i == 0,
                    sliding: eps.map(|(s, at)| (s.switch(), at)),
                    slots: input.slots(m, i).map(|s| x_at + s),
                };
            }
            sliding[part] = eps;
            x_at += input.n_inputs(m);
            e_at += m;
        }
        let nets: Vec<FusedNet<'_>> = parts.iter().map(|p| p.net).collect();
        let nets = FusedNets::new(&nets)?;
        if nets.n_inputs() != x_at || nets.n_outputs() != e_at || x_at > MAX_INPUTS {
            return None;
        }
        let mut covered = vec![false; dof];
        for jp in &joints[..e_at] {
            *covered.get_mut(jp.j)? = true;
        }
        Some(FusedStep {
            nets,
            n_joints: e_at,
            n_parts: parts.len(),
            n_inputs: x_at,
            joints,
            sliding,
            input,
            covers_all: covered.iter().all(|&c| c),
            in_order: joints[..e_at].iter().enumerate().all(|(i, jp)| jp.j == i),
            x: [0.0; MAX_INPUTS],
            e_f: [0.0; MAX_JOINTS],
            r: [0.0; MAX_JOINTS],
            l1: [0.0; MAX_JOINTS],
        })
    }

    /// The sampled step of every part (torque into `torque_out`, the state
    /// stepped), as the parts' own `evaluate_and_step` would. Returns
    /// `false`, with `state` untouched, if the fused networks declined.
    #[inline]
    pub(crate) fn step(
        &mut self,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        ts: f64,
        state: &mut [f64],
        torque_out: &mut [f64],
    ) -> bool {
        self.errors_and_inputs(meas, reference, torque_out);
        let (ni, n) = (self.n_inputs, self.n_joints);
        if !self
            .nets
            .output_and_step(&self.x[..ni], &self.e_f[..n], ts, state, &mut self.r[..n])
        {
            return false;
        }
        // The torques, then eps_hat, from the value it had on entry (the
        // state's `eps_hat` entries change only in the last loop).
        self.torques(state, torque_out);
        let np = self.n_parts;
        for (s, &l1) in self.sliding[..np].iter().zip(&self.l1[..np]) {
            if let Some((law, at)) = s {
                state[*at] = eps_step(law, l1, state[*at], ts);
            }
        }
        true
    }

    /// The continuous-time evaluation of every part (torque into
    /// `torque_out`, the rate of every adaptive state into `rate_out`), as
    /// the parts' own `evaluate` would. Returns `false`, with `rate_out`
    /// untouched, if the fused networks declined.
    #[inline]
    pub(crate) fn evaluate(
        &mut self,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        state: &[f64],
        torque_out: &mut [f64],
        rate_out: &mut [f64],
    ) -> bool {
        self.errors_and_inputs(meas, reference, torque_out);
        let (ni, n) = (self.n_inputs, self.n_joints);
        if !self.nets.output_and_rate(
            &self.x[..ni],
            &self.e_f[..n],
            state,
            &mut self.r[..n],
            rate_out,
        ) {
            return false;
        }
        self.torques(state, torque_out);
        let np = self.n_parts;
        for (s, &l1) in self.sliding[..np].iter().zip(&self.l1[..np]) {
            if let Some((law, at)) = s {
                rate_out[*at] = law.rate(l1, state[*at]);
            }
        }
        true
    }

    /// Every joint's filtered error, each part's `|e_f|_1` and every
    /// network input; the torques of joints no part drives zeroed.
    #[inline(always)]
    fn errors_and_inputs(
        &mut self,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        torque_out: &mut [f64],
    ) {
        if !self.covers_all {
            torque_out.fill(0.0);
        }
        let n = self.n_joints;
        let (x, l1, input) = (&mut self.x, &mut self.l1, self.input);
        let plan = self.joints[..n].iter().zip(&mut self.e_f[..n]);
        let (Measurement { q, qd }, Reference { q: rq, qd: rqd, .. }) = (meas, reference);
        if self.in_order && [q, qd, rq, rqd].iter().all(|v| v.len() >= n) {
            // Joint `i` of the plan is joint `i` (the paper's): read the
            // slices in step, without an index (and its bounds check).
            let values = q.iter().zip(qd).zip(rq).zip(rqd);
            for (i, ((jp, ef_out), (((&q, &qd), &rq), &rqd))) in plan.zip(values).enumerate() {
                *ef_out = filtered_error(jp.lambda, q, qd, rq, rqd);
                joint_inputs(jp, *ef_out, input.values(i, meas, reference), x, l1);
            }
        } else {
            for (jp, ef_out) in plan {
                let j = jp.j;
                *ef_out = filtered_error(jp.lambda, q[j], qd[j], rq[j], rqd[j]);
                joint_inputs(jp, *ef_out, input.values(j, meas, reference), x, l1);
            }
        }
    }

    /// Every joint's torque, with `eps_hat` as `state` holds it.
    #[inline(always)]
    fn torques(&self, state: &[f64], torque_out: &mut [f64]) {
        let n = self.n_joints;
        let joints = self.joints[..n]
            .iter()
            .zip(&self.r[..n])
            .zip(&self.e_f[..n]);
        if self.in_order && torque_out.len() >= n {
            for (((jp, &r), &ef), out) in joints.zip(torque_out.iter_mut()) {
                *out = joint_torque(jp, r, ef, state);
            }
        } else {
            for ((jp, &r), &ef) in joints {
                torque_out[jp.j] = joint_torque(jp, r, ef, state);
            }
        }
    }
}

/// One joint's share of its part's `|e_f|_1` (`0.0 + |e_f|` for the part's
/// first joint, as a part sums) and its network input values into `x`.
#[inline(always)]
fn joint_inputs(
    jp: &JointPlan,
    ef: f64,
    values: [f64; 4],
    x: &mut [f64; MAX_INPUTS],
    l1: &mut [f64; MAX_JOINTS],
) {
    let l1 = &mut l1[jp.part % MAX_JOINTS];
    let sum = if jp.first { 0.0 } else { *l1 };
    *l1 = sum + ef.abs();
    for (s, v) in jp.slots.into_iter().zip(values) {
        x[s % MAX_INPUTS] = v;
    }
}

/// One joint's torque, with its part's `eps_hat` as `state` holds it.
#[inline(always)]
fn joint_torque(jp: &JointPlan, r: f64, ef: f64, state: &[f64]) -> f64 {
    let sliding = jp.sliding.map(|(switch, at)| (state[at], switch));
    torque(jp.k, ef, Some(r), sliding)
}

#[cfg(test)]
mod tests {
    //! Law checked: the paper's controller builds a fused step, which runs
    //! (on a CPU with AVX2 + FMA) for inputs inside the networks' range and
    //! declines, touching nothing, for one outside it.
    use crate::paper::{self, PaperVariant};
    use crate::{Controller, Measurement, Reference};

    #[test]
    fn the_paper_controllers_fused_step_runs() {
        let mut c = paper::controller(PaperVariant::Nn).unwrap();
        let mut state = vec![0.0; c.state_len()];
        c.init_state(&mut state);
        let f = c.fused.as_mut().expect("the paper controller is fused");
        let (q, qd) = ([0.3, 0.7, 0.1], [0.01, -0.02, 0.0]);
        let (rq, rqd, rqdd) = ([0.28, 0.78, 0.1], [0.04, -0.15, 0.03], [-0.05, 0.02, 0.0]);
        let meas = Measurement { q: &q, qd: &qd };
        let mut u = [0.0; 3];
        let reference = Reference {
            q: &rq,
            qd: &rqd,
            qdd: &rqdd,
        };
        assert_eq!(
            f.step(meas, reference, 1e-4, &mut state, &mut u),
            cfg!(vector_cpu)
        );
        let far = [40.0, 0.78, 0.1];
        let before = state.clone();
        let reference = Reference {
            q: &far,
            qd: &rqd,
            qdd: &rqdd,
        };
        assert!(!f.step(meas, reference, 1e-4, &mut state, &mut u));
        assert_eq!(state, before, "declined, the state untouched");
    }
}
