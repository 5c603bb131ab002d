//! The classic two-link planar arm with two revolute joints.
//!
//! Joint 1 at the origin, `q1` the absolute angle of link 1 from the `+x`
//! axis, `q2` the angle of link 2 relative to link 1 (both rad,
//! counter-clockwise positive). Gravity acts in the plane of motion, along
//! `-y`. Link `i` has mass `m_i`, length `l_i`, centre of mass at distance
//! `lc_i` from its joint and inertia `I_i` about its centre of mass (both
//! set by [`LinkMassModel`]). With
//!
//! ```text
//! alpha = I_1 + I_2 + m_1 lc_1^2 + m_2 (l_1^2 + lc_2^2)
//! beta  = m_2 l_1 lc_2
//! delta = I_2 + m_2 lc_2^2
//! ```
//!
//! the model is
//!
//! ```text
//! M = [[alpha + 2 beta c2, delta + beta c2], [delta + beta c2, delta]]
//! C = [[-beta s2 q2d, -beta s2 (q1d + q2d)], [beta s2 q1d, 0]]      (Christoffel)
//! G = g [(m_1 lc_1 + m_2 l_1) c1 + m_2 lc_2 c12,  m_2 lc_2 c12]
//! T = 1/2 qd^T M qd,   V = g [(m_1 lc_1 + m_2 l_1) s1 + m_2 lc_2 s12]
//! ```
//!
//! (`c2 = cos q2`, `c12 = cos(q1 + q2)`, ...). The end effector is
//! `p = (l_1 c1 + l_2 c12, l_1 s1 + l_2 s12)`.

use crate::error::{all_finite, check_len, finite, positive};
use crate::{Joint, Kinematics, ModelError, RobotDynamics};
use faer::MatMut;

/// Where the mass of each link sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinkMassModel {
    /// The mass of each link is a point at its distal end (`lc_i = l_i`,
    /// `I_i = 0`): the textbook arm with masses at the elbow and the tip.
    PointMass,
    /// Each link is a thin uniform rod: centre of mass at `lc_i = l_i / 2`,
    /// inertia `I_i = m_i l_i^2 / 12` about it.
    #[default]
    UniformRod,
}

/// Which of the two inverse-kinematics solutions to take.
///
/// Seen with `+y` up and the arm reaching along `+x`: `Down` has the elbow
/// below the line from the base to the tip, `Up` above it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Elbow {
    /// `q2` in `(-pi, 0)` (`sin q2 < 0`).
    Up,
    /// `q2` in `(0, pi)` (`sin q2 > 0`).
    #[default]
    Down,
}

/// Parameters of the two-link planar arm (SI units). Validated by
/// [`TwoLinkPlanar::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkParams {
    /// `m_1`: mass of link 1, kg. Must be > 0. Default 1 kg.
    pub m1: f64,
    /// `m_2`: mass of link 2, kg. Must be > 0. Default 1 kg.
    pub m2: f64,
    /// `l_1`: length of link 1, m. Must be > 0. Default 0.5 m.
    pub l1: f64,
    /// `l_2`: length of link 2, m. Must be > 0. Default 0.5 m.
    pub l2: f64,
    /// `g`: gravitational acceleration along `-y`, m/s^2. Any finite value
    /// (zero for an arm moving in a horizontal plane). Default 9.8 m/s^2,
    /// the paper's value.
    pub g: f64,
    /// Where the link masses sit. Default [`LinkMassModel::UniformRod`].
    pub mass_model: LinkMassModel,
    /// Singularity tolerance of inverse kinematics: points whose solution
    /// has `|sin q2| < min_abs_sin_q2` are refused with
    /// [`ModelError::Singular`]. Must lie in `(0, 1)`. Default `1e-3`:
    /// `det J = l_1 l_2 sin q2`, so below it the rates `J^-1 pd` amplify the
    /// task velocity by more than `1000 / min(l_1, l_2)`, beyond any
    /// realistic actuator (the arm is within about 0.05 degrees of being
    /// fully stretched or folded).
    pub min_abs_sin_q2: f64,
}

impl Default for TwoLinkParams {
    /// `m1 = m2 = 1 kg`, `l1 = l2 = 0.5 m`, `g = 9.8 m/s^2`, uniform rods,
    /// `min_abs_sin_q2 = 1e-3` (see the field docs).
    fn default() -> Self {
        Self {
            m1: 1.0,
            m2: 1.0,
            l1: 0.5,
            l2: 0.5,
            g: 9.8,
            mass_model: LinkMassModel::UniformRod,
            min_abs_sin_q2: 1e-3,
        }
    }
}

/// The two-link planar arm, validated, with a fixed inverse-kinematics
/// branch ([`Elbow`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoLinkPlanar {
    params: TwoLinkParams,
    elbow: Elbow,
    alpha: f64,
    beta: f64,
    delta: f64,
    /// `g (m_1 lc_1 + m_2 l_1)`.
    g1: f64,
    /// `g m_2 lc_2`.
    g2: f64,
    bounds: (f64, f64),
    /// `min(M_11)` over `cos q2 in [-1, 1]`: `alpha - 2 |beta|`.
    m11_min: f64,
}

/// Eigenvalues `(lambda_min, lambda_max)` of `[[a, b], [b, d]]`, with the
/// small one computed as `det / lambda_max` to avoid cancellation.
fn sym2_eigen(a: f64, b: f64, d: f64) -> (f64, f64) {
    let mean = 0.5 * (a + d);
    let half_diff = 0.5 * (a - d);
    let lambda_max = mean + libm::hypot(half_diff, b);
    let det = a * d - b * b;
    (det / lambda_max, lambda_max)
}

impl TwoLinkPlanar {
    /// Validates `params` and builds the arm; `elbow` picks the
    /// inverse-kinematics branch.
    ///
    /// Errors: [`ModelError::NonFinite`] for any non-finite field;
    /// [`ModelError::NotPositive`] for masses or lengths `<= 0`, or when the
    /// smallest eigenvalue bound of `M` is not positive in floating point
    /// (`"mass_lower_bound"`, underflow with absurd parameters);
    /// [`ModelError::InvalidRange`] for `min_abs_sin_q2` outside `(0, 1)`;
    /// [`ModelError::NonFinite`] with field `"mass_upper_bound"` or `"weight"` (a
    /// gravity torque) on overflow.
    pub fn new(params: TwoLinkParams, elbow: Elbow) -> Result<Self, ModelError> {
        let TwoLinkParams {
            m1,
            m2,
            l1,
            l2,
            g,
            mass_model,
            min_abs_sin_q2,
        } = params;
        for (field, value) in [
            ("m1", m1),
            ("m2", m2),
            ("l1", l1),
            ("l2", l2),
            ("g", g),
            ("min_abs_sin_q2", min_abs_sin_q2),
        ] {
            finite(field, value)?;
        }
        positive("m1", m1)?;
        positive("m2", m2)?;
        positive("l1", l1)?;
        positive("l2", l2)?;
        if !(min_abs_sin_q2 > 0.0 && min_abs_sin_q2 < 1.0) {
            return Err(ModelError::InvalidRange {
                field: "min_abs_sin_q2",
                value: min_abs_sin_q2,
                min: 0.0,
                max: 1.0,
            });
        }
        let (lc1, lc2, i1, i2) = match mass_model {
            LinkMassModel::PointMass => (l1, l2, 0.0, 0.0),
            LinkMassModel::UniformRod => {
                (0.5 * l1, 0.5 * l2, m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0)
            }
        };
        let alpha = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2);
        let beta = m2 * l1 * lc2;
        let delta = i2 + m2 * lc2 * lc2;
        // M(c) = M0 + c M1 is affine in c = cos q2 in [-1, 1]. lambda_max of an
        // affine symmetric matrix function is convex in c and lambda_min is
        // concave, so both extremes over [-1, 1] are attained at c = +-1.
        let (lo_p, hi_p) = sym2_eigen(alpha + 2.0 * beta, delta + beta, delta);
        let (lo_m, hi_m) = sym2_eigen(alpha - 2.0 * beta, delta - beta, delta);
        let upper = finite("mass_upper_bound", hi_p.max(hi_m))?;
        let lower = lo_p.min(lo_m);
        if lower.is_nan() || lower <= 0.0 {
            return Err(ModelError::NotPositive {
                field: "mass_lower_bound",
                value: lower,
            });
        }
        // The gravity torques must not overflow.
        let g1 = finite("weight", g * (m1 * lc1 + m2 * l1))?;
        let g2 = finite("weight", g * m2 * lc2)?;
        Ok(Self {
            params,
            elbow,
            alpha,
            beta,
            delta,
            g1,
            g2,
            bounds: (lower, upper),
            m11_min: (alpha + 2.0 * beta).min(alpha - 2.0 * beta),
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &TwoLinkParams {
        &self.params
    }

    /// Number of joints, 2. Inherent so that `robot.dof()` is not ambiguous
    /// when both [`RobotDynamics`] and [`Kinematics`] are in scope.
    #[inline]
    pub fn dof(&self) -> usize {
        2
    }

    /// The inverse-kinematics branch.
    pub fn elbow(&self) -> Elbow {
        self.elbow
    }

    /// The same arm with the other (or the same) inverse-kinematics branch.
    pub fn with_elbow(mut self, elbow: Elbow) -> Self {
        self.elbow = elbow;
        self
    }

    /// The constants `(alpha, beta, delta)` of the mass matrix
    /// `M = [[alpha + 2 beta c2, delta + beta c2], [delta + beta c2, delta]]`, kg m^2.
    pub fn inertia_constants(&self) -> (f64, f64, f64) {
        (self.alpha, self.beta, self.delta)
    }
}

/// The joints in state order.
static JOINTS: [Joint; 2] = [Joint::revolute("q1"), Joint::revolute("q2")];

/// The task-space axes (Cartesian position of the end point).
const AXES: [&str; 2] = ["x", "y"];

impl RobotDynamics for TwoLinkPlanar {
    fn joints(&self) -> &[Joint] {
        &JOINTS
    }

    #[inline]
    fn mass_matrix(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 2);
        let c2 = libm::cos(q[1]);
        let off = self.delta + self.beta * c2;
        out[(0, 0)] = self.alpha + 2.0 * self.beta * c2;
        out[(0, 1)] = off;
        out[(1, 0)] = off;
        out[(1, 1)] = self.delta;
    }

    #[inline]
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 2);
        debug_assert_eq!(qd.len(), 2);
        let bs = self.beta * libm::sin(q[1]);
        out[(0, 0)] = -bs * qd[1];
        out[(0, 1)] = -bs * (qd[0] + qd[1]);
        out[(1, 0)] = bs * qd[0];
        out[(1, 1)] = 0.0;
    }

    /// `h = [-beta s2 (2 q1d q2d + q2d^2), beta s2 q1d^2]`.
    #[inline]
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        debug_assert_eq!(q.len(), 2);
        debug_assert_eq!(qd.len(), 2);
        debug_assert_eq!(out.len(), 2);
        let bs = self.beta * libm::sin(q[1]);
        out[0] = -bs * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
        out[1] = bs * qd[0] * qd[0];
    }

    #[inline]
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        debug_assert_eq!(q.len(), 2);
        debug_assert_eq!(out.len(), 2);
        let c12 = libm::cos(q[0] + q[1]);
        out[0] = self.g1 * libm::cos(q[0]) + self.g2 * c12;
        out[1] = self.g2 * c12;
    }

    #[inline]
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let c2 = libm::cos(q[1]);
        let m11 = self.alpha + 2.0 * self.beta * c2;
        let m12 = self.delta + self.beta * c2;
        0.5 * (m11 * qd[0] * qd[0] + 2.0 * m12 * qd[0] * qd[1] + self.delta * qd[1] * qd[1])
    }

    #[inline]
    fn potential_energy(&self, q: &[f64]) -> f64 {
        self.g1 * libm::sin(q[0]) + self.g2 * libm::sin(q[0] + q[1])
    }

    /// `M` depends on `q` only through `c = cos q2`, affinely. Over
    /// `c` in `[-1, 1]`, `lambda_max(M(c))` is convex and `lambda_min(M(c))`
    /// concave (they are the max and min of `v^T M(c) v` over unit `v`, a
    /// max/min of affine functions), so `M_M = max(lambda_max(M(1)), lambda_max(M(-1)))`
    /// and `M_m = min(lambda_min(M(1)), lambda_min(M(-1)))` are valid (and
    /// tight) bounds for every configuration. The 2x2 eigenvalues are
    /// closed-form.
    #[inline]
    fn mass_bounds(&self) -> (f64, f64) {
        self.bounds
    }

    /// `[alpha - 2 |beta|, delta]`: `M_11 = alpha + 2 beta cos q2` is smallest
    /// at `cos q2 = -1` (beta >= 0), `M_22 = delta` is constant.
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        out.copy_from_slice(&[self.m11_min, self.delta]);
    }
}

impl Kinematics for TwoLinkPlanar {
    #[inline]
    fn dof(&self) -> usize {
        2
    }

    fn axis_names(&self) -> &[&'static str] {
        &AXES
    }

    #[inline]
    fn forward_kinematics(&self, q: &[f64], p_out: &mut [f64]) {
        debug_assert_eq!(q.len(), 2);
        debug_assert_eq!(p_out.len(), 2);
        let (l1, l2) = (self.params.l1, self.params.l2);
        let (s1, c1) = libm::sincos(q[0]);
        let (s12, c12) = libm::sincos(q[0] + q[1]);
        p_out[0] = l1 * c1 + l2 * c12;
        p_out[1] = l1 * s1 + l2 * s12;
    }

    /// `J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]]`.
    #[inline]
    fn jacobian(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 2);
        let (l1, l2) = (self.params.l1, self.params.l2);
        let (s1, c1) = libm::sincos(q[0]);
        let (s12, c12) = libm::sincos(q[0] + q[1]);
        out[(0, 0)] = -l1 * s1 - l2 * s12;
        out[(0, 1)] = -l2 * s12;
        out[(1, 0)] = l1 * c1 + l2 * c12;
        out[(1, 1)] = l2 * c12;
    }

    /// Analytic inverse with rates on the robot's [`Elbow`] branch:
    /// `c2 = (|p|^2 - l1^2 - l2^2) / (2 l1 l2)`, `s2 = +-sqrt(1 - c2^2)`
    /// (`+` for [`Elbow::Down`]), `q2 = atan2(s2, c2)`,
    /// `q1 = atan2(y, x) - atan2(l2 s2, l1 + l2 c2)` wrapped to `(-pi, pi]`;
    /// then `qd = J^-1 pd` and `qdd = J^-1 (pdd - Jdot qd)` with the
    /// closed-form 2x2 inverse (`det J = l1 l2 s2`).
    ///
    /// Errors: [`ModelError::DimensionMismatch`] for a slice whose length is
    /// not 2; [`ModelError::NonFinite`] (`"p"`, `"pd"`, `"pdd"`);
    /// [`ModelError::Unreachable`] when `|p| > l1 + l2` or `|p| < |l1 - l2|`;
    /// [`ModelError::Singular`] when `|sin q2| < min_abs_sin_q2` (includes
    /// the workspace boundary and, for `l1 = l2`, the base). Outputs are
    /// untouched on error.
    fn inverse_kinematics(
        &self,
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
        q_out: &mut [f64],
        qd_out: &mut [f64],
        qdd_out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("p", 2, p.len())?;
        check_len("pd", 2, pd.len())?;
        check_len("pdd", 2, pdd.len())?;
        check_len("q_out", 2, q_out.len())?;
        check_len("qd_out", 2, qd_out.len())?;
        check_len("qdd_out", 2, qdd_out.len())?;
        all_finite("p", p)?;
        all_finite("pd", pd)?;
        all_finite("pdd", pdd)?;
        let (l1, l2) = (self.params.l1, self.params.l2);
        let (x, y) = (p[0], p[1]);
        let r2 = x * x + y * y;
        let r = r2.sqrt();
        let (min_reach, max_reach) = ((l1 - l2).abs(), l1 + l2);
        if r > max_reach || r < min_reach {
            return Err(ModelError::Unreachable {
                radius: r,
                min_reach,
                max_reach,
            });
        }
        // Rounding can push c2 a hair outside [-1, 1] at the boundary.
        let c2 = ((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let s2_abs = (1.0 - c2 * c2).sqrt();
        if s2_abs < self.params.min_abs_sin_q2 {
            return Err(ModelError::Singular {
                sin_q2: s2_abs,
                min_abs_sin_q2: self.params.min_abs_sin_q2,
            });
        }
        let s2 = match self.elbow {
            Elbow::Down => s2_abs,
            Elbow::Up => -s2_abs,
        };
        let q2 = libm::atan2(s2, c2);
        let mut q1 = libm::atan2(y, x) - libm::atan2(l2 * s2, l1 + l2 * c2);
        if q1 > core::f64::consts::PI {
            q1 -= core::f64::consts::TAU;
        } else if q1 <= -core::f64::consts::PI {
            q1 += core::f64::consts::TAU;
        }
        let (s1, c1) = libm::sincos(q1);
        let (s12, c12) = libm::sincos(q1 + q2);
        let j11 = -l1 * s1 - l2 * s12;
        let j12 = -l2 * s12;
        let j21 = l1 * c1 + l2 * c12;
        let j22 = l2 * c12;
        let inv_det = 1.0 / (l1 * l2 * s2);
        let solve = |bx: f64, by: f64| {
            (
                inv_det * (j22 * bx - j12 * by),
                inv_det * (-j21 * bx + j11 * by),
            )
        };
        let (q1d, q2d) = solve(pd[0], pd[1]);
        let w12 = q1d + q2d;
        // Jdot qd = [-l1 c1 q1d^2 - l2 c12 (q1d + q2d)^2, -l1 s1 q1d^2 - l2 s12 (q1d + q2d)^2].
        let jdqd_x = -l1 * c1 * q1d * q1d - l2 * c12 * w12 * w12;
        let jdqd_y = -l1 * s1 * q1d * q1d - l2 * s12 * w12 * w12;
        let (q1dd, q2dd) = solve(pdd[0] - jdqd_x, pdd[1] - jdqd_y);
        q_out[0] = q1;
        q_out[1] = q2;
        qd_out[0] = q1d;
        qd_out[1] = q2d;
        qdd_out[0] = q1dd;
        qdd_out[1] = q2dd;
        Ok(())
    }
}
