//! A dead zone around a law: no adaptation while the error is small.

use faer::{MatMut, MatRef};

use super::{LearningLaw, check_nonneg, norm2};
use crate::RbfError;
use crate::accel::seal::Sealed;

/// Dead zone around an inner law: no adaptation while `|e_f| <= d0`.
///
/// Inside the dead zone the rate is written as `-0.0` in every entry, so the
/// Euler update `Theta + Ts * rate` leaves the weights bit-for-bit unchanged
/// (`x + (-0.0) == x` for every `x`, including `+-0`). Outside it the inner
/// rate is used; [`LearningLaw::project`] forwards to the inner law.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadZone<L> {
    inner: L,
    d0: f64,
}

impl<L: LearningLaw> DeadZone<L> {
    /// Freeze `inner` while `|e_f|_2 <= d0` (`d0` in the units of `e_f`).
    ///
    /// Errors: `d0` negative or non-finite ([`RbfError::InvalidParameter`],
    /// field `d0`).
    pub fn new(inner: L, d0: f64) -> Result<Self, RbfError> {
        check_nonneg("d0", d0)?;
        Ok(DeadZone { inner, d0 })
    }

    /// The inner law.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// The dead-zone radius `d0` on `|e_f|_2`.
    pub fn d0(&self) -> f64 {
        self.d0
    }
}

impl<L: LearningLaw> LearningLaw for DeadZone<L> {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        if norm2(e_f) <= self.d0 {
            out.fill(-0.0);
        } else {
            self.inner.weight_rate(y, e_f, weights, out);
        }
    }

    fn project(&self, weights: MatMut<'_, f64>) {
        self.inner.project(weights);
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.inner.check_dims(n_basis)
    }

    /// Inside the zone the rate is `-0.0` and `w + ts * -0.0 == w` bit for
    /// bit (also for signed zeros and NaN): the output, the weights left as
    /// they are, then `project`. Outside it, the inner law's step.
    fn accelerated_step(
        &self,
        seal: Sealed,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        weights: MatMut<'_, f64>,
        out: &mut [f64],
    ) -> bool {
        if norm2(e_f) <= self.d0 {
            crate::network_output(weights.as_ref(), y, out);
            self.project(weights);
            true
        } else {
            self.inner.accelerated_step(seal, y, e_f, ts, weights, out)
        }
    }
}
