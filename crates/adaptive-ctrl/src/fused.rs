//! The fused sampled step and the fused continuous-time evaluation of a
//! [`Decentralized`](crate::Decentralized) controller: every part's errors,
//! PD and sliding terms in plain code, and all their networks in one call of
//! [`rbf_net::FusedNets`].
//!
//! A part offers itself through
//! [`JointController::fused_part`](crate::JointController::fused_part)
//! ([`NnAdaptive`](crate::NnAdaptive) does when its network qualifies, see
//! [`rbf_net::FusedNets`]); if every part does, `Decentralized` builds a
//! [`FusedStep`], and its `evaluate_and_step` and `evaluate` run it. Each
//! performs the operations of the parts' own `evaluate_and_step` or
//! `evaluate` in the same order, so it gives the same bits (tested), and
//! falls back to them, having changed nothing in the state or the rates,
//! whenever the fused networks decline (vector kernels off, an input
//! outside the fast path's range).

use rbf_net::{FusedNet, FusedNets, ScalarLeakage, SeparableGaussian};

use crate::controller::{Measurement, Reference};
use crate::filtered::{filtered_error_scalar, sgn};
use crate::input::NetworkInput;
use crate::sliding::{SlidingGainLaw, SwitchFn};

/// A part of a [`Decentralized`](crate::Decentralized) controller described
/// for the fused step: the composite law of [`NnAdaptive`](crate::NnAdaptive)
/// with a network, whose state is its weights (`n_basis x joints.len()`,
/// column-major) followed by `eps_hat` if it has a sliding law.
#[derive(Debug, Clone, Copy)]
pub struct FusedPart<'a> {
    /// The joints it drives.
    pub joints: &'a [usize],
    /// `Lambda` (one entry per joint).
    pub lambda: &'a [f64],
    /// `K` (one entry per joint).
    pub k: &'a [f64],
    /// The sliding gain law, if any.
    pub sliding: Option<&'a SlidingGainLaw>,
    /// The network's basis.
    pub basis: &'a SeparableGaussian,
    /// The network's law.
    pub law: ScalarLeakage,
    /// How the network input is built.
    pub input: NetworkInput,
}

/// Most joints the fused step drives: [`FusedNets`] takes at most 32
/// inputs, and the paper's input has four per joint.
const MAX_JOINTS: usize = 8;
/// Capacity of the network input scratch. A power of two: slots are used
/// as `slot % MAX_INPUTS`, which is the slot itself (every slot is below
/// the plan's input count, checked in `new`) and spares the bounds check.
const MAX_INPUTS: usize = 4 * MAX_JOINTS;

/// One joint's share of the fused step (all parts' joints in one list, part
/// by part, each part's in its own order; joint `i` of the list has its
/// filtered error and network output at `e_f[i]` and `r[i]`).
#[derive(Debug, Clone, Copy, Default)]
struct JointPlan {
    /// The joint.
    j: usize,
    lambda: f64,
    k: f64,
    /// Its part (below `MAX_JOINTS`, used as `part % MAX_JOINTS` like the
    /// slots), and whether it is the part's first joint.
    part: usize,
    first: bool,
    /// Its part's switching function and the index of the part's `eps_hat`
    /// in the whole state, if the part has a sliding law.
    sliding: Option<(SwitchFn, usize)>,
    /// Where its `q_d`, `qd_d`, `qdd_d`, `sgn(qd)` go in `x`.
    slots: [usize; 4],
}

/// One part's sliding law and where its `eps_hat` is in the whole state.
#[derive(Debug, Clone, Copy)]
struct SlidingPlan {
    law: SlidingGainLaw,
    eps_at: usize,
}

/// The fused sampled step and evaluation of a whole decentralized controller
/// (module docs).
///
/// The plan and the scratch are fixed-size arrays inside the struct rather
/// than vectors: the step reads them at constant offsets from one pointer,
/// with no pointers or lengths to reload and, through the masked indices, no
/// bounds checks (with the in-order loops below, the glue of a paper step
/// went from 464 to 374 instructions).
#[derive(Debug, Clone)]
pub(crate) struct FusedStep {
    nets: FusedNets,
    /// Joints in the plan (`1..=MAX_JOINTS`), parts (`1..=n_joints`) and
    /// network inputs (`<= MAX_INPUTS`).
    n_joints: usize,
    n_parts: usize,
    n_inputs: usize,
    joints: [JointPlan; MAX_JOINTS],
    /// Per part.
    sliding: [Option<SlidingPlan>; MAX_JOINTS],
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
    /// The plan for parts `parts` of a `dof`-joint controller whose states
    /// start at `state_at` in the whole state, or `None` if the networks do
    /// not qualify.
    pub(crate) fn new(dof: usize, parts: &[FusedPart<'_>], state_at: &[usize]) -> Option<Self> {
        if parts.len() > MAX_JOINTS {
            return None;
        }
        let mut nets = Vec::with_capacity(parts.len());
        let mut joints = [JointPlan::default(); MAX_JOINTS];
        let mut sliding = [None; MAX_JOINTS];
        let (mut x_at, mut e_at) = (0, 0);
        for (part, (p, &at)) in parts.iter().zip(state_at).enumerate() {
            let m = p.joints.len();
            if m == 0
                || e_at + m > MAX_JOINTS
                || p.lambda.len() != m
                || p.k.len() != m
                || p.input != NetworkInput::Paper
            {
                return None;
            }
            let n_basis = rbf_net::Basis::n_basis(p.basis);
            nets.push(FusedNet {
                basis: p.basis,
                law: p.law,
                n_outputs: m,
                weights_at: at,
            });
            for (i, ((&j, &lambda), &k)) in p.joints.iter().zip(p.lambda).zip(p.k).enumerate() {
                joints[e_at + i] = JointPlan {
                    j,
                    lambda,
                    k,
                    part,
                    first: i == 0,
                    sliding: p.sliding.map(|s| (s.switch(), at + n_basis * m)),
                    slots: p.input.slots(m, i).map(|s| x_at + s),
                };
            }
            sliding[part] = p.sliding.map(|law| SlidingPlan {
                law: *law,
                eps_at: at + n_basis * m,
            });
            x_at += p.input.n_inputs(m);
            e_at += m;
        }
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
            covers_all: covered.iter().all(|&c| c),
            in_order: joints[..e_at].iter().enumerate().all(|(i, jp)| jp.j == i),
            x: [0.0; MAX_INPUTS],
            e_f: [0.0; MAX_JOINTS],
            r: [0.0; MAX_JOINTS],
            l1: [0.0; MAX_JOINTS],
        })
    }

    /// The sampled step of every part (torque into `torque_out`, the state
    /// stepped), exactly as `Decentralized` running the parts'
    /// `evaluate_and_step` would. Returns `false`, with `state` untouched,
    /// if the fused networks declined; the caller then runs the parts.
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
        // Every network: output, weights stepped.
        let (ni, n) = (self.n_inputs, self.n_joints);
        if !self
            .nets
            .output_and_step(&self.x[..ni], &self.e_f[..n], ts, state, &mut self.r[..n])
        {
            return false;
        }
        // The torques, then eps_hat, from the value it had on entry (the
        // state's `eps_hat` entries change only in the last loop).
        self.network_and_sliding_torques(state, torque_out);
        let np = self.n_parts;
        for (s, &l1) in self.sliding[..np].iter().zip(&self.l1[..np]) {
            if let Some(s) = s {
                let eps_hat = state[s.eps_at];
                state[s.eps_at] = eps_hat + ts * s.law.rate(l1, eps_hat);
            }
        }
        true
    }

    /// The continuous-time evaluation of every part (torque into
    /// `torque_out`, the rate of every adaptive state into `rate_out`),
    /// exactly as `Decentralized` running the parts' `evaluate` would.
    /// Returns `false`, with `rate_out` untouched, if the fused networks
    /// declined; the caller then runs the parts.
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
        // Every network: output, weight rates.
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
        self.network_and_sliding_torques(state, torque_out);
        let np = self.n_parts;
        for (s, &l1) in self.sliding[..np].iter().zip(&self.l1[..np]) {
            if let Some(s) = s {
                rate_out[s.eps_at] = s.law.rate(l1, state[s.eps_at]);
            }
        }
        true
    }

    /// Errors (`NnAdaptive::errors_and_pd`, per part `|e_f|_1` into `l1`)
    /// and the network inputs (`NetworkInput::build`), all parts; the
    /// torques of joints no part drives zeroed.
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
        let (x, l1) = (&mut self.x, &mut self.l1);
        let mut joint = |jp: &JointPlan, ef_out: &mut f64, [q, qd, rq, rqd, rqdd]: [f64; 5]| {
            let ef = filtered_error_scalar(q - rq, qd - rqd, jp.lambda);
            *ef_out = ef;
            // `0.0 + |e_f|` for the part's first joint, as the parts sum.
            let l1 = &mut l1[jp.part % MAX_JOINTS];
            let sum = if jp.first { 0.0 } else { *l1 };
            *l1 = sum + ef.abs();
            let [sq, sqd, sqdd, ssgn] = jp.slots;
            x[sq % MAX_INPUTS] = rq;
            x[sqd % MAX_INPUTS] = rqd;
            x[sqdd % MAX_INPUTS] = rqdd;
            x[ssgn % MAX_INPUTS] = sgn(qd);
        };
        let plan = self.joints[..n].iter().zip(&mut self.e_f[..n]);
        let Measurement { q, qd } = meas;
        let Reference {
            q: rq,
            qd: rqd,
            qdd: rqdd,
        } = reference;
        if self.in_order && [q, qd, rq, rqd, rqdd].iter().all(|v| v.len() >= n) {
            // Joint `i` of the plan is joint `i` (the paper's): read the
            // slices in step, without an index (and its bounds check).
            let values = q.iter().zip(qd).zip(rq).zip(rqd).zip(rqdd);
            for ((jp, ef_out), ((((&q, &qd), &rq), &rqd), &rqdd)) in plan.zip(values) {
                joint(jp, ef_out, [q, qd, rq, rqd, rqdd]);
            }
        } else {
            for (jp, ef_out) in plan {
                let j = jp.j;
                joint(jp, ef_out, [q[j], qd[j], rq[j], rqd[j], rqdd[j]]);
            }
        }
    }

    /// The torques: PD, network and sliding terms (`NnAdaptive::evaluate`
    /// and `evaluate_and_step`: `-K e_f`, then `- r`, then
    /// `- eps_hat switch(e_f)`, in that order), with `eps_hat` as `state`
    /// holds it.
    #[inline(always)]
    fn network_and_sliding_torques(&self, state: &[f64], torque_out: &mut [f64]) {
        let n = self.n_joints;
        let torque = |jp: &JointPlan, r: f64, ef: f64| {
            let u = -jp.k * ef - r;
            match jp.sliding {
                Some((switch, eps_at)) => {
                    let sw = match switch {
                        SwitchFn::Sign => sgn(ef),
                        other => other.eval(ef),
                    };
                    u - state[eps_at] * sw
                }
                None => u,
            }
        };
        let joints = self.joints[..n]
            .iter()
            .zip(&self.r[..n])
            .zip(&self.e_f[..n]);
        if self.in_order && torque_out.len() >= n {
            for (((jp, &r), &ef), u) in joints.zip(torque_out.iter_mut()) {
                *u = torque(jp, r, ef);
            }
        } else {
            for ((jp, &r), &ef) in joints {
                torque_out[jp.j] = torque(jp, r, ef);
            }
        }
    }
}
