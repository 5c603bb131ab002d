//! Laws checked: classical RK4 is exact (to rounding) when the solution is a
//! polynomial of degree <= 3 in t (Simpson's rule) or the flow of a nilpotent
//! linear system of index 3; its global error is O(h^4) (halving h divides the
//! error by ~16) and forward Euler's is O(h) (ratio ~2); on the cylindrical
//! robot with u = 0 and g = 0 the mechanical energy is conserved by the exact
//! flow, so RK4's energy drift is bounded by the derived truncation plus
//! rounding bound (and Euler violates it, so the check can fail).

mod core_support;

use robot_model::RobotDynamics;
use sim::integrate::{AnyIntegrator, Euler, Integrator, IntegratorKind, OdeSystem, Rk4};
use sim::plant::{Plant, PlantOde};
use sim::scenario::IntegratorSpec;

/// `x' = f(t)`: a pure quadrature.
struct Quad<F: Fn(f64) -> f64>(F);
impl<F: Fn(f64) -> f64> OdeSystem for Quad<F> {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _x: &[f64], dxdt: &mut [f64]) {
        dxdt[0] = (self.0)(t);
    }
}

/// `x1' = 1, x2' = x1, x3' = x2`: solution `(t, t^2/2, t^3/6)` from 0.
struct Chain;
impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        dxdt[0] = 1.0;
        dxdt[1] = x[0];
        dxdt[2] = x[1];
    }
}

/// The logistic equation `x' = x (1 - x)`, `x(0) = 0.1`: solution
/// `1 / (1 + 9 e^-t)`. (Smooth and nonlinear; unlike `x' = 1 + x^2` on
/// [0, 1], its RK4 error does not change sign as h shrinks, so the
/// asymptotic ratio is visible already at coarse steps.)
struct Logistic;
impl OdeSystem for Logistic {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        dxdt[0] = x[0] * (1.0 - x[0]);
    }
}

fn integrate<I: Integrator, S: OdeSystem>(
    integ: &mut I,
    sys: &mut S,
    x: &mut [f64],
    t_end: f64,
    n: usize,
) {
    let h = t_end / n as f64;
    for k in 0..n {
        integ.step(sys, k as f64 * h, h, x);
    }
}

#[test]
fn rk4_is_exact_for_cubic_quadrature() {
    // x' = 4t^3 - 3t^2 + 1 -> x = t^4 - t^3 + t is quartic, so use a cubic
    // solution: x' = 3t^2 - 2t + 5 -> x = t^3 - t^2 + 5t.
    let mut sys = Quad(|t: f64| 3.0 * t * t - 2.0 * t + 5.0);
    let mut x = [0.0];
    integrate(&mut Rk4::new(1), &mut sys, &mut x, 2.0, 7);
    let exact = 8.0 - 4.0 + 10.0;
    assert!((x[0] - exact).abs() <= 1e-14 * exact, "{} vs {exact}", x[0]);
}

#[test]
fn rk4_is_exact_for_a_nilpotent_chain() {
    let mut x = [0.0; 3];
    let t = 3.0;
    integrate(&mut Rk4::new(3), &mut Chain, &mut x, t, 10);
    let exact = [t, t * t / 2.0, t * t * t / 6.0];
    for i in 0..3 {
        assert!(
            (x[i] - exact[i]).abs() <= 1e-14 * exact[i],
            "x[{i}] = {} vs {}",
            x[i],
            exact[i]
        );
    }
}

#[test]
fn rk4_quartic_quadrature_is_not_exact_but_fourth_order() {
    // Sanity of the test above: a quartic integrand is not integrated exactly.
    let mut sys = Quad(|t: f64| 5.0 * t.powi(4));
    let mut x = [0.0];
    integrate(&mut Rk4::new(1), &mut sys, &mut x, 1.0, 4);
    assert!((x[0] - 1.0).abs() > 1e-6);
}

fn global_error<I: Integrator>(mut make: impl FnMut() -> I, n: usize) -> f64 {
    let mut x = [0.1];
    integrate(&mut make(), &mut Logistic, &mut x, 5.0, n);
    (x[0] - 1.0 / (1.0 + 9.0 * (-5.0f64).exp())).abs()
}

#[test]
fn rk4_global_error_is_fourth_order() {
    for n in [20, 40, 80] {
        let e1 = global_error(|| Rk4::new(1), n);
        let e2 = global_error(|| Rk4::new(1), 2 * n);
        let ratio = e1 / e2;
        assert!(
            (14.0..=18.0).contains(&ratio),
            "n = {n}: ratio {ratio} ({e1} / {e2})"
        );
    }
}

#[test]
fn euler_global_error_is_first_order() {
    for n in [1000, 2000] {
        let e1 = global_error(|| Euler::new(1), n);
        let e2 = global_error(|| Euler::new(1), 2 * n);
        let ratio = e1 / e2;
        assert!((1.8..=2.2).contains(&ratio), "n = {n}: ratio {ratio}");
    }
}

#[test]
fn any_integrator_dispatches_to_the_named_method() {
    let mut a = IntegratorKind::Rk4.build(1);
    let mut b = IntegratorKind::Euler.build(1);
    assert_eq!(a.kind(), IntegratorKind::Rk4);
    assert_eq!(b.kind(), IntegratorKind::Euler);
    let (mut xa, mut xr, mut xb, mut xe) = ([0.1], [0.1], [0.1], [0.1]);
    integrate(&mut a, &mut Logistic, &mut xa, 1.0, 10);
    integrate(&mut Rk4::new(1), &mut Logistic, &mut xr, 1.0, 10);
    integrate(&mut b, &mut Logistic, &mut xb, 1.0, 10);
    integrate(&mut Euler::new(1), &mut Logistic, &mut xe, 1.0, 10);
    assert_eq!(xa[0].to_bits(), xr[0].to_bits());
    assert_eq!(xb[0].to_bits(), xe[0].to_bits());
    assert_ne!(xa[0], xb[0]);
    assert!(matches!(a, AnyIntegrator::Rk4(_)));
}

#[test]
fn integrator_kind_names_round_trip() {
    for kind in [IntegratorKind::Rk4, IntegratorKind::Euler] {
        let s = kind.to_string();
        assert_eq!(s.parse::<IntegratorKind>().unwrap(), kind);
    }
    // Scenario files spell them the same way.
    for (spec, kind) in [
        (IntegratorSpec::Rk4, IntegratorKind::Rk4),
        (IntegratorSpec::Euler, IntegratorKind::Euler),
    ] {
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(json, format!("\"{kind}\""));
        assert_eq!(serde_json::from_str::<IntegratorSpec>(&json).unwrap(), spec);
        assert_eq!(IntegratorKind::from(spec), kind);
    }
    match "rk5".parse::<IntegratorKind>() {
        Err(sim::SimError::UnknownName { field, value, .. }) => {
            assert_eq!(field, "integrator");
            assert_eq!(value, "rk5");
        }
        other => panic!("expected UnknownName, got {other:?}"),
    }
}

/// Relative energy drift of the cylinder with u = 0, g = 0 over `t_end`.
fn energy_drift<I: Integrator>(integ: &mut I, h: f64, t_end: f64) -> (f64, f64) {
    let robot = core_support::robot_with_g(0.0);
    let plant = Plant::ideal(robot).unwrap();
    let mut ode = PlantOde::new(&plant);
    // gammad = 0.2 m/s, psid = 2 rad/s, zd = 0.3 m/s from gamma = 0.3 m.
    let mut x = [0.3, 0.7, 0.1, 0.2, 2.0, 0.3];
    let e0 = plant.robot().kinetic_energy(&x[..3], &x[3..]);
    let n = (t_end / h).round() as usize;
    let mut max_rate: f64 = 0.0;
    for k in 0..n {
        let t = k as f64 * h;
        ode.begin_step(t);
        integ.step(&mut ode, t, h, &mut x);
        // The fastest rate of the motion: |psid| and |gammad| / gamma.
        max_rate = max_rate.max(x[4].abs()).max(x[3].abs() / x[0].abs());
    }
    let e1 = plant.robot().kinetic_energy(&x[..3], &x[3..]);
    ((e1 - e0).abs() / e0, max_rate)
}

/// Energy bound for `n` steps of size `h` on a motion whose rates are below `omega`:
///
/// - truncation: RK4's local error is the Taylor remainder `h^5 |x^(5)| / 120`
///   (times the stage constants, below 1); for a motion with time scale
///   `1/omega`, `|x^(5)| <= omega^5 |x|` componentwise in energy-weighted
///   norm, so the relative energy error per step is at most
///   `2 (omega h)^5` (factor 2: E is quadratic in the velocities, and the
///   120 is kept as safety margin);
/// - rounding: each step rounds each state component with relative error
///   `<= u = 2^-53` in about 8 flops, giving a relative energy change of at
///   most `16 u` per step (quadratic again).
///
/// The errors of the steps add: `n (2 (omega h)^5 + 16 u)`.
fn energy_bound(n: f64, omega: f64, h: f64) -> f64 {
    n * (2.0 * (omega * h).powi(5) + 16.0 * f64::EPSILON / 2.0)
}

#[test]
fn rk4_conserves_energy_of_the_free_cylinder_within_the_derived_bound() {
    let (h, t_end) = (1e-4, 10.0);
    let (drift, omega) = energy_drift(&mut Rk4::new(6), h, t_end);
    let bound = energy_bound(t_end / h, omega, h);
    eprintln!(
        "RK4 relative energy drift over {t_end} s: {drift:.3e} (bound {bound:.3e}, omega = {omega:.3})"
    );
    assert!(
        drift <= bound,
        "relative energy drift {drift:e} > bound {bound:e}"
    );
    // The bound is far below a first-order method's drift: the check can fail.
    let (drift_euler, _) = energy_drift(&mut Euler::new(6), h, t_end);
    assert!(
        drift_euler > 100.0 * bound,
        "Euler drift {drift_euler:e} vs bound {bound:e}"
    );
}
