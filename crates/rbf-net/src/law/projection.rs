//! Projection of a law onto a Frobenius ball of weights.

use faer::{MatMut, MatRef};

use super::{LearningLaw, axpy, frobenius_inner, scale};
use crate::RbfError;
use crate::net::frobenius_norm;

/// Projection onto the Frobenius ball `|Theta|_F <= bound` around an inner law.
///
/// * **Rate** (continuous time): with `r` the inner law's rate, if
///   `|Theta|_F >= bound` and `<Theta, r>_F > 0` the outward component is
///   removed, `r - (<Theta, r>_F / |Theta|_F^2) Theta`; otherwise `r` unchanged.
///   The exact flow then never leaves the ball.
/// * **[`LearningLaw::project`]** (discrete time): a forward Euler step along
///   a tangent still leaves the ball at second order (`|Theta + Ts r|^2 =
///   |Theta|^2 + Ts^2 |r|^2`), so after each step the simulator calls
///   `project`, which first applies the inner law's projection and then maps
///   the weights radially back onto the ball if `|Theta|_F > bound`
///   (rescaled until the computed norm is `<= bound`, so rounding cannot leave
///   it outside).
#[derive(Debug, Clone, PartialEq)]
pub struct Projection<L> {
    inner: L,
    bound: f64,
}

impl<L: LearningLaw> Projection<L> {
    /// Project `inner` onto `|Theta|_F <= bound`.
    ///
    /// Errors: `bound` not finite or `<= 0` ([`RbfError::InvalidParameter`],
    /// field `bound`).
    pub fn new(inner: L, bound: f64) -> Result<Self, RbfError> {
        if !(bound.is_finite() && bound > 0.0) {
            return Err(RbfError::InvalidParameter {
                field: "bound",
                value: bound,
                reason: "the radius of the weight ball must be finite and > 0",
            });
        }
        Ok(Projection { inner, bound })
    }

    /// The inner law.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// The radius of the ball, in the units of the weights.
    pub fn bound(&self) -> f64 {
        self.bound
    }

    /// On or outside the ball, remove the outward component of `out`
    /// (the inner law's rate), see the type's docs.
    fn remove_outward(&self, weights: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        let n2 = frobenius_inner(weights, weights);
        if n2.sqrt() >= self.bound {
            let ip = frobenius_inner(weights, out.as_ref());
            if ip > 0.0 {
                axpy(-(ip / n2), weights, out);
            }
        }
    }
}

impl<L: LearningLaw> LearningLaw for Projection<L> {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        self.inner.weight_rate(y, e_f, weights, out.as_mut());
        self.remove_outward(weights, out);
    }

    fn project(&self, mut weights: MatMut<'_, f64>) {
        self.inner.project(weights.as_mut());
        let nrm = frobenius_norm(weights.as_ref());
        if nrm > self.bound {
            scale(self.bound / nrm, weights.as_mut());
            // Rounding may leave the computed norm an ulp or two above the
            // bound; shrink by 4 ulp until it is inside (at most a few rounds).
            let shrink = 1.0 - 4.0 * f64::EPSILON;
            for _ in 0..64 {
                if frobenius_norm(weights.as_ref()) <= self.bound {
                    return;
                }
                scale(shrink, weights.as_mut());
            }
            // Not reached for finite weights; a last, larger margin.
            let nrm = frobenius_norm(weights.as_ref());
            if nrm > self.bound {
                scale(self.bound / nrm * (1.0 - 1e-12), weights.as_mut());
            }
        }
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.inner.check_dims(n_basis)
    }
}
