//! Law checked: the Lyapunov identity of the paper's Theorem I, written out
//! correctly (docs/theory/controller.md). For the continuous-time closed
//! loop `M(q) qdd + h(q, qd) + G(q) = u` (cylindrical robot, paper
//! parameters, no friction) with the decentralized controller
//! (NN1 on gamma, psi; NN2 on z), state `(q, qd, Theta_hat, eps_hat)`, and
//!
//!   V = 1/2 e_f^T M e_f + sum_b [ 1/2 tr(Theta_tilde_b^T eta^-1 Theta_tilde_b)
//!                                + 1/2 eta_eps^-1 eps_tilde_b^2 ],
//!   Theta_tilde = Theta* - Theta_hat,  eps_tilde = eps_m - eps_hat,
//!
//! the derivative of V along the vector field equals, for ANY fixed Theta*,
//! eps_m (the cross term e_f^T Theta_tilde^T Y cancels exactly):
//!
//!   Vdot = -e_f^T K e_f + 1/2 e_f^T Mdot e_f + e_f^T (R - Theta*^T Y)
//!          - sum_b eps_m,b |e_f,b|_1
//!          + sum_b delta |e_f,b| tr(Theta_tilde_b^T Theta_hat_b)
//!          - sum_b sigma eps_tilde_b (eps_0 - eps_hat_b),
//!   R = M (-qdd_d + Lambda edot) - h - G.
//!
//! dV/dt is measured by a central finite difference along the vector field,
//! (V(x + s f, t + s) - V(x - s f, t - s)) / 2s, Richardson-extrapolated over
//! s = 1e-5 and s/2 (truncation O(s^4) on a function that is polynomial in
//! everything but the sinusoidal reference; rounding ~ 1e-16 |V| / s ~ 1e-10
//! relative). Tolerance: 1e-6 relative to the sum of the magnitudes of the
//! closed-form terms. States are drawn away from sgn switching
//! (|e_f,i|, |qd_i| >= 0.05).
//!
//! A second test flips the sign of the weight update and checks that the
//! identity then fails, by exactly the uncancelled cross term.

use adaptive_ctrl::paper::{self, NN1_JOINTS, NN2_JOINTS, PaperGains, PaperVariant};
use adaptive_ctrl::{
    Controller, Decentralized, Measurement, NetworkInput, NetworkSpec, NnAdaptive, Reference,
};
use faer::{Mat, MatMut, MatRef};
use proptest::prelude::*;
use rbf_net::{Basis, GradientLaw, LearningLaw, LearningRate, RbfError, SeparableGaussian};
use robot_model::{CylindricalParams, CylindricalRobot, DynamicsWorkspace, RobotDynamics};

const N: usize = 3;
const TOL: f64 = 1e-6;
const BLOCKS: [&[usize]; 2] = [&NN1_JOINTS, &NN2_JOINTS];

/// Deterministic generator for the large random arrays (Theta*, Theta_hat).
struct SplitMix(u64);
impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// Smooth reference q_d,i(t) = a_i + b_i sin(w_i t + p_i) and its first three derivatives.
#[derive(Clone, Copy, Debug)]
struct Sinusoid {
    a: [f64; N],
    b: [f64; N],
    w: [f64; N],
    p: [f64; N],
}
impl Sinusoid {
    /// (q_d, qd_d, qdd_d) at t.
    fn eval(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let mut q = [0.0; N];
        let mut qd = [0.0; N];
        let mut qdd = [0.0; N];
        for i in 0..N {
            let (s, c) = (self.w[i] * t + self.p[i]).sin_cos();
            q[i] = self.a[i] + self.b[i] * s;
            qd[i] = self.b[i] * self.w[i] * c;
            qdd[i] = -self.b[i] * self.w[i] * self.w[i] * s;
        }
        (q, qd, qdd)
    }
}

/// The closed-loop system: plant + controller + the fixed "ideal" parameters.
struct Loop<C> {
    robot: CylindricalRobot,
    ws: DynamicsWorkspace,
    ctrl: Decentralized<C>,
    reference: Sinusoid,
    gains: PaperGains,
    /// Theta*_b (column-major, n_basis_b x n_out_b) and eps_m,b per block.
    theta_star: [Vec<f64>; 2],
    eps_m: [f64; 2],
    bases: [SeparableGaussian; 2],
}

/// Full state x = [q (3), qd (3), controller state].
impl<C: adaptive_ctrl::JointController> Loop<C> {
    fn n_state(&self) -> usize {
        2 * N + self.ctrl.state_len()
    }

    /// f(x, t) into `out`.
    fn rhs(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        let (q, rest) = x.split_at(N);
        let (qd, s) = rest.split_at(N);
        let (rq, rqd, rqdd) = self.reference.eval(t);
        let mut u = [0.0; N];
        let (out_q, rest) = out.split_at_mut(N);
        let (out_qd, out_s) = rest.split_at_mut(N);
        self.ctrl.evaluate(
            t,
            Measurement { q, qd },
            Reference {
                q: &rq,
                qd: &rqd,
                qdd: &rqdd,
            },
            s,
            &mut u,
            out_s,
        );
        out_q.copy_from_slice(qd);
        self.robot.forward_dynamics(q, qd, &u, &mut self.ws, out_qd);
    }

    fn mass(&self, q: &[f64]) -> Mat<f64> {
        let mut m = Mat::<f64>::zeros(N, N);
        self.robot.mass_matrix(q, m.as_mut());
        m
    }

    fn e_f(&self, t: f64, q: &[f64], qd: &[f64]) -> ([f64; N], [f64; N]) {
        let (rq, rqd, _) = self.reference.eval(t);
        let mut ef = [0.0; N];
        let mut edot = [0.0; N];
        for i in 0..N {
            edot[i] = qd[i] - rqd[i];
            ef[i] = edot[i] + self.gains.lambda * (q[i] - rq[i]);
        }
        (ef, edot)
    }

    /// Controller-state slices of block b: (Theta_hat_b, eps_hat_b).
    fn block<'a>(&self, b: usize, s: &'a [f64]) -> (&'a [f64], f64) {
        let r = self.ctrl.part_state_range(b);
        let st = &s[r];
        let nw = self.theta_star[b].len();
        (&st[..nw], st[nw])
    }

    fn lyapunov(&self, t: f64, x: &[f64]) -> f64 {
        let (q, rest) = x.split_at(N);
        let (qd, s) = rest.split_at(N);
        let (ef, _) = self.e_f(t, q, qd);
        let m = self.mass(q);
        let mut v = 0.0;
        for i in 0..N {
            for j in 0..N {
                v += 0.5 * ef[i] * m[(i, j)] * ef[j];
            }
        }
        for b in 0..2 {
            let (th, eps) = self.block(b, s);
            let tt: f64 = self.theta_star[b]
                .iter()
                .zip(th)
                .map(|(a, h)| (a - h) * (a - h))
                .sum();
            v += 0.5 * tt / self.gains.eta;
            let et = self.eps_m[b] - eps;
            v += 0.5 * et * et / self.gains.eta_eps;
        }
        v
    }

    /// Basis vector of block b, with the input built here (independently of
    /// the controller): [q_d, qd_d, qdd_d, sgn(qd)] of the block's joints.
    fn y(&self, b: usize, t: f64, qd: &[f64]) -> Vec<f64> {
        let (rq, rqd, rqdd) = self.reference.eval(t);
        let joints = BLOCKS[b];
        let mut x = Vec::new();
        x.extend(joints.iter().map(|&j| rq[j]));
        x.extend(joints.iter().map(|&j| rqd[j]));
        x.extend(joints.iter().map(|&j| rqdd[j]));
        x.extend(joints.iter().map(|&j| qd[j].signum()));
        let mut y = vec![0.0; self.bases[b].n_basis()];
        self.bases[b].eval(&x, &mut y);
        y
    }

    /// The closed form of Vdot: (value, scale = sum of term magnitudes,
    /// cross = sum_b e_f,b^T Theta_tilde_b^T Y_b, emod = sum_b delta |e_f,b| tr(...)).
    fn vdot_closed_form(&self, t: f64, x: &[f64]) -> (f64, f64, f64, f64) {
        let (q, rest) = x.split_at(N);
        let (qd, s) = rest.split_at(N);
        let (ef, edot) = self.e_f(t, q, qd);
        let (_, _, rqdd) = self.reference.eval(t);
        let m = self.mass(q);
        // Mdot by a central difference along qd (M is quadratic in q here, so exact up to rounding).
        let hm = 1e-4;
        let qp: Vec<f64> = (0..N).map(|i| q[i] + hm * qd[i]).collect();
        let qm: Vec<f64> = (0..N).map(|i| q[i] - hm * qd[i]).collect();
        let (mp, mm) = (self.mass(&qp), self.mass(&qm));
        let mut h = [0.0; N];
        let mut g = [0.0; N];
        self.robot.h(q, qd, &mut h);
        self.robot.gravity(q, &mut g);
        // R = M(-qdd_d + Lambda edot) - h - G.
        let mut r = [0.0; N];
        for i in 0..N {
            for j in 0..N {
                r[i] += m[(i, j)] * (-rqdd[j] + self.gains.lambda * edot[j]);
            }
            r[i] -= h[i] + g[i];
        }
        let mut terms = Vec::new();
        let (mut kterm, mut mdot_term, mut ef_r) = (0.0, 0.0, 0.0);
        for i in 0..N {
            kterm -= self.gains.k * ef[i] * ef[i];
            ef_r += ef[i] * r[i];
            for j in 0..N {
                mdot_term += 0.5 * ef[i] * (mp[(i, j)] - mm[(i, j)]) / (2.0 * hm) * ef[j];
            }
        }
        terms.extend([kterm, mdot_term, ef_r]);
        let (mut cross, mut emod_total) = (0.0, 0.0);
        for (b, joints) in BLOCKS.iter().enumerate() {
            let (th, eps) = self.block(b, s);
            let y = self.y(b, t, qd);
            let nb = y.len();
            let star = MatRef::from_column_major_slice(&self.theta_star[b], nb, joints.len());
            let hat = MatRef::from_column_major_slice(th, nb, joints.len());
            let (mut star_y, mut tilde_y, mut tr, mut l1, mut l2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (o, &j) in joints.iter().enumerate() {
                l1 += ef[j].abs();
                l2 += ef[j] * ef[j];
                for k in 0..nb {
                    star_y += ef[j] * star[(k, o)] * y[k];
                    tilde_y += ef[j] * (star[(k, o)] - hat[(k, o)]) * y[k];
                    tr += (star[(k, o)] - hat[(k, o)]) * hat[(k, o)];
                }
            }
            let et = self.eps_m[b] - eps;
            let emod = self.gains.delta * l2.sqrt() * tr;
            cross += tilde_y;
            emod_total += emod;
            terms.extend([
                -star_y,
                -self.eps_m[b] * l1,
                emod,
                -self.gains.sigma * et * (self.gains.eps_0 - eps),
            ]);
        }
        let value = terms.iter().sum();
        let scale = terms.iter().map(|v: &f64| v.abs()).sum();
        (value, scale, cross, emod_total)
    }

    /// dV/dt by Richardson-extrapolated central differences along f.
    fn vdot_fd(&mut self, t: f64, x: &[f64]) -> f64 {
        let mut f = vec![0.0; self.n_state()];
        self.rhs(t, x, &mut f);
        let d = |lp: &Self, s: f64| {
            let xp: Vec<f64> = x.iter().zip(&f).map(|(a, b)| a + s * b).collect();
            let xm: Vec<f64> = x.iter().zip(&f).map(|(a, b)| a - s * b).collect();
            (lp.lyapunov(t + s, &xp) - lp.lyapunov(t - s, &xm)) / (2.0 * s)
        };
        let s = 1e-5;
        let (d1, d2) = (d(self, s), d(self, s / 2.0));
        (4.0 * d2 - d1) / 3.0
    }
}

/// Everything random about one test case.
#[derive(Clone, Debug)]
struct Case {
    gains: PaperGains,
    reference: Sinusoid,
    t: f64,
    q: [f64; N],
    qd: [f64; N],
    seed: u64,
}

fn gains_strategy(random: bool) -> BoxedStrategy<PaperGains> {
    if !random {
        return Just(PaperGains::PAPER).boxed();
    }
    (
        0.01f64..1.0,
        0.001f64..0.2,
        0.001f64..0.2,
        0.1f64..2.0,
        0.0f64..0.5,
        1.0f64..20.0,
        20.0f64..200.0,
    )
        .prop_map(
            |(eta, delta, sigma, eta_eps, eps_0, lambda, k)| PaperGains {
                eta,
                delta,
                sigma,
                eta_eps,
                eps_0,
                lambda,
                k,
                ..PaperGains::PAPER
            },
        )
        .boxed()
}

fn case_strategy(random_gains: bool) -> impl Strategy<Value = Case> {
    let sinus = (
        prop::array::uniform3(-0.5f64..0.5),
        prop::array::uniform3(0.0f64..0.3),
        prop::array::uniform3(0.1f64..3.0),
        prop::array::uniform3(0.0f64..6.3),
    )
        .prop_map(|(a, b, w, p)| Sinusoid {
            a: [0.25 + 0.1 * a[0], 0.5 + a[1], a[2]],
            b,
            w,
            p,
        });
    let speed = (0.05f64..1.5, any::<bool>()).prop_map(|(m, s)| if s { m } else { -m });
    (
        gains_strategy(random_gains),
        sinus,
        0.0f64..20.0,
        (0.12f64..0.4, -1.0f64..1.5, -1.3f64..1.3),
        prop::array::uniform3(speed),
        any::<u64>(),
    )
        .prop_map(|(gains, reference, t, (g, p, z), qd, seed)| Case {
            gains,
            reference,
            t,
            q: [g, p, z],
            qd,
            seed,
        })
}

fn n_basis(b: usize) -> usize {
    11 * 4 * BLOCKS[b].len()
}

/// Build the loop and the state for a case; `theta_star_aligned` makes
/// Theta*_b = Theta_hat_b + Y_b e_f,b^T (a clear cross term, for the flip test).
fn setup<C: adaptive_ctrl::JointController>(
    case: &Case,
    ctrl: Decentralized<C>,
    theta_star_aligned: bool,
) -> Option<(Loop<C>, Vec<f64>)> {
    let robot = CylindricalRobot::new(CylindricalParams::paper()).expect("paper params are valid");
    let mut rng = SplitMix(case.seed);
    let mut lp = Loop {
        robot,
        ws: DynamicsWorkspace::new(N),
        ctrl,
        reference: case.reference,
        gains: case.gains,
        theta_star: [vec![0.0; n_basis(0) * 2], vec![0.0; n_basis(1)]],
        eps_m: [rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0)],
        bases: [paper::basis(8).unwrap(), paper::basis(4).unwrap()],
    };
    let mut x = vec![0.0; lp.n_state()];
    x[..N].copy_from_slice(&case.q);
    x[N..2 * N].copy_from_slice(&case.qd);
    // Random adaptive state: Theta_hat in [-1, 1], eps_hat in [0, 1].
    for b in 0..2 {
        let r = lp.ctrl.part_state_range(b);
        let nw = lp.theta_star[b].len();
        let st = &mut x[2 * N..][r];
        for v in &mut st[..nw] {
            *v = rng.uniform(-1.0, 1.0);
        }
        st[nw] = rng.uniform(0.0, 1.0);
    }
    let (ef, _) = lp.e_f(case.t, &case.q, &case.qd);
    if ef.iter().any(|e| e.abs() < 0.05) {
        return None; // too close to sgn switching
    }
    for (b, joints) in BLOCKS.iter().enumerate() {
        let nb = n_basis(b);
        if theta_star_aligned {
            let y = lp.y(b, case.t, &case.qd);
            let th: Vec<f64> = lp.block(b, &x[2 * N..]).0.to_vec();
            for (o, &j) in joints.iter().enumerate() {
                for k in 0..nb {
                    lp.theta_star[b][o * nb + k] = th[o * nb + k] + y[k] * ef[j];
                }
            }
        } else {
            for v in &mut lp.theta_star[b] {
                *v = rng.uniform(-1.0, 1.0);
            }
        }
    }
    Some((lp, x))
}

fn check_identity(case: &Case) -> Result<(), TestCaseError> {
    let ctrl = paper::controller_with(PaperVariant::Nn, &case.gains).unwrap();
    let Some((mut lp, x)) = setup(case, ctrl, false) else {
        return Err(TestCaseError::reject("e_f too close to 0"));
    };
    let fd = lp.vdot_fd(case.t, &x);
    let (cf, scale, _, _) = lp.vdot_closed_form(case.t, &x);
    prop_assert!(
        (fd - cf).abs() <= TOL * scale,
        "Vdot FD {fd} vs closed form {cf} (scale {scale}, rel {})",
        (fd - cf).abs() / scale
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The paper's gains exactly.
    #[test]
    fn lyapunov_identity_paper_gains(case in case_strategy(false)) {
        check_identity(&case)?;
    }

    /// Random eta, delta > 0, sigma > 0, eta_eps, eps_0, Lambda, K.
    #[test]
    fn lyapunov_identity_random_gains(case in case_strategy(true)) {
        check_identity(&case)?;
    }
}

/// The weight law with its sign flipped (a deliberately wrong controller).
struct Flipped<L>(L);
impl<L: LearningLaw> LearningLaw for Flipped<L> {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        self.0.weight_rate(y, e_f, weights, out.as_mut());
        for j in 0..out.ncols() {
            for i in 0..out.nrows() {
                out[(i, j)] = -out[(i, j)];
            }
        }
    }
    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.0.check_dims(n_basis)
    }
}

fn flipped_controller(
    gains: &PaperGains,
) -> Decentralized<NnAdaptive<SeparableGaussian, Flipped<GradientLaw>>> {
    let make = |joints: &[usize]| {
        let spec = NetworkSpec {
            basis: paper::basis(4 * joints.len()).unwrap(),
            law: Flipped(
                GradientLaw::e_modification(LearningRate::Scalar(gains.eta), gains.delta).unwrap(),
            ),
            input: NetworkInput::Paper,
            theta_init: 0.0,
        };
        paper::part(joints, gains, true, Some(spec)).unwrap()
    };
    Decentralized::new(3, vec![make(&NN1_JOINTS), make(&NN2_JOINTS)]).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// With the update's sign flipped, the cross term no longer cancels:
    /// FD Vdot - closed form = 2 sum_b (e_f^T Theta_tilde^T Y - delta |e_f| tr(Theta_tilde^T Theta_hat)),
    /// far outside the tolerance.
    #[test]
    fn flipped_weight_update_breaks_identity(case in case_strategy(false)) {
        let ctrl = flipped_controller(&case.gains);
        let Some((mut lp, x)) = setup(&case, ctrl, true) else {
            return Err(TestCaseError::reject("e_f too close to 0"));
        };
        let fd = lp.vdot_fd(case.t, &x);
        let (cf, scale, cross, emod) = lp.vdot_closed_form(case.t, &x);
        let predicted = 2.0 * (cross - emod);
        prop_assert!(
            (fd - cf).abs() > 1e3 * TOL * scale,
            "flipped law still satisfies the identity: FD {fd}, closed form {cf}, scale {scale}"
        );
        prop_assert!(
            (fd - cf - predicted).abs() <= TOL * (scale + predicted.abs()),
            "mismatch is not the uncancelled cross term: {} vs {predicted}", fd - cf
        );
    }
}

/// The flip really changes the controller (guards the wrapper itself).
#[test]
fn flipped_law_negates_rate() {
    let gains = PaperGains::PAPER;
    let law = GradientLaw::e_modification(LearningRate::Scalar(gains.eta), gains.delta).unwrap();
    let flipped =
        Flipped(GradientLaw::e_modification(LearningRate::Scalar(gains.eta), gains.delta).unwrap());
    let y = [0.5, 0.25];
    let e_f = [1.0];
    let w = [0.1, -0.2];
    let mut a = [0.0; 2];
    let mut b = [0.0; 2];
    let wv = MatRef::from_column_major_slice(&w, 2, 1);
    law.weight_rate(
        &y,
        &e_f,
        wv,
        MatMut::from_column_major_slice_mut(&mut a, 2, 1),
    );
    flipped.weight_rate(
        &y,
        &e_f,
        wv,
        MatMut::from_column_major_slice_mut(&mut b, 2, 1),
    );
    assert!(a[0] != 0.0);
    assert_eq!(a.map(|v| -v), b);
}
