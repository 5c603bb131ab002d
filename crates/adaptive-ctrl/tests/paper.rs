//! Law checked: `paper::controller` is the configuration of `docs/paper-scenario.md`
//! (gains, joint sets, network sizes 88 x 2 and 44 x 1, variants nn /
//! nn-plain / pd / pd-smc, names), the statically typed controller computes
//! bit-identical numbers, and the first sample of the paper run (robot at
//! rest at q(0) = [0.3, 0.7, 0.1], reference of eqs. 32-34 at t = 0, derived
//! here by hand) gives u = -K e_f and the eq.-22 rate.

use adaptive_ctrl::paper::{self, PaperGains, PaperVariant};
use adaptive_ctrl::{Controller, JointController, Measurement, Reference};
use proptest::prelude::*;
use std::f64::consts::PI;

#[test]
fn gains_are_the_papers() {
    let g = PaperGains::PAPER;
    assert_eq!(
        (g.lambda, g.k, g.eta, g.eta_eps, g.sigma, g.eps_0, g.delta),
        (10.0, 100.0, 0.109, 0.5, 0.01, 0.05, 0.01)
    );
    assert_eq!((g.theta_init, g.eps_init), (0.0, 0.0));
    assert_eq!(PaperGains::default(), g);
    assert_eq!(
        paper::CENTRES.to_vec(),
        (0..11).map(|j| -5.0 + j as f64).collect::<Vec<_>>()
    );
    assert_eq!(paper::WIDTH, 3.0);
}

#[test]
fn variant_names_round_trip() {
    let names = ["nn", "nn-plain", "pd", "pd-smc"];
    for (v, n) in PaperVariant::ALL.iter().zip(names) {
        assert_eq!(v.to_string(), n);
        assert_eq!(n.parse::<PaperVariant>().unwrap(), *v);
    }
    assert_eq!(PaperVariant::default(), PaperVariant::Nn);
    assert!(" nn".parse::<PaperVariant>().is_err());
}

#[test]
fn structure_of_each_variant() {
    for v in PaperVariant::ALL {
        let c = paper::controller(v).unwrap();
        assert_eq!(c.dof(), 3);
        assert_eq!(c.parts().len(), 2);
        assert_eq!(c.parts()[0].joints(), &[0, 1]);
        assert_eq!(c.parts()[1].joints(), &[2]);
        assert_eq!(c.n_summaries(), 2);
        for p in c.parts() {
            assert!(p.lambda().iter().all(|&l| l == 10.0));
            assert!(p.k().iter().all(|&k| k == 100.0));
            assert_eq!(p.sliding().is_some(), v.has_sliding());
            assert_eq!(p.network().is_some(), v.has_network());
            if let Some(s) = p.sliding() {
                assert_eq!(
                    (s.eta_eps(), s.sigma(), s.eps_0(), s.eps_init()),
                    (0.5, 0.01, 0.05, 0.0)
                );
                assert_eq!(s.switch(), adaptive_ctrl::SwitchFn::Sign);
            }
        }
        let expect_len = match v {
            PaperVariant::Nn | PaperVariant::NnPlain => 88 * 2 + 1 + 44 + 1,
            PaperVariant::Pd => 0,
            PaperVariant::PdSmc => 2,
        };
        assert_eq!(c.state_len(), expect_len, "{v}");
        if v.has_network() {
            assert_eq!((c.parts()[0].n_basis(), c.parts()[0].n_outputs()), (88, 2));
            assert_eq!((c.parts()[1].n_basis(), c.parts()[1].n_outputs()), (44, 1));
        }
    }
}

fn eval<C: Controller>(c: &mut C, state: &[f64], x: &[[f64; 3]; 5]) -> ([f64; 3], Vec<f64>) {
    let mut u = [0.0; 3];
    let mut r = vec![0.0; state.len()];
    c.evaluate(
        0.0,
        Measurement {
            q: &x[0],
            qd: &x[1],
        },
        Reference {
            q: &x[2],
            qd: &x[3],
            qdd: &x[4],
        },
        state,
        &mut u,
        &mut r,
    );
    (u, r)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn static_equals_dynamic(x in prop::array::uniform5(prop::array::uniform3(-3.0f64..3.0)), seed in 0u64..1000) {
        let mut dynamic = paper::controller(PaperVariant::Nn).unwrap();
        let mut stat = paper::controller_static().unwrap();
        prop_assert_eq!(dynamic.state_len(), stat.state_len());
        let st: Vec<f64> = (0..dynamic.state_len()).map(|i| ((i as u64 * 2654435761 + seed) % 1000) as f64 / 500.0 - 1.0).collect();
        let (ua, ra) = eval(&mut dynamic, &st, &x);
        let (ub, rb) = eval(&mut stat, &st, &x);
        prop_assert_eq!(ua.map(f64::to_bits), ub.map(f64::to_bits));
        prop_assert_eq!(ra.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), rb.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    }

    /// nn-plain is the gradient law (eq. 21): its weight rate does not depend
    /// on the weights; nn (eq. 28) does, by -delta |e_f| eta Theta_hat.
    #[test]
    fn plain_versus_emod(x in prop::array::uniform5(prop::array::uniform3(-3.0f64..3.0))) {
        let mut plain = paper::controller(PaperVariant::NnPlain).unwrap();
        let mut emod = paper::controller(PaperVariant::Nn).unwrap();
        let zero = vec![0.0; 222];
        let ones = vec![1.0; 222];
        let (_, p0) = eval(&mut plain, &zero, &x);
        let (_, p1) = eval(&mut plain, &ones, &x);
        let (_, e0) = eval(&mut emod, &zero, &x);
        let (_, e1) = eval(&mut emod, &ones, &x);
        prop_assert_eq!(&p0[..176], &p1[..176]);
        prop_assert_eq!(&p0[177..221], &p1[177..221]);
        prop_assert_eq!(&p0, &e0);
        // NN2's own |e_f| = |e_f,z|.
        let ef_z = (x[1][2] - x[3][2]) + 10.0 * (x[0][2] - x[2][2]);
        for k in 177..221 {
            let want = e0[k] - 0.01 * ef_z.abs() * 0.109 * 1.0;
            prop_assert!((e1[k] - want).abs() <= 1e-12 * (1.0 + want.abs()));
        }
    }
}

/// Sample k = 0 of the paper run: Theta = 0, eps_hat = 0, so u = -K e_f and
/// eps_hat' = eta_eps (|e_f|_1 + sigma eps_0) per block. The reference is
/// derived here from eqs. 32-34 at t = 0: x_d = 0.2, y_d = 0.2, xd_d = 0.2 pi / 10,
/// yd_d = 0, xdd_d = 0, ydd_d = -0.1 (2 pi / 10)^2; z_d = 0, zd_d = 2.6 pi / 241.
#[test]
fn first_sample_of_the_paper_run() {
    let w = 2.0 * PI / 10.0;
    let (x, y, xd, yd, xdd, ydd) = (0.2, 0.2, 0.1 * w, 0.0, 0.0, -0.1 * w * w);
    let gamma = f64::sqrt(x * x + y * y);
    let gammad = (x * xd + y * yd) / gamma;
    let psid = (x * yd - y * xd) / (gamma * gamma);
    let gammadd = (xd * xd + yd * yd + x * xdd + y * ydd - gammad * gammad) / gamma;
    let psidd = (x * ydd - y * xdd) / (gamma * gamma) - 2.0 * psid * gammad / gamma;
    let zd = 1.3 * 2.0 * PI / 241.0;
    let rq = [gamma, PI / 4.0, 0.0];
    let rqd = [gammad, psid, zd];
    let rqdd = [gammadd, psidd, 0.0];
    let q = [0.3, 0.7, 0.1];
    let qd = [0.0; 3];
    let ef: Vec<f64> = (0..3)
        .map(|i| (qd[i] - rqd[i]) + 10.0 * (q[i] - rq[i]))
        .collect();
    for v in PaperVariant::ALL {
        let mut c = paper::controller(v).unwrap();
        let mut st = vec![f64::NAN; c.state_len()];
        c.init_state(&mut st);
        let (u, r) = eval(&mut c, &st, &[q, qd, rq, rqd, rqdd]);
        for i in 0..3 {
            assert!(
                (u[i] + 100.0 * ef[i]).abs() < 1e-12,
                "{v}: u[{i}] = {}",
                u[i]
            );
        }
        if v.has_sliding() {
            let n = r.len();
            let (i1, i2) = if v.has_network() {
                (176, n - 1)
            } else {
                (0, 1)
            };
            let want1 = 0.5 * (ef[0].abs() + ef[1].abs() + 0.01 * 0.05);
            let want2 = 0.5 * (ef[2].abs() + 0.01 * 0.05);
            assert!(
                (r[i1] - want1).abs() < 1e-14 && (r[i2] - want2).abs() < 1e-14,
                "{v}"
            );
        }
    }
}
