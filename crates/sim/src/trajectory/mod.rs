//! Reference trajectories: joint reference `(q_d, qd_d, qdd_d)` at any
//! time, and for task-space paths the desired point `p_d`.
//!
//! Every derivative is analytic (no finite differences): sums of sinusoids
//! are differentiated term by term ([`SumOfSinusoids`]), task-space paths go
//! through the robot's analytic inverse kinematics with rates
//! ([`TaskSpacePath`]), and the minimum-jerk profile is a quintic
//! ([`MinimumJerk`]). Joint-space
//! references need no kinematics. [`paper_path`] is the paper's circle
//! (eqs. 32-34) exactly.

mod any;
mod joint;
mod sinusoid;
mod task;

pub use any::AnyTrajectory;
pub use joint::{JointSinusoids, MinimumJerk};
pub use sinusoid::{SinusoidTerm, SumOfSinusoids, Wave};
pub use task::{MAX_TASK_DIM, TaskSpacePath, min_task_radius, paper_axes, paper_path};

use crate::SimError;

/// A reference generator.
pub trait Trajectory {
    /// Number of joints of `q_d`.
    fn dof(&self) -> usize;
    /// Dimension of the desired task-space point `p_d` the reference gives
    /// itself: 0 (the default) for a joint-space reference, whose `p_d`, if
    /// a run wants one, is the forward kinematics of `q_d`.
    fn task_dim(&self) -> usize {
        0
    }
    /// Joint reference and desired task-space point at `t`; `Err` if the
    /// kinematics refuse the point. Slices have lengths `dof` (`q_d`, `qd_d`,
    /// `qdd_d`) and `task_dim` (`p_d`). Does not allocate.
    fn sample(
        &self,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
        p_d: &mut [f64],
    ) -> Result<(), SimError>;
}
