//! # model-ctrl
//!
//! The model-based baselines an adaptive controller is measured against,
//! for any robot described by `robot_model::RobotDynamics`:
//! [`ComputedTorque`] (`u = M(q) v + h(q, qd) + G(q)` with the outer loop
//! `v = qdd_d - Kv edot - Kp e`) and [`PdGravity`] (`u = -K e_f + G(q)`).
//!
//! **Key design decision:** a baseline owns the model it *believes*, a value
//! of any `RobotDynamics` type, separate from the plant it drives; a model
//! error is a different model value, e.g. the robot wrapped in
//! `robot_model::MassScaled` (every mass and inertia 20 % high). Both
//! implement `adaptive_ctrl::Controller` with an empty adaptive state, so a
//! simulator runs them exactly as it runs the adaptive controllers. This
//! crate is the one place where a controller depends on `robot-model`:
//! `adaptive-ctrl` knows no model, deliberately.
//!
//! Neither allocates after construction (scratch sized once; tested).
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod computed_torque;
mod error;
mod gains;
mod pd_gravity;

pub use computed_torque::ComputedTorque;
pub use error::ModelCtrlError;
pub use pd_gravity::PdGravity;
