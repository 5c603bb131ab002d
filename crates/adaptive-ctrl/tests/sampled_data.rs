//! Law checked: the sampled-data stability limit of docs/theory/sampled-data.md.
//! The PD part of the controller (`pd` variant), sampled with period Ts and
//! held (zero-order hold) on the cylindrical robot, is stable iff
//! Ts K / I < 2 on the swing joint, I = I(gamma) = 0.0308333 kg m^2 at
//! gamma = 0.25 m (the path's worst case). Checked on the nonlinear plant
//! (RK4, 20 sub-steps per sample) near a constant reference, starting from a
//! 1e-6 rad swing error (e_f = 1e-5 rad/s): the swing filtered error
//! contracts by 100x for kappa = 1.9 and the paper's 10 kHz (kappa = 0.32), and
//! grows by 100x for kappa = 2.1 and the paper's gains at 1 kHz (kappa = 3.24).

use adaptive_ctrl::paper::{self, PaperGains, PaperVariant};
use adaptive_ctrl::{Controller, Measurement, Reference};
use robot_model::{CylindricalParams, CylindricalRobot, DynamicsWorkspace, RobotDynamics};

const I_MIN: f64 = 2.0 * 0.1 * 0.1 / 2.0 + 1.0 * 0.5 * 0.5 / 12.0; // m_B r_B^2/2 + m_R L^2/12

/// |e_f| of the swing joint after `n` samples of period `ts` with PD gain `k`
/// (the fast mode; the slow mode e' = -lambda e lies on e_f = 0).
fn swing_error_after(ts: f64, k: f64, n: usize) -> f64 {
    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let mut ws = DynamicsWorkspace::new(3);
    let gains = PaperGains {
        k,
        ..PaperGains::PAPER
    };
    let mut c = paper::controller_with(PaperVariant::Pd, &gains).unwrap();
    // Reference at rest. z sags under gravity (PD offset m_R g / K), which
    // does not couple into the swing joint.
    let (rq, rqd, rqdd) = ([0.25, 0.0, 0.0], [0.0; 3], [0.0; 3]);
    let mut q = [0.25, 1e-6, 0.0];
    let mut qd = [0.0; 3];
    let mut u = [0.0; 3];
    let sub = 20;
    let h = ts / sub as f64;
    let mut f = |q: &[f64; 3], qd: &[f64; 3], u: &[f64; 3]| {
        let mut a = [0.0; 3];
        robot.forward_dynamics(q, qd, u, &mut ws, &mut a);
        a
    };
    for _ in 0..n {
        c.evaluate(
            0.0,
            Measurement { q: &q, qd: &qd },
            Reference {
                q: &rq,
                qd: &rqd,
                qdd: &rqdd,
            },
            &[],
            &mut u,
            &mut [],
        );
        for _ in 0..sub {
            let add = |x: &[f64; 3], d: &[f64; 3], s: f64| {
                [x[0] + s * d[0], x[1] + s * d[1], x[2] + s * d[2]]
            };
            let k1v = qd;
            let k1a = f(&q, &qd, &u);
            let k2v = add(&qd, &k1a, h / 2.0);
            let k2a = f(&add(&q, &k1v, h / 2.0), &k2v, &u);
            let k3v = add(&qd, &k2a, h / 2.0);
            let k3a = f(&add(&q, &k2v, h / 2.0), &k3v, &u);
            let k4v = add(&qd, &k3a, h);
            let k4a = f(&add(&q, &k3v, h), &k4v, &u);
            for i in 0..3 {
                q[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
                qd[i] += h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
            }
        }
    }
    (qd[1] + PaperGains::PAPER.lambda * q[1]).abs()
}

#[test]
fn limit_is_ts_k_over_i_equal_two() {
    let k = 100.0;
    let ts_for = |kappa: f64| kappa * I_MIN / k;
    let stable = swing_error_after(ts_for(1.9), k, 200);
    let unstable = swing_error_after(ts_for(2.1), k, 200);
    assert!(stable < 1e-7, "kappa = 1.9 should contract: {stable}");
    assert!(unstable > 1e-3, "kappa = 2.1 should diverge: {unstable}");
}

#[test]
fn paper_gains_need_a_fast_loop() {
    let fast = swing_error_after(1e-4, 100.0, 2000); // 10 kHz, kappa = 0.32, 0.2 s
    let slow = swing_error_after(1e-3, 100.0, 200); // 1 kHz, kappa = 3.24, 0.2 s
    assert!(fast < 1e-7, "10 kHz: {fast}");
    assert!(slow > 1e-3, "1 kHz: {slow}");
}
