//! A trajectory chosen at run time.

use super::{JointSinusoids, MinimumJerk, TaskSpacePath, Trajectory};
use crate::SimError;
use crate::robot::AnyRobot;

/// Any trajectory of this module for a run-time robot; dispatches by `match`.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyTrajectory {
    /// Task-space path through inverse kinematics.
    Task(TaskSpacePath<AnyRobot>),
    /// Joint-space sinusoids.
    Joint(JointSinusoids),
    /// Minimum-jerk point to point.
    MinJerk(MinimumJerk),
}

impl Trajectory for AnyTrajectory {
    fn dof(&self) -> usize {
        match self {
            Self::Task(t) => t.dof(),
            Self::Joint(t) => t.dof(),
            Self::MinJerk(t) => t.dof(),
        }
    }
    fn task_dim(&self) -> usize {
        match self {
            Self::Task(t) => t.task_dim(),
            Self::Joint(t) => t.task_dim(),
            Self::MinJerk(t) => t.task_dim(),
        }
    }
    #[inline]
    fn sample(
        &self,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
        p_d: &mut [f64],
    ) -> Result<(), SimError> {
        match self {
            Self::Task(x) => x.sample(t, q_d, qd_d, qdd_d, p_d),
            Self::Joint(x) => x.sample(t, q_d, qd_d, qdd_d, p_d),
            Self::MinJerk(x) => x.sample(t, q_d, qd_d, qdd_d, p_d),
        }
    }
}
