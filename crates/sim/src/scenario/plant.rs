//! `[plant]` and `[noise]`: what the plant adds to the rigid-body model,
//! and the measurement noise.

use super::{PerJoint, RobotSpec};
use serde::{Deserialize, Serialize};

/// Plant effects beyond the rigid-body model (`[plant]`); all absent in the
/// paper.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSpec {
    /// Every mass and inertia of the plant's robot (and of a payload's)
    /// times this factor (> 0), the controller not told: a model error for
    /// every controller (model-based ones believe `[robot]`). Absent = 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_scale: Option<f64>,
    /// Actuator limits `|u_i| <= torque_limit_i` (N or N m, > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<PerJoint>,
    /// Joint friction `F(q, qd)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    /// A change of the robot's parameters during the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadSpec>,
    /// External disturbances `d(t)` (summed), `[[plant.disturbance]]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub disturbance: Vec<DisturbanceSpec>,
}

/// Viscous plus Coulomb friction `F = viscous qd + coulomb sgn(qd)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous coefficients (N s/m or N m s/rad, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub viscous: PerJoint,
    /// Coulomb levels (N or N m, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub coulomb: PerJoint,
}

fn zero_per_joint() -> PerJoint {
    PerJoint::Scalar(0.0)
}

/// From time `t` the plant uses other parameters: either the cylindrical
/// robot's `m_r` changed (the payload) or a full parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Time of the change (s, >= 0).
    pub t: f64,
    /// New upper-arm mass `m_R` (kg) of the cylindrical robot, other
    /// parameters unchanged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_r: Option<f64>,
    /// A full new robot (same kind as `[robot]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
}

/// One external disturbance `d(t)`, per joint (`kind = "sinusoid" |
/// "constant" | "step"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// `amplitude_i sin(2 pi frequency_hz_i t + phase_i)`.
    Sinusoid {
        /// Amplitudes (N or N m).
        amplitude: PerJoint,
        /// Frequencies (Hz, >= 0).
        frequency_hz: PerJoint,
        /// Phases (rad). Default 0.
        #[serde(default = "zero_per_joint")]
        phase: PerJoint,
    },
    /// A constant `value_i`.
    Constant {
        /// The values (N or N m).
        value: PerJoint,
    },
    /// `value_i` for `t >= t_on`, zero before.
    Step {
        /// Switch-on time (s, >= 0).
        t_on: f64,
        /// The values (N or N m).
        value: PerJoint,
    },
}

/// Additive Gaussian measurement noise on `q` and `qd` (`[noise]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviations on `q` (m or rad, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub q_std: PerJoint,
    /// Standard deviations on `qd` (m/s or rad/s, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub qd_std: PerJoint,
    /// Seed of the deterministic generator. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_seed() -> u64 {
    1
}
