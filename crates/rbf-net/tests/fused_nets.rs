//! Law checked: `FusedNets::output_and_step` gives, bit for bit, the outputs
//! and the stepped weights of `Basis::eval` followed by
//! `rbf_net::output_and_step`, network by network, and
//! `FusedNets::output_and_rate` the outputs and weight rates of
//! `Basis::eval` followed by `network_output` and `weight_rate` (the
//! paper's two networks and other shapes it accepts: 4 to 16 inputs, one or
//! two outputs, the three leakages, other grids of eleven Gaussians), for
//! inputs anywhere in the row's range and the sign values -1, 0, 1 and -0.
//! When it declines (an input out of range or not finite, wrong lengths, the
//! vector kernels off) it returns `false` and touches nothing; and its
//! constructor declines every configuration it does not cover. Both of its
//! compilations (AVX2 + FMA, and with the AVX-512F/VL registers) are
//! checked.

use std::sync::{RwLock, RwLockReadGuard};

use faer::{MatMut, MatRef};
use proptest::prelude::*;
use rbf_net::accel::{FusedNet, FusedNets, set_vector_kernels, takes_row};
use rbf_net::{
    AnyBasis, AnyLaw, Basis, GradientLaw, JointGaussian, LearningLaw, LearningRate, Projection,
    SeparableGaussian, network_output, output_and_step,
};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// One network of a test case: basis, law, outputs.
struct Net {
    basis: SeparableGaussian,
    law: AnyLaw,
    m: usize,
}

impl Net {
    fn n_weights(&self) -> usize {
        self.basis.n_basis() * self.m
    }
}

/// The networks laid out one after the other in a state vector, with a gap
/// of one entry between them (where a controller keeps `eps_hat`).
fn offsets(nets: &[Net]) -> Vec<usize> {
    let mut at = 0;
    nets.iter()
        .map(|n| {
            let here = at;
            at += n.n_weights() + 1;
            here
        })
        .collect()
}

fn plan(nets: &[Net]) -> Option<FusedNets> {
    let offs = offsets(nets);
    let specs: Vec<FusedNet<'_>> = nets
        .iter()
        .zip(&offs)
        .map(|(n, &at)| FusedNet::new(&n.basis, &n.law, n.m, at).expect("a gradient law"))
        .collect();
    FusedNets::new(&specs)
}

/// Every network in turn with its `Y` (from `Basis::eval` on its inputs),
/// the offset of its weights and the index of its first output.
fn each_net(nets: &[Net], x: &[f64], mut f: impl FnMut(&Net, &[f64], usize, usize)) {
    let (mut xi, mut ei) = (0, 0);
    for (n, at) in nets.iter().zip(offsets(nets)) {
        let ni = n.basis.n_inputs();
        let mut y = vec![0.0; n.basis.n_basis()];
        n.basis.eval(&x[xi..xi + ni], &mut y);
        f(n, &y, at, ei);
        xi += ni;
        ei += n.m;
    }
}

/// The general path: every network's `Basis::eval` then `rbf_net::output_and_step`.
fn general(nets: &[Net], x: &[f64], e: &[f64], ts: f64, state: &mut [f64], out: &mut [f64]) {
    each_net(nets, x, |n, y, at, ei| {
        let (nb, m) = (y.len(), n.m);
        let w = MatMut::from_column_major_slice_mut(&mut state[at..at + nb * m], nb, m);
        let mut scratch = vec![0.0; nb * m];
        let scratch = MatMut::from_column_major_slice_mut(&mut scratch, nb, m);
        let (e, out) = (&e[ei..ei + m], &mut out[ei..ei + m]);
        output_and_step(&n.law, y, e, ts, w, out, scratch);
    });
}

/// The general path of the rates: every network's `Basis::eval`, then
/// `network_output` and `weight_rate` (rates at the weights' offsets in
/// `rate`).
fn general_rate(
    nets: &[Net],
    x: &[f64],
    e: &[f64],
    state: &[f64],
    out: &mut [f64],
    rate: &mut [f64],
) {
    each_net(nets, x, |n, y, at, ei| {
        let (nb, m) = (y.len(), n.m);
        let w = MatRef::from_column_major_slice(&state[at..at + nb * m], nb, m);
        let r = MatMut::from_column_major_slice_mut(&mut rate[at..at + nb * m], nb, m);
        let (e, out) = (&e[ei..ei + m], &mut out[ei..ei + m]);
        network_output(w, y, out);
        n.law.weight_rate(y, e, w, r);
    });
}

fn law(kind: u8, eta: f64, leak: f64) -> AnyLaw {
    let rate = LearningRate::Scalar(eta);
    match kind % 3 {
        0 => GradientLaw::e_modification(rate, leak).unwrap().into(),
        1 => GradientLaw::sigma_modification(rate, leak).unwrap().into(),
        _ => GradientLaw::plain(rate).unwrap().into(),
    }
}

fn paper_nets(kind: u8) -> Vec<Net> {
    vec![
        Net {
            basis: SeparableGaussian::paper(8),
            law: law(kind, 0.109, 0.01),
            m: 2,
        },
        Net {
            basis: SeparableGaussian::paper(4),
            law: law(kind, 0.109, 0.01),
            m: 1,
        },
    ]
}

/// An input: mostly inside the paper grid's fast range (about -22 to 12),
/// sometimes exactly one of the cached values.
fn input() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -20.0..11.0f64,
        1 => -1.0..1.0f64,
        1 => prop::sample::select(vec![-1.0, 0.0, 1.0, -0.0]),
    ]
}

/// Run both paths from the same state and compare every bit, for the step
/// and for the rates; returns whether the fused path ran (in both
/// compilations and both modes alike).
fn compare(nets: &[Net], x: &[f64], e: &[f64], ts: f64, seed: f64) -> bool {
    let plan = plan(nets).expect("the plan covers these networks");
    let len: usize = nets.iter().map(|n| n.n_weights() + 1).sum();
    let state0: Vec<f64> = (0..len)
        .map(|i| seed * (0.37 * i as f64 + seed).sin())
        .collect();
    let n_out: usize = nets.iter().map(|n| n.m).sum();
    let (mut s_gen, mut o_gen) = (state0.clone(), vec![0.0; n_out]);
    general(nets, x, e, ts, &mut s_gen, &mut o_gen);
    // The rates: entries between the networks stay as they were (9.0).
    let (mut r_gen, mut or_gen) = (vec![9.0; len], vec![0.0; n_out]);
    general_rate(nets, x, e, &state0, &mut or_gen, &mut r_gen);
    // Both compilations: with the AVX-512F/VL registers where the CPU has
    // them (the default), and AVX2 + FMA only.
    let mut runs = Vec::new();
    for wide in [true, false] {
        let mut plan = plan.clone();
        plan.set_wide_registers(wide);
        let (mut s_fused, mut o_fused) = (state0.clone(), vec![7.0; n_out]);
        let ran = plan.output_and_step(x, e, ts, &mut s_fused, &mut o_fused);
        if ran {
            assert_eq!(bits(&o_fused), bits(&o_gen), "outputs (wide: {wide})");
            assert_eq!(
                bits(&s_fused),
                bits(&s_gen),
                "stepped weights (wide: {wide})"
            );
        } else {
            assert_eq!(bits(&s_fused), bits(&state0), "declined, state untouched");
            assert!(o_fused.iter().all(|&o| o == 7.0), "declined, out untouched");
        }
        let (mut r_fused, mut or_fused) = (vec![9.0; len], vec![7.0; n_out]);
        let ran_rate = plan.output_and_rate(x, e, &state0, &mut or_fused, &mut r_fused);
        assert_eq!(ran_rate, ran, "both modes run or decline alike");
        if ran_rate {
            assert_eq!(
                bits(&or_fused),
                bits(&or_gen),
                "rate outputs (wide: {wide})"
            );
            assert_eq!(bits(&r_fused), bits(&r_gen), "rates (wide: {wide})");
        } else {
            assert!(
                r_fused.iter().all(|&r| r == 9.0),
                "declined, rates untouched"
            );
            assert!(
                or_fused.iter().all(|&o| o == 7.0),
                "declined, out untouched"
            );
        }
        runs.push(ran);
    }
    assert_eq!(runs[0], runs[1], "both compilations run or decline alike");
    runs[0]
}

/// The vector kernels' switch is process-wide. The test that flips it holds
/// this lock for writing; the tests that expect the fused path to run (and
/// both compilations to agree on running) hold it for reading, so the
/// switch cannot move during one of their cases.
static SWITCH: RwLock<()> = RwLock::new(());

/// A read guard on [`SWITCH`] (a panicking holder does not matter here).
fn switch_held() -> RwLockReadGuard<'static, ()> {
    SWITCH.read().unwrap_or_else(|e| e.into_inner())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    #[cfg_attr(not(vector_cpu), ignore = "this CPU has no AVX2 + FMA: the fused pass declines, nothing to compare")]
    fn paper_networks_give_the_general_paths_bits(
        x in prop::collection::vec(input(), 12),
        e in prop::collection::vec(-2.0..2.0f64, 3),
        ts in prop::sample::select(vec![1e-4, 1e-3, 0.37]),
        seed in 0.01..1.0f64,
        kind in 0u8..3,
    ) {
        let _switch = switch_held();
        // Every input above is inside the row's range: the fused path runs.
        prop_assert!(compare(&paper_nets(kind), &x, &e, ts, seed));
    }

    #[test]
    #[cfg_attr(not(vector_cpu), ignore = "this CPU has no AVX2 + FMA: the fused pass declines, nothing to compare")]
    fn other_shapes_and_grids_give_the_general_paths_bits(
        groups in prop::collection::vec((1usize..=4, 1usize..=2), 1..=2),
        lo in -3.0..1.0f64,
        span in 2.0..12.0f64,
        s_rel in 0.4..1.0f64,
        xs in prop::collection::vec(-1.5..1.5f64, 32),
        e in prop::collection::vec(-2.0..2.0f64, 4),
        seed in 0.01..1.0f64,
        kind in 0u8..3,
    ) {
        // Eleven means over lo..lo+span, width s = s_rel * span / 2 (wide
        // enough for the fast path), inputs within the grid.
        let s = s_rel * span / 2.0;
        let nets: Vec<Net> = groups
            .iter()
            .map(|&(ng, m)| Net {
                basis: SeparableGaussian::uniform_grid(4 * ng, lo, lo + span, 11, s).unwrap(),
                law: law(kind, 0.05 + seed, 0.02),
                m,
            })
            .collect();
        prop_assume!(nets.iter().all(|n| (0..n.basis.n_inputs()).all(|i| takes_row(&n.basis, i))));
        let n_x: usize = nets.iter().map(|n| n.basis.n_inputs()).sum();
        let n_e: usize = nets.iter().map(|n| n.m).sum();
        let x: Vec<f64> = xs[..n_x].iter().map(|u| lo + span * (0.5 + u / 3.0)).collect();
        let _switch = switch_held();
        prop_assert!(compare(&nets, &x, &e[..n_e], 1e-3, seed));
    }

    #[test]
    fn an_input_outside_the_range_declines_and_touches_nothing(
        x in prop::collection::vec(input(), 12),
        which in 0usize..12,
        bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, -1e3, 40.0, -25.0]),
    ) {
        let mut x = x;
        x[which] = bad;
        let _switch = switch_held();
        let ran = compare(&paper_nets(0), &x, &[0.1, -0.2, 0.3], 1e-4, 0.5);
        prop_assert!(!ran);
    }
}

#[test]
fn wrong_lengths_decline_and_touch_nothing() {
    let nets = paper_nets(0);
    let mut p = plan(&nets).unwrap();
    assert_eq!((p.n_inputs(), p.n_outputs()), (12, 3));
    let mut state = vec![0.5; 222];
    let mut out = vec![7.0; 3];
    let x = vec![0.25; 12];
    let e = [0.1, 0.2, 0.3];
    assert!(!p.output_and_step(&x[..11], &e, 1e-4, &mut state, &mut out));
    assert!(!p.output_and_step(&x, &e[..2], 1e-4, &mut state, &mut out));
    assert!(!p.output_and_step(&x, &e, 1e-4, &mut state[..220], &mut out));
    assert!(!p.output_and_step(&x, &e, 1e-4, &mut state, &mut out[..2]));
    assert!(state.iter().all(|&v| v == 0.5) && out.iter().all(|&v| v == 7.0));
    let mut rate = vec![9.0; 222];
    assert!(!p.output_and_rate(&x[..11], &e, &state, &mut out, &mut rate));
    assert!(!p.output_and_rate(&x, &e[..2], &state, &mut out, &mut rate));
    assert!(!p.output_and_rate(&x, &e, &state[..220], &mut out, &mut rate));
    assert!(!p.output_and_rate(&x, &e, &state, &mut out, &mut rate[..220]));
    assert!(!p.output_and_rate(&x, &e, &state, &mut out[..2], &mut rate));
    assert!(rate.iter().all(|&v| v == 9.0) && out.iter().all(|&v| v == 7.0));
}

#[test]
fn the_constructor_declines_what_it_does_not_cover() {
    let emod = GradientLaw::e_modification(LearningRate::Scalar(0.1), 0.01).unwrap();
    fn net(basis: &SeparableGaussian, m: usize, at: usize) -> FusedNet<'_> {
        let emod = GradientLaw::e_modification(LearningRate::Scalar(0.1), 0.01).unwrap();
        FusedNet::new(basis, &emod, m, at).expect("a separable basis and a gradient law")
    }
    let paper8 = SeparableGaussian::paper(8);
    let paper4 = SeparableGaussian::paper(4);
    assert!(FusedNets::new(&[net(&paper8, 2, 0), net(&paper4, 1, 177)]).is_some());
    // No networks; three outputs; overlapping or decreasing weight ranges.
    assert!(FusedNets::new(&[]).is_none());
    assert!(FusedNets::new(&[net(&paper8, 3, 0)]).is_none());
    assert!(FusedNets::new(&[net(&paper8, 2, 0), net(&paper4, 1, 175)]).is_none());
    // Inputs not a multiple of four, more than 16, or more than 32 in all.
    assert!(FusedNets::new(&[net(&SeparableGaussian::paper(6), 1, 0)]).is_none());
    assert!(FusedNets::new(&[net(&SeparableGaussian::paper(20), 1, 0)]).is_none());
    let p16 = SeparableGaussian::paper(16);
    let p4b = SeparableGaussian::paper(4);
    assert!(FusedNets::new(&[net(&p16, 1, 0), net(&p16, 1, 176), net(&p4b, 1, 352)]).is_none());
    // Other numbers of Gaussians per input; inputs off the row.
    let ten = SeparableGaussian::uniform_grid(4, -5.0, 5.0, 10, 3.0).unwrap();
    assert!(FusedNets::new(&[net(&ten, 1, 0)]).is_none());
    let narrow = SeparableGaussian::uniform_grid(4, -5.0, 5.0, 11, 0.5).unwrap();
    assert!(!takes_row(&narrow, 0));
    assert!(FusedNets::new(&[net(&narrow, 1, 0)]).is_none());
    // A diagonal learning rate, a law around the gradient law and a joint
    // basis are not taken.
    let diag = GradientLaw::e_modification(LearningRate::Diagonal(vec![0.1; 44]), 0.01).unwrap();
    assert!(FusedNet::new(&paper4, &diag, 1, 0).is_none());
    let proj: AnyLaw = Projection::new(AnyLaw::from(emod.clone()), 10.0)
        .unwrap()
        .into();
    assert!(FusedNet::new(&paper4, &proj, 1, 0).is_none());
    let joint = JointGaussian::new(vec![vec![0.0; 4]], vec![1.0]).unwrap();
    assert!(FusedNet::new(&joint, &emod, 1, 0).is_none());
    assert!(
        FusedNet::new(
            &AnyBasis::from(paper4.clone()),
            &AnyLaw::from(emod.clone()),
            1,
            0
        )
        .is_some()
    );
}

#[test]
fn with_the_vector_kernels_off_it_declines() {
    // The switch is process-wide: hold `SWITCH` while it is off.
    let nets = paper_nets(0);
    let x: Vec<f64> = (0..12).map(|i| 0.1 * i as f64 - 0.55).collect();
    let switch = SWITCH.write().unwrap_or_else(|e| e.into_inner());
    set_vector_kernels(false);
    let ran = compare(&nets, &x, &[0.1, -0.2, 0.3], 1e-4, 0.5);
    set_vector_kernels(true);
    drop(switch);
    assert!(!ran);
    assert_eq!(
        compare(&nets, &x, &[0.1, -0.2, 0.3], 1e-4, 0.5),
        cfg!(vector_cpu)
    );
}
