//! Law checked: `Controller::evaluate_and_step` (the fused sampled-data step
//! the simulator calls) gives bit for bit the torque of `evaluate`, and the
//! state of the forward-Euler update `state += Ts * rate` then
//! `project_state` to rounding (the NN weights step in the learning law's
//! factored form; `rbf-net` checks that form bit for bit) — over several
//! samples, each from the same state on both paths,
//! for every paper variant (run-time dispatched and static), and for the NN
//! controller under every learning law (gradient, e- and sigma-modification
//! with scalar and diagonal `eta`, projection with a bound that is hit, dead
//! zone inside and outside its zone) with and without the sliding term.

use adaptive_ctrl::paper::{self, PaperGains, PaperVariant};
use adaptive_ctrl::{
    Controller, Decentralized, Measurement, NetworkInput, NetworkSpec, NnAdaptive, Reference,
    Sample, euler_step,
};
use proptest::prelude::*;
use rbf_net::{AnyBasis, AnyLaw, DeadZone, GradientLaw, LearningRate, Projection};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

type Case = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

fn sample() -> impl Strategy<Value = Case> {
    let a = || prop::array::uniform3(-2.0f64..2.0);
    (a(), a(), a(), a(), a())
}

/// The states agree to rounding: `|a - b| <= 1e-14 (1 + |a|)` elementwise
/// (the two Euler forms differ by a few ulp of terms of order one here).
fn state_close(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= 1e-14 * (1.0 + x.abs()))
}

/// Run `samples` through both paths from the same initial state (perturbed
/// so that no weight is trivially zero); compare the torque bitwise and the
/// state to rounding, then continue both from the first path's state.
fn check<C: Controller + Clone>(ctrl: &C, samples: &[Case], ts: f64) -> Result<(), TestCaseError> {
    let (mut a, mut b) = (ctrl.clone(), ctrl.clone());
    let n = ctrl.state_len();
    let mut s_a = vec![0.0; n];
    ctrl.init_state(&mut s_a);
    for (i, s) in s_a.iter_mut().enumerate() {
        *s += 0.3 * ((i as f64) * 0.77).sin();
    }
    let mut s_b = s_a.clone();
    let (mut rate_a, mut rate_b) = (vec![0.0; n], vec![f64::NAN; n]);
    let (mut u_a, mut u_b) = ([0.0; 3], [0.0; 3]);
    for (k, (q, qd, rq, rqd, rqdd)) in samples.iter().enumerate() {
        let t = k as f64 * ts;
        let meas = Measurement { q, qd };
        let reference = Reference {
            q: rq,
            qd: rqd,
            qdd: rqdd,
        };
        a.evaluate(t, meas, reference, &s_a, &mut u_a, &mut rate_a);
        euler_step(ts, &rate_a, &mut s_a);
        a.project_state(&mut s_a);
        b.evaluate_and_step(
            &Sample {
                t,
                ts,
                meas,
                reference,
            },
            &mut s_b,
            &mut u_b,
            &mut rate_b,
        );
        prop_assert_eq!(bits(&u_a), bits(&u_b), "torque, sample {}", k);
        prop_assert!(state_close(&s_a, &s_b), "state, sample {}", k);
        s_b.copy_from_slice(&s_a);
    }
    Ok(())
}

/// The paper's decentralized NN controller with `law` in both networks.
fn with_law(law: AnyLaw, diag: bool, sliding: bool) -> Decentralized<NnAdaptive<AnyBasis, AnyLaw>> {
    let g = PaperGains::PAPER;
    let part = |joints: &[usize]| {
        let basis = paper::basis(4 * joints.len()).unwrap();
        let n_basis = 44 * joints.len();
        let law = if diag {
            // The same law with a diagonal learning rate of matching size.
            let d: Vec<f64> = (0..n_basis).map(|i| 0.05 + 0.01 * i as f64).collect();
            relabel(&law, LearningRate::Diagonal(d))
        } else {
            law.clone()
        };
        let spec = NetworkSpec {
            basis: AnyBasis::Separable(basis),
            law,
            input: NetworkInput::Paper,
            theta_init: 0.0,
        };
        paper::part(joints, &g, sliding, Some(spec)).unwrap()
    };
    Decentralized::new(3, vec![part(&paper::NN1_JOINTS), part(&paper::NN2_JOINTS)]).unwrap()
}

/// `law` with its learning rate replaced by `eta`.
fn relabel(law: &AnyLaw, eta: LearningRate) -> AnyLaw {
    match law {
        AnyLaw::Gradient(l) => GradientLaw::new(eta, l.leakage()).unwrap().into(),
        AnyLaw::Projection(p) => Projection::new(relabel(p.inner(), eta), p.bound())
            .unwrap()
            .into(),
        AnyLaw::DeadZone(d) => DeadZone::new(relabel(d.inner(), eta), d.d0())
            .unwrap()
            .into(),
    }
}

fn laws() -> Vec<AnyLaw> {
    let eta = LearningRate::Scalar(0.109);
    let g = GradientLaw::plain(eta.clone()).unwrap();
    let em = GradientLaw::e_modification(eta.clone(), 0.01).unwrap();
    let sm = GradientLaw::sigma_modification(eta, 0.2).unwrap();
    vec![
        g.clone().into(),
        em.clone().into(),
        sm.clone().into(),
        // Bound below the perturbed initial norm: the projection acts.
        Projection::new(AnyLaw::from(em.clone()), 0.5)
            .unwrap()
            .into(),
        // Zone wider than most |e_f| (frozen) and narrow (adapting).
        DeadZone::new(AnyLaw::from(sm), 3.0).unwrap().into(),
        DeadZone::new(AnyLaw::from(g), 0.1).unwrap().into(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn fused_step_equals_evaluate_then_euler(samples in prop::collection::vec(sample(), 1..6)) {
        for v in PaperVariant::ALL {
            check(&paper::controller(v).unwrap(), &samples, 1e-4)?;
        }
        check(&paper::controller_static().unwrap(), &samples, 1e-4)?;
        for law in laws() {
            for diag in [false, true] {
                for sliding in [false, true] {
                    // A large step so that the update is far from a no-op.
                    check(&with_law(law.clone(), diag, sliding), &samples, 0.05)?;
                }
            }
        }
    }
}

/// Teeth: the comparisons see a step with a different `Ts` (bitwise at a
/// relative change of 1e-12, and `state_close` at 1e-6).
#[test]
fn comparison_detects_a_different_step() {
    let ctrl = paper::controller(PaperVariant::Nn).unwrap();
    let mut a = ctrl.clone();
    let mut b = ctrl;
    let n = a.state_len();
    let (mut s_a, mut s_b) = (vec![0.1; n], vec![0.1; n]);
    let (mut r_a, mut r_b) = (vec![0.0; n], vec![0.0; n]);
    let mut u = [0.0; 3];
    let (q, qd, rq) = ([0.3, 0.7, 0.1], [0.01, -0.02, 0.0], [0.28, 0.78, 0.0]);
    let m = Measurement { q: &q, qd: &qd };
    let r = Reference {
        q: &rq,
        qd: &qd,
        qdd: &qd,
    };
    a.evaluate_and_step(
        &Sample {
            t: 0.0,
            ts: 1e-4,
            meas: m,
            reference: r,
        },
        &mut s_a,
        &mut u,
        &mut r_a,
    );
    b.evaluate_and_step(
        &Sample {
            t: 0.0,
            ts: 1e-4 * (1.0 + 1e-12),
            meas: m,
            reference: r,
        },
        &mut s_b,
        &mut u,
        &mut r_b,
    );
    assert_ne!(bits(&s_a), bits(&s_b));
    let (mut s_a, mut s_b) = (vec![0.1; n], vec![0.1; n]);
    a.evaluate_and_step(
        &Sample {
            t: 0.0,
            ts: 0.05,
            meas: m,
            reference: r,
        },
        &mut s_a,
        &mut u,
        &mut r_a,
    );
    b.evaluate_and_step(
        &Sample {
            t: 0.0,
            ts: 0.05 * (1.0 + 1e-6),
            meas: m,
            reference: r,
        },
        &mut s_b,
        &mut u,
        &mut r_b,
    );
    assert!(!state_close(&s_a, &s_b));
}
