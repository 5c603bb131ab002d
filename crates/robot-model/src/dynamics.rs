//! The dynamics trait and the generic forward/inverse dynamics.

use faer::MatMut;

/// Scratch space for generic forward and inverse dynamics of a robot with
/// `dof` joints: the mass matrix, its Cholesky factor and two vectors. Sized
/// once by [`DynamicsWorkspace::new`], reused by every call, never reallocated.
pub struct DynamicsWorkspace {
    // Implementation-defined fields.
}

impl DynamicsWorkspace {
    /// A workspace for robots with `dof` joints.
    pub fn new(dof: usize) -> Self {
        todo!("robot-model owner")
    }
    /// The number of joints this workspace is sized for.
    pub fn dof(&self) -> usize {
        todo!()
    }
}

/// Joint-space rigid-body dynamics
/// `M(q) qdd + C(q, qd) qd + G(q) + F(q, qd) = u` (paper eq. 1).
///
/// All vectors are slices of length [`dof`](Self::dof); matrices are
/// `dof x dof` faer views. Implementations must not allocate in any method.
/// Callers guarantee lengths (debug-asserted).
pub trait RobotDynamics {
    /// Number of joints `n`.
    fn dof(&self) -> usize;
    /// Mass (inertia) matrix `M(q)`, symmetric positive definite.
    fn mass_matrix(&self, q: &[f64], out: MatMut<'_, f64>);
    /// Coriolis/centrifugal matrix `C(q, qd)` in the Christoffel form, so that
    /// `Mdot - 2C` is skew-symmetric (paper Prop. II).
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64], out: MatMut<'_, f64>);
    /// Coriolis/centrifugal vector `h(q, qd) = C(q, qd) qd`.
    fn coriolis(&self, q: &[f64], qd: &[f64], out: &mut [f64]);
    /// Gravity vector `G(q)` (generalized forces).
    fn gravity(&self, q: &[f64], out: &mut [f64]);
    /// Friction `F(q, qd)` modelled by the robot itself (zero by default; the
    /// simulator adds its own configurable friction on top).
    fn friction(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let _ = (q, qd);
        out.fill(0.0);
    }
    /// Kinetic energy `T = 1/2 qd^T M(q) qd` (J).
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64;
    /// Potential energy `V(q)` with `G = dV/dq` (J).
    fn potential_energy(&self, q: &[f64]) -> f64;
    /// Documented bounds `(M_m, M_M)` on the eigenvalues of `M(q)` over all
    /// configurations the robot admits (paper Prop. I).
    fn mass_bounds(&self) -> (f64, f64);
    /// Forward dynamics: `qdd = M^-1 (u - h - G - F)`. The default goes
    /// through the workspace's Cholesky factorization; robots with a closed
    /// form override it. Does not allocate.
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ws: &mut DynamicsWorkspace,
        qdd_out: &mut [f64],
    ) {
        todo!()
    }
    /// Inverse dynamics: `u = M qdd + h + G + F`. Does not allocate.
    fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        ws: &mut DynamicsWorkspace,
        u_out: &mut [f64],
    ) {
        todo!()
    }
}

/// Generic forward dynamics through the Cholesky factorization of `M(q)`,
/// for any robot (the default of [`RobotDynamics::forward_dynamics`], exposed
/// so closed forms can be compared with it and benchmarked against it).
pub fn forward_dynamics_cholesky<R: RobotDynamics + ?Sized>(
    robot: &R,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ws: &mut DynamicsWorkspace,
    qdd_out: &mut [f64],
) {
    todo!()
}
