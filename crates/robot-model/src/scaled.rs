//! A robot with every link's mass and inertia multiplied by one factor.
//!
//! The rigid-body terms are linear in the inertial parameters, so scaling
//! every mass and inertia tensor by `s` (geometry and centres of mass kept)
//! scales `M`, `C`, `G`, the energies and the mass bounds by `s` exactly:
//! [`MassScaled`] computes them from the wrapped robot, for any
//! [`RobotDynamics`]. It models a mass error of a controller's model (a
//! computed-torque law that believes every link 20 % heavier) or of a plant
//! the controller was not told about. The robot's own friction is not an
//! inertial term and is not scaled.

use faer::MatMut;

use crate::dynamics::{DynamicsWorkspace, RobotDynamics, STACK_DOF, forward_dynamics_cholesky};
use crate::{Joint, Kinematics, ModelError};

/// `robot` with every mass and inertia times [`scale`](Self::scale).
#[derive(Debug, Clone, PartialEq)]
pub struct MassScaled<R> {
    robot: R,
    scale: f64,
}

impl<R: RobotDynamics> MassScaled<R> {
    /// `robot` with its inertial parameters times `scale` (finite, > 0).
    pub fn new(robot: R, scale: f64) -> Result<Self, ModelError> {
        if !scale.is_finite() {
            return Err(ModelError::NonFinite {
                field: "mass_scale",
                value: scale,
            });
        }
        if scale <= 0.0 {
            return Err(ModelError::NotPositive {
                field: "mass_scale",
                value: scale,
            });
        }
        Ok(Self { robot, scale })
    }

    /// The factor on every mass and inertia.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The robot with its own parameters.
    pub fn inner(&self) -> &R {
        &self.robot
    }
}

fn scale_mat(s: f64, mut m: MatMut<'_, f64>) {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            m[(i, j)] *= s;
        }
    }
}

fn scale_vec(s: f64, v: &mut [f64]) {
    for x in v {
        *x *= s;
    }
}

impl<R: RobotDynamics> RobotDynamics for MassScaled<R> {
    fn joints(&self) -> &[Joint] {
        self.robot.joints()
    }
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    fn mass_matrix(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        self.robot.mass_matrix(q, out.as_mut());
        scale_mat(self.scale, out);
    }
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], mut out: MatMut<'_, f64>) {
        self.robot.coriolis_matrix(q, qd, out.as_mut());
        scale_mat(self.scale, out);
    }
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.robot.h(q, qd, out);
        scale_vec(self.scale, out);
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        self.robot.gravity(q, out);
        scale_vec(self.scale, out);
    }
    fn friction(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.robot.friction(q, qd, out);
    }
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.scale * self.robot.kinetic_energy(q, qd)
    }
    fn potential_energy(&self, q: &[f64]) -> f64 {
        self.scale * self.robot.potential_energy(q)
    }
    fn mass_bounds(&self) -> (f64, f64) {
        let (lo, hi) = self.robot.mass_bounds();
        (self.scale * lo, self.scale * hi)
    }
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        self.robot.mass_diagonal_lower_bounds(out);
        scale_vec(self.scale, out);
    }
    /// `s (M qdd + h + G) + F = u` is `M qdd + h + G + F = u'` with
    /// `u' = (u - F) / s + F`: the wrapped robot's own (closed-form or
    /// articulated-body) solve on `u'`. Above [`STACK_DOF`] joints, the
    /// generic Cholesky solve on the scaled terms.
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ws: &mut DynamicsWorkspace,
        qdd_out: &mut [f64],
    ) {
        let n = self.robot.dof();
        if n > STACK_DOF || u.len() != n {
            forward_dynamics_cholesky(self, q, qd, u, ws, qdd_out);
            return;
        }
        let mut f = [0.0; STACK_DOF];
        self.robot.friction(q, qd, &mut f[..n]);
        let mut u_inner = [0.0; STACK_DOF];
        for ((ui, &u), &f) in u_inner.iter_mut().zip(u).zip(&f[..n]) {
            *ui = (u - f) / self.scale + f;
        }
        self.robot
            .forward_dynamics(q, qd, &u_inner[..n], ws, qdd_out);
    }
    /// `u = s (M qdd + h + G + F) - (s - 1) F`, from the wrapped robot's.
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ws: &mut DynamicsWorkspace,
        u_out: &mut [f64],
    ) {
        self.robot.inverse_dynamics(q, qd, qdd, ws, u_out);
        scale_vec(self.scale, u_out);
        let n = u_out.len();
        if n <= STACK_DOF {
            let mut f = [0.0; STACK_DOF];
            self.robot.friction(q, qd, &mut f[..n]);
            for (u, &f) in u_out.iter_mut().zip(&f[..n]) {
                *u -= (self.scale - 1.0) * f;
            }
        } else {
            let mut f = vec![0.0; n];
            self.robot.friction(q, qd, &mut f);
            for (u, &f) in u_out.iter_mut().zip(&f) {
                *u -= (self.scale - 1.0) * f;
            }
        }
    }
}

/// Scaling masses moves nothing: the kinematics are the wrapped robot's.
impl<R: Kinematics> Kinematics for MassScaled<R> {
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    fn axis_names(&self) -> &[&'static str] {
        self.robot.axis_names()
    }
    fn task_dim(&self) -> usize {
        self.robot.task_dim()
    }
    fn forward_kinematics(&self, q: &[f64], p_out: &mut [f64]) {
        self.robot.forward_kinematics(q, p_out)
    }
    fn jacobian(&self, q: &[f64], out: MatMut<'_, f64>) {
        self.robot.jacobian(q, out)
    }
    fn inverse_kinematics(
        &self,
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
        q_out: &mut [f64],
        qd_out: &mut [f64],
        qdd_out: &mut [f64],
    ) -> Result<(), ModelError> {
        self.robot
            .inverse_kinematics(p, pd, pdd, q_out, qd_out, qdd_out)
    }
    fn inverse_kinematics_uses_start(&self) -> bool {
        self.robot.inverse_kinematics_uses_start()
    }
    fn inverse_kinematics_near(
        &self,
        q_near: &[f64],
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
        q_out: &mut [f64],
        qd_out: &mut [f64],
        qdd_out: &mut [f64],
    ) -> Result<(), ModelError> {
        self.robot
            .inverse_kinematics_near(q_near, p, pd, pdd, q_out, qd_out, qdd_out)
    }
}
