//! Joint-space references: sinusoids per joint and minimum-jerk motions.

use super::Trajectory;
use super::sinusoid::{SinCosCache, SumOfSinusoids};
use crate::SimError;
use crate::plant::{check_len, finite};

/// Joint-space sinusoids, one [`SumOfSinusoids`] per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSinusoids {
    /// One function per joint (length `dof`).
    pub joints: Vec<SumOfSinusoids>,
}

impl JointSinusoids {
    /// Validate the joint functions (at least one; finite numbers, positive periods).
    pub fn new(joints: Vec<SumOfSinusoids>) -> Result<Self, SimError> {
        if joints.is_empty() {
            return Err(SimError::InvalidCount {
                field: "joints",
                value: 0,
                reason: "needs one function per joint",
            });
        }
        joints.iter().try_for_each(SumOfSinusoids::validate)?;
        Ok(Self { joints })
    }
}

impl Trajectory for JointSinusoids {
    fn dof(&self) -> usize {
        self.joints.len()
    }
    #[inline]
    fn sample(
        &self,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
        _p_d: &mut [f64],
    ) -> Result<(), SimError> {
        let mut cache = SinCosCache::new();
        for (i, j) in self.joints.iter().enumerate() {
            let (v, vd, vdd) = j.eval_cached(t, &mut cache);
            q_d[i] = v;
            qd_d[i] = vd;
            qdd_d[i] = vdd;
        }
        Ok(())
    }
}

/// Minimum-jerk point-to-point motion from `q0` to `q1`:
/// `q_d = q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5)`, `s = (t - t0) / duration`,
/// holding `q0` before `t0` and `q1` after `t0 + duration` (zero velocity and
/// acceleration at both ends).
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumJerk {
    /// Start configuration.
    pub q0: Vec<f64>,
    /// End configuration.
    pub q1: Vec<f64>,
    /// Start time (s).
    pub t0: f64,
    /// Duration of the motion (s), `> 0`.
    pub duration: f64,
}

impl MinimumJerk {
    /// Validate lengths (`q1` as long as `q0`, at least one joint) and numbers.
    pub fn new(q0: Vec<f64>, q1: Vec<f64>, t0: f64, duration: f64) -> Result<Self, SimError> {
        if q0.is_empty() {
            return Err(SimError::InvalidCount {
                field: "q0",
                value: 0,
                reason: "needs one position per joint",
            });
        }
        check_len("q1", q0.len(), q1.len())?;
        q0.iter()
            .chain(&q1)
            .try_for_each(|&x| finite("min_jerk.q", x))?;
        finite("min_jerk.t0", t0)?;
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(SimError::InvalidParameter {
                field: "min_jerk.duration",
                value: duration,
                reason: "must be finite and > 0",
            });
        }
        Ok(Self {
            q0,
            q1,
            t0,
            duration,
        })
    }
}

impl Trajectory for MinimumJerk {
    fn dof(&self) -> usize {
        self.q0.len()
    }
    #[inline]
    fn sample(
        &self,
        t: f64,
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
        _p_d: &mut [f64],
    ) -> Result<(), SimError> {
        let d = self.duration;
        let s = ((t - self.t0) / d).clamp(0.0, 1.0);
        let moving = t > self.t0 && t < self.t0 + d;
        let s2 = s * s;
        let s3 = s2 * s;
        let pos = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let (vel, acc) = if moving {
            (
                s2 * (30.0 - 60.0 * s + 30.0 * s2) / d,
                s * (60.0 - 180.0 * s + 120.0 * s2) / (d * d),
            )
        } else {
            (0.0, 0.0)
        };
        for i in 0..q_d.len() {
            let delta = self.q1[i] - self.q0[i];
            q_d[i] = self.q0[i] + delta * pos;
            qd_d[i] = delta * vel;
            qdd_d[i] = delta * acc;
        }
        Ok(())
    }
}
