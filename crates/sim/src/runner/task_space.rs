//! The task space of a run's records: which point of the robot `p` is, and
//! so the desired point `p_d` of a joint-space reference.

use robot_model::{Kinematics, RobotDynamics};

use crate::plant::Plant;

/// How a run maps joint positions to the task-space point it records.
///
/// A run without a task space records joint quantities only. With one,
/// every record carries `p = map(robot, q)` of the robot at that time (the
/// payload robot after a payload change) and `p_d`: the reference's own
/// point for a task-space path, else `map(nominal robot, q_d)`.
///
/// ```
/// use robot_model::{CylindricalParams, CylindricalRobot};
/// use sim::runner::TaskSpace;
///
/// let robot = CylindricalRobot::new(CylindricalParams::paper())?;
/// let space = TaskSpace::forward_kinematics(&robot);
/// assert_eq!(space.axis_names(), ["x", "y", "z"]);
/// let mut p = [0.0; 3];
/// space.point(&robot, &[0.2, 0.0, 0.5], &mut p);
/// assert_eq!(p, [0.2, 0.0, 0.5]); // reach 0.2 m along x, stroke 0.5 m
/// # Ok::<(), robot_model::ModelError>(())
/// ```
pub struct TaskSpace<R> {
    axes: Vec<&'static str>,
    map: fn(&R, &[f64], &mut [f64]),
}

impl<R> TaskSpace<R> {
    /// A task space with these axis names and this map from `(robot, q)`
    /// to the point (of length `axes.len()`; it must not allocate).
    pub fn new(axes: Vec<&'static str>, map: fn(&R, &[f64], &mut [f64])) -> Self {
        Self { axes, map }
    }

    /// Dimension of the point.
    pub fn dim(&self) -> usize {
        self.axes.len()
    }

    /// Names of the coordinates of the point.
    pub fn axis_names(&self) -> &[&'static str] {
        &self.axes
    }

    /// The point of `robot` at joint positions `q`, into `p` (length [`dim`](Self::dim)).
    #[inline]
    pub fn point(&self, robot: &R, q: &[f64], p: &mut [f64]) {
        (self.map)(robot, q, p)
    }
}

impl<R: Kinematics> TaskSpace<R> {
    /// The robot's own forward kinematics and axis names.
    pub fn forward_kinematics(robot: &R) -> Self {
        Self::new(robot.axis_names().to_vec(), |r, q, p| {
            r.forward_kinematics(q, p)
        })
    }
}

impl<R> Clone for TaskSpace<R> {
    fn clone(&self) -> Self {
        Self {
            axes: self.axes.clone(),
            map: self.map,
        }
    }
}

impl<R> std::fmt::Debug for TaskSpace<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TaskSpace")
            .field("axes", &self.axes)
            .finish_non_exhaustive()
    }
}

/// The task-space part of a run's records: the space, if any, and whether
/// the reference gives `p_d` itself.
pub(super) struct TaskRecords<R> {
    space: Option<TaskSpace<R>>,
    from_reference: bool,
}

impl<R> TaskRecords<R> {
    pub(super) fn new(space: Option<TaskSpace<R>>, reference_task_dim: usize) -> Self {
        Self {
            space,
            from_reference: reference_task_dim > 0,
        }
    }

    /// Move the records out, leaving none.
    pub(super) fn take(&mut self) -> Self {
        Self {
            space: self.space.take(),
            from_reference: self.from_reference,
        }
    }

    /// Dimension of the recorded `p` and `p_d` (0 without a task space).
    pub(super) fn dim(&self) -> usize {
        self.space.as_ref().map_or(0, TaskSpace::dim)
    }

    /// `p` of the robot at time `t` (the payload robot after a change).
    #[inline]
    pub(super) fn p(&self, plant: &Plant<R>, t: f64, q: &[f64], p: &mut [f64])
    where
        R: RobotDynamics,
    {
        if let Some(space) = &self.space {
            space.point(plant.robot_at(t), q, p);
        }
    }

    /// The `p_d` to record: the reference's own, or the map of `q_d` on the
    /// nominal robot (written into `scratch`); empty without a task space.
    #[inline]
    pub(super) fn p_d<'b>(
        &self,
        plant: &Plant<R>,
        q_d: &[f64],
        reference: &'b [f64],
        scratch: &'b mut [f64],
    ) -> &'b [f64]
    where
        R: RobotDynamics,
    {
        match &self.space {
            None => &[],
            Some(_) if self.from_reference => reference,
            Some(space) => {
                space.point(plant.robot(), q_d, scratch);
                scratch
            }
        }
    }
}
