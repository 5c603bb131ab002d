//! Law checked: the fused sampled step of `Decentralized` (all networks in
//! one `rbf_net::accel::FusedNets` call) gives, bit for bit, the torque and the
//! stepped state of the parts run one by one (`set_fused(false)`), sample
//! after sample, and its fused `evaluate` the torque and the state rates of
//! the parts' `evaluate` (and the same torque as the step): for the paper's
//! `nn` and `nn-plain` controllers (whose joints are in order, so the step
//! walks the slices in step), for other leakage laws (sigma-modification,
//! gradient) on joints out of order, parts with and without the sliding
//! term, boundary-layer switches (saturation, tanh), a joint that no part
//! drives, and references outside the fused kernel's range (where it
//! declines and the parts run). Which controllers take the fused step is
//! checked too.

use adaptive_ctrl::paper::{self, PaperGains, PaperVariant};
use adaptive_ctrl::{
    Controller, Decentralized, Measurement, NetworkInput, NetworkSpec, NnAdaptive, Reference,
    Sample, SlidingGainLaw, SwitchFn,
};
use proptest::prelude::*;
use rbf_net::{AnyBasis, AnyLaw, GradientLaw, LearningRate};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

type Case = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

/// Measurement and reference of the paper's magnitudes; now and then a
/// velocity of exactly zero (`sgn = 0`), and now and then a reference far
/// outside the basis grid (the fused kernel declines such inputs).
fn sample() -> impl Strategy<Value = Case> {
    let v = || {
        prop_oneof![
            8 => -2.0..2.0f64,
            1 => Just(0.0),
            1 => prop::sample::select(vec![-40.0, 35.0, 1e3]),
        ]
    };
    let a = move || prop::array::uniform3(v());
    (a(), a(), a(), a(), a())
}

/// Run the same samples through `ctrl` fused and not fused, from the same
/// perturbed initial state, comparing torque and state bits at every step.
fn check(ctrl: &Decentralized<NnAdaptive<AnyBasis, AnyLaw>>, samples: &[Case], ts: f64) {
    let mut fused = ctrl.clone();
    fused.set_fused(true);
    let mut plain = ctrl.clone();
    plain.set_fused(false);
    assert!(!plain.is_fused());
    let n = ctrl.state_len();
    let mut s_f = vec![0.0; n];
    ctrl.init_state(&mut s_f);
    for (i, s) in s_f.iter_mut().enumerate() {
        *s += 0.3 * ((i as f64) * 0.77).sin();
    }
    let mut s_p = s_f.clone();
    let (mut r_f, mut r_p) = (vec![0.0; n], vec![0.0; n]);
    let (mut u_f, mut u_p) = ([f64::NAN; 3], [f64::NAN; 3]);
    for (k, (q, qd, rq, rqd, rqdd)) in samples.iter().enumerate() {
        let meas = Measurement { q, qd };
        let reference = Reference {
            q: rq,
            qd: rqd,
            qdd: rqdd,
        };
        let t = k as f64 * ts;
        // The continuous-time evaluation at the state on entry; rates that
        // no one writes would stay 5.0 on both sides.
        let (mut ue_f, mut ue_p) = ([f64::NAN; 3], [f64::NAN; 3]);
        let (mut re_f, mut re_p) = (vec![5.0; n], vec![5.0; n]);
        fused.evaluate(t, meas, reference, &s_f, &mut ue_f, &mut re_f);
        plain.evaluate(t, meas, reference, &s_p, &mut ue_p, &mut re_p);
        assert_eq!(bits(&ue_f), bits(&ue_p), "evaluate torque at sample {k}");
        assert_eq!(bits(&re_f), bits(&re_p), "evaluate rates at sample {k}");
        fused.evaluate_and_step(
            &Sample {
                t,
                ts,
                meas,
                reference,
            },
            &mut s_f,
            &mut u_f,
            &mut r_f,
        );
        plain.evaluate_and_step(
            &Sample {
                t,
                ts,
                meas,
                reference,
            },
            &mut s_p,
            &mut u_p,
            &mut r_p,
        );
        assert_eq!(bits(&u_f), bits(&u_p), "torque at sample {k}");
        assert_eq!(bits(&s_f), bits(&s_p), "state at sample {k}");
        assert_eq!(
            bits(&u_f),
            bits(&ue_f),
            "step and evaluate torque at sample {k}"
        );
    }
}

fn net(n_inputs: usize, law: AnyLaw) -> NetworkSpec<AnyBasis, AnyLaw> {
    NetworkSpec {
        basis: AnyBasis::Separable(paper::basis(n_inputs).unwrap()),
        law,
        input: NetworkInput::Paper,
        theta_init: 0.0,
    }
}

/// A part on `joints` with `law`, distinct gains per joint and an optional
/// sliding law with switch `switch`.
fn part(joints: &[usize], law: AnyLaw, switch: Option<SwitchFn>) -> NnAdaptive<AnyBasis, AnyLaw> {
    let m = joints.len();
    let sliding = switch.map(|s| SlidingGainLaw::new(0.5, 0.01, 0.05, s).unwrap());
    NnAdaptive::new(
        3,
        joints.to_vec(),
        (0..m).map(|i| 10.0 + i as f64).collect(),
        (0..m).map(|i| 100.0 - 7.0 * i as f64).collect(),
        sliding,
        Some(net(4 * m, law)),
    )
    .unwrap()
}

fn emod(delta: f64) -> AnyLaw {
    GradientLaw::e_modification(LearningRate::Scalar(0.109), delta)
        .unwrap()
        .into()
}

/// Controllers that take the fused step (on CPUs with AVX2 and FMA).
fn fused_controllers() -> Vec<Decentralized<NnAdaptive<AnyBasis, AnyLaw>>> {
    let sigma: AnyLaw = GradientLaw::sigma_modification(LearningRate::Scalar(0.2), 0.03)
        .unwrap()
        .into();
    let grad: AnyLaw = GradientLaw::plain(LearningRate::Scalar(0.05))
        .unwrap()
        .into();
    vec![
        paper::controller(PaperVariant::Nn).unwrap(),
        paper::controller(PaperVariant::NnPlain).unwrap(),
        // Other laws, a sliding law with a boundary layer, a part without one.
        Decentralized::new(
            3,
            vec![
                part(&[1, 0], sigma.clone(), Some(SwitchFn::Sat { phi: 0.3 })),
                part(&[2], grad.clone(), None),
            ],
        )
        .unwrap(),
        // Joint 1 is driven by no part (zero torque).
        Decentralized::new(
            3,
            vec![
                part(&[2], emod(0.01), Some(SwitchFn::Tanh { phi: 0.1 })),
                part(&[0], grad, Some(SwitchFn::Sign)),
            ],
        )
        .unwrap(),
    ]
}

#[test]
fn the_paper_controller_and_the_others_above_take_the_fused_step() {
    for c in fused_controllers() {
        assert!(c.is_fused());
    }
    // Without networks there is nothing to fuse.
    for v in [PaperVariant::Pd, PaperVariant::PdSmc] {
        assert!(!paper::controller(v).unwrap().is_fused());
    }
    // Three outputs in one network are beyond the fused kernel.
    let wide = Decentralized::new(3, vec![part(&[0, 1, 2], emod(0.01), None)]).unwrap();
    assert!(!wide.is_fused());
    // A diagonal learning rate has no scalar-leakage form.
    let g = PaperGains::PAPER;
    let diag: AnyLaw = GradientLaw::e_modification(LearningRate::Diagonal(vec![0.1; 88]), 0.01)
        .unwrap()
        .into();
    let diag_part = paper::part(&[0, 1], &g, true, Some(net(8, diag))).unwrap();
    let nn2 = paper::part(&[2], &g, true, Some(net(4, emod(0.01)))).unwrap();
    assert!(
        !Decentralized::new(3, vec![diag_part, nn2])
            .unwrap()
            .is_fused()
    );
    // `parts_mut` turns it off, `set_fused(true)` back on.
    let mut c = paper::controller(PaperVariant::Nn).unwrap();
    let _ = c.parts_mut();
    assert!(!c.is_fused());
    c.set_fused(true);
    assert!(c.is_fused());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    #[cfg_attr(
        not(vector_cpu),
        ignore = "this CPU has no AVX2 + FMA: the fused step declines, both sides run the parts"
    )]
    fn fused_step_equals_the_parts_run_one_by_one(
        samples in prop::collection::vec(sample(), 1..40),
        which in 0usize..4,
        ts in prop::sample::select(vec![1e-4, 1e-3]),
    ) {
        check(&fused_controllers()[which], &samples, ts);
    }
}
