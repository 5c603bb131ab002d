//! Law checked: the classic parameter-drift example (Ioannou & Sun, Robust
//! Adaptive Control, ch. 8) through the crate's learning laws, as a 1x1
//! network with `Y = [u]` and error `e = y - theta u`:
//! `y = theta* u + n`, `u = (1+t)^(-1/2)`, `n = (1+t)^(-1/4) (5/4 - 2 (1+t)^(-1/4))`,
//! `theta* = 2`, `theta(0) = 1`, `eta = 1`.
//!
//! Plain gradient: `theta' = u (y - theta u)` has the exact solution
//! `theta = (1+t)^(1/4)`. Check by substitution: with `v = (1+t)^(-1/4)`,
//! `u = v^2`, `y - theta u = 2 v^2 + v (5/4 - 2 v) - v^{-1} v^2 = v/4`, so
//! `u (y - theta u) = v^3 / 4 = (1/4) (1+t)^(-3/4) = d/dt (1+t)^(1/4)`, and
//! `theta(0) = 1`. The weight drifts without bound although `e -> 0`.
//! The robust laws stay bounded over the same horizon, with the bounds:
//! - e-modification (`delta = 0.1`): `theta' = |e| (u sgn(e) - delta theta)`
//!   is negative whenever `theta > u / delta`, so `theta <= max(1, 1/delta) = 10`
//!   (`u <= 1`); and `theta >= -10` likewise.
//! - sigma-modification (`sigma = 0.5`): `theta' = u y - (u^2 + sigma) theta`
//!   with `|u y| <= 2 u^2 + u |n| <= 2 + 1.25 = 3.25`, so
//!   `|theta| <= max(1, 3.25 / sigma) = 6.5`.
//! - projection onto `|theta| <= 3` around the gradient law: `|theta| <= 3`
//!   (the drifting solution passes 3 at `t = 80`, so the bound is active).
//! - dead zone `d0 = 0.2` around the gradient law: `e = (2 - theta) u + n` and
//!   `n <= max_v v (5/4 - 2v) = 25/128 < 0.2`; theta only moves while
//!   `e > 0.2`, i.e. while `(2 - theta) u > 0.2 - n > 0`, so `theta <= 2`
//!   (it starts adapting: `e(0) = 1/4 > 0.2`).
//!
//! Integrated with a classical RK4 written here, step `h = 1e-3 (1 + t)`
//! (uniform in `ln(1+t)`, matching the problem's time scale), capped for the
//! stiff sigma-modification.

use faer::{MatMut, MatRef};
use rbf_net::{DeadZone, GradientLaw, LearningLaw, LearningRate, Projection};

fn u(t: f64) -> f64 {
    (1.0 + t).powf(-0.5)
}

fn y(t: f64) -> f64 {
    let v = (1.0 + t).powf(-0.25);
    2.0 * u(t) + v * (1.25 - 2.0 * v)
}

/// `d theta / dt` from the law's weight rate.
fn f(law: &impl LearningLaw, t: f64, theta: f64) -> f64 {
    let ut = u(t);
    let e = y(t) - theta * ut;
    let th = [theta];
    let mut out = [0.0];
    law.weight_rate(
        &[ut],
        &[e],
        MatRef::from_column_major_slice(&th, 1, 1),
        MatMut::from_column_major_slice_mut(&mut out, 1, 1),
    );
    out[0]
}

/// Integrate to `t_end`, returning theta at each checkpoint and the extreme
/// values seen on the way (after `project` at each step, as the simulator).
fn integrate(law: &impl LearningLaw, checkpoints: &[f64], h_max: f64) -> (Vec<f64>, f64, f64) {
    let mut t = 0.0;
    let mut theta = 1.0;
    let (mut lo, mut hi) = (theta, theta);
    let mut values = Vec::new();
    for &tc in checkpoints {
        while t < tc {
            let h = (1e-3 * (1.0 + t)).min(h_max).min(tc - t);
            let k1 = f(law, t, theta);
            let k2 = f(law, t + h / 2.0, theta + h / 2.0 * k1);
            let k3 = f(law, t + h / 2.0, theta + h / 2.0 * k2);
            let k4 = f(law, t + h, theta + h * k3);
            theta += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let mut th = [theta];
            law.project(MatMut::from_column_major_slice_mut(&mut th, 1, 1));
            theta = th[0];
            t += h;
            lo = lo.min(theta);
            hi = hi.max(theta);
        }
        values.push(theta);
    }
    (values, lo, hi)
}

const CHECKPOINTS: [f64; 5] = [10.0, 100.0, 1e3, 1e4, 1e5];

fn eta() -> LearningRate {
    LearningRate::Scalar(1.0)
}

#[test]
fn gradient_law_follows_the_exact_drifting_solution() {
    let (values, _, _) = integrate(
        &GradientLaw::plain(eta()).unwrap(),
        &CHECKPOINTS,
        f64::INFINITY,
    );
    for (&t, &v) in CHECKPOINTS.iter().zip(&values) {
        let exact = (1.0 + t).powf(0.25);
        assert!((v - exact).abs() <= 1e-9 * exact, "t = {t}: {v} vs {exact}");
    }
    // Unbounded drift: 17.8 at t = 1e5, beyond every robust bound below.
    assert!(values[4] > 17.0);
}

#[test]
fn emod_stays_bounded() {
    let (values, lo, hi) = integrate(
        &GradientLaw::e_modification(eta(), 0.1).unwrap(),
        &CHECKPOINTS,
        f64::INFINITY,
    );
    assert!(hi <= 10.0 && lo >= -10.0, "[{lo}, {hi}]");
    assert!(values[4] < 17.0);
}

#[test]
fn sigma_mod_stays_bounded() {
    // The leakage makes the equation stiff (rate >= sigma): RK4 needs
    // h sigma well inside its stability limit, so h <= 0.5.
    let (_, lo, hi) = integrate(
        &GradientLaw::sigma_modification(eta(), 0.5).unwrap(),
        &CHECKPOINTS,
        0.5,
    );
    assert!(hi <= 6.5 && lo >= -6.5, "[{lo}, {hi}]");
}

#[test]
fn projection_stays_in_its_ball() {
    let law = Projection::new(GradientLaw::plain(eta()).unwrap(), 3.0).unwrap();
    let (values, lo, hi) = integrate(&law, &CHECKPOINTS, f64::INFINITY);
    assert!(hi <= 3.0 && lo >= -3.0, "[{lo}, {hi}]");
    // The bound is active: the weight sits on the ball at the end.
    assert!((values[4] - 3.0).abs() < 1e-12);
}

#[test]
fn dead_zone_stays_bounded() {
    let law = DeadZone::new(GradientLaw::plain(eta()).unwrap(), 0.2).unwrap();
    let (values, lo, hi) = integrate(&law, &CHECKPOINTS, f64::INFINITY);
    assert!(hi <= 2.0 + 1e-9 && lo >= 1.0, "[{lo}, {hi}]");
    // It did adapt (e(0) = 1/4 > d0) and then froze.
    assert!(values[0] > 1.0);
    assert_eq!(values[3], values[4]);
}
