//! The closed loops the baselines promise, on the cylindrical robot, the
//! two-link arm and the UR5e, at random states and references:
//! - computed torque with the exact model gives the plant the acceleration
//!   `qdd = v = qdd_d - Kv edot - Kp e` (the plant's own forward dynamics);
//! - with the model's masses times `s` it gives `M (qdd - s v) = (s - 1)(h + G)`
//!   (`M`, `h`, `G` of the plant);
//! - PD with gravity compensation gives `u = G(q) - K e_f`, so on a constant
//!   reference at rest the torque is the plant's gravity exactly;
//! - neither allocates, and bad gains are typed errors naming the gain.

use adaptive_ctrl::{Controller, Measurement, Reference};
use faer::Mat;
use model_ctrl::{ComputedTorque, ModelCtrlError, PdGravity};
use proptest::prelude::*;
use robot_model::urdf::bundled;
use robot_model::{
    CylindricalParams, CylindricalRobot, DynamicsWorkspace, Elbow, MassScaled, RobotDynamics,
    TwoLinkParams, TwoLinkPlanar, UrdfRobot,
};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn robots() -> Vec<Box<dyn Fn() -> Box<dyn RobotDynamicsClone>>> {
    vec![
        Box::new(|| Box::new(CylindricalRobot::new(CylindricalParams::paper()).unwrap())),
        Box::new(|| Box::new(TwoLinkPlanar::new(TwoLinkParams::default(), Elbow::Down).unwrap())),
        Box::new(|| Box::new(UrdfRobot::from_urdf_str(bundled::UR5E, None).unwrap())),
    ]
}

/// A robot the tests can hand to a controller by value.
trait RobotDynamicsClone: RobotDynamics {}
impl<R: RobotDynamics> RobotDynamicsClone for R {}

impl RobotDynamics for Box<dyn RobotDynamicsClone> {
    fn joints(&self) -> &[robot_model::Joint] {
        (**self).joints()
    }
    fn mass_matrix(&self, q: &[f64], out: faer::MatMut<'_, f64>) {
        (**self).mass_matrix(q, out)
    }
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], out: faer::MatMut<'_, f64>) {
        (**self).coriolis_matrix(q, qd, out)
    }
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        (**self).h(q, qd, out)
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        (**self).gravity(q, out)
    }
    fn potential_energy(&self, q: &[f64]) -> f64 {
        (**self).potential_energy(q)
    }
    fn mass_bounds(&self) -> (f64, f64) {
        (**self).mass_bounds()
    }
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ws: &mut DynamicsWorkspace,
        out: &mut [f64],
    ) {
        (**self).forward_dynamics(q, qd, u, ws, out)
    }
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ws: &mut DynamicsWorkspace,
        out: &mut [f64],
    ) {
        (**self).inverse_dynamics(q, qd, qdd, ws, out)
    }
}

/// A state and a reference of `n` joints from `seed` values in [-1, 1]; the
/// cylinder's radius is kept away from its axis.
fn state(n: usize, x: &[f64]) -> [Vec<f64>; 5] {
    let at = |k: usize| -> Vec<f64> { (0..n).map(|i| x[(k * 12 + i) % x.len()]).collect() };
    let mut q = at(0);
    if n == 3 {
        q[0] = 0.3 + 0.2 * q[0];
    }
    let mut qr = at(1);
    if n == 3 {
        qr[0] = 0.3 + 0.2 * qr[0];
    }
    [q, at(2), qr, at(3), at(4)]
}

fn close(a: f64, b: f64, scale: f64, what: &str) {
    assert!((a - b).abs() <= 1e-10 * (1.0 + scale), "{what}: {a} vs {b}");
}

proptest! {
    #[test]
    fn computed_torque_exact_and_with_a_mass_error(
        x in prop::collection::vec(-1.0..1.0f64, 60),
        w in 1.0..50.0f64,
        s in 0.5..1.5f64,
    ) {
        for make in robots() {
            let plant = make();
            let n = plant.dof();
            let [q, qd, qr, qdr, qddr] = state(n, &x);
            let (kp, kv) = (vec![w * w; n], vec![2.0 * w; n]);
            let meas = Measurement { q: &q, qd: &qd };
            let reference = Reference { q: &qr, qd: &qdr, qdd: &qddr };
            let v: Vec<f64> = (0..n)
                .map(|i| qddr[i] - kv[i] * (qd[i] - qdr[i]) - kp[i] * (q[i] - qr[i]))
                .collect();
            let mut ws = DynamicsWorkspace::new(n);
            let (mut u, mut qdd) = (vec![0.0; n], vec![0.0; n]);

            let mut exact = ComputedTorque::new(make(), &kp, &kv).unwrap();
            exact.evaluate(0.0, meas, reference, &[], &mut u, &mut []);
            plant.forward_dynamics(&q, &qd, &u, &mut ws, &mut qdd);
            let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..n {
                close(qdd[i], v[i], scale, "qdd = v");
            }

            let mut wrong = ComputedTorque::new(MassScaled::new(make(), s).unwrap(), &kp, &kv).unwrap();
            wrong.evaluate(0.0, meas, reference, &[], &mut u, &mut []);
            plant.forward_dynamics(&q, &qd, &u, &mut ws, &mut qdd);
            let mut m = Mat::<f64>::zeros(n, n);
            plant.mass_matrix(&q, m.as_mut());
            let (mut h, mut g) = (vec![0.0; n], vec![0.0; n]);
            plant.h(&q, &qd, &mut h);
            plant.gravity(&q, &mut g);
            let scale = scale + g.iter().chain(&h).fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..n {
                let lhs: f64 = (0..n).map(|j| m[(i, j)] * (qdd[j] - s * v[j])).sum();
                close(lhs, (s - 1.0) * (h[i] + g[i]), scale, "M (qdd - s v) = (s - 1)(h + G)");
            }
        }
    }

    #[test]
    fn pd_gravity_is_gravity_minus_pd(
        x in prop::collection::vec(-1.0..1.0f64, 60),
        lambda in 1.0..20.0f64,
        k in 1.0..200.0f64,
    ) {
        for make in robots() {
            let plant = make();
            let n = plant.dof();
            let [q, qd, qr, qdr, qddr] = state(n, &x);
            let mut c = PdGravity::new(make(), &vec![lambda; n], &vec![k; n]).unwrap();
            let mut u = vec![0.0; n];
            let mut g = vec![0.0; n];
            plant.gravity(&q, &mut g);
            let reference = Reference { q: &qr, qd: &qdr, qdd: &qddr };
            c.evaluate(0.0, Measurement { q: &q, qd: &qd }, reference, &[], &mut u, &mut []);
            for i in 0..n {
                let ef = (qd[i] - qdr[i]) + lambda * (q[i] - qr[i]);
                close(u[i], g[i] - k * ef, g[i].abs() + k * ef.abs(), "u = G - K e_f");
            }
            // At rest on a constant reference: gravity exactly.
            let zero = vec![0.0; n];
            let at_rest = Reference { q: &q, qd: &zero, qdd: &zero };
            c.evaluate(0.0, Measurement { q: &q, qd: &zero }, at_rest, &[], &mut u, &mut []);
            prop_assert_eq!(&u, &g);
        }
    }
}

#[test]
fn neither_allocates() {
    for make in robots() {
        let n = make().dof();
        let mut ct = ComputedTorque::new(make(), &vec![100.0; n], &vec![20.0; n]).unwrap();
        let mut pg = PdGravity::new(make(), &vec![10.0; n], &vec![100.0; n]).unwrap();
        let [q, qd, qr, qdr, qddr] = state(n, &[0.3, -0.2, 0.5, 0.1, -0.7, 0.9]);
        let mut u = vec![0.0; n];
        let meas = Measurement { q: &q, qd: &qd };
        let reference = Reference {
            q: &qr,
            qd: &qdr,
            qdd: &qddr,
        };
        let allocs = alloc_count::count_allocs(|| {
            for _ in 0..100 {
                ct.evaluate(0.0, meas, reference, &[], &mut u, &mut []);
                pg.evaluate(0.0, meas, reference, &[], &mut u, &mut []);
            }
        });
        assert_eq!(allocs, 0, "{n} joints");
    }
    assert!(alloc_count::count_allocs(|| drop(vec![1.0; 3])) > 0);
}

#[test]
fn bad_gains_name_the_gain() {
    let r = || CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let e = ComputedTorque::new(r(), &[1.0, 0.0, 1.0], &[1.0; 3]).unwrap_err();
    assert_eq!(
        e,
        ModelCtrlError::InvalidGain {
            field: "kp",
            joint: 1,
            value: 0.0
        }
    );
    let e = ComputedTorque::new(r(), &[1.0; 3], &[1.0; 2]).unwrap_err();
    assert_eq!(
        e,
        ModelCtrlError::LengthMismatch {
            field: "kv",
            expected: 3,
            actual: 2
        }
    );
    let e = PdGravity::new(r(), &[1.0; 3], &[1.0, 1.0, f64::NAN]).unwrap_err();
    assert!(
        matches!(e, ModelCtrlError::InvalidGain { field: "k", joint: 2, value } if value.is_nan())
    );
    assert!(e.to_string().contains("k[2]"));
}
