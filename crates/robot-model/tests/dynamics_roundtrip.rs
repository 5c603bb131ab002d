//! Laws checked: forward dynamics inverts inverse dynamics
//! (`FD(q, qd, ID(q, qd, qdd)) = qdd`, 1e-12 relative to the size of the
//! terms involved, `|qdd| + (|h| + |G|) / M_m`), for the closed forms and for
//! the generic Cholesky path (`forward_dynamics_cholesky`,
//! `inverse_dynamics_generic`), both robots; the cylinder's closed forms
//! equal the generic paths; a reused workspace gives bit-identical results
//! (no state leaks between calls); and the documented failure mode: a mass
//! matrix that is not positive definite, or a workspace of the wrong size,
//! yields NaN instead of a panic.

mod common;

use common::*;
use faer::MatMut;
use proptest::prelude::*;
use robot_model::{
    DynamicsWorkspace, Joint, ModelError, RobotDynamics, forward_dynamics_cholesky,
    inverse_dynamics_generic,
};

fn scale<R: RobotDynamics>(robot: &R, q: &[f64], qd: &[f64], qdd: &[f64]) -> f64 {
    let n = robot.dof();
    let (mut h, mut g) = (vec![0.0; n], vec![0.0; n]);
    robot.h(q, qd, &mut h);
    robot.gravity(q, &mut g);
    norm_inf(qdd) + (norm_inf(&h) + norm_inf(&g)) / robot.mass_bounds().0
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) -> Result<(), TestCaseError> {
    for i in 0..a.len() {
        prop_assert!(
            (a[i] - b[i]).abs() <= tol,
            "{}: {:?} vs {:?} (tol {})",
            what,
            a,
            b,
            tol
        );
    }
    Ok(())
}

fn check_roundtrip<R: RobotDynamics>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(), TestCaseError> {
    let n = robot.dof();
    let mut ws = DynamicsWorkspace::for_robot(robot);
    let tol = 1e-12 * scale(robot, q, qd, qdd);
    let (mut u, mut back) = (vec![0.0; n], vec![0.0; n]);
    // Trait methods (closed forms where the robot overrides them).
    robot.inverse_dynamics(q, qd, qdd, &mut ws, &mut u);
    robot.forward_dynamics(q, qd, &u, &mut ws, &mut back);
    assert_close(&back, qdd, tol, "trait forward(inverse)")?;
    // Generic paths.
    let (mut u_gen, mut back_gen) = (vec![0.0; n], vec![0.0; n]);
    inverse_dynamics_generic(robot, q, qd, qdd, &mut ws, &mut u_gen);
    forward_dynamics_cholesky(robot, q, qd, &u_gen, &mut ws, &mut back_gen);
    assert_close(&back_gen, qdd, tol, "cholesky forward(generic inverse)")?;
    // Closed form equals generic: torques, and accelerations for one torque.
    let u_scale = norm_inf(&u_gen) + 1.0;
    assert_close(
        &u,
        &u_gen,
        1e-13 * u_scale,
        "closed-form vs generic inverse",
    )?;
    let mut a = vec![0.0; n];
    robot.forward_dynamics(q, qd, &u_gen, &mut ws, &mut a);
    assert_close(&a, &back_gen, tol, "closed-form vs cholesky forward")?;
    // Reusing the workspace is deterministic to the bit.
    let mut again = vec![0.0; n];
    forward_dynamics_cholesky(robot, q, qd, &u_gen, &mut ws, &mut again);
    prop_assert_eq!(
        again.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        back_gen.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cylinder_inverse_then_forward(robot in cylinder(), q in cyl_q(), qd in vec3(5.0), qdd in vec3(20.0)) {
        check_roundtrip(&robot, &q, &qd, &qdd)?;
    }

    #[test]
    fn two_link_inverse_then_forward(robot in two_link(), q in vec2(7.0), qd in vec2(5.0), qdd in vec2(20.0)) {
        check_roundtrip(&robot, &q, &qd, &qdd)?;
    }
}

/// A 2-joint "robot" whose mass matrix is indefinite (a broken model).
struct Indefinite;

static INDEFINITE_JOINTS: [Joint; 2] = [Joint::revolute("a"), Joint::revolute("b")];

impl RobotDynamics for Indefinite {
    fn joints(&self) -> &[Joint] {
        &INDEFINITE_JOINTS
    }
    fn mass_matrix(&self, _q: &[f64], mut out: MatMut<'_, f64>) {
        out[(0, 0)] = 1.0;
        out[(0, 1)] = 0.0;
        out[(1, 0)] = 0.0;
        out[(1, 1)] = -1.0;
    }
    fn coriolis_matrix(&self, _q: &[f64], _qd: &[f64], mut out: MatMut<'_, f64>) {
        out.fill(0.0);
    }
    fn gravity(&self, _q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn potential_energy(&self, _q: &[f64]) -> f64 {
        0.0
    }
    fn mass_bounds(&self) -> (f64, f64) {
        (1.0, 1.0)
    }
}

#[test]
fn not_positive_definite_gives_nan_not_panic() {
    let mut ws = DynamicsWorkspace::new(2);
    let mut qdd = [0.0; 2];
    Indefinite.forward_dynamics(&[0.0; 2], &[0.0; 2], &[1.0, 1.0], &mut ws, &mut qdd);
    assert!(qdd.iter().all(|x| x.is_nan()), "{qdd:?}");
    // The workspace still works afterwards for a valid robot.
    let arm = robot_model::TwoLinkPlanar::new(Default::default(), robot_model::Elbow::Up).unwrap();
    arm.forward_dynamics(&[0.1, 0.2], &[0.0; 2], &[0.0; 2], &mut ws, &mut qdd);
    assert!(qdd.iter().all(|x| x.is_finite()), "{qdd:?}");
}

#[test]
fn wrong_workspace_size_gives_nan_and_a_typed_check() {
    let arm = robot_model::TwoLinkPlanar::new(Default::default(), robot_model::Elbow::Up).unwrap();
    let mut ws = DynamicsWorkspace::new(3);
    assert_eq!(ws.dof(), 3);
    assert_eq!(
        ws.check_dof(arm.dof()),
        Err(ModelError::DimensionMismatch {
            what: "workspace dof",
            expected: 2,
            got: 3
        })
    );
    assert_eq!(DynamicsWorkspace::for_robot(&arm).check_dof(2), Ok(()));
    let mut out = [0.0; 2];
    arm.forward_dynamics(&[0.1, 0.2], &[0.0; 2], &[0.0; 2], &mut ws, &mut out);
    assert!(out.iter().all(|x| x.is_nan()), "{out:?}");
    out = [0.0; 2];
    arm.inverse_dynamics(&[0.1, 0.2], &[0.0; 2], &[0.0; 2], &mut ws, &mut out);
    assert!(out.iter().all(|x| x.is_nan()), "{out:?}");
}

/// The robots and the workspace can move to (and be shared with) worker
/// threads, e.g. for parallel scenario sweeps; `dof()` resolves on the
/// concrete types although both traits are in scope.
#[test]
fn types_are_send_sync_and_dof_is_unambiguous() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<robot_model::CylindricalRobot>();
    send_sync::<robot_model::TwoLinkPlanar>();
    send_sync::<DynamicsWorkspace>();
    send_sync::<ModelError>();
    use robot_model::Kinematics as _;
    let cyl = robot_model::CylindricalRobot::new(Default::default()).unwrap();
    let arm =
        robot_model::TwoLinkPlanar::new(Default::default(), robot_model::Elbow::Down).unwrap();
    assert_eq!((cyl.dof(), arm.dof()), (3, 2));
    assert_eq!((cyl.task_dim(), arm.task_dim()), (3, 2));
}
