//! # robot-model
//!
//! Rigid-body dynamics and kinematics of serial robot manipulators, written so
//! that controllers and simulators can be reused across robots.
//!
//! **Key design decision:** robots are described by two small traits,
//! [`RobotDynamics`] (the terms of `M(q) qdd + C(q, qd) qd + G(q) + F(q, qd) = u`)
//! and [`Kinematics`] (task-space map, Jacobian, inverse with rates). Every hot
//! function writes into caller-owned buffers and never allocates; forward and
//! inverse dynamics of *any* robot go through a reusable [`DynamicsWorkspace`]
//! (faer Cholesky), and robots with closed forms override them.
//!
//! CONTRACT NOTE (for parallel development): the trait signatures below are
//! the workspace-wide contract used by `adaptive-ctrl` tests and `sim`.
//! Implementations may add items but must not change these signatures.
#![deny(missing_docs)]

mod cylindrical;
mod dynamics;
mod error;
mod kinematics;
mod two_link;

pub use cylindrical::{CylindricalParams, CylindricalRobot};
pub use dynamics::{DynamicsWorkspace, RobotDynamics};
pub use error::ModelError;
pub use kinematics::Kinematics;
pub use two_link::{Elbow, LinkMassModel, TwoLinkParams, TwoLinkPlanar};
