//! Law checked: the two-link arm's energies equal those derived
//! independently from its geometry, for both mass models. The test places
//! each link's centre of mass (PointMass: at the distal end, no rotational
//! inertia; UniformRod: at mid-link with m l^2 / 12 about it), differentiates
//! the positions by hand, and sums `1/2 m |v_c|^2 + 1/2 I w^2` and `m g y_c`;
//! the robot's `kinetic_energy`, `1/2 qd^T M qd` and `potential_energy` must
//! match (1e-12 relative). Together with the Euler-Lagrange test this ties
//! M, C and G to the physical arm, not only to each other. Also checks the
//! documented elbow convention (Down: elbow below the base-to-tip line).

mod common;

use common::*;
use proptest::prelude::*;
use robot_model::{Elbow, Kinematics, LinkMassModel, RobotDynamics, TwoLinkParams, TwoLinkPlanar};

/// (T, V) from the geometry.
fn energies_from_geometry(p: &TwoLinkParams, q: [f64; 2], qd: [f64; 2]) -> (f64, f64) {
    let (lc1, lc2, i1, i2) = match p.mass_model {
        LinkMassModel::PointMass => (p.l1, p.l2, 0.0, 0.0),
        LinkMassModel::UniformRod => (
            p.l1 / 2.0,
            p.l2 / 2.0,
            p.m1 * p.l1 * p.l1 / 12.0,
            p.m2 * p.l2 * p.l2 / 12.0,
        ),
    };
    let (a1, a12) = (q[0], q[0] + q[1]);
    let (w1, w12) = (qd[0], qd[0] + qd[1]);
    // Centres of mass and their velocities.
    let y1 = lc1 * a1.sin();
    let v1 = [-lc1 * a1.sin() * w1, lc1 * a1.cos() * w1];
    let y2 = p.l1 * a1.sin() + lc2 * a12.sin();
    let v2 = [
        -p.l1 * a1.sin() * w1 - lc2 * a12.sin() * w12,
        p.l1 * a1.cos() * w1 + lc2 * a12.cos() * w12,
    ];
    let t = 0.5 * p.m1 * (v1[0] * v1[0] + v1[1] * v1[1])
        + 0.5 * i1 * w1 * w1
        + 0.5 * p.m2 * (v2[0] * v2[0] + v2[1] * v2[1])
        + 0.5 * i2 * w12 * w12;
    let v = p.g * (p.m1 * y1 + p.m2 * y2);
    (t, v)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn energies_match_the_geometry(robot in two_link(), q in vec2(7.0), qd in vec2(5.0)) {
        let p = *robot.params();
        let (t_geo, v_geo) = energies_from_geometry(&p, q, qd);
        let t = robot.kinetic_energy(&q, &qd);
        let m = mass(&robot, &q);
        let t_m = 0.5 * (0..2).map(|i| (0..2).map(|j| qd[i] * m[(i, j)] * qd[j]).sum::<f64>()).sum::<f64>();
        let v = robot.potential_energy(&q);
        let t_scale = 1e-12 * (1e-300 + t_geo.abs() + robot.mass_bounds().1 * (qd[0] * qd[0] + qd[1] * qd[1]));
        prop_assert!((t - t_geo).abs() <= t_scale, "T = {} vs geometry {}", t, t_geo);
        prop_assert!((t_m - t_geo).abs() <= t_scale, "qd^T M qd / 2 = {} vs geometry {}", t_m, t_geo);
        let v_scale = 1e-12 * (1e-300 + p.g.abs() * (p.m1 + p.m2) * (p.l1 + p.l2));
        prop_assert!((v - v_geo).abs() <= v_scale, "V = {} vs geometry {}", v, v_geo);
    }
}

/// Textbook point-mass arm at q2 = 0 (stretched), by hand:
/// M11 = (m1 + m2) l1^2 + m2 l2^2 + 2 m2 l1 l2, M12 = m2 l2^2 + m2 l1 l2, M22 = m2 l2^2.
#[test]
fn point_mass_arm_stretched() {
    let p = TwoLinkParams {
        m1: 2.0,
        m2: 3.0,
        l1: 0.5,
        l2: 0.25,
        g: 9.8,
        mass_model: LinkMassModel::PointMass,
        min_abs_sin_q2: 1e-3,
    };
    let arm = TwoLinkPlanar::new(p, Elbow::Down).unwrap();
    let m = mass(&arm, &[0.4, 0.0]);
    let m11 = 5.0 * 0.25 + 3.0 * 0.0625 + 2.0 * 3.0 * 0.125;
    let m12 = 3.0 * 0.0625 + 3.0 * 0.125;
    assert!((m[(0, 0)] - m11).abs() < 1e-14 && (m[(0, 1)] - m12).abs() < 1e-14);
    assert!((m[(1, 0)] - m12).abs() < 1e-14 && (m[(1, 1)] - 3.0 * 0.0625).abs() < 1e-14);
    // Horizontal arm (q = 0): G1 = g (m1 l1 + m2 (l1 + l2)), G2 = g m2 l2.
    let mut g = [0.0; 2];
    arm.gravity(&[0.0, 0.0], &mut g);
    assert!((g[0] - 9.8 * (1.0 + 3.0 * 0.75)).abs() < 1e-13, "{g:?}");
    assert!((g[1] - 9.8 * 0.75).abs() < 1e-13, "{g:?}");
}

#[test]
fn elbow_convention() {
    let p = TwoLinkParams::default();
    // Reach along +x: the elbow is at (l1 cos q1, l1 sin q1).
    let target = [0.7, 0.0];
    for (elbow, below) in [(Elbow::Down, true), (Elbow::Up, false)] {
        let arm = TwoLinkPlanar::new(p, elbow).unwrap();
        assert_eq!(arm.elbow(), elbow);
        let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        arm.inverse_kinematics(&target, &[0.0; 2], &[0.0; 2], &mut q, &mut qd, &mut qdd)
            .unwrap();
        let elbow_y = p.l1 * q[0].sin();
        assert_eq!(elbow_y < 0.0, below, "{elbow:?}: q = {q:?}");
        assert_eq!(q[1] > 0.0, below, "{elbow:?}: q = {q:?}");
    }
    let up = TwoLinkPlanar::new(p, Elbow::Down)
        .unwrap()
        .with_elbow(Elbow::Up);
    assert_eq!(up.elbow(), Elbow::Up);
}
