//! `MassScaled`: scaling every mass and inertia by `s` is the same robot as
//! the one whose parameters say so: the cylindrical robot with `m_R`, `m_B`
//! times `s`, the two-link arm with `m_1`, `m_2` times `s`, and the UR5e
//! whose URDF has every `<mass>` and `<inertia>` attribute times `s` (each
//! built independently by its own constructor). Forward and inverse
//! dynamics stay inverse to each other.

use faer::Mat;
use proptest::prelude::*;
use robot_model::urdf::bundled;
use robot_model::{
    CylindricalParams, CylindricalRobot, DynamicsWorkspace, Elbow, MassScaled, ModelError,
    RobotDynamics, TwoLinkParams, TwoLinkPlanar, UrdfRobot,
};

/// The UR5e's URDF with every mass and inertia attribute times `s`.
fn ur5e_scaled_text(s: f64) -> String {
    let mut out = String::new();
    for line in bundled::UR5E.lines() {
        let t = line.trim_start();
        if t.starts_with("<mass ") || t.starts_with("<inertia ") {
            // Every attribute of these two elements is an inertial value.
            let mut rest = line;
            while let Some(i) = rest.find("=\"") {
                out.push_str(&rest[..i + 2]);
                let tail = &rest[i + 2..];
                let j = tail.find('"').unwrap();
                let v: f64 = tail[..j].parse().unwrap();
                out.push_str(&format!("{}", v * s));
                rest = &tail[j..];
            }
            out.push_str(rest);
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// Every term of `a` equals that of `b` to `tol` relative to its size.
fn same_terms(a: &dyn RobotDynamics, b: &dyn RobotDynamics, q: &[f64], qd: &[f64], tol: f64) {
    let n = a.dof();
    let close = |x: f64, y: f64, what: &str| {
        assert!(
            (x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())),
            "{what}: {x} vs {y}"
        );
    };
    let (mut ma, mut mb) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
    a.mass_matrix(q, ma.as_mut());
    b.mass_matrix(q, mb.as_mut());
    let (mut ca, mut cb) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
    a.coriolis_matrix(q, qd, ca.as_mut());
    b.coriolis_matrix(q, qd, cb.as_mut());
    for i in 0..n {
        for j in 0..n {
            close(ma[(i, j)], mb[(i, j)], "M");
            close(ca[(i, j)], cb[(i, j)], "C");
        }
    }
    let (mut va, mut vb) = (vec![0.0; n], vec![0.0; n]);
    a.gravity(q, &mut va);
    b.gravity(q, &mut vb);
    va.iter().zip(&vb).for_each(|(&x, &y)| close(x, y, "G"));
    a.h(q, qd, &mut va);
    b.h(q, qd, &mut vb);
    va.iter().zip(&vb).for_each(|(&x, &y)| close(x, y, "h"));
    close(a.potential_energy(q), b.potential_energy(q), "V");
    close(a.kinetic_energy(q, qd), b.kinetic_energy(q, qd), "T");
    let ((la, ha), (lb, hb)) = (a.mass_bounds(), b.mass_bounds());
    close(ha, hb, "M_M");
    close(la, lb, "M_m");
    let u: Vec<f64> = (0..n).map(|i| 1.5 - 0.7 * i as f64).collect();
    let mut ws = DynamicsWorkspace::new(n);
    a.forward_dynamics(q, qd, &u, &mut ws, &mut va);
    b.forward_dynamics(q, qd, &u, &mut ws, &mut vb);
    va.iter().zip(&vb).for_each(|(&x, &y)| close(x, y, "qdd"));
    // The scaled robot's inverse dynamics gives back u.
    let qdd = va.clone();
    a.inverse_dynamics(q, qd, &qdd, &mut ws, &mut va);
    va.iter().zip(&u).for_each(|(&x, &y)| close(x, y, "u"));
}

proptest! {
    #[test]
    fn cylinder_scaled_is_the_heavier_cylinder(
        s in 0.3..3.0f64,
        q in (0.15..0.6f64, -3.0..3.0f64, -0.5..0.5f64),
        qd in prop::array::uniform3(-2.0..2.0f64),
    ) {
        let p = CylindricalParams::paper();
        let scaled = MassScaled::new(CylindricalRobot::new(p).unwrap(), s).unwrap();
        let heavy = CylindricalRobot::new(CylindricalParams { m_r: p.m_r * s, m_b: p.m_b * s, ..p }).unwrap();
        same_terms(&scaled, &heavy, &[q.0, q.1, q.2], &qd, 1e-12);
    }

    #[test]
    fn two_link_scaled_is_the_heavier_arm(
        s in 0.3..3.0f64,
        q in prop::array::uniform2(-3.0..3.0f64),
        qd in prop::array::uniform2(-2.0..2.0f64),
    ) {
        let p = TwoLinkParams::default();
        let scaled = MassScaled::new(TwoLinkPlanar::new(p, Elbow::Down).unwrap(), s).unwrap();
        let heavy = TwoLinkPlanar::new(TwoLinkParams { m1: p.m1 * s, m2: p.m2 * s, ..p }, Elbow::Down).unwrap();
        same_terms(&scaled, &heavy, &q, &qd, 1e-12);
    }
}

#[test]
fn ur5e_scaled_is_the_urdf_with_scaled_inertials() {
    let nominal = UrdfRobot::from_urdf_str(bundled::UR5E, None).unwrap();
    for s in [0.8, 1.2, 2.5] {
        let scaled = MassScaled::new(nominal.clone(), s).unwrap();
        let heavy = UrdfRobot::from_urdf_str(&ur5e_scaled_text(s), None).unwrap();
        for k in 0..5 {
            let x = k as f64;
            let q: Vec<f64> = (0..6)
                .map(|i| (0.7 * x + 0.3 * i as f64).sin() * 2.0)
                .collect();
            let qd: Vec<f64> = (0..6).map(|i| (1.1 * x - 0.5 * i as f64).cos()).collect();
            // The estimated M_m is half the smallest eigenvalue over fixed
            // configurations: it scales too.
            same_terms(&scaled, &heavy, &q, &qd, 1e-10);
        }
    }
}

#[test]
fn the_factor_must_be_finite_and_positive() {
    let r = || CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    for (s, nonfinite) in [
        (0.0, false),
        (-1.0, false),
        (f64::NAN, true),
        (f64::INFINITY, true),
    ] {
        let e = MassScaled::new(r(), s).unwrap_err();
        match e {
            ModelError::NonFinite { field, .. } if nonfinite => assert_eq!(field, "mass_scale"),
            ModelError::NotPositive { field, value } if !nonfinite => {
                assert_eq!(field, "mass_scale");
                assert_eq!(value, s);
            }
            other => panic!("{s}: {other:?}"),
        }
    }
}
