//! Reference trajectories: joint reference `(q_d, qd_d, qdd_d)` and the
//! desired task-space point `p_d` at any time.
//!
//! Every derivative is analytic (no finite differences): sums of sinusoids
//! are differentiated term by term, task-space paths go through the robot's
//! analytic inverse kinematics with rates, and the minimum-jerk profile is a
//! quintic. [`paper_path`] is the paper's circle (eqs. 32-34) exactly.

use std::f64::consts::TAU;

use robot_model::Kinematics;

use crate::SimError;
use crate::plant::{check_len, finite};
use crate::robot::AnyRobot;

/// Largest task-space dimension supported (stack scratch in [`TaskSpacePath::sample`]).
pub const MAX_TASK_DIM: usize = 6;

/// A reference generator.
pub trait Trajectory {
    /// Number of joints of `q_d`.
    fn dof(&self) -> usize;
    /// Dimension of `p_d`.
    fn task_dim(&self) -> usize;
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

/// `sin` or `cos`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wave {
    /// `sin(2 pi t / period + phase)`.
    #[default]
    Sin,
    /// `cos(2 pi t / period + phase)`.
    Cos,
}

/// One term `amplitude * wave(2 pi t / period + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinusoidTerm {
    /// Amplitude (m or rad).
    pub amplitude: f64,
    /// Period (s), `> 0`.
    pub period: f64,
    /// Phase (rad).
    pub phase: f64,
    /// `sin` or `cos` (a cos term reproduces a formula written with cos
    /// bit-for-bit, where `sin(.. + pi/2)` would differ in the last bits).
    pub kind: Wave,
}

impl SinusoidTerm {
    /// Value, first and second time derivative at `t`.
    ///
    /// The argument is evaluated as `2 pi t / period + phase`, the order in
    /// which the paper writes it.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let (s, c) = libm::sincos(TAU * t / self.period + self.phase);
        self.eval_with(s, c)
    }

    /// As [`eval`](Self::eval) given `(sin, cos)` of this term's argument
    /// at `t` (so terms sharing period and phase share one `sin_cos`).
    #[inline]
    fn eval_with(&self, s: f64, c: f64) -> (f64, f64, f64) {
        let w = TAU / self.period;
        let a = self.amplitude;
        match self.kind {
            Wave::Sin => (a * s, a * w * c, -a * w * w * s),
            Wave::Cos => (a * c, -a * w * s, -a * w * w * c),
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        finite("sinusoid.amplitude", self.amplitude)?;
        finite("sinusoid.phase", self.phase)?;
        if !(self.period > 0.0 && self.period.is_finite()) {
            return Err(SimError::InvalidParameter {
                field: "sinusoid.period",
                value: self.period,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// `offset + sum_i terms_i(t)`: one coordinate of a path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SumOfSinusoids {
    /// Constant part (m or rad).
    pub offset: f64,
    /// The sinusoidal terms.
    pub terms: Vec<SinusoidTerm>,
}

impl SumOfSinusoids {
    /// A constant.
    pub fn constant(offset: f64) -> Self {
        Self {
            offset,
            terms: Vec::new(),
        }
    }

    /// `offset + amplitude * wave(2 pi t / period)`.
    pub fn single(offset: f64, amplitude: f64, period: f64, kind: Wave) -> Self {
        Self {
            offset,
            terms: vec![SinusoidTerm {
                amplitude,
                period,
                phase: 0.0,
                kind,
            }],
        }
    }

    /// Value, first and second time derivative at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        self.eval_cached(t, &mut SinCosCache::new())
    }

    /// As [`eval`](Self::eval), reusing `sin_cos` of the argument of the
    /// previous term seen by `cache` when period and phase are the same
    /// (bit-identical: the argument is the same expression of the same numbers).
    #[inline]
    fn eval_cached(&self, t: f64, cache: &mut SinCosCache) -> (f64, f64, f64) {
        let mut v = self.offset;
        let (mut vd, mut vdd) = (0.0, 0.0);
        for term in &self.terms {
            let (s, c) = cache.get(t, term);
            let (a, b, c) = term.eval_with(s, c);
            v += a;
            vd += b;
            vdd += c;
        }
        (v, vd, vdd)
    }

    /// Check that every number is finite and every period positive.
    pub fn validate(&self) -> Result<(), SimError> {
        finite("sinusoid.offset", self.offset)?;
        self.terms.iter().try_for_each(SinusoidTerm::validate)
    }
}

/// The last `(period, phase) -> (sin, cos)` of a sinusoid argument at one `t`.
struct SinCosCache {
    period: f64,
    phase: f64,
    sin: f64,
    cos: f64,
}

impl SinCosCache {
    #[inline]
    fn new() -> Self {
        Self {
            period: f64::NAN,
            phase: f64::NAN,
            sin: 0.0,
            cos: 0.0,
        }
    }

    #[inline]
    fn get(&mut self, t: f64, term: &SinusoidTerm) -> (f64, f64) {
        // NaN never compares equal, so the first call always computes.
        if term.period != self.period || term.phase != self.phase {
            let (s, c) = libm::sincos(TAU * t / term.period + term.phase);
            *self = Self {
                period: term.period,
                phase: term.phase,
                sin: s,
                cos: c,
            };
        }
        (self.sin, self.cos)
    }
}

/// A task-space path, one [`SumOfSinusoids`] per axis, mapped to the joints
/// by the analytic inverse kinematics with rates.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpacePath<K> {
    /// The robot's kinematics.
    pub kinematics: K,
    /// One coordinate function per task axis (length `task_dim`).
    pub axes: Vec<SumOfSinusoids>,
}

impl<K: Kinematics> TaskSpacePath<K> {
    /// Validate the axes against the kinematics (count, finiteness) and check
    /// that the inverse kinematics accept the point at `t = 0`.
    pub fn new(kinematics: K, axes: Vec<SumOfSinusoids>) -> Result<Self, SimError> {
        let td = kinematics.task_dim();
        if td > MAX_TASK_DIM {
            return Err(SimError::DimensionMismatch {
                field: "task_dim",
                expected: MAX_TASK_DIM,
                got: td,
            });
        }
        check_len("axes", td, axes.len())?;
        axes.iter().try_for_each(SumOfSinusoids::validate)?;
        let path = Self { kinematics, axes };
        let n = path.kinematics.dof();
        let (mut a, mut b, mut c, mut p) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; td]);
        path.sample(0.0, &mut a, &mut b, &mut c, &mut p)?;
        Ok(path)
    }
}

impl<K: Kinematics> Trajectory for TaskSpacePath<K> {
    fn dof(&self) -> usize {
        self.kinematics.dof()
    }
    fn task_dim(&self) -> usize {
        self.kinematics.task_dim()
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
        let td = self.axes.len();
        if td > MAX_TASK_DIM || p_d.len() != td {
            return Err(SimError::DimensionMismatch {
                field: "p_d",
                expected: td,
                got: p_d.len(),
            });
        }
        let mut pd = [0.0; MAX_TASK_DIM];
        let mut pdd = [0.0; MAX_TASK_DIM];
        // The paper's x and y share their argument 2 pi t / 10: one sin_cos.
        let mut cache = SinCosCache::new();
        for (i, axis) in self.axes.iter().enumerate() {
            let (v, vd, vdd) = axis.eval_cached(t, &mut cache);
            p_d[i] = v;
            pd[i] = vd;
            pdd[i] = vdd;
        }
        self.kinematics
            .inverse_kinematics(p_d, &pd[..td], &pdd[..td], q_d, qd_d, qdd_d)
            .map_err(|source| SimError::Kinematics { t, source })
    }
}

/// Joint-space sinusoids, one [`SumOfSinusoids`] per joint; `p_d` by forward kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSinusoids<K> {
    /// The robot's kinematics (for `p_d`).
    pub kinematics: K,
    /// One function per joint (length `dof`).
    pub joints: Vec<SumOfSinusoids>,
}

impl<K: Kinematics> JointSinusoids<K> {
    /// Validate the joint functions against the kinematics.
    pub fn new(kinematics: K, joints: Vec<SumOfSinusoids>) -> Result<Self, SimError> {
        check_len("joints", kinematics.dof(), joints.len())?;
        joints.iter().try_for_each(SumOfSinusoids::validate)?;
        Ok(Self { kinematics, joints })
    }
}

impl<K: Kinematics> Trajectory for JointSinusoids<K> {
    fn dof(&self) -> usize {
        self.kinematics.dof()
    }
    fn task_dim(&self) -> usize {
        self.kinematics.task_dim()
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
        let mut cache = SinCosCache::new();
        for (i, j) in self.joints.iter().enumerate() {
            let (v, vd, vdd) = j.eval_cached(t, &mut cache);
            q_d[i] = v;
            qd_d[i] = vd;
            qdd_d[i] = vdd;
        }
        self.kinematics.forward_kinematics(q_d, p_d);
        Ok(())
    }
}

/// Minimum-jerk point-to-point motion from `q0` to `q1`:
/// `q_d = q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5)`, `s = (t - t0) / duration`,
/// holding `q0` before `t0` and `q1` after `t0 + duration` (zero velocity and
/// acceleration at both ends); `p_d` by forward kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumJerk<K> {
    /// The robot's kinematics (for `p_d`).
    pub kinematics: K,
    /// Start configuration.
    pub q0: Vec<f64>,
    /// End configuration.
    pub q1: Vec<f64>,
    /// Start time (s).
    pub t0: f64,
    /// Duration of the motion (s), `> 0`.
    pub duration: f64,
}

impl<K: Kinematics> MinimumJerk<K> {
    /// Validate lengths and numbers.
    pub fn new(
        kinematics: K,
        q0: Vec<f64>,
        q1: Vec<f64>,
        t0: f64,
        duration: f64,
    ) -> Result<Self, SimError> {
        let n = kinematics.dof();
        check_len("q0", n, q0.len())?;
        check_len("q1", n, q1.len())?;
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
            kinematics,
            q0,
            q1,
            t0,
            duration,
        })
    }
}

impl<K: Kinematics> Trajectory for MinimumJerk<K> {
    fn dof(&self) -> usize {
        self.kinematics.dof()
    }
    fn task_dim(&self) -> usize {
        self.kinematics.task_dim()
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
        self.kinematics.forward_kinematics(q_d, p_d);
        Ok(())
    }
}

/// Any trajectory of this module for a run-time robot; dispatches by `match`.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyTrajectory {
    /// Task-space path through inverse kinematics.
    Task(TaskSpacePath<AnyRobot>),
    /// Joint-space sinusoids.
    Joint(JointSinusoids<AnyRobot>),
    /// Minimum-jerk point to point.
    MinJerk(MinimumJerk<AnyRobot>),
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

/// The paper's axes (eqs. 32-34):
/// `x_d = 0.2 + 0.1 sin(2 pi t / 10)`, `y_d = 0.1 + 0.1 cos(2 pi t / 10)`,
/// `z_d = 1.3 sin(2 pi t / 241)` (m, t in s).
pub fn paper_axes() -> Vec<SumOfSinusoids> {
    vec![
        SumOfSinusoids::single(0.2, 0.1, 10.0, Wave::Sin),
        SumOfSinusoids::single(0.1, 0.1, 10.0, Wave::Cos),
        SumOfSinusoids::single(0.0, 1.3, 241.0, Wave::Sin),
    ]
}

/// The paper's desired path (eqs. 32-34) for `robot` (meant for the
/// cylindrical robot, `AnyRobot::Cylindrical` or `CylindricalRobot`).
///
/// Not validated: on the paper path `gamma_d` stays in [0.1236, 0.3236] m, so
/// the cylinder's inverse kinematics accept every point. For another robot
/// use [`TaskSpacePath::new`] with [`paper_axes`] to have it checked.
pub fn paper_path<K>(robot: K) -> TaskSpacePath<K> {
    TaskSpacePath {
        kinematics: robot,
        axes: paper_axes(),
    }
}

/// Closest approach to the vertical axis of the horizontal part
/// `(axes[0], axes[1])` of a path, sampled at `n + 1` evenly spaced times on
/// `[0, t_end]`: `min_k sqrt(x(t_k)^2 + y(t_k)^2)` (m). For validation of a
/// path against a robot's minimum radius; `+inf` with fewer than two axes.
pub fn min_task_radius(axes: &[SumOfSinusoids], t_end: f64, n: usize) -> f64 {
    if axes.len() < 2 {
        return f64::INFINITY;
    }
    let n = n.max(1);
    (0..=n)
        .map(|k| {
            let t = t_end * k as f64 / n as f64;
            libm::hypot(axes[0].eval(t).0, axes[1].eval(t).0)
        })
        .fold(f64::INFINITY, f64::min)
}
