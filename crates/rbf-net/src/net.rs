//! The network: a basis plus weights.

use faer::{Mat, MatRef};

/// `out = weights^T y` (eq. 19): `weights` is `n_basis x n_outputs`, `y` has
/// `n_basis` entries, `out` has `n_outputs`. Does not allocate.
pub fn network_output(weights: MatRef<'_, f64>, y: &[f64], out: &mut [f64]) {
    todo!()
}

/// Frobenius norm `|A|_F = sqrt(tr(A A^T))` (paper Defn. I).
pub fn frobenius_norm(a: MatRef<'_, f64>) -> f64 {
    todo!()
}

/// A basis plus its own `n_basis x n_outputs` weight matrix.
pub struct RbfNet<B> {
    basis: B,
    weights: Mat<f64>,
}
