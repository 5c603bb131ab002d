//! # robot-model
//!
//! Rigid-body dynamics and kinematics of serial robot manipulators, written so
//! that controllers and simulators can be reused across robots. Two robots are
//! provided: the paper's three-link cylindrical (R2P) robot
//! ([`CylindricalRobot`], paper eqs. 29-31) and the classic two-link planar
//! arm ([`TwoLinkPlanar`]), which proves the traits serve other robots; and
//! any fixed-base serial arm read from a URDF ([`UrdfRobot`], module
//! [`urdf`], with its own RNEA, CRBA and ABA on stack arrays), with bundled
//! models ([`urdf::bundled`]: the UR5e and the two robots above).
//!
//! **Key design decision:** robots are described by two small traits,
//! [`RobotDynamics`] (the terms of `M(q) qdd + C(q, qd) qd + G(q) + F(q, qd) = u`)
//! and [`Kinematics`] (task-space map, Jacobian, inverse with rates). Every hot
//! function writes into caller-owned buffers and never allocates; forward and
//! inverse dynamics of *any* robot go through a reusable [`DynamicsWorkspace`]
//! (faer in-place Cholesky, scratch allocated once), and robots with closed
//! forms override them. Parameters are validated once, at construction
//! ([`ModelError`]); afterwards every dynamics method is infallible, and a
//! numerical breakdown shows up as NaN (checked by the simulator once per
//! step), never as a panic.
//!
//! The Coriolis matrix is the Christoffel one, so `Mdot - 2C` is
//! skew-symmetric (paper Prop. II), and each robot documents eigenvalue
//! bounds of `M(q)` ([`RobotDynamics::mass_bounds`], paper Prop. I).
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod cylindrical;
mod dynamics;
mod error;
mod joint;
mod kinematics;
mod scaled;
mod two_link;
pub mod urdf;

/// The faer of the traits' matrix views (`MatMut`, `MatRef`), so that a robot
/// written elsewhere needs no faer dependency of its own.
pub use faer;

pub use cylindrical::{CylindricalParams, CylindricalRobot};
pub use dynamics::{
    DynamicsWorkspace, RobotDynamics, STACK_DOF, forward_dynamics_cholesky,
    inverse_dynamics_generic,
};
pub use error::ModelError;
pub use joint::{Joint, JointKind};
pub use kinematics::Kinematics;
pub use scaled::MassScaled;
pub use two_link::{Elbow, LinkMassModel, TwoLinkParams, TwoLinkPlanar};
pub use urdf::{JointLimits, UrdfRobot};
