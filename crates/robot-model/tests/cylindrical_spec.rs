//! Law checked: the cylindrical robot reproduces the plant of
//! `docs/paper-scenario.md` ("The robot", paper eqs. 29-31, Table 1) at hand-computed
//! points. Every expected value below is derived by hand from the spec's
//! formulas with the Table 1 numbers (m_R = 1, m_B = 2, L = 0.5, r_B = 0.1,
//! g = 9.8), not taken from the code.

use faer::Mat;
use robot_model::{
    CylindricalParams, CylindricalRobot, DynamicsWorkspace, Kinematics, RobotDynamics,
    forward_dynamics_cholesky,
};

fn paper_robot() -> CylindricalRobot {
    CylindricalRobot::new(CylindricalParams::paper()).expect("paper parameters are valid")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn table_1_parameters() {
    let p = CylindricalParams::paper();
    assert_eq!((p.m_r, p.m_b, p.l, p.r_b, p.g), (1.0, 2.0, 0.5, 0.1, 9.8));
    assert_eq!(p.min_radius, 0.1);
    assert_eq!(p.reach_max, 1.0);
}

#[test]
fn mass_matrix_at_gamma_0_3() {
    // I(0.3) = 2*0.01/2 + 0.25/3 - 0.5*0.3 + 0.09 = 1/12 - 0.05 = 1/30.
    let robot = paper_robot();
    let mut m = Mat::<f64>::from_fn(3, 3, |_, _| 7.0);
    robot.mass_matrix(&[0.3, 0.7, 0.1], m.as_mut());
    let expected = [[1.0, 0.0, 0.0], [0.0, 1.0 / 30.0, 0.0], [0.0, 0.0, 1.0]];
    for (i, row) in expected.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            assert!(close(m[(i, j)], e, 1e-14), "M[{i},{j}] = {}", m[(i, j)]);
        }
    }
}

#[test]
fn mass_bounds_are_the_documented_ones() {
    // M_m = min(m_R, m_B r_B^2/2 + m_R L^2/12) = 0.01 + 1/48;
    // M_M = max(m_R, I(-1)) = 0.01 + 1/12 + 0.5 + 1.
    let (lo, hi) = paper_robot().mass_bounds();
    assert!(close(lo, 0.01 + 1.0 / 48.0, 1e-14), "{lo}");
    assert!(close(hi, 0.01 + 1.0 / 12.0 + 1.5, 1e-14), "{hi}");
}

#[test]
fn diagonal_mass_bounds_are_the_documented_ones() {
    // [m_R, I(L/2), m_R] = [1, 0.01 + 1/48, 1] (`docs/paper-scenario.md` values).
    let mut d = [0.0; 3];
    paper_robot().mass_diagonal_lower_bounds(&mut d);
    assert_eq!(d[0], 1.0);
    assert!(close(d[1], 0.01 + 1.0 / 48.0, 1e-14), "{}", d[1]);
    assert_eq!(d[2], 1.0);
}

#[test]
fn coriolis_and_gravity_at_a_hand_point() {
    // gamma = 0.3, gammad = 1, psid = 2:
    // h_0 = (0.5*0.5 - 0.3) * 4 = -0.2, h_1 = (0.6 - 0.5) * 1 * 2 = 0.2, h_2 = 0.
    let robot = paper_robot();
    let q = [0.3, 0.7, 0.1];
    let qd = [1.0, 2.0, -0.4];
    let mut h = [9.0; 3];
    robot.h(&q, &qd, &mut h);
    assert!(
        close(h[0], -0.2, 1e-14) && close(h[1], 0.2, 1e-14) && h[2] == 0.0,
        "{h:?}"
    );
    let mut g = [9.0; 3];
    robot.gravity(&q, &mut g);
    assert_eq!(g, [0.0, 0.0, 9.8]);
    // T = 1/2*1 + 1/2*(1/30)*4 + 1/2*0.16 = 0.5 + 1/15 + 0.08; V = 9.8 * 0.1.
    assert!(close(
        robot.kinetic_energy(&q, &qd),
        0.58 + 1.0 / 15.0,
        1e-14
    ));
    assert!(close(robot.potential_energy(&q), 0.98, 1e-14));
}

#[test]
fn forward_dynamics_at_a_hand_point() {
    // With u = 0 at the point above: qdd = [0.2 / 1, -0.2 / (1/30), -9.8] = [0.2, -6, -9.8].
    let robot = paper_robot();
    let mut ws = DynamicsWorkspace::new(3);
    let (q, qd, u) = ([0.3, 0.7, 0.1], [1.0, 2.0, -0.4], [0.0; 3]);
    let expected = [0.2, -6.0, -9.8];
    let mut qdd = [0.0; 3];
    robot.forward_dynamics(&q, &qd, &u, &mut ws, &mut qdd);
    let mut qdd_chol = [0.0; 3];
    forward_dynamics_cholesky(&robot, &q, &qd, &u, &mut ws, &mut qdd_chol);
    for i in 0..3 {
        assert!(close(qdd[i], expected[i], 1e-13), "closed form {qdd:?}");
        assert!(
            close(qdd_chol[i], expected[i], 1e-13),
            "cholesky {qdd_chol:?}"
        );
    }
    // The paper's initial state at rest: only gravity acts.
    robot.forward_dynamics(&[0.3, 0.7, 0.1], &[0.0; 3], &[0.0; 3], &mut ws, &mut qdd);
    assert_eq!(qdd, [0.0, 0.0, -9.8]);
}

#[test]
fn reference_starts_where_the_spec_says() {
    // `docs/paper-scenario.md`: at t = 0 the path point is (0.2, 0.2, 0), and the
    // reference starts at gamma_d = 0.2828 (= sqrt(0.08)), psi_d = pi/4, z_d = 0.
    // Rates: pd = (0.2 pi / 10, 0, 2.6 pi / 241), so by the spec's formulas
    // gammad = 0.2 xd / gamma, psid = -0.2 xd / 0.08.
    let robot = paper_robot();
    let w = 2.0 * std::f64::consts::PI / 10.0;
    let p = [0.2, 0.2, 0.0];
    let pd = [0.1 * w, 0.0, 1.3 * 2.0 * std::f64::consts::PI / 241.0];
    let pdd = [0.0, -0.1 * w * w, 0.0];
    let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    robot
        .inverse_kinematics(&p, &pd, &pdd, &mut q, &mut qd, &mut qdd)
        .expect("the path start is reachable");
    assert!(close(q[0], 0.08f64.sqrt(), 1e-15) && (q[0] - 0.2828).abs() < 1e-4);
    assert!(close(q[1], std::f64::consts::FRAC_PI_4, 1e-15));
    assert_eq!(q[2], 0.0);
    assert!(close(qd[0], 0.2 * pd[0] / 0.08f64.sqrt(), 1e-14));
    assert!(close(qd[1], -0.2 * pd[0] / 0.08, 1e-14));
    assert_eq!(qd[2], pd[2]);
    assert_eq!(qdd[2], 0.0);
}
