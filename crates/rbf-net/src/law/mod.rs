//! Weight-adaptation laws: each gives `d(Theta_hat)/dt`.
//!
//! - [`GradientLaw`]: `Theta' = eta (Y e_f^T - c Theta)` with the leakage
//!   `c` of a [`Leakage`]: none (eq. 21), e-modification `delta |e_f|`
//!   (eq. 28) or sigma-modification `sigma`;
//! - [`Projection`]: any law kept inside a Frobenius ball;
//! - [`DeadZone`]: any law frozen while `|e_f|` is small;
//! - [`AnyLaw`]: one of these chosen at run time.
//!
//! In a sampled-data loop the weights take one forward-Euler step per
//! sample, `Theta + ts * d(Theta)/dt`, then [`LearningLaw::project`]:
//! [`output_and_step`] does it (faster for this crate's laws, see its docs).

mod dead_zone;
mod gradient;
mod projection;

pub use dead_zone::DeadZone;
pub use gradient::{GradientLaw, Leakage};
pub use projection::Projection;

use faer::{MatMut, MatRef};

use crate::RbfError;
use crate::accel::seal::Sealed;
use crate::net::{dot, dot_cols};

/// Learning rate `eta` (paper eq. 21): a positive scalar, or a positive
/// diagonal with one entry per basis function (`eta in R^{n_psi x n_psi}`).
#[derive(Debug, Clone, PartialEq)]
pub enum LearningRate {
    /// `eta = value * I`.
    Scalar(f64),
    /// `eta = diag(values)`, one entry per basis function.
    Diagonal(Vec<f64>),
}

impl LearningRate {
    /// Check that every entry is finite and `> 0` (and a diagonal is not empty).
    ///
    /// Errors: [`RbfError::InvalidParameter`] (field `eta`) for a bad entry,
    /// [`RbfError::InvalidSize`] for an empty diagonal.
    pub fn validate(&self) -> Result<(), RbfError> {
        let bad = |v: f64| RbfError::InvalidParameter {
            field: "eta",
            value: v,
            reason: "a learning rate must be finite and > 0",
        };
        match self {
            LearningRate::Scalar(v) => {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(bad(*v));
                }
            }
            LearningRate::Diagonal(d) => {
                if d.is_empty() {
                    return Err(RbfError::InvalidSize {
                        field: "eta",
                        value: 0,
                        reason: "a diagonal learning rate needs one entry per basis function",
                    });
                }
                if let Some(v) = d.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                    return Err(bad(*v));
                }
            }
        }
        Ok(())
    }

    /// Check that a diagonal has `n_basis` entries (a scalar fits any size).
    ///
    /// Errors: [`RbfError::DimensionMismatch`] (field `eta`).
    pub fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        match self {
            LearningRate::Diagonal(d) if d.len() != n_basis => Err(RbfError::DimensionMismatch {
                field: "eta",
                expected: n_basis,
                found: d.len(),
            }),
            _ => Ok(()),
        }
    }

    /// `eta_i`, the rate of basis function `i`.
    pub fn get(&self, i: usize) -> f64 {
        match self {
            LearningRate::Scalar(v) => *v,
            LearningRate::Diagonal(d) => d[i],
        }
    }
}

/// An adaptation law for the weights `Theta_hat` (`n_basis x n_outputs`).
pub trait LearningLaw {
    /// Write `d(Theta_hat)/dt` into `out` (same shape as `weights`) for the
    /// basis vector `y` (`n_basis`), the filtered error `e_f`
    /// (`n_outputs`) and the current weights. Must not allocate.
    fn weight_rate(&self, y: &[f64], e_f: &[f64], weights: MatRef<'_, f64>, out: MatMut<'_, f64>);
    /// After a discrete integration step, map the weights back onto the
    /// law's constraint set (only [`Projection`] has one: the Frobenius
    /// ball). The default does nothing. Must not allocate.
    fn project(&self, weights: MatMut<'_, f64>) {
        let _ = weights;
    }
    /// Check that the law fits a network with `n_basis` basis functions
    /// (a diagonal learning rate must have `n_basis` entries).
    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError>;
    /// The accelerated path's hook for [`output_and_step`]: take the whole
    /// sampled update and return `true`, or leave everything and return
    /// `false`. Only this crate can name its argument, so a law of another
    /// crate keeps the default.
    #[doc(hidden)]
    fn accelerated_step(
        &self,
        _: Sealed,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        weights: MatMut<'_, f64>,
        out: &mut [f64],
    ) -> bool {
        let _ = (y, e_f, ts, weights, out);
        false
    }
    /// The accelerated path's hook for `accel::FusedNet`.
    #[doc(hidden)]
    fn as_gradient(&self, _: Sealed) -> Option<&GradientLaw> {
        None
    }
}

/// The sampled-data update of one network, as a sampled controller takes
/// it at every sample: `out = weights^T y` for the weights on entry (eq.
/// 19), then one forward-Euler step `weights += ts * d(Theta_hat)/dt` (the
/// rate for the weights on entry, written to `rate_scratch`, same shape as
/// `weights`), then [`LearningLaw::project`].
///
/// This crate's laws take the accelerated path instead and leave
/// `rate_scratch` alone: a [`GradientLaw`] (also inside a [`DeadZone`] or an
/// [`AnyLaw`]) steps in factored form, one pass over the weights that also
/// forms the output, within a few ulp of the Euler step (`accel`); a
/// [`DeadZone`] inside its zone leaves the weights as they are, as the Euler
/// step of its zero rate does. Does not allocate.
pub fn output_and_step<L: LearningLaw + ?Sized>(
    law: &L,
    y: &[f64],
    e_f: &[f64],
    ts: f64,
    mut weights: MatMut<'_, f64>,
    out: &mut [f64],
    mut rate_scratch: MatMut<'_, f64>,
) {
    if law.accelerated_step(Sealed, y, e_f, ts, weights.as_mut(), out) {
        return;
    }
    crate::network_output(weights.as_ref(), y, out);
    law.weight_rate(y, e_f, weights.as_ref(), rate_scratch.as_mut());
    axpy(ts, rate_scratch.as_ref(), weights.as_mut());
    law.project(weights);
}

/// Any of the laws of this crate, chosen at run time (a scenario file picks
/// it); dispatches by `match`, so the hot loop stays free of virtual calls.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLaw {
    /// The gradient law with its leakage (eqs. 21, 28, sigma-modification).
    Gradient(GradientLaw),
    /// Projection around another law.
    Projection(Box<Projection<AnyLaw>>),
    /// Dead zone around another law.
    DeadZone(Box<DeadZone<AnyLaw>>),
}

impl From<GradientLaw> for AnyLaw {
    fn from(l: GradientLaw) -> Self {
        AnyLaw::Gradient(l)
    }
}

impl From<Projection<AnyLaw>> for AnyLaw {
    fn from(l: Projection<AnyLaw>) -> Self {
        AnyLaw::Projection(Box::new(l))
    }
}

impl From<DeadZone<AnyLaw>> for AnyLaw {
    fn from(l: DeadZone<AnyLaw>) -> Self {
        AnyLaw::DeadZone(Box::new(l))
    }
}

/// `match` over the variants of [`AnyLaw`], binding each one's law.
macro_rules! each_law {
    ($self:expr, $l:ident => $body:expr) => {
        match $self {
            AnyLaw::Gradient($l) => $body,
            AnyLaw::Projection($l) => $body,
            AnyLaw::DeadZone($l) => $body,
        }
    };
}

impl LearningLaw for AnyLaw {
    #[inline]
    fn weight_rate(&self, y: &[f64], e_f: &[f64], weights: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        each_law!(self, l => l.weight_rate(y, e_f, weights, out))
    }

    fn project(&self, weights: MatMut<'_, f64>) {
        each_law!(self, l => l.project(weights))
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        each_law!(self, l => l.check_dims(n_basis))
    }

    #[inline]
    fn accelerated_step(
        &self,
        seal: Sealed,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        weights: MatMut<'_, f64>,
        out: &mut [f64],
    ) -> bool {
        each_law!(self, l => l.accelerated_step(seal, y, e_f, ts, weights, out))
    }

    fn as_gradient(&self, seal: Sealed) -> Option<&GradientLaw> {
        each_law!(self, l => l.as_gradient(seal))
    }
}

// ---------------------------------------------------------------------------
// Matrix helpers of the laws.
// ---------------------------------------------------------------------------

/// Euclidean norm `|v|_2` (plain sum of squares in order, then `sqrt`).
#[inline]
pub(crate) fn norm2(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// `<A, B>_F = sum_ij A_ij B_ij` (column-major order).
fn frobenius_inner(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    debug_assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    if let (Some(a), Some(b)) = (a.try_as_col_major(), b.try_as_col_major()) {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            s += dot(a.col(j).as_slice(), b.col(j).as_slice());
        }
        s
    } else {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            s += dot_cols(a, b, j);
        }
        s
    }
}

/// `y += alpha x`.
fn axpy(alpha: f64, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    if let (Some(x), Some(mut y)) = (x.try_as_col_major(), y.as_mut().try_as_col_major_mut()) {
        for j in 0..x.ncols() {
            let xs = x.col(j).as_slice();
            let ys = y.as_mut().col_mut(j).as_slice_mut();
            for (yi, &xi) in ys.iter_mut().zip(xs) {
                *yi += alpha * xi;
            }
        }
        return;
    }
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            y[(i, j)] += alpha * x[(i, j)];
        }
    }
}

/// `a *= alpha`.
fn scale(alpha: f64, mut a: MatMut<'_, f64>) {
    if let Some(mut c) = a.as_mut().try_as_col_major_mut() {
        for j in 0..c.ncols() {
            for v in c.as_mut().col_mut(j).as_slice_mut() {
                *v *= alpha;
            }
        }
        return;
    }
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            a[(i, j)] *= alpha;
        }
    }
}

/// Validate a non-negative, finite gain.
fn check_nonneg(field: &'static str, v: f64) -> Result<(), RbfError> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(RbfError::InvalidParameter {
            field,
            value: v,
            reason: "must be finite and >= 0",
        });
    }
    Ok(())
}
