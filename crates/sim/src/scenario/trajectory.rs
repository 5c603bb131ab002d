//! `[trajectory]`: the reference the controller tracks.

use serde::{Deserialize, Serialize};

/// Sine or cosine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WaveSpec {
    /// `sin`.
    #[default]
    Sin,
    /// `cos`.
    Cos,
}

/// One term `amplitude * wave(2 pi t / period + phase)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidTermSpec {
    /// Amplitude (m or rad).
    pub amplitude: f64,
    /// Period (s), > 0.
    pub period: f64,
    /// Phase (rad). Default 0.
    #[serde(default)]
    pub phase: f64,
    /// `sin` or `cos`. Default `sin`.
    #[serde(default)]
    pub wave: WaveSpec,
}

/// `offset + sum of terms`, one coordinate of a reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumOfSinusoidsSpec {
    /// Constant part (m or rad). Default 0.
    #[serde(default)]
    pub offset: f64,
    /// The sinusoidal terms. Default none.
    #[serde(default)]
    pub terms: Vec<SinusoidTermSpec>,
}

/// The reference (`[trajectory]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// The paper's path, eqs. 32-34 (cylindrical robot only).
    Paper {},
    /// A task-space path, one sum of sinusoids per task axis, mapped to joint
    /// space by the analytic inverse kinematics with rates.
    Task {
        /// One entry per task axis (x, y[, z]).
        axes: Vec<SumOfSinusoidsSpec>,
    },
    /// A joint-space reference, one sum of sinusoids per joint.
    Joint {
        /// One entry per joint.
        joints: Vec<SumOfSinusoidsSpec>,
    },
    /// A minimum-jerk point-to-point move from `q0` to `q1` in joint space,
    /// starting at `t0` and lasting `duration`; at rest before and after.
    MinJerk {
        /// Start configuration.
        q0: Vec<f64>,
        /// End configuration.
        q1: Vec<f64>,
        /// Start time (s). Default 0.
        #[serde(default)]
        t0: f64,
        /// Duration of the move (s), > 0.
        duration: f64,
    },
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        Self::Paper {}
    }
}
