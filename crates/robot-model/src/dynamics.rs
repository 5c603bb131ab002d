//! The dynamics trait and the generic forward/inverse dynamics.
//!
//! The generic paths work for any [`RobotDynamics`]: forward dynamics builds
//! `M(q)` in a [`DynamicsWorkspace`], factors it in place with faer's `LL^T`
//! Cholesky (`faer::linalg::cholesky::llt`) using a scratch buffer allocated
//! once with the workspace, and solves `M qdd = u - h - G - F`. Robots with a
//! closed form (e.g. the diagonal mass matrix of the cylindrical robot)
//! override [`RobotDynamics::forward_dynamics`] and
//! [`RobotDynamics::inverse_dynamics`]; the generic functions stay available
//! as [`forward_dynamics_cholesky`] and [`inverse_dynamics_generic`] so the
//! two can be compared and benchmarked.

use crate::ModelError;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::{Mat, MatMut, MatRef, Par};

use crate::Joint;

/// Scratch space for generic forward and inverse dynamics of a robot with
/// `dof` joints: the mass matrix, its Cholesky factor and two vectors. Sized
/// once by [`DynamicsWorkspace::new`], reused by every call, never reallocated.
///
/// The mass matrix is factored in place (its lower triangle becomes the
/// Cholesky factor `L`); faer's scratch memory (`MemBuffer`) for the
/// factorization and the triangular solves is allocated here, once, so the
/// dynamics calls themselves never touch the allocator.
pub struct DynamicsWorkspace {
    /// Number of joints the buffers are sized for.
    dof: usize,
    /// `dof x dof`: `M(q)`, then overwritten by its Cholesky factor.
    mass: Mat<f64>,
    /// `dof x 1`: right-hand side `u - h - G - F`, then the solution `qdd`.
    rhs: Mat<f64>,
    /// Length `dof`: temporary for `h`, `G`, `F`.
    tmp: Vec<f64>,
    /// faer scratch for `llt::factor::cholesky_in_place` and `llt::solve`.
    stack: MemBuffer,
}

impl DynamicsWorkspace {
    /// A workspace for robots with `dof` joints.
    pub fn new(dof: usize) -> Self {
        let req: StackReq =
            llt::factor::cholesky_in_place_scratch::<f64>(dof, Par::Seq, Default::default())
                .or(llt::solve::solve_in_place_scratch::<f64>(dof, 1, Par::Seq));
        Self {
            dof,
            mass: Mat::zeros(dof, dof),
            rhs: Mat::zeros(dof, 1),
            tmp: vec![0.0; dof],
            stack: MemBuffer::new(req),
        }
    }

    /// A workspace sized for `robot` (same as `DynamicsWorkspace::new(robot.dof())`).
    pub fn for_robot<R: RobotDynamics + ?Sized>(robot: &R) -> Self {
        Self::new(robot.dof())
    }

    /// The number of joints this workspace is sized for.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// `Ok(())` when the workspace is sized for `dof` joints, else
    /// [`ModelError::DimensionMismatch`]. Call it once at set-up; the
    /// dynamics functions then run without checks (a mismatched workspace
    /// makes them write NaN, see [`forward_dynamics_cholesky`]).
    pub fn check_dof(&self, dof: usize) -> Result<(), ModelError> {
        crate::error::check_len("workspace dof", dof, self.dof)
    }
}

impl Clone for DynamicsWorkspace {
    /// A fresh workspace of the same size (the scratch contents are not
    /// meaningful between calls, so nothing else needs copying).
    fn clone(&self) -> Self {
        Self::new(self.dof)
    }
}

impl core::fmt::Debug for DynamicsWorkspace {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DynamicsWorkspace")
            .field("dof", &self.dof)
            .finish_non_exhaustive()
    }
}

/// Joint-space rigid-body dynamics
/// `M(q) qdd + C(q, qd) qd + G(q) + F(q, qd) = u` (paper eq. 1).
///
/// All vectors are slices of length [`dof`](Self::dof); matrices are
/// `dof x dof` faer views. Implementations must not allocate in any method.
/// Callers guarantee lengths (debug-asserted).
///
/// A robot must give its [joints](Self::joints), `M`, the Christoffel
/// matrix `C`, `G`, the potential energy and bounds on `M`; the vector
/// `h = C qd`, the kinetic energy and forward and inverse dynamics have
/// default bodies built from those (robots with closed forms override them).
pub trait RobotDynamics {
    /// The joints in state order: names, kinds and so units.
    fn joints(&self) -> &[Joint];
    /// Number of joints `n` (default: the length of [`joints`](Self::joints)).
    fn dof(&self) -> usize {
        self.joints().len()
    }
    /// Mass (inertia) matrix `M(q)`, symmetric positive definite.
    fn mass_matrix(&self, q: &[f64], out: MatMut<'_, f64>);
    /// Coriolis/centrifugal matrix `C(q, qd)` in the Christoffel form, so that
    /// `Mdot - 2C` is skew-symmetric (paper Prop. II).
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], out: MatMut<'_, f64>);
    /// Coriolis/centrifugal vector `h(q, qd) = C(q, qd) qd`.
    ///
    /// Default: the product with [`coriolis_matrix`](Self::coriolis_matrix),
    /// built in a stack buffer for up to [`STACK_DOF`] joints (larger robots
    /// get a heap buffer per call: override `h` for them).
    fn h(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        with_square(self.dof(), |mut c| {
            self.coriolis_matrix(q, qd, c.as_mut());
            mat_vec(c.as_ref(), qd, out);
        })
    }
    /// Gravity vector `G(q)` (generalized forces).
    fn gravity(&self, q: &[f64], out: &mut [f64]);
    /// Friction `F(q, qd)` modelled by the robot itself (zero by default; the
    /// simulator adds its own configurable friction on top).
    fn friction(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let _ = (q, qd);
        out.fill(0.0);
    }
    /// Kinetic energy `T = 1/2 qd^T M(q) qd` (J).
    ///
    /// Default: from [`mass_matrix`](Self::mass_matrix), in a stack buffer
    /// for up to [`STACK_DOF`] joints (as [`h`](Self::h)).
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        with_square(self.dof(), |mut m| {
            self.mass_matrix(q, m.as_mut());
            let mut t = 0.0;
            for (i, &a) in qd.iter().enumerate() {
                for (j, &b) in qd.iter().enumerate() {
                    t += a * m[(i, j)] * b;
                }
            }
            0.5 * t
        })
    }
    /// Potential energy `V(q)` with `G = dV/dq` (J).
    fn potential_energy(&self, q: &[f64]) -> f64;
    /// Documented bounds `(M_m, M_M)` on the eigenvalues of `M(q)` over all
    /// configurations the robot admits (paper Prop. I).
    fn mass_bounds(&self) -> (f64, f64);
    /// Lower bounds `M_min,i <= M_ii(q)` on the diagonal of the mass matrix
    /// over the same configurations, one per joint (kg or kg m^2), written
    /// into `out` (length `dof`): the smallest inertia joint `i` shows with
    /// the other joints held. The sampled-data stability check
    /// `Ts K_i / M_min,i < 2` uses them. Default: the eigenvalue bound
    /// `mass_bounds().0` for every joint (valid, since
    /// `M_ii >= lambda_min(M)`), which robots with closed forms sharpen.
    fn mass_diagonal_lower_bounds(&self, out: &mut [f64]) {
        out.fill(self.mass_bounds().0);
    }
    /// Forward dynamics: `qdd = M^-1 (u - h - G - F)`. The default goes
    /// through the workspace's Cholesky factorization; robots with a closed
    /// form override it. Does not allocate.
    ///
    /// If `M(q)` is not numerically positive definite (impossible for a
    /// validated robot at a finite state) or `ws` is sized for another number
    /// of joints, `qdd_out` is filled with NaN instead of panicking; the
    /// simulator checks finiteness once per step.
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ws: &mut DynamicsWorkspace,
        qdd_out: &mut [f64],
    ) {
        forward_dynamics_cholesky(self, q, qd, u, ws, qdd_out);
    }
    /// Inverse dynamics: `u = M qdd + h + G + F`. Does not allocate.
    ///
    /// The default is [`inverse_dynamics_generic`] (it fills `u_out` with NaN
    /// if `ws` is sized for another number of joints).
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ws: &mut DynamicsWorkspace,
        u_out: &mut [f64],
    ) {
        inverse_dynamics_generic(self, q, qd, qdd, ws, u_out);
    }
}

/// Largest number of joints for which the default [`RobotDynamics::h`] and
/// [`RobotDynamics::kinetic_energy`] build their matrix on the stack.
pub const STACK_DOF: usize = 12;

/// Run `f` on an `n x n` scratch matrix: on the stack up to [`STACK_DOF`].
fn with_square<T>(n: usize, f: impl FnOnce(MatMut<'_, f64>) -> T) -> T {
    if n <= STACK_DOF {
        let mut buf = [0.0; STACK_DOF * STACK_DOF];
        f(MatMut::from_column_major_slice_mut(&mut buf[..n * n], n, n))
    } else {
        f(Mat::<f64>::zeros(n, n).as_mut())
    }
}

/// `out = a x`.
fn mat_vec(a: MatRef<'_, f64>, x: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (j, &xj) in x.iter().enumerate() {
            acc += a[(i, j)] * xj;
        }
        *o = acc;
    }
}

/// Debug-asserts that every slice has length `n`.
#[inline]
fn debug_check_lengths(n: usize, a: &[f64], b: &[f64], c: &[f64], out: &[f64]) {
    debug_assert_eq!(a.len(), n, "q must have length dof");
    debug_assert_eq!(b.len(), n, "qd must have length dof");
    debug_assert_eq!(c.len(), n, "third input must have length dof");
    debug_assert_eq!(out.len(), n, "output must have length dof");
}

/// Generic forward dynamics through the Cholesky factorization of `M(q)`,
/// for any robot (the default of [`RobotDynamics::forward_dynamics`], exposed
/// so closed forms can be compared with it and benchmarked against it).
///
/// Computes `qdd = M(q)^-1 (u - h(q, qd) - G(q) - F(q, qd))`: `M` is written
/// into the workspace, factored in place (`LL^T`, faer, sequential), and the
/// right-hand side is solved by two triangular solves. Does not allocate.
///
/// If the factorization meets a non-positive pivot (`M` not positive
/// definite, or NaN in the state) or `ws.dof() != robot.dof()`, `qdd_out` is
/// filled with NaN rather than panicking.
pub fn forward_dynamics_cholesky<R: RobotDynamics + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ws: &mut DynamicsWorkspace,
    qdd_out: &mut [f64],
) {
    let n = robot.dof();
    debug_check_lengths(n, q, qd, u, qdd_out);
    if ws.dof != n {
        qdd_out.fill(f64::NAN);
        return;
    }
    robot.mass_matrix(q, ws.mass.as_mut());
    robot.h(q, qd, &mut ws.tmp);
    for (i, (&ui, &hi)) in u.iter().zip(&ws.tmp).enumerate() {
        ws.rhs[(i, 0)] = ui - hi;
    }
    robot.gravity(q, &mut ws.tmp);
    for (i, &gi) in ws.tmp.iter().enumerate() {
        ws.rhs[(i, 0)] -= gi;
    }
    robot.friction(q, qd, &mut ws.tmp);
    for (i, &fi) in ws.tmp.iter().enumerate() {
        ws.rhs[(i, 0)] -= fi;
    }
    let factored = llt::factor::cholesky_in_place(
        ws.mass.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut ws.stack),
        Default::default(),
    );
    if factored.is_err() {
        qdd_out.fill(f64::NAN);
        return;
    }
    llt::solve::solve_in_place(
        ws.mass.as_ref(),
        ws.rhs.as_mut(),
        Par::Seq,
        MemStack::new(&mut ws.stack),
    );
    for (i, out) in qdd_out.iter_mut().enumerate() {
        *out = ws.rhs[(i, 0)];
    }
}

/// Generic inverse dynamics for any robot (the default of
/// [`RobotDynamics::inverse_dynamics`]): `u = M(q) qdd + h(q, qd) + G(q) + F(q, qd)`
/// with `M` built in the workspace. Does not allocate. Fills `u_out` with NaN
/// if `ws.dof() != robot.dof()`.
pub fn inverse_dynamics_generic<R: RobotDynamics + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    ws: &mut DynamicsWorkspace,
    u_out: &mut [f64],
) {
    let n = robot.dof();
    debug_check_lengths(n, q, qd, qdd, u_out);
    if ws.dof != n {
        u_out.fill(f64::NAN);
        return;
    }
    robot.mass_matrix(q, ws.mass.as_mut());
    for (i, out) in u_out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (j, &a) in qdd.iter().enumerate() {
            acc += ws.mass[(i, j)] * a;
        }
        *out = acc;
    }
    robot.h(q, qd, &mut ws.tmp);
    for (out, t) in u_out.iter_mut().zip(&ws.tmp) {
        *out += t;
    }
    robot.gravity(q, &mut ws.tmp);
    for (out, t) in u_out.iter_mut().zip(&ws.tmp) {
        *out += t;
    }
    robot.friction(q, qd, &mut ws.tmp);
    for (out, t) in u_out.iter_mut().zip(&ws.tmp) {
        *out += t;
    }
}
