//! A robot chosen at run time.
//!
//! [`AnyRobot`] wraps every robot of `robot-model` and implements
//! [`RobotDynamics`] and [`Kinematics`] by `match`, so a scenario picks the
//! robot from a file while the runner stays statically dispatched (no
//! virtual call in the hot loop; each arm forwards to the robot's own,
//! possibly closed-form, implementation).

use faer::MatMut;
use robot_model::urdf::UrdfRobot;
use robot_model::{
    CylindricalRobot, DynamicsWorkspace, Joint, Kinematics, MassScaled, ModelError, RobotDynamics,
    TwoLinkPlanar,
};

/// Any robot of `robot-model`.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyRobot {
    /// The paper's R2P cylindrical robot, `q = [gamma, psi, z]`.
    Cylindrical(CylindricalRobot),
    /// The classic two-link planar arm, `q = [q1, q2]`.
    TwoLink(TwoLinkPlanar),
    /// A serial arm from a URDF file (boxed: its per-body tables are large).
    Urdf(Box<UrdfRobot>),
    /// One of these with every mass and inertia scaled (a plant heavier or
    /// lighter than the robot its controller was built for).
    Scaled(Box<MassScaled<AnyRobot>>),
}

impl AnyRobot {
    /// What the robot is, in a few words (for reports).
    pub fn description(&self) -> String {
        match self {
            Self::Cylindrical(_) => "the cylindrical R2P robot (3 joints)".into(),
            Self::TwoLink(_) => "the two-link planar arm (2 joints)".into(),
            Self::Urdf(r) => format!(
                "the URDF arm `{}` ({} joints, tool link `{}`, g = {} m/s^2)",
                r.name(),
                RobotDynamics::dof(r.as_ref()),
                r.tool_link(),
                r.gravity_magnitude()
            ),
            Self::Scaled(r) => format!(
                "{} with every mass and inertia times {}",
                r.inner().description(),
                r.scale()
            ),
        }
    }
}

impl From<UrdfRobot> for AnyRobot {
    fn from(r: UrdfRobot) -> Self {
        Self::Urdf(Box::new(r))
    }
}

impl From<CylindricalRobot> for AnyRobot {
    fn from(r: CylindricalRobot) -> Self {
        Self::Cylindrical(r)
    }
}

impl From<TwoLinkPlanar> for AnyRobot {
    fn from(r: TwoLinkPlanar) -> Self {
        Self::TwoLink(r)
    }
}

macro_rules! dispatch {
    ($self:ident, $r:ident => $e:expr) => {
        match $self {
            AnyRobot::Cylindrical($r) => $e,
            AnyRobot::TwoLink($r) => $e,
            AnyRobot::Urdf(boxed) => {
                let $r: &UrdfRobot = boxed;
                $e
            }
            AnyRobot::Scaled(boxed) => {
                let $r: &MassScaled<AnyRobot> = boxed;
                $e
            }
        }
    };
}

/// The two-link arm's forward dynamics (a Cholesky solve), kept out of line
/// so that [`AnyRobot::forward_dynamics`] stays small enough to inline.
#[inline(never)]
fn two_link_forward_dynamics(
    r: &TwoLinkPlanar,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ws: &mut DynamicsWorkspace,
    qdd_out: &mut [f64],
) {
    r.forward_dynamics(q, qd, u, ws, qdd_out)
}

/// A URDF arm's forward dynamics (articulated-body algorithm), out of line
/// as the two-link arm's.
#[inline(never)]
fn urdf_forward_dynamics(
    r: &UrdfRobot,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ws: &mut DynamicsWorkspace,
    qdd_out: &mut [f64],
) {
    r.forward_dynamics(q, qd, u, ws, qdd_out)
}

/// A scaled robot's forward dynamics, out of line as the two-link arm's.
#[inline(never)]
fn scaled_forward_dynamics(
    r: &MassScaled<AnyRobot>,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ws: &mut DynamicsWorkspace,
    qdd_out: &mut [f64],
) {
    r.forward_dynamics(q, qd, u, ws, qdd_out)
}

impl RobotDynamics for AnyRobot {
    fn joints(&self) -> &[Joint] {
        dispatch!(self, r => r.joints())
    }
    #[inline]
    fn dof(&self) -> usize {
        dispatch!(self, r => RobotDynamics::dof(r))
    }
    #[inline]
    fn mass_matrix(&self, q: &[f64], out: MatMut<'_, f64>) {
        dispatch!(self, r => r.mass_matrix(q, out))
    }
    #[inline]
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], out: MatMut<'_, f64>) {
        dispatch!(self, r => r.coriolis_matrix(q, qd, out))
    }
    #[inline]
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        dispatch!(self, r => r.h(q, qd, out))
    }
    #[inline]
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        dispatch!(self, r => r.gravity(q, out))
    }
    #[inline]
    fn friction(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        dispatch!(self, r => r.friction(q, qd, out))
    }
    #[inline]
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        dispatch!(self, r => r.kinetic_energy(q, qd))
    }
    #[inline]
    fn potential_energy(&self, q: &[f64]) -> f64 {
        dispatch!(self, r => r.potential_energy(q))
    }
    #[inline]
    fn mass_bounds(&self) -> (f64, f64) {
        dispatch!(self, r => r.mass_bounds())
    }
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        dispatch!(self, r => r.mass_diagonal_lower_bounds(out))
    }
    /// Always inlined: the cylindrical robot's closed form then sits in the
    /// integrator's stage code (its inputs and outputs stay in registers);
    /// the two-link arm's solve remains a call.
    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ws: &mut DynamicsWorkspace,
        qdd_out: &mut [f64],
    ) {
        match self {
            AnyRobot::Cylindrical(r) => r.forward_dynamics(q, qd, u, ws, qdd_out),
            AnyRobot::TwoLink(r) => two_link_forward_dynamics(r, q, qd, u, ws, qdd_out),
            AnyRobot::Urdf(r) => urdf_forward_dynamics(r, q, qd, u, ws, qdd_out),
            AnyRobot::Scaled(r) => scaled_forward_dynamics(r, q, qd, u, ws, qdd_out),
        }
    }
    #[inline]
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ws: &mut DynamicsWorkspace,
        u_out: &mut [f64],
    ) {
        dispatch!(self, r => r.inverse_dynamics(q, qd, qdd, ws, u_out))
    }
}

impl Kinematics for AnyRobot {
    #[inline]
    fn dof(&self) -> usize {
        dispatch!(self, r => Kinematics::dof(r))
    }
    fn axis_names(&self) -> &[&'static str] {
        dispatch!(self, r => r.axis_names())
    }
    #[inline]
    fn task_dim(&self) -> usize {
        dispatch!(self, r => r.task_dim())
    }
    #[inline]
    fn forward_kinematics(&self, q: &[f64], p_out: &mut [f64]) {
        dispatch!(self, r => r.forward_kinematics(q, p_out))
    }
    #[inline]
    fn jacobian(&self, q: &[f64], out: MatMut<'_, f64>) {
        dispatch!(self, r => r.jacobian(q, out))
    }
    #[inline]
    fn inverse_kinematics(
        &self,
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
        q_out: &mut [f64],
        qd_out: &mut [f64],
        qdd_out: &mut [f64],
    ) -> Result<(), ModelError> {
        dispatch!(self, r => r.inverse_kinematics(p, pd, pdd, q_out, qd_out, qdd_out))
    }
    fn inverse_kinematics_uses_start(&self) -> bool {
        dispatch!(self, r => r.inverse_kinematics_uses_start())
    }
    #[inline]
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
        dispatch!(self, r => r.inverse_kinematics_near(q_near, p, pd, pdd, q_out, qd_out, qdd_out))
    }
}
