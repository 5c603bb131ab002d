//! Law checked: the composite control law and its rates, against formulas
//! written out here from `docs/paper-scenario.md` (not from the code):
//!   e = q - q_d, edot = qd - qd_d, e_f = edot + Lambda e           (3, 4)
//!   u_j = -(Theta_hat^T Y(x))_j - K_j e_f,j - eps_hat switch(e_f,j) (13, 14, 19)
//!   Theta_hat' = eta Y e_f^T - delta |e_f| eta Theta_hat            (28)
//!   eps_hat'   = eta_eps (|e_f|_1 + sigma (eps_0 - eps_hat))        (22)
//!   x = [q_d, qd_d, qdd_d, sgn(qd)] of the controller's joints      (11)
//! with sgn(0) = 0, the norms of the controller's own e_f, and the
//! boundary-layer switches sat(s / phi), tanh(s / phi). Also: evaluation is
//! deterministic and a function of its arguments only (scratch never leaks).

use adaptive_ctrl::{
    Controller, Measurement, NetworkInput, NetworkSpec, NnAdaptive, Reference, SlidingGainLaw,
    SwitchFn, filtered_error, sgn,
};
use faer::MatMut;
use proptest::prelude::*;
use rbf_net::{Basis, GradientLaw, LearningLaw, LearningRate, Projection, frobenius_norm};

/// Test basis: Y(x) = x (so Theta^T Y exposes the input vector x itself).
#[derive(Clone, Debug)]
struct IdentityBasis(usize);
impl Basis for IdentityBasis {
    fn n_inputs(&self) -> usize {
        self.0
    }
    fn n_basis(&self) -> usize {
        self.0
    }
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
}

fn sg(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[test]
fn sign_function() {
    assert_eq!(sgn(0.0), 0.0);
    assert_eq!(sgn(-0.0), 0.0);
    assert_eq!(sgn(f64::NAN), 0.0);
    assert_eq!(sgn(1e-300), 1.0);
    assert_eq!(sgn(-3.0), -1.0);
    assert_eq!(SwitchFn::default(), SwitchFn::Sign);
    assert_eq!(SwitchFn::Sign.eval(0.0), 0.0);
    assert_eq!(SwitchFn::Sat { phi: 0.1 }.eval(0.05), 0.5);
    assert_eq!(SwitchFn::Sat { phi: 0.1 }.eval(-7.0), -1.0);
    assert_eq!(SwitchFn::Tanh { phi: 0.5 }.eval(0.5), 1.0f64.tanh());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn filtered_error_eq4(v in prop::collection::vec((-5.0f64..5.0, -5.0f64..5.0, 0.1f64..50.0), 1..6)) {
        let e: Vec<f64> = v.iter().map(|t| t.0).collect();
        let edot: Vec<f64> = v.iter().map(|t| t.1).collect();
        let lambda: Vec<f64> = v.iter().map(|t| t.2).collect();
        let mut out = vec![f64::NAN; v.len()];
        filtered_error(&e, &edot, &lambda, &mut out);
        for i in 0..v.len() {
            prop_assert_eq!(out[i], edot[i] + lambda[i] * e[i]);
        }
    }

    /// PD (no network, no sliding): u = -K e_f at own joints, others untouched.
    #[test]
    fn pd_law(q in prop::array::uniform4(-2.0f64..2.0), qd in prop::array::uniform4(-2.0f64..2.0),
              rq in prop::array::uniform4(-2.0f64..2.0), rqd in prop::array::uniform4(-2.0f64..2.0),
              l in prop::array::uniform2(0.5f64..20.0), k in prop::array::uniform2(1.0f64..200.0)) {
        let joints = vec![3, 1];
        let mut c: NnAdaptive<IdentityBasis, GradientLaw> =
            NnAdaptive::new(4, joints.clone(), l.to_vec(), k.to_vec(), None, None).unwrap();
        prop_assert_eq!(c.state_len(), 0);
        let mut u = [11.0, f64::NAN, 13.0, f64::NAN];
        c.evaluate(0.0, Measurement { q: &q, qd: &qd }, Reference { q: &rq, qd: &rqd, qdd: &[0.0; 4] }, &[], &mut u, &mut []);
        prop_assert_eq!(u[0], 11.0);
        prop_assert_eq!(u[2], 13.0);
        for (i, &j) in joints.iter().enumerate() {
            let ef = (qd[j] - rqd[j]) + l[i] * (q[j] - rq[j]);
            prop_assert!((u[j] + k[i] * ef).abs() <= 1e-12 * (1.0 + (k[i] * ef).abs()));
        }
    }

    /// Full composite law and both rates, with Y = x to expose the input order.
    #[test]
    fn composite_law_and_rates(
        q in prop::array::uniform3(-2.0f64..2.0), qd in prop::array::uniform3(-2.0f64..2.0),
        rq in prop::array::uniform3(-2.0f64..2.0), rqd in prop::array::uniform3(-2.0f64..2.0),
        rqdd in prop::array::uniform3(-2.0f64..2.0),
        theta in prop::collection::vec(-1.0f64..1.0, 16),
        eps in 0.0f64..2.0, eta in 0.01f64..1.0, delta in 0.0f64..0.5,
        eta_eps in 0.1f64..2.0, sigma in 0.0f64..0.5, eps_0 in 0.0f64..1.0,
        switch_kind in 0usize..3, phi in 0.01f64..1.0,
    ) {
        let joints = [2usize, 0];
        let (lam, kk) = ([10.0, 4.0], [100.0, 30.0]);
        let switch = match switch_kind { 0 => SwitchFn::Sign, 1 => SwitchFn::Sat { phi }, _ => SwitchFn::Tanh { phi } };
        let sliding = SlidingGainLaw::new(eta_eps, sigma, eps_0, switch).unwrap();
        let law = GradientLaw::e_modification(LearningRate::Scalar(eta), delta).unwrap();
        let spec = NetworkSpec { basis: IdentityBasis(8), law, input: NetworkInput::Paper, theta_init: 0.0 };
        let mut c = NnAdaptive::new(3, joints.to_vec(), lam.to_vec(), kk.to_vec(), Some(sliding), Some(spec)).unwrap();
        prop_assert_eq!(c.state_len(), 8 * 2 + 1);
        let mut state = theta.clone();
        state.push(eps);
        let mut u = [0.0, f64::NAN, 0.0];
        u[1] = 42.0;
        let mut rate = vec![f64::NAN; 17];
        c.evaluate(0.0, Measurement { q: &q, qd: &qd }, Reference { q: &rq, qd: &rqd, qdd: &rqdd }, &state, &mut u, &mut rate);
        prop_assert_eq!(u[1], 42.0);

        // Independent evaluation.
        let x: Vec<f64> = [
            joints.map(|j| rq[j]), joints.map(|j| rqd[j]), joints.map(|j| rqdd[j]), joints.map(|j| sg(qd[j])),
        ].concat();
        let ef: Vec<f64> = (0..2).map(|i| { let j = joints[i]; (qd[j] - rqd[j]) + lam[i] * (q[j] - rq[j]) }).collect();
        let norm2 = (ef[0] * ef[0] + ef[1] * ef[1]).sqrt();
        let norm1 = ef[0].abs() + ef[1].abs();
        let sw = |s: f64| match switch { SwitchFn::Sign => sg(s), SwitchFn::Sat { phi } => (s / phi).clamp(-1.0, 1.0), SwitchFn::Tanh { phi } => (s / phi).tanh() };
        for o in 0..2 {
            let r_hat: f64 = (0..8).map(|kx| theta[o * 8 + kx] * x[kx]).sum();
            let want = -r_hat - kk[o] * ef[o] - eps * sw(ef[o]);
            let scale = 1.0 + r_hat.abs() + (kk[o] * ef[o]).abs() + eps;
            prop_assert!((u[joints[o]] - want).abs() <= 1e-12 * scale, "u[{}] = {} want {}", joints[o], u[joints[o]], want);
            for kx in 0..8 {
                let want = eta * x[kx] * ef[o] - delta * norm2 * eta * theta[o * 8 + kx];
                prop_assert!((rate[o * 8 + kx] - want).abs() <= 1e-12 * (1.0 + want.abs()));
            }
        }
        let want = eta_eps * (norm1 + sigma * (eps_0 - eps));
        prop_assert!((rate[16] - want).abs() <= 1e-12 * (1.0 + want.abs()));
    }

    /// Evaluation is a pure function of its arguments: interleaving another
    /// input does not change the result (bitwise).
    #[test]
    fn deterministic(a in prop::array::uniform3(-2.0f64..2.0), b in prop::array::uniform3(-2.0f64..2.0)) {
        let mut c = adaptive_ctrl::paper::controller(adaptive_ctrl::paper::PaperVariant::Nn).unwrap();
        let st: Vec<f64> = (0..c.state_len()).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut run = |x: &[f64; 3]| {
            let mut u = [0.0; 3];
            let mut r = vec![0.0; st.len()];
            c.evaluate(0.0, Measurement { q: x, qd: x }, Reference { q: &[0.1; 3], qd: &[0.2; 3], qdd: &[0.3; 3] }, &st, &mut u, &mut r);
            (u.map(f64::to_bits), r.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        };
        let first = run(&a);
        let _ = run(&b);
        prop_assert_eq!(first, run(&a));
    }
}

/// The input map puts q_d, qd_d, qdd_d, sgn(qd) of the joints, in joint order.
#[test]
fn input_map_order() {
    let joints = [2usize, 0];
    let meas_qd = [-0.5, 9.0, 0.0];
    let mut x = [f64::NAN; 8];
    NetworkInput::Paper.build(
        &joints,
        Measurement {
            q: &[7.0; 3],
            qd: &meas_qd,
        },
        Reference {
            q: &[1.0, 2.0, 3.0],
            qd: &[4.0, 5.0, 6.0],
            qdd: &[7.0, 8.0, 9.0],
        },
        &mut x,
    );
    assert_eq!(x, [3.0, 1.0, 6.0, 4.0, 9.0, 7.0, 0.0, -1.0]);
    assert_eq!(NetworkInput::Paper.n_inputs(2), 8);
    assert_eq!(NetworkInput::Paper.n_inputs(1), 4);
}

/// PD + adaptive sliding (no network), e.g. with eps_hat(0) != 0.
#[test]
fn pd_smc_law() {
    let sliding = SlidingGainLaw::new(0.5, 0.01, 0.05, SwitchFn::Sign)
        .unwrap()
        .with_eps_init(0.2)
        .unwrap();
    let mut c: NnAdaptive<IdentityBasis, GradientLaw> = NnAdaptive::new(
        2,
        vec![0, 1],
        vec![10.0, 10.0],
        vec![100.0, 100.0],
        Some(sliding),
        None,
    )
    .unwrap();
    let mut st = [f64::NAN];
    c.init_state(&mut st);
    assert_eq!(st, [0.2]);
    let mut u = [0.0; 2];
    let mut r = [0.0];
    // e = [0.01, 0], edot = [-0.2, 0] -> e_f = [-0.1, 0]: sgn gives [-1, 0].
    c.evaluate(
        0.0,
        Measurement {
            q: &[0.01, 0.0],
            qd: &[-0.2, 0.0],
        },
        Reference {
            q: &[0.0; 2],
            qd: &[0.0; 2],
            qdd: &[0.0; 2],
        },
        &st,
        &mut u,
        &mut r,
    );
    let ef0: f64 = -0.2 + 10.0 * 0.01;
    assert!((u[0] - (-100.0 * ef0 + 0.2)).abs() < 1e-12, "{u:?}");
    assert_eq!(u[1], 0.0);
    assert!((r[0] - 0.5 * (ef0.abs() + 0.01 * (0.05 - 0.2))).abs() < 1e-15);
}

/// `project_state` forwards to the law's projection on the weight view.
#[test]
fn project_state_forwards_to_law() {
    let law = Projection::new(GradientLaw::plain(LearningRate::Scalar(0.1)).unwrap(), 1.0).unwrap();
    let spec = NetworkSpec {
        basis: IdentityBasis(4),
        law,
        input: NetworkInput::Paper,
        theta_init: 3.0,
    };
    let sliding = SlidingGainLaw::new(0.5, 0.0, 0.0, SwitchFn::Sign)
        .unwrap()
        .with_eps_init(5.0)
        .unwrap();
    let c = NnAdaptive::new(1, vec![0], vec![1.0], vec![1.0], Some(sliding), Some(spec)).unwrap();
    let mut st = vec![0.0; c.state_len()];
    c.init_state(&mut st);
    assert_eq!(st, [3.0, 3.0, 3.0, 3.0, 5.0]);
    c.project_state(&mut st);
    let n = frobenius_norm(c.weights(&st).unwrap());
    assert!(n <= 1.0 && n > 0.99, "{n}");
    assert_eq!(st[4], 5.0, "eps_hat is not projected");
    // The same via the law on a view of a copy.
    let mut w = [3.0; 4];
    c.network()
        .unwrap()
        .law
        .project(MatMut::from_column_major_slice_mut(&mut w, 4, 1));
    assert_eq!(&st[..4], &w);
}
