//! Basis-function vectors `Y(x)`.

/// A vector of basis functions `Y: R^n_inputs -> R^n_basis`.
/// `eval` must not allocate. Callers guarantee slice lengths (debug-asserted).
pub trait Basis {
    /// Number of inputs `x`.
    fn n_inputs(&self) -> usize;
    /// Number of basis functions (length of `Y`).
    fn n_basis(&self) -> usize;
    /// Evaluate `Y(x)` into `out` (length `n_basis`).
    fn eval(&self, x: &[f64], out: &mut [f64]);
}

/// Per-input (separable) Gaussians, stacked input-major:
/// `Y = [y_11 .. y_1m, y_21 .. y_2m, ...]`, `y_ij = exp(-(x_i - c_ij)^2 / (2 s_ij^2))`.
/// The paper's basis: `SeparableGaussian::uniform_grid(8, -5.0, 5.0, 11, 3.0)`.
pub struct SeparableGaussian {
    // Implementation-defined.
}

/// Joint Gaussians over nodes with centre vectors:
/// `y_j = exp(-|x - c_j|^2 / (2 s_j^2))`.
pub struct JointGaussian {
    // Implementation-defined.
}

/// Either basis, chosen at run time; dispatches by `match`.
pub enum AnyBasis {
    /// The paper's per-input basis.
    Separable(SeparableGaussian),
    /// Nodes with centre vectors.
    Joint(JointGaussian),
}
