//! Laws checked, for both robots over bounded random inputs:
//! FK(IK(p)) = p; IK(FK(q)) = q on the admitted branch (cylinder:
//! gamma >= min_radius, psi in (-pi, pi); two-link: the robot's elbow sign,
//! q1 in (-pi, pi]); the analytic Jacobian equals central finite differences
//! of FK (step 1e-6, tol 1e-7 (1 + |J|)); the analytic IK rates equal finite
//! differences of IK along a smooth task-space curve
//! p(t) = p0 + v t + a t^2 / 2 (qd = d/dt q(p(t)) and qdd = d/dt qd(p(t)),
//! central differences with step 1e-5, tol 1e-6 (1 + |qd| + |qdd|), the
//! truncation being O(1e-10 |q'''|)).

mod common;

use common::*;
use faer::Mat;
use proptest::prelude::*;
use robot_model::{CylindricalRobot, Elbow, Kinematics, TwoLinkPlanar};

fn ik<K: Kinematics>(
    robot: &K,
    p: &[f64],
    pd: &[f64],
    pdd: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = robot.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    robot
        .inverse_kinematics(p, pd, pdd, &mut q, &mut qd, &mut qdd)
        .expect("test point is admitted");
    (q, qd, qdd)
}

fn fk<K: Kinematics>(robot: &K, q: &[f64]) -> Vec<f64> {
    let mut p = vec![0.0; robot.task_dim()];
    robot.forward_kinematics(q, &mut p);
    p
}

/// A joint-position difference, wrapped into (-pi, pi] when joint `i` is angular.
fn angle_diff(angular: &[bool], i: usize, d: f64) -> f64 {
    if angular[i] { wrap(d) } else { d }
}

fn check_jacobian<K: Kinematics>(robot: &K, q: &[f64]) -> Result<(), TestCaseError> {
    let (m, n) = (robot.task_dim(), robot.dof());
    let mut j = Mat::<f64>::zeros(m, n);
    robot.jacobian(q, j.as_mut());
    let step = 1e-6;
    let tol = 1e-7 * (1.0 + mat_norm_max(&j));
    for k in 0..n {
        let (mut a, mut b) = (q.to_vec(), q.to_vec());
        a[k] += step;
        b[k] -= step;
        let (pa, pb) = (fk(robot, &a), fk(robot, &b));
        for i in 0..m {
            let fd = (pa[i] - pb[i]) / (2.0 * step);
            prop_assert!(
                (fd - j[(i, k)]).abs() <= tol,
                "J[{},{}] = {} vs FD {}",
                i,
                k,
                j[(i, k)],
                fd
            );
        }
    }
    Ok(())
}

fn check_rates<K: Kinematics>(
    robot: &K,
    angular: &[bool],
    p0: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<(), TestCaseError> {
    let h = 1e-5;
    let at = |t: f64| -> (Vec<f64>, Vec<f64>) {
        let p = (0..p0.len())
            .map(|i| p0[i] + v[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let pd = (0..p0.len()).map(|i| v[i] + a[i] * t).collect();
        (p, pd)
    };
    let (q0, qd0, qdd0) = ik(robot, p0, v, a);
    let (pp, pdp) = at(h);
    let (pm, pdm) = at(-h);
    let (qp, qdp, _) = ik(robot, &pp, &pdp, a);
    let (qm, qdm, _) = ik(robot, &pm, &pdm, a);
    let tol = 1e-6 * (1.0 + norm_inf(&qd0) + norm_inf(&qdd0));
    for i in 0..robot.dof() {
        let qd_fd = angle_diff(angular, i, qp[i] - qm[i]) / (2.0 * h);
        let qdd_fd = (qdp[i] - qdm[i]) / (2.0 * h);
        prop_assert!(
            (qd_fd - qd0[i]).abs() <= tol,
            "qd[{}] = {} vs FD {} at q {:?}",
            i,
            qd0[i],
            qd_fd,
            q0
        );
        prop_assert!(
            (qdd_fd - qdd0[i]).abs() <= tol,
            "qdd[{}] = {} vs FD {} at q {:?}",
            i,
            qdd0[i],
            qdd_fd,
            q0
        );
    }
    Ok(())
}

/// A two-link configuration on the robot's branch, away from singularity.
fn branch_q(robot: &TwoLinkPlanar, q1: f64, q2_abs: f64) -> [f64; 2] {
    match robot.elbow() {
        Elbow::Down => [q1, q2_abs],
        Elbow::Up => [q1, -q2_abs],
    }
}

fn cyl_point() -> impl Strategy<Value = [f64; 3]> {
    (0.11..1.5f64, -ANG..ANG, -2.0..2.0f64).prop_map(|(r, th, z)| [r * th.cos(), r * th.sin(), z])
}

/// Angles strictly inside (-pi, pi), where the principal branch is continuous.
const ANG: f64 = std::f64::consts::PI - 1e-3;
const CYL_ANGULAR: [bool; 3] = [false, true, false];
const ARM_ANGULAR: [bool; 2] = [true, true];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cylinder_fk_of_ik_is_identity(robot in cylinder(), p in cyl_point()) {
        let (q, _, _) = ik(&robot, &p, &[0.0; 3], &[0.0; 3]);
        let back = fk(&robot, &q);
        for i in 0..3 {
            prop_assert!((back[i] - p[i]).abs() <= 1e-14 * (1.0 + p[i].abs()), "{:?} vs {:?}", back, p);
        }
        prop_assert!(q[0] >= robot.params().min_radius);
    }

    #[test]
    fn cylinder_ik_of_fk_is_identity(
        robot in cylinder(), gamma in 0.11..1.5f64, psi in -ANG..ANG, z in -2.0..2.0f64
    ) {
        let q = [gamma, psi, z];
        let (back, _, _) = ik(&robot, &fk(&robot, &q), &[0.0; 3], &[0.0; 3]);
        for i in 0..3 {
            prop_assert!((back[i] - q[i]).abs() <= 1e-13 * (1.0 + q[i].abs()), "{:?} vs {:?}", back, q);
        }
    }

    #[test]
    fn cylinder_jacobian_matches_finite_differences(robot in cylinder(), q in cyl_q()) {
        check_jacobian(&robot, &q)?;
    }

    #[test]
    fn cylinder_ik_rates_match_finite_differences(
        robot in cylinder(),
        r in 0.15..1.5f64, th in -ANG..ANG, z in -2.0..2.0f64,
        v in vec3(1.0), a in vec3(3.0)
    ) {
        let p0 = [r * th.cos(), r * th.sin(), z];
        check_rates(&robot, &CYL_ANGULAR, &p0, &v, &a)?;
    }

    #[test]
    fn two_link_ik_of_fk_is_identity(robot in two_link(), q1 in -ANG..ANG, q2 in 0.05..3.09f64) {
        let q = branch_q(&robot, q1, q2);
        let (back, _, _) = ik(&robot, &fk(&robot, &q), &[0.0; 2], &[0.0; 2]);
        for i in 0..2 {
            prop_assert!(wrap(back[i] - q[i]).abs() <= 1e-10, "{:?} vs {:?}", back, q);
        }
    }

    #[test]
    fn two_link_fk_of_ik_is_identity(robot in two_link(), q1 in -ANG..ANG, q2 in 0.05..3.09f64) {
        // Reachable points, generated as FK of a configuration on either branch.
        let p = fk(&robot, &[q1, q2]);
        let (q, _, _) = ik(&robot, &p, &[0.0; 2], &[0.0; 2]);
        let back = fk(&robot, &q);
        let reach = robot.params().l1 + robot.params().l2;
        for i in 0..2 {
            prop_assert!((back[i] - p[i]).abs() <= 1e-13 * reach, "{:?} vs {:?}", back, p);
        }
        // The admitted branch is the robot's elbow.
        match robot.elbow() {
            Elbow::Down => prop_assert!(q[1] > 0.0),
            Elbow::Up => prop_assert!(q[1] < 0.0),
        }
    }

    #[test]
    fn two_link_jacobian_matches_finite_differences(robot in two_link(), q in vec2(7.0)) {
        check_jacobian(&robot, &q)?;
    }

    #[test]
    fn two_link_ik_rates_match_finite_differences(
        robot in two_link(), q1 in -ANG..ANG, q2 in 0.2..2.94f64,
        v in vec2(1.0), a in vec2(1.0)
    ) {
        let p0 = fk(&robot, &branch_q(&robot, q1, q2));
        let lmin = robot.params().l1.min(robot.params().l2);
        let v = [v[0] * lmin, v[1] * lmin];
        let a = [a[0] * lmin, a[1] * lmin];
        check_rates(&robot, &ARM_ANGULAR, &p0, &v, &a)?;
    }
}

/// The analytic IK rates agree with the Jacobian: J qd = pd, and
/// J qdd + Jdot qd = pdd with Jdot qd from finite differences of J.
#[test]
fn ik_rates_are_consistent_with_the_jacobian() {
    let cyl = CylindricalRobot::new(Default::default()).unwrap();
    let arm = TwoLinkPlanar::new(Default::default(), Elbow::Up).unwrap();
    fn consistent<K: Kinematics>(robot: &K, p: &[f64], pd: &[f64], pdd: &[f64]) {
        let (m, n) = (robot.task_dim(), robot.dof());
        let (q, qd, qdd) = ik(robot, p, pd, pdd);
        let mut j = Mat::<f64>::zeros(m, n);
        robot.jacobian(&q, j.as_mut());
        let h = 1e-6;
        let (mut jp, mut jm) = (Mat::<f64>::zeros(m, n), Mat::<f64>::zeros(m, n));
        let qp: Vec<f64> = (0..n).map(|k| q[k] + h * qd[k]).collect();
        let qm: Vec<f64> = (0..n).map(|k| q[k] - h * qd[k]).collect();
        robot.jacobian(&qp, jp.as_mut());
        robot.jacobian(&qm, jm.as_mut());
        for i in 0..m {
            let jqd: f64 = (0..n).map(|k| j[(i, k)] * qd[k]).sum();
            let jdot_qd: f64 = (0..n)
                .map(|k| (jp[(i, k)] - jm[(i, k)]) / (2.0 * h) * qd[k])
                .sum();
            let jqdd: f64 = (0..n).map(|k| j[(i, k)] * qdd[k]).sum();
            assert!(
                (jqd - pd[i]).abs() < 1e-12,
                "row {i}: J qd = {jqd} vs pd {}",
                pd[i]
            );
            assert!(
                (jqdd + jdot_qd - pdd[i]).abs() < 1e-7,
                "row {i}: {} vs pdd {}",
                jqdd + jdot_qd,
                pdd[i]
            );
        }
    }
    consistent(
        &cyl,
        &[0.2, 0.15, 0.3],
        &[0.1, -0.05, 0.2],
        &[0.3, 0.2, -0.1],
    );
    consistent(
        &cyl,
        &[-0.25, -0.01, -1.0],
        &[0.02, 0.3, 0.0],
        &[-0.4, 0.1, 1.0],
    );
    consistent(&arm, &[0.6, 0.3], &[0.1, -0.2], &[0.5, 0.3]);
    consistent(&arm, &[-0.2, -0.5], &[-0.3, 0.05], &[0.0, -1.0]);
}
