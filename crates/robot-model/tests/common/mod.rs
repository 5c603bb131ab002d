//! Shared test support: proptest strategies for valid robots and bounded
//! states, and small numeric helpers. Not a test itself.
#![allow(dead_code)]

use faer::Mat;
use proptest::prelude::*;
use robot_model::{
    CylindricalParams, CylindricalRobot, Elbow, LinkMassModel, RobotDynamics, TwoLinkParams,
    TwoLinkPlanar,
};

/// Cylindrical robots: the paper's, and random valid parameter sets.
pub fn cylinder() -> impl Strategy<Value = CylindricalRobot> {
    prop_oneof![
        Just(CylindricalRobot::new(CylindricalParams::paper()).unwrap()),
        (
            0.1..10.0f64,
            0.1..10.0f64,
            0.1..2.0f64,
            0.0..0.5f64,
            -20.0..20.0f64
        )
            .prop_map(|(m_r, m_b, l, r_b, g)| {
                CylindricalRobot::new(CylindricalParams {
                    m_r,
                    m_b,
                    l,
                    r_b,
                    g,
                    min_radius: 0.05,
                    reach_max: 1.5,
                })
                .unwrap()
            }),
    ]
}

/// Two-link arms: both mass models, both elbows, random valid parameters.
pub fn two_link() -> impl Strategy<Value = TwoLinkPlanar> {
    (
        0.1..10.0f64,
        0.1..10.0f64,
        0.1..2.0f64,
        0.1..2.0f64,
        -20.0..20.0f64,
        prop_oneof![
            Just(LinkMassModel::PointMass),
            Just(LinkMassModel::UniformRod)
        ],
        prop_oneof![Just(Elbow::Up), Just(Elbow::Down)],
    )
        .prop_map(|(m1, m2, l1, l2, g, mass_model, elbow)| {
            TwoLinkPlanar::new(
                TwoLinkParams {
                    m1,
                    m2,
                    l1,
                    l2,
                    g,
                    mass_model,
                    min_abs_sin_q2: 1e-3,
                },
                elbow,
            )
            .unwrap()
        })
}

/// Cylinder joint positions with `|gamma| <= 1.5` (the strategies' `reach_max`).
pub fn cyl_q() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..1.0f64, -3.2..3.2f64, -2.0..2.0f64).prop_map(|(a, b, c)| [a, b, c])
}

/// Any 3-vector with entries in `[-r, r]`.
pub fn vec3(r: f64) -> impl Strategy<Value = [f64; 3]> {
    (-r..r, -r..r, -r..r).prop_map(|(a, b, c)| [a, b, c])
}

/// Any 2-vector with entries in `[-r, r]`.
pub fn vec2(r: f64) -> impl Strategy<Value = [f64; 2]> {
    (-r..r, -r..r).prop_map(|(a, b)| [a, b])
}

/// `dof x dof` mass matrix as an owned faer matrix.
pub fn mass<R: RobotDynamics>(robot: &R, q: &[f64]) -> Mat<f64> {
    let n = robot.dof();
    let mut m = Mat::zeros(n, n);
    robot.mass_matrix(q, m.as_mut());
    m
}

/// `dof x dof` Coriolis matrix as an owned faer matrix.
pub fn coriolis_mat<R: RobotDynamics>(robot: &R, q: &[f64], qd: &[f64]) -> Mat<f64> {
    let n = robot.dof();
    let mut c = Mat::zeros(n, n);
    robot.coriolis_matrix(q, qd, c.as_mut());
    c
}

/// Infinity norm of a slice.
pub fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Max-abs entry of a matrix.
pub fn mat_norm_max(m: &Mat<f64>) -> f64 {
    let mut r: f64 = 0.0;
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            r = r.max(m[(i, j)].abs());
        }
    }
    r
}

/// Wraps an angle difference into `(-pi, pi]`.
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut r = a % t;
    if r > std::f64::consts::PI {
        r -= t;
    } else if r <= -std::f64::consts::PI {
        r += t;
    }
    r
}
