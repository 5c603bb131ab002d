//! Law checked: a `Decentralized` controller is exactly its parts run
//! separately (bitwise: torque, state rates, summaries, over several Euler
//! steps), joints no part covers get zero torque, an `NnAdaptive` leaves other
//! joints' torque untouched, and the flat state layout
//! `[Theta_hat_1 (88 x 2 column-major), eps_hat_1, Theta_hat_2 (44 x 1), eps_hat_2]`
//! round-trips through the accessors and `summarize`.

use adaptive_ctrl::paper::{self, NN1_JOINTS, NN2_JOINTS, PaperGains, PaperVariant};
use adaptive_ctrl::{
    AdaptiveSummary, Controller, Decentralized, JointController, Measurement, NetworkInput,
    NetworkSpec, NnAdaptive, Reference,
};
use proptest::prelude::*;
use rbf_net::{AnyBasis, AnyLaw, GradientLaw, LearningRate};

fn any_part(joints: &[usize]) -> NnAdaptive<AnyBasis, AnyLaw> {
    let g = PaperGains::PAPER;
    let spec = NetworkSpec {
        basis: AnyBasis::Separable(paper::basis(4 * joints.len()).unwrap()),
        law: AnyLaw::Gradient(
            GradientLaw::e_modification(LearningRate::Scalar(g.eta), g.delta).unwrap(),
        ),
        input: NetworkInput::Paper,
        theta_init: 0.0,
    };
    paper::part(joints, &g, true, Some(spec)).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

type Sample = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

fn sample() -> impl Strategy<Value = Sample> {
    let a = || prop::array::uniform3(-2.0f64..2.0);
    (a(), a(), a(), a(), a())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn equals_parts_run_separately(samples in prop::collection::vec(sample(), 1..6)) {
        let mut dec = paper::controller(PaperVariant::Nn).unwrap();
        let mut p1 = any_part(&NN1_JOINTS);
        let mut p2 = any_part(&NN2_JOINTS);
        let n1 = p1.state_len();
        let mut state = vec![0.0; dec.state_len()];
        dec.init_state(&mut state);
        let mut s1 = vec![0.0; n1];
        let mut s2 = vec![0.0; p2.state_len()];
        p1.init_state(&mut s1);
        p2.init_state(&mut s2);
        prop_assert_eq!(state.len(), s1.len() + s2.len());
        let mut rate = vec![0.0; state.len()];
        let mut r1 = vec![0.0; s1.len()];
        let mut r2 = vec![0.0; s2.len()];
        for (k, (q, qd, rq, rqd, rqdd)) in samples.iter().enumerate() {
            let t = k as f64 * 1e-4;
            let meas = Measurement { q, qd };
            let reference = Reference { q: rq, qd: rqd, qdd: rqdd };
            let mut u = [f64::NAN; 3];
            dec.evaluate(t, meas, reference, &state, &mut u, &mut rate);
            let mut u_sep = [0.0; 3];
            p1.evaluate(t, meas, reference, &s1, &mut u_sep, &mut r1);
            p2.evaluate(t, meas, reference, &s2, &mut u_sep, &mut r2);
            prop_assert_eq!(bits(&u), bits(&u_sep));
            prop_assert_eq!(bits(&rate[..n1]), bits(&r1));
            prop_assert_eq!(bits(&rate[n1..]), bits(&r2));
            // Forward Euler on both, then compare summaries.
            for (s, r) in state.iter_mut().zip(&rate) { *s += 1e-2 * r; }
            for (s, r) in s1.iter_mut().zip(&r1) { *s += 1e-2 * r; }
            for (s, r) in s2.iter_mut().zip(&r2) { *s += 1e-2 * r; }
            let mut sum = [AdaptiveSummary::default(); 2];
            dec.summarize(&state, &mut sum);
            let mut a = [AdaptiveSummary::default()];
            let mut b = [AdaptiveSummary::default()];
            p1.summarize(&s1, &mut a);
            p2.summarize(&s2, &mut b);
            prop_assert_eq!(sum, [a[0], b[0]]);
        }
    }
}

#[test]
fn state_layout_round_trips() {
    let dec = paper::controller(PaperVariant::Nn).unwrap();
    assert_eq!(dec.state_len(), 88 * 2 + 1 + 44 + 1);
    assert_eq!(dec.part_state_range(0), 0..177);
    assert_eq!(dec.part_state_range(1), 177..222);
    assert_eq!(dec.n_summaries(), 2);
    let state: Vec<f64> = (0..222).map(|i| 0.5 * i as f64 - 3.0).collect();
    let (p1, p2) = (&dec.parts()[0], &dec.parts()[1]);
    assert_eq!(p1.weights_range(), Some(0..176));
    assert_eq!(p1.eps_index(), Some(176));
    assert_eq!(p2.weights_range(), Some(0..44));
    assert_eq!(p2.eps_index(), Some(44));
    let w1 = p1.weights(dec.part_state(0, &state)).unwrap();
    assert_eq!((w1.nrows(), w1.ncols()), (88, 2));
    for o in 0..2 {
        for k in 0..88 {
            // Column-major: output o's weight k at flat index o * 88 + k.
            assert_eq!(w1[(k, o)], state[o * 88 + k]);
        }
    }
    assert_eq!(p1.eps_hat(dec.part_state(0, &state)), Some(state[176]));
    let w2 = p2.weights(dec.part_state(1, &state)).unwrap();
    assert_eq!((w2.nrows(), w2.ncols()), (44, 1));
    for k in 0..44 {
        assert_eq!(w2[(k, 0)], state[177 + k]);
    }
    assert_eq!(p2.eps_hat(dec.part_state(1, &state)), Some(state[221]));

    let mut sum = [AdaptiveSummary::default(); 2];
    dec.summarize(&state, &mut sum);
    let norm = |r: std::ops::Range<usize>| state[r].iter().map(|v| v * v).sum::<f64>().sqrt();
    assert_eq!(sum[0].eps_hat, state[176]);
    assert_eq!(sum[1].eps_hat, state[221]);
    assert!((sum[0].weight_norm - norm(0..176)).abs() <= 1e-12 * norm(0..176));
    assert!((sum[1].weight_norm - norm(177..221)).abs() <= 1e-12 * norm(177..221));

    // Writing through the mutable views lands at the documented indices.
    let mut st = vec![0.0; 222];
    p1.weights_mut(dec.part_state_mut(0, &mut st)).unwrap()[(3, 1)] = 7.0;
    p2.weights_mut(dec.part_state_mut(1, &mut st)).unwrap()[(5, 0)] = 9.0;
    assert_eq!(st[88 + 3], 7.0);
    assert_eq!(st[177 + 5], 9.0);
    assert_eq!(st.iter().filter(|v| **v != 0.0).count(), 2);
}

#[test]
fn init_state_layout() {
    let g = PaperGains {
        theta_init: 0.25,
        eps_init: 0.75,
        ..PaperGains::PAPER
    };
    let dec = paper::controller_with(PaperVariant::Nn, &g).unwrap();
    let mut st = vec![f64::NAN; dec.state_len()];
    dec.init_state(&mut st);
    for (i, v) in st.iter().enumerate() {
        let want = if i == 176 || i == 221 { 0.75 } else { 0.25 };
        assert_eq!(*v, want, "index {i}");
    }
}

#[test]
fn baseline_layouts() {
    let pd = paper::controller(PaperVariant::Pd).unwrap();
    assert_eq!(pd.state_len(), 0);
    assert_eq!(pd.n_summaries(), 2);
    let smc = paper::controller(PaperVariant::PdSmc).unwrap();
    assert_eq!(smc.state_len(), 2);
    assert_eq!(smc.part_state_range(1), 1..2);
    let mut sum = [AdaptiveSummary {
        eps_hat: 9.0,
        weight_norm: 9.0,
    }; 2];
    smc.summarize(&[0.125, 0.5], &mut sum);
    assert_eq!(
        sum,
        [
            AdaptiveSummary {
                eps_hat: 0.125,
                weight_norm: 0.0
            },
            AdaptiveSummary {
                eps_hat: 0.5,
                weight_norm: 0.0
            },
        ]
    );
}

#[test]
fn uncovered_joints_get_zero_torque() {
    let mut dec = Decentralized::new(3, vec![any_part(&NN2_JOINTS)]).unwrap();
    assert_eq!(dec.joints(), &[2]);
    let st = vec![0.0; dec.state_len()];
    let mut rate = vec![0.0; dec.state_len()];
    let mut u = [f64::NAN, 5.0, f64::NAN];
    let x = [0.3, 0.2, 0.1];
    dec.evaluate(
        0.0,
        Measurement { q: &x, qd: &x },
        Reference {
            q: &[0.0; 3],
            qd: &[0.0; 3],
            qdd: &[0.0; 3],
        },
        &st,
        &mut u,
        &mut rate,
    );
    assert_eq!(&u[..2], &[0.0, 0.0]);
    // z: e_f = 0.1 + 10 * 0.1 = 1.1, u = -100 * 1.1 (Theta = 0, eps_hat = 0).
    assert!((u[2] + 110.0).abs() < 1e-12, "{}", u[2]);

    let empty: Decentralized<NnAdaptive<AnyBasis, AnyLaw>> = Decentralized::new(3, vec![]).unwrap();
    let mut empty = empty;
    let mut u = [1.0; 3];
    empty.evaluate(
        0.0,
        Measurement { q: &x, qd: &x },
        Reference {
            q: &x,
            qd: &x,
            qdd: &x,
        },
        &[],
        &mut u,
        &mut [],
    );
    assert_eq!(u, [0.0; 3]);
}

#[test]
fn nn_adaptive_leaves_other_joints_untouched() {
    let mut p = any_part(&NN1_JOINTS);
    let st = vec![0.0; p.state_len()];
    let mut rate = vec![0.0; p.state_len()];
    let mut u = [1.0, 2.0, 3.5];
    let x = [0.3, 0.2, 0.1];
    p.evaluate(
        0.0,
        Measurement { q: &x, qd: &x },
        Reference {
            q: &[0.0; 3],
            qd: &[0.0; 3],
            qdd: &[0.0; 3],
        },
        &st,
        &mut u,
        &mut rate,
    );
    assert_eq!(u[2].to_bits(), 3.5f64.to_bits());
    assert_ne!(u[0], 1.0);
    assert_ne!(u[1], 2.0);
}

#[test]
fn boxed_parts_compose() {
    // Heterogeneous parts behind `Box<dyn JointController>`.
    let parts: Vec<Box<dyn JointController>> = vec![
        Box::new(any_part(&NN1_JOINTS)),
        Box::new(any_part(&NN2_JOINTS)),
    ];
    let mut boxed = Decentralized::new(3, parts).unwrap();
    let mut plain = paper::controller(PaperVariant::Nn).unwrap();
    let st: Vec<f64> = (0..222).map(|i| ((i * 37) % 11) as f64 * 0.01).collect();
    let (q, qd) = ([0.3, 0.7, 0.1], [0.1, -0.2, 0.3]);
    let (rq, rqd, rqdd) = ([0.28, 0.78, 0.0], [0.05, 0.3, 0.03], [-0.1, 0.2, 0.0]);
    let mut ua = [0.0; 3];
    let mut ub = [0.0; 3];
    let mut ra = vec![0.0; 222];
    let mut rb = vec![0.0; 222];
    let (m, r) = (
        Measurement { q: &q, qd: &qd },
        Reference {
            q: &rq,
            qd: &rqd,
            qdd: &rqdd,
        },
    );
    boxed.evaluate(0.0, m, r, &st, &mut ua, &mut ra);
    plain.evaluate(0.0, m, r, &st, &mut ub, &mut rb);
    assert_eq!(bits(&ua), bits(&ub));
    assert_eq!(bits(&ra), bits(&rb));
}
