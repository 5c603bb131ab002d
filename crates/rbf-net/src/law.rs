//! Weight-adaptation laws: each gives `d(Theta_hat)/dt`.

use faer::{MatMut, MatRef};

/// Learning rate `eta` (paper eq. 21): a positive scalar, or a positive
/// diagonal with one entry per basis function (`eta in R^{n_psi x n_psi}`).
#[derive(Debug, Clone, PartialEq)]
pub enum LearningRate {
    /// `eta = value * I`.
    Scalar(f64),
    /// `eta = diag(values)`, one entry per basis function.
    Diagonal(Vec<f64>),
}

/// An adaptation law for the weights `Theta_hat` (`n_basis x n_outputs`).
///
/// `weight_rate` writes `d(Theta_hat)/dt` for the basis vector `y`
/// (`n_basis`), the filtered error `e_f` (`n_outputs`) and the current weights.
/// It must not allocate.
pub trait LearningLaw {
    /// Write `d(Theta_hat)/dt` into `out` (same shape as `weights`).
    fn weight_rate(&self, y: &[f64], e_f: &[f64], weights: MatRef<'_, f64>, out: MatMut<'_, f64>);
    /// After a discrete integration step, map the weights back onto the law's
    /// constraint set (only [`Projection`] has one: the Frobenius ball). The
    /// default does nothing. Must not allocate.
    fn project(&self, weights: MatMut<'_, f64>) {
        let _ = weights;
    }
    /// Check that the law fits a network with `n_basis` basis functions
    /// (a diagonal learning rate must have `n_basis` entries).
    fn check_dims(&self, n_basis: usize) -> Result<(), crate::RbfError>;
}

/// Plain gradient law (eq. 21): `Theta' = eta Y e_f^T`.
pub struct Gradient {
    // Implementation-defined.
}
/// e-modification (eq. 28): `Theta' = eta Y e_f^T - delta |e_f| eta Theta`.
pub struct EModification {
    // Implementation-defined.
}
/// sigma-modification: `Theta' = eta Y e_f^T - sigma eta Theta`.
pub struct SigmaModification {
    // Implementation-defined.
}
/// Projection onto the Frobenius ball `|Theta|_F <= bound` around an inner law.
pub struct Projection<L> {
    inner: L,
}
/// Dead zone around an inner law: no adaptation while `|e_f| <= d0`.
pub struct DeadZone<L> {
    inner: L,
}

/// Any of the laws above, chosen at run time (a scenario file picks it);
/// dispatches by `match`, so the hot loop stays free of virtual calls.
pub enum AnyLaw {
    /// eq. 21.
    Gradient(Gradient),
    /// eq. 28.
    EModification(EModification),
    /// sigma-modification.
    SigmaModification(SigmaModification),
    /// Projection around another law.
    Projection(Box<Projection<AnyLaw>>),
    /// Dead zone around another law.
    DeadZone(Box<DeadZone<AnyLaw>>),
}
