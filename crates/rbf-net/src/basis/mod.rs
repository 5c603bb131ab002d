//! Basis-function vectors `Y(x)` (paper eq. 18) and the Gaussian they are
//! made of.
//!
//! Every Gaussian of this crate is, by definition, the **direct formula**
//! evaluated in this order (so that it is reproducible to the bit):
//!
//! ```text
//! y = exp( (x - c)^2 * (-(1 / (2 s^2))) )               separable, one input
//! y = exp( sum_i (x_i - c_i)^2 * (-(1 / (2 s^2))) )     joint, summed in input order
//! ```
//!
//! with `exp` the `libm` crate's (not the C library's, whose last bits
//! differ between platforms). [`SeparableGaussian`] evaluates evenly spaced
//! inputs faster, within `1e-13` relative of this formula.

mod joint;
mod separable;

pub use joint::JointGaussian;
pub use separable::SeparableGaussian;

use crate::RbfError;
use crate::accel::seal::Sealed;

/// A vector of basis functions `Y: R^n_inputs -> R^n_basis`.
///
/// `eval` must not allocate. Callers guarantee slice lengths
/// (debug-asserted).
pub trait Basis {
    /// Number of inputs `x`.
    fn n_inputs(&self) -> usize;
    /// Number of basis functions (length of `Y`).
    fn n_basis(&self) -> usize;
    /// Evaluate `Y(x)` into `out` (length `n_basis`).
    fn eval(&self, x: &[f64], out: &mut [f64]);
    /// The accelerated path's hook (`accel::FusedNet`); only this crate can
    /// name its argument, so a basis of another crate keeps the default.
    #[doc(hidden)]
    fn as_separable(&self, _: Sealed) -> Option<&SeparableGaussian> {
        None
    }
}

/// Smallest accepted squared width `s^2` of a Gaussian. Below it,
/// `1 / (2 s^2)` exceeds `5e11` and the basis is numerically a set of spikes:
/// almost certainly a unit mistake, so it is rejected.
pub(crate) const MIN_WIDTH_SQUARED: f64 = 1e-12;

/// Validate one width (a standard deviation `s`).
fn check_width(field: &'static str, s: f64) -> Result<(), RbfError> {
    if !(s.is_finite() && s > 0.0 && s * s >= MIN_WIDTH_SQUARED && (s * s).is_finite()) {
        return Err(RbfError::InvalidParameter {
            field,
            value: s,
            reason: "a width is a standard deviation s: finite, > 0, with s^2 >= 1e-12",
        });
    }
    Ok(())
}

/// Validate one centre coordinate.
fn check_mean(field: &'static str, c: f64) -> Result<(), RbfError> {
    if !c.is_finite() {
        return Err(RbfError::InvalidParameter {
            field,
            value: c,
            reason: "must be finite",
        });
    }
    Ok(())
}

/// `-(1 / (2 s^2))`, the factor of the direct formula.
#[inline]
fn neg_inv_two_s2(s: f64) -> f64 {
    -(1.0 / (2.0 * s * s))
}

/// The direct formula for one input (module docs), `neg_inv` its factor.
#[inline(always)]
fn gauss(x: f64, c: f64, neg_inv: f64) -> f64 {
    let d = x - c;
    libm::exp(d * d * neg_inv)
}

/// `n` points evenly spaced over `lo..=hi`, endpoints exact
/// (`c_j = ((n-1-j) lo + j hi) / (n-1)`); one point is the midpoint.
fn linspace(field_lo: &'static str, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, RbfError> {
    check_mean(field_lo, lo)?;
    check_mean("hi", hi)?;
    if n == 0 {
        return Err(RbfError::InvalidSize {
            field: "n_per_input",
            value: 0,
            reason: "at least one Gaussian per input is needed",
        });
    }
    if n == 1 {
        return Ok(vec![0.5 * lo + 0.5 * hi]);
    }
    // Both are finite here.
    if hi <= lo {
        return Err(RbfError::InvalidParameter {
            field: "hi",
            value: hi,
            reason: "must exceed lo when there is more than one mean",
        });
    }
    let den = (n - 1) as f64;
    // The exact form gives e.g. exactly the integers for -5..5 in 11 steps;
    // if it overflows (|lo|, |hi| near f64::MAX), divide first.
    let exact: Vec<f64> = (0..n)
        .map(|j| (((n - 1 - j) as f64) * lo + (j as f64) * hi) / den)
        .collect();
    if exact.iter().all(|c| c.is_finite()) {
        return Ok(exact);
    }
    Ok((0..n)
        .map(|j| (((n - 1 - j) as f64) / den) * lo + ((j as f64) / den) * hi)
        .collect())
}

/// Either basis, chosen at run time; dispatches by `match`.
#[derive(Debug, Clone)]
pub enum AnyBasis {
    /// The paper's per-input basis.
    Separable(SeparableGaussian),
    /// Nodes with centre vectors.
    Joint(JointGaussian),
}

impl From<SeparableGaussian> for AnyBasis {
    fn from(b: SeparableGaussian) -> Self {
        AnyBasis::Separable(b)
    }
}

impl From<JointGaussian> for AnyBasis {
    fn from(b: JointGaussian) -> Self {
        AnyBasis::Joint(b)
    }
}

impl Basis for AnyBasis {
    fn n_inputs(&self) -> usize {
        match self {
            AnyBasis::Separable(b) => b.n_inputs(),
            AnyBasis::Joint(b) => b.n_inputs(),
        }
    }

    fn n_basis(&self) -> usize {
        match self {
            AnyBasis::Separable(b) => b.n_basis(),
            AnyBasis::Joint(b) => b.n_basis(),
        }
    }

    #[inline]
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        match self {
            AnyBasis::Separable(b) => b.eval(x, out),
            AnyBasis::Joint(b) => b.eval(x, out),
        }
    }

    fn as_separable(&self, _: Sealed) -> Option<&SeparableGaussian> {
        match self {
            AnyBasis::Separable(b) => Some(b),
            AnyBasis::Joint(_) => None,
        }
    }
}
