//! The three-link cylindrical (R2P) robot of the paper, eqs. 29-31.
//!
//! Generalized coordinates `q = [gamma, psi, z]`: reach (prismatic, m),
//! swing (revolute about the vertical axis, rad) and stroke (prismatic,
//! vertical, m). With the swing inertia
//!
//! ```text
//! I(gamma) = m_B r_B^2 / 2 + m_R L^2 / 3 - m_R L gamma + m_R gamma^2
//! ```
//!
//! the model is
//!
//! ```text
//! M(q) = diag(m_R, I(gamma), m_R)
//! h    = [ (0.5 m_R L - m_R gamma) psid^2,  m_R (2 gamma - L) gammad psid,  0 ]
//! G    = [ 0, 0, m_R g ]
//! ```
//!
//! It is Lagrangian with `T = 1/2 m_R gammad^2 + 1/2 I(gamma) psid^2 + 1/2 m_R zd^2`
//! and `V = m_R g z`; the Christoffel matrix, with `I' = dI/dgamma = m_R (2 gamma - L)`, is
//!
//! ```text
//! C = [ [ 0,             -I'/2 psid,    0 ],
//!       [ I'/2 psid,      I'/2 gammad,  0 ],
//!       [ 0,              0,            0 ] ]
//! ```
//!
//! so that `C qd = h` and `Mdot - 2C` is skew-symmetric. Because `M` is
//! diagonal, forward and inverse dynamics have closed forms that override the
//! generic Cholesky path.

use crate::error::{all_finite, check_len, finite, non_negative, positive};
use crate::{DynamicsWorkspace, Joint, Kinematics, ModelError, RobotDynamics};
use faer::MatMut;

/// Physical parameters of the cylindrical robot (SI units).
///
/// [`CylindricalParams::paper`] gives the paper's Table 1. Validated by
/// [`CylindricalRobot::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylindricalParams {
    /// `m_R`: mass of the upper (reach) arm, kg. Must be > 0. Paper: 1 kg.
    pub m_r: f64,
    /// `m_B`: mass of the base (the rotating lower arm), kg. Must be > 0. Paper: 2 kg.
    pub m_b: f64,
    /// `L`: length of the upper arm, m. Must be > 0. Paper: 0.5 m.
    pub l: f64,
    /// `r_B`: radius of the base, m. Must be >= 0 (a zero radius is a
    /// massless-axis limit, still with positive inertia `m_R L^2 / 12`). Paper: 0.1 m.
    pub r_b: f64,
    /// `g`: gravitational acceleration along `-z`, m/s^2. Any finite value
    /// (negative for an inverted mounting, zero for a horizontal test bench);
    /// it only enters `G = [0, 0, m_R g]`. Paper: 9.8 m/s^2.
    pub g: f64,
    /// Smallest horizontal radius `sqrt(x^2 + y^2)` inverse kinematics accepts,
    /// m. Must be > 0: at the axis `psi` is undefined and the rates divide by
    /// `gamma`. Default: the base radius 0.1 m (the paper path stays at
    /// >= 0.1236 m).
    pub min_radius: f64,
    /// Largest reach `|gamma|` assumed for the upper eigenvalue bound `M_M`
    /// of Prop. I, m (`I(gamma)` grows without bound, so a bound on `M`
    /// needs a bound on `gamma`). Must exceed `min_radius`. It is not
    /// enforced anywhere else. Default: 1.0 m (twice the arm length; the paper
    /// path stays below 0.3236 m).
    pub reach_max: f64,
}

impl CylindricalParams {
    /// The paper's Table 1: `m_R = 1 kg`, `m_B = 2 kg`, `L = 0.5 m`,
    /// `r_B = 0.1 m`, `g = 9.8 m/s^2`, with `min_radius = 0.1 m` and
    /// `reach_max = 1.0 m` (see the field docs).
    pub fn paper() -> Self {
        Self {
            m_r: 1.0,
            m_b: 2.0,
            l: 0.5,
            r_b: 0.1,
            g: 9.8,
            min_radius: 0.1,
            reach_max: 1.0,
        }
    }
}

impl Default for CylindricalParams {
    /// Same as [`CylindricalParams::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// The cylindrical R2P robot (paper eqs. 29-31), validated.
///
/// Implements [`RobotDynamics`] (with closed-form forward and inverse
/// dynamics) and [`Kinematics`] (`p = [gamma cos psi, gamma sin psi, z]`).
#[derive(Debug, Clone, PartialEq)]
pub struct CylindricalRobot {
    params: CylindricalParams,
    /// `m_B r_B^2 / 2 + m_R L^2 / 3`, the constant part of `I(gamma)`.
    inertia_const: f64,
    /// `m_R L`.
    m_r_l: f64,
    /// `(M_m, M_M)`.
    bounds: (f64, f64),
    /// `min_gamma I(gamma) = m_B r_B^2/2 + m_R L^2/12`.
    inertia_min: f64,
}

impl CylindricalRobot {
    /// Validates `params` and builds the robot.
    ///
    /// Errors: [`ModelError::NonFinite`] for any non-finite field;
    /// [`ModelError::NotPositive`] for `m_r`, `m_b`, `l`, `min_radius <= 0`,
    /// or a smallest inertia `m_B r_B^2/2 + m_R L^2/12` that is not positive
    /// in floating point (`"inertia_min"`); [`ModelError::Negative`] for
    /// `r_b < 0`; [`ModelError::InvalidRange`] for `reach_max <= min_radius`;
    /// [`ModelError::NonFinite`] with field `"mass_upper_bound"` when `M_M`
    /// overflows, `"weight"` when `m_R g` does.
    pub fn new(params: CylindricalParams) -> Result<Self, ModelError> {
        let CylindricalParams {
            m_r,
            m_b,
            l,
            r_b,
            g,
            min_radius,
            reach_max,
        } = params;
        for (field, value) in [
            ("m_r", m_r),
            ("m_b", m_b),
            ("l", l),
            ("r_b", r_b),
            ("g", g),
            ("min_radius", min_radius),
            ("reach_max", reach_max),
        ] {
            finite(field, value)?;
        }
        positive("m_r", m_r)?;
        positive("m_b", m_b)?;
        positive("l", l)?;
        non_negative("r_b", r_b)?;
        positive("min_radius", min_radius)?;
        if reach_max <= min_radius {
            return Err(ModelError::InvalidRange {
                field: "reach_max",
                value: reach_max,
                min: min_radius,
                max: f64::INFINITY,
            });
        }
        // I(gamma) is a convex parabola with its minimum at gamma = L/2:
        // I(L/2) = m_B r_B^2/2 + m_R L^2/12.
        let inertia_min = m_b * r_b * r_b / 2.0 + m_r * l * l / 12.0;
        positive("inertia_min", inertia_min)?;
        let inertia_const = m_b * r_b * r_b / 2.0 + m_r * l * l / 3.0;
        let m_r_l = m_r * l;
        // Over |gamma| <= reach_max the convex I attains its maximum at an end
        // point, and I(-R) - I(R) = 2 m_R L R > 0, so the maximum is I(-R).
        let inertia_max = inertia_const + m_r_l * reach_max + m_r * reach_max * reach_max;
        let upper = finite("mass_upper_bound", m_r.max(inertia_max))?;
        let lower = m_r.min(inertia_min);
        // G = [0, 0, m_R g] must not overflow.
        finite("weight", m_r * g)?;
        Ok(Self {
            params,
            inertia_const,
            m_r_l,
            bounds: (lower, upper),
            inertia_min,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &CylindricalParams {
        &self.params
    }

    /// Number of joints, 3. Inherent so that `robot.dof()` is not ambiguous
    /// when both [`RobotDynamics`] and [`Kinematics`] are in scope.
    #[inline]
    pub fn dof(&self) -> usize {
        3
    }

    /// Swing inertia `I(gamma) = m_B r_B^2/2 + m_R L^2/3 - m_R L gamma + m_R gamma^2`
    /// (paper eq. 30), kg m^2.
    #[inline]
    pub fn inertia(&self, gamma: f64) -> f64 {
        self.inertia_const - self.m_r_l * gamma + self.params.m_r * gamma * gamma
    }

    /// `I'(gamma) = dI/dgamma = m_R (2 gamma - L)`, kg m.
    #[inline]
    pub fn inertia_derivative(&self, gamma: f64) -> f64 {
        self.params.m_r * (2.0 * gamma - self.params.l)
    }

    /// Forward kinematics on arrays: `[gamma cos psi, gamma sin psi, z]`.
    #[inline]
    pub fn forward_kinematics_array(&self, q: &[f64; 3]) -> [f64; 3] {
        let (s, c) = libm::sincos(q[1]);
        [q[0] * c, q[0] * s, q[2]]
    }

    /// Closed-form forward dynamics on arrays (same arithmetic as
    /// [`RobotDynamics::forward_dynamics`] for this robot).
    #[inline]
    pub fn forward_dynamics_array(&self, q: &[f64; 3], qd: &[f64; 3], u: &[f64; 3]) -> [f64; 3] {
        let m_r = self.params.m_r;
        let gamma = q[0];
        let (gd, pd) = (qd[0], qd[1]);
        let h0 = (0.5 * self.m_r_l - m_r * gamma) * pd * pd;
        let h1 = self.inertia_derivative(gamma) * gd * pd;
        [
            (u[0] - h0) / m_r,
            (u[1] - h1) / self.inertia(gamma),
            (u[2] - m_r * self.params.g) / m_r,
        ]
    }
}

/// Writes a row-major 3x3 array into a faer view (debug-asserted 3x3).
#[inline]
fn write3(out: &mut MatMut<'_, f64>, a: [[f64; 3]; 3]) {
    debug_assert!(out.nrows() == 3 && out.ncols() == 3);
    for (i, row) in a.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            out[(i, j)] = v;
        }
    }
}

/// The joints in state order.
static JOINTS: [Joint; 3] = [
    Joint::prismatic("gamma"),
    Joint::revolute("psi"),
    Joint::prismatic("z"),
];

/// The task-space axes (Cartesian position of the end point).
const AXES: [&str; 3] = ["x", "y", "z"];

impl RobotDynamics for CylindricalRobot {
    fn joints(&self) -> &[Joint] {
        &JOINTS
    }

    #[inline]
    fn mass_matrix(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 3);
        write3(
            &mut out,
            [
                [self.params.m_r, 0.0, 0.0],
                [0.0, self.inertia(q[0]), 0.0],
                [0.0, 0.0, self.params.m_r],
            ],
        );
    }

    #[inline]
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 3);
        debug_assert_eq!(qd.len(), 3);
        let half = 0.5 * self.inertia_derivative(q[0]);
        write3(
            &mut out,
            [
                [0.0, -half * qd[1], 0.0],
                [half * qd[1], half * qd[0], 0.0],
                [0.0, 0.0, 0.0],
            ],
        );
    }

    #[inline]
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        debug_assert_eq!(q.len(), 3);
        debug_assert_eq!(qd.len(), 3);
        debug_assert_eq!(out.len(), 3);
        let m_r = self.params.m_r;
        let (gamma, gd, pd) = (q[0], qd[0], qd[1]);
        out[0] = (0.5 * self.m_r_l - m_r * gamma) * pd * pd;
        out[1] = self.inertia_derivative(gamma) * gd * pd;
        out[2] = 0.0;
    }

    #[inline]
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        debug_assert_eq!(q.len(), 3);
        debug_assert_eq!(out.len(), 3);
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = self.params.m_r * self.params.g;
    }

    #[inline]
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let m_r = self.params.m_r;
        0.5 * m_r * qd[0] * qd[0]
            + 0.5 * self.inertia(q[0]) * qd[1] * qd[1]
            + 0.5 * m_r * qd[2] * qd[2]
    }

    #[inline]
    fn potential_energy(&self, q: &[f64]) -> f64 {
        self.params.m_r * self.params.g * q[2]
    }

    /// `M_m = min(m_R, m_B r_B^2/2 + m_R L^2/12)` (the minimum of `I` over
    /// all `gamma`, attained at `gamma = L/2`) and
    /// `M_M = max(m_R, I(-reach_max))` (the maximum of the convex `I` over
    /// `|gamma| <= reach_max`). `M` is diagonal, so these are exact
    /// eigenvalue bounds; `M_M` holds only for `|gamma| <= reach_max`.
    #[inline]
    fn mass_bounds(&self) -> (f64, f64) {
        self.bounds
    }

    /// `[m_R, m_B r_B^2/2 + m_R L^2/12, m_R]`: `M` is diagonal, and `I` is
    /// smallest at `gamma = L/2`.
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        out.copy_from_slice(&[self.params.m_r, self.inertia_min, self.params.m_r]);
    }

    /// Closed form: `qdd = [(u_0 - h_0)/m_R, (u_1 - h_1)/I(gamma), (u_2 - m_R g)/m_R]`
    /// (the robot's own friction is zero). `ws` is not used. Always inlined:
    /// a few operations, in a simulator's inner loop.
    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        _ws: &mut DynamicsWorkspace,
        qdd_out: &mut [f64],
    ) {
        debug_assert_eq!(q.len(), 3);
        debug_assert_eq!(qd.len(), 3);
        debug_assert_eq!(u.len(), 3);
        debug_assert_eq!(qdd_out.len(), 3);
        let r = self.forward_dynamics_array(
            &[q[0], q[1], q[2]],
            &[qd[0], qd[1], qd[2]],
            &[u[0], u[1], u[2]],
        );
        qdd_out.copy_from_slice(&r);
    }

    /// Closed form: `u = [m_R gammadd + h_0, I(gamma) psidd + h_1, m_R zdd + m_R g]`.
    /// `ws` is not used.
    #[inline]
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        _ws: &mut DynamicsWorkspace,
        u_out: &mut [f64],
    ) {
        debug_assert_eq!(qdd.len(), 3);
        debug_assert_eq!(u_out.len(), 3);
        let m_r = self.params.m_r;
        self.h(q, qd, u_out);
        u_out[0] += m_r * qdd[0];
        u_out[1] += self.inertia(q[0]) * qdd[1];
        u_out[2] = m_r * qdd[2] + m_r * self.params.g;
    }
}

impl Kinematics for CylindricalRobot {
    #[inline]
    fn dof(&self) -> usize {
        3
    }

    fn axis_names(&self) -> &[&'static str] {
        &AXES
    }

    #[inline]
    fn forward_kinematics(&self, q: &[f64], p_out: &mut [f64]) {
        debug_assert_eq!(q.len(), 3);
        debug_assert_eq!(p_out.len(), 3);
        p_out.copy_from_slice(&self.forward_kinematics_array(&[q[0], q[1], q[2]]));
    }

    /// `J = [[cos psi, -gamma sin psi, 0], [sin psi, gamma cos psi, 0], [0, 0, 1]]`.
    #[inline]
    fn jacobian(&self, q: &[f64], mut out: MatMut<'_, f64>) {
        debug_assert_eq!(q.len(), 3);
        let (s, c) = libm::sincos(q[1]);
        let gamma = q[0];
        write3(
            &mut out,
            [[c, -gamma * s, 0.0], [s, gamma * c, 0.0], [0.0, 0.0, 1.0]],
        );
    }

    /// Analytic inverse with rates (`docs/paper-scenario.md` "The desired path"):
    /// `gamma = sqrt(x^2 + y^2)`, `psi = atan2(y, x)` (principal value in
    /// `(-pi, pi]`; callers tracking a path that crosses `psi = pi` unwrap it),
    /// `z = z`, and
    ///
    /// ```text
    /// gammad  = (x xd + y yd) / gamma
    /// psid    = (x yd - y xd) / gamma^2
    /// gammadd = (xd^2 + yd^2 + x xdd + y ydd - gammad^2) / gamma
    /// psidd   = (x ydd - y xdd) / gamma^2 - 2 psid gammad / gamma
    /// ```
    ///
    /// with `zd`, `zdd` passed through. The admitted branch is `gamma > 0`.
    ///
    /// Errors: [`ModelError::DimensionMismatch`] for a slice whose length is
    /// not 3; [`ModelError::NonFinite`] (`"p"`, `"pd"`, `"pdd"`) for a
    /// non-finite input; [`ModelError::TooCloseToAxis`] when
    /// `sqrt(x^2 + y^2) < min_radius`. Outputs are untouched on error.
    fn inverse_kinematics(
        &self,
        p: &[f64],
        pd: &[f64],
        pdd: &[f64],
        q_out: &mut [f64],
        qd_out: &mut [f64],
        qdd_out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("p", 3, p.len())?;
        check_len("pd", 3, pd.len())?;
        check_len("pdd", 3, pdd.len())?;
        check_len("q_out", 3, q_out.len())?;
        check_len("qd_out", 3, qd_out.len())?;
        check_len("qdd_out", 3, qdd_out.len())?;
        all_finite("p", p)?;
        all_finite("pd", pd)?;
        all_finite("pdd", pdd)?;
        let (x, y) = (p[0], p[1]);
        let (xd, yd) = (pd[0], pd[1]);
        let (xdd, ydd) = (pdd[0], pdd[1]);
        let gamma = (x * x + y * y).sqrt();
        if gamma < self.params.min_radius {
            return Err(ModelError::TooCloseToAxis {
                radius: gamma,
                min_radius: self.params.min_radius,
            });
        }
        let gamma2 = gamma * gamma;
        let gammad = (x * xd + y * yd) / gamma;
        let psid = (x * yd - y * xd) / gamma2;
        let gammadd = (xd * xd + yd * yd + x * xdd + y * ydd - gammad * gammad) / gamma;
        let psidd = (x * ydd - y * xdd) / gamma2 - 2.0 * psid * gammad / gamma;
        q_out[0] = gamma;
        q_out[1] = libm::atan2(y, x);
        q_out[2] = p[2];
        qd_out[0] = gammad;
        qd_out[1] = psid;
        qd_out[2] = pd[2];
        qdd_out[0] = gammadd;
        qdd_out[1] = psidd;
        qdd_out[2] = pdd[2];
        Ok(())
    }
}
