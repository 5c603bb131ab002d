//! Law checked: the default bodies of `RobotDynamics` are the mathematics
//! they stand for. `h = C(q, qd) qd` and `T = 1/2 qd^T M(q) qd` built from
//! a robot's matrices equal the closed forms of both robots, on the stack
//! (up to `STACK_DOF` joints) and on the heap (more joints); `dof` is the
//! number of joints.

use faer::MatMut;
use proptest::prelude::*;
use robot_model::{
    CylindricalParams, CylindricalRobot, Elbow, Joint, JointKind, RobotDynamics, STACK_DOF,
    TwoLinkParams, TwoLinkPlanar,
};

/// A robot that gives only what the trait requires, by delegation, so that
/// every default body runs.
struct RequiredOnly<R>(R);

impl<R: RobotDynamics> RobotDynamics for RequiredOnly<R> {
    fn joints(&self) -> &[Joint] {
        self.0.joints()
    }
    fn mass_matrix(&self, q: &[f64], out: MatMut<'_, f64>) {
        self.0.mass_matrix(q, out)
    }
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], out: MatMut<'_, f64>) {
        self.0.coriolis_matrix(q, qd, out)
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        self.0.gravity(q, out)
    }
    fn potential_energy(&self, q: &[f64]) -> f64 {
        self.0.potential_energy(q)
    }
    fn mass_bounds(&self) -> (f64, f64) {
        self.0.mass_bounds()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

fn check_defaults<R: RobotDynamics>(robot: R, q: &[f64], qd: &[f64]) -> Result<(), TestCaseError> {
    let n = robot.dof();
    let (mut h, mut h_default) = (vec![0.0; n], vec![0.0; n]);
    robot.h(q, qd, &mut h);
    let plain = RequiredOnly(robot);
    prop_assert_eq!(plain.dof(), n);
    plain.h(q, qd, &mut h_default);
    for i in 0..n {
        prop_assert!(
            close(h[i], h_default[i]),
            "h[{}]: {} vs {}",
            i,
            h[i],
            h_default[i]
        );
    }
    let (t, t_default) = (plain.0.kinetic_energy(q, qd), plain.kinetic_energy(q, qd));
    prop_assert!(close(t, t_default), "T: {} vs {}", t, t_default);
    Ok(())
}

proptest! {
    #[test]
    fn defaults_match_the_cylindrical_closed_forms(
        gamma in 0.1..1.0f64, psi in -3.0..3.0f64, z in -1.0..1.0f64,
        qd in proptest::array::uniform3(-5.0..5.0f64),
    ) {
        let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
        check_defaults(robot, &[gamma, psi, z], &qd)?;
    }

    #[test]
    fn defaults_match_the_two_link_closed_forms(
        q in proptest::array::uniform2(-3.0..3.0f64),
        qd in proptest::array::uniform2(-5.0..5.0f64),
    ) {
        let robot = TwoLinkPlanar::new(TwoLinkParams::default(), Elbow::Up).unwrap();
        check_defaults(robot, &q, &qd)?;
    }
}

/// `n` decoupled prismatic joints of masses `1, 2, ..., n` with a constant
/// Coriolis matrix `C_ij = 1` if `j = i + 1` (not a physical robot: it
/// only has matrices whose products are known).
struct Chain {
    joints: Vec<Joint>,
}

impl Chain {
    fn new(n: usize) -> Self {
        Self {
            joints: (0..n)
                .map(|i| Joint::new(format!("j{i}"), JointKind::Prismatic))
                .collect(),
        }
    }
}

impl RobotDynamics for Chain {
    fn joints(&self) -> &[Joint] {
        &self.joints
    }
    fn mass_matrix(&self, _q: &[f64], mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in 0..self.dof() {
            out[(i, i)] = (i + 1) as f64;
        }
    }
    fn coriolis_matrix(&self, _q: &[f64], _qd: &[f64], mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in 1..self.dof() {
            out[(i - 1, i)] = 1.0;
        }
    }
    fn gravity(&self, _q: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn potential_energy(&self, _q: &[f64]) -> f64 {
        0.0
    }
    fn mass_bounds(&self) -> (f64, f64) {
        (1.0, self.dof() as f64)
    }
}

#[test]
fn defaults_hold_on_the_stack_and_beyond_it() {
    for n in [1, STACK_DOF, STACK_DOF + 1, 3 * STACK_DOF] {
        let robot = Chain::new(n);
        assert_eq!(robot.dof(), n);
        let qd: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
        let mut h = vec![f64::NAN; n];
        robot.h(&vec![0.0; n], &qd, &mut h);
        // h_i = qd_{i+1}, the last one 0.
        let want: Vec<f64> = (0..n)
            .map(|i| if i + 1 < n { qd[i + 1] } else { 0.0 })
            .collect();
        assert_eq!(h, want, "n = {n}");
        let t = robot.kinetic_energy(&vec![0.0; n], &qd);
        let want_t: f64 = qd
            .iter()
            .enumerate()
            .map(|(i, v)| 0.5 * (i + 1) as f64 * v * v)
            .sum();
        assert!(close(t, want_t), "n = {n}: {t} vs {want_t}");
    }
}
