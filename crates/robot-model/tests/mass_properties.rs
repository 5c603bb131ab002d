//! Laws checked, for both robots over bounded random states and random valid
//! parameters: paper Prop. I (M(q) is symmetric positive definite with every
//! eigenvalue inside the documented `mass_bounds()`, every diagonal entry
//! `M_ii` at least `mass_diagonal_lower_bounds()[i]`, which is itself at least
//! the eigenvalue bound, and attained: the cylindrical swing at `gamma = L/2`,
//! the two-link shoulder at `q2 = pi`), paper Prop. II
//! (`Mdot - 2C` is skew-symmetric, with `Mdot` from central finite
//! differences of `M` along `q(t) = q + t qd`), and `C(q, qd) qd = h(q, qd)`.
//! Eigenvalues come from faer's self-adjoint eigensolver, independent of the
//! closed-form bounds. Tolerances: Prop. I 1e-12 relative (eigensolver
//! rounding); Prop. II 1e-7 absolute on a unit scale (FD step 1e-5:
//! truncation ~1e-10, rounding ~1e-11 |M|); C qd = h 1e-13 relative.

mod common;

use common::*;
use faer::{Mat, Side};
use proptest::prelude::*;
use robot_model::{CylindricalParams, CylindricalRobot, RobotDynamics, TwoLinkParams};
use robot_model::{Elbow, LinkMassModel, TwoLinkPlanar};

fn check_prop_one<R: RobotDynamics>(robot: &R, q: &[f64]) -> Result<(), TestCaseError> {
    let m = mass(robot, q);
    let n = robot.dof();
    for i in 0..n {
        for j in 0..n {
            prop_assert_eq!(m[(i, j)], m[(j, i)], "M not symmetric at ({}, {})", i, j);
        }
    }
    let eig = m
        .self_adjoint_eigenvalues(Side::Lower)
        .expect("eigensolver converges");
    let (lo, hi) = robot.mass_bounds();
    prop_assert!(lo > 0.0 && lo <= hi, "bounds ({}, {})", lo, hi);
    let mut diag = vec![0.0; n];
    robot.mass_diagonal_lower_bounds(&mut diag);
    for i in 0..n {
        prop_assert!(
            diag[i] >= lo * (1.0 - 1e-12),
            "M_min,{} = {} below M_m",
            i,
            diag[i]
        );
        prop_assert!(
            m[(i, i)] >= diag[i] * (1.0 - 1e-12),
            "M_{}{} = {} below M_min,{} = {}",
            i,
            i,
            m[(i, i)],
            i,
            diag[i]
        );
    }
    for &e in &eig {
        prop_assert!(e > 0.0, "eigenvalue {} not positive", e);
        prop_assert!(
            e >= lo * (1.0 - 1e-12),
            "eigenvalue {} below M_m = {}",
            e,
            lo
        );
        prop_assert!(
            e <= hi * (1.0 + 1e-12),
            "eigenvalue {} above M_M = {}",
            e,
            hi
        );
    }
    Ok(())
}

fn check_prop_two<R: RobotDynamics>(robot: &R, q: &[f64], qd: &[f64]) -> Result<(), TestCaseError> {
    let n = robot.dof();
    let step = 1e-5;
    let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + step * b).collect();
    let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - step * b).collect();
    let (mp, mm) = (mass(robot, &qp), mass(robot, &qm));
    let c = coriolis_mat(robot, q, qd);
    let mdot = Mat::<f64>::from_fn(n, n, |i, j| (mp[(i, j)] - mm[(i, j)]) / (2.0 * step));
    let s = Mat::<f64>::from_fn(n, n, |i, j| mdot[(i, j)] - 2.0 * c[(i, j)]);
    let tol = 1e-7 * (1.0 + mat_norm_max(&mass(robot, q)) + mat_norm_max(&c));
    for i in 0..n {
        for j in 0..n {
            let sym = s[(i, j)] + s[(j, i)];
            prop_assert!(
                sym.abs() <= tol,
                "(Mdot - 2C) + its transpose = {} at ({}, {})",
                sym,
                i,
                j
            );
        }
    }
    // C qd = h, to rounding: relative to the terms of the product, and to
    // |M| qd^2 for the cancellation inside the entries of C and h (the
    // cylinder's I' = m_R (2 gamma - L) vanishes at gamma = L / 2).
    let mut h = vec![0.0; n];
    robot.h(q, qd, &mut h);
    let qd_max = qd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let cancel = 1e-15 * (1.0 + mat_norm_max(&mass(robot, q))) * qd_max * qd_max;
    for i in 0..n {
        let cqd: f64 = (0..n).map(|j| c[(i, j)] * qd[j]).sum();
        let scale: f64 = (0..n).map(|j| (c[(i, j)] * qd[j]).abs()).sum();
        prop_assert!(
            (cqd - h[i]).abs() <= 1e-13 * scale + cancel,
            "C qd = {} but h = {} (row {})",
            cqd,
            h[i],
            i
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cylinder_mass_matrix_spd_within_bounds(robot in cylinder(), q in cyl_q()) {
        check_prop_one(&robot, &q)?;
    }

    #[test]
    fn two_link_mass_matrix_spd_within_bounds(robot in two_link(), q in vec2(7.0)) {
        check_prop_one(&robot, &q)?;
    }

    #[test]
    fn cylinder_skew_symmetry_and_c_qd_is_h(robot in cylinder(), q in cyl_q(), qd in vec3(5.0)) {
        check_prop_two(&robot, &q, &qd)?;
    }

    #[test]
    fn two_link_skew_symmetry_and_c_qd_is_h(robot in two_link(), q in vec2(7.0), qd in vec2(5.0)) {
        check_prop_two(&robot, &q, &qd)?;
    }
}

/// The bounds are not just valid but attained, so they are not a loose
/// guess: cylinder at gamma = L/2 (smallest I) and gamma = -reach_max
/// (largest admitted I); two-link at q2 = 0 or pi (the extremes of cos q2).
#[test]
fn bounds_are_attained() {
    let cyl = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let (lo, hi) = cyl.mass_bounds();
    let low_eig = mass(&cyl, &[0.25, 0.0, 0.0])
        .self_adjoint_eigenvalues(Side::Lower)
        .unwrap();
    let high_eig = mass(&cyl, &[-1.0, 0.0, 0.0])
        .self_adjoint_eigenvalues(Side::Lower)
        .unwrap();
    assert!((low_eig[0] - lo).abs() <= 1e-14 * lo, "{low_eig:?} vs {lo}");
    assert!(
        (high_eig[2] - hi).abs() <= 1e-14 * hi,
        "{high_eig:?} vs {hi}"
    );

    for mass_model in [LinkMassModel::PointMass, LinkMassModel::UniformRod] {
        let arm = TwoLinkPlanar::new(
            TwoLinkParams {
                mass_model,
                ..TwoLinkParams::default()
            },
            Elbow::Down,
        )
        .unwrap();
        let (lo, hi) = arm.mass_bounds();
        let mut e_lo = f64::INFINITY;
        let mut e_hi: f64 = 0.0;
        for q2 in [0.0, std::f64::consts::PI] {
            let e = mass(&arm, &[0.3, q2])
                .self_adjoint_eigenvalues(Side::Lower)
                .unwrap();
            e_lo = e_lo.min(e[0]);
            e_hi = e_hi.max(e[1]);
        }
        assert!(
            (e_lo - lo).abs() <= 1e-12 * lo,
            "{mass_model:?}: {e_lo} vs {lo}"
        );
        assert!(
            (e_hi - hi).abs() <= 1e-12 * hi,
            "{mass_model:?}: {e_hi} vs {hi}"
        );
    }
}

/// The diagonal bounds are tight: attained where the closed forms say.
#[test]
fn diagonal_bounds_are_attained() {
    let cyl = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let mut d = [0.0; 3];
    cyl.mass_diagonal_lower_bounds(&mut d);
    let l = CylindricalParams::paper().l;
    let m = mass(&cyl, &[0.5 * l, 0.3, 0.0]);
    for i in 0..3 {
        assert!((m[(i, i)] - d[i]).abs() <= 1e-15 * d[i], "joint {i}");
    }
    for model in [LinkMassModel::PointMass, LinkMassModel::UniformRod] {
        let p = TwoLinkParams {
            mass_model: model,
            ..TwoLinkParams::default()
        };
        let arm = TwoLinkPlanar::new(p, Elbow::Up).unwrap();
        let mut d = [0.0; 2];
        arm.mass_diagonal_lower_bounds(&mut d);
        let m = mass(&arm, &[0.4, std::f64::consts::PI]);
        for i in 0..2 {
            assert!(
                (m[(i, i)] - d[i]).abs() <= 1e-12 * d[i],
                "joint {i}: {} vs {}",
                m[(i, i)],
                d[i]
            );
        }
    }
}
