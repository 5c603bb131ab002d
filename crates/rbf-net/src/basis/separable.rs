//! Per-input (separable) Gaussians: the paper's basis.

use super::{Basis, check_mean, check_width, gauss, linspace, neg_inv_two_s2};
use crate::RbfError;
use crate::accel::seal::Sealed;
use crate::accel::separable::Rows;

/// Per-input (separable) Gaussians, stacked input-major (paper eq. 18):
/// `Y = [y_11 .. y_1m, y_21 .. y_2m, ...]`,
/// `y_ij = exp(-(x_i - c_ij)^2 / (2 s_ij^2))`.
/// The paper's basis: `SeparableGaussian::paper(n_inputs)`, eleven
/// Gaussians per input with means `-5, -4, ..., 5` and `s = 3`.
///
/// [`eval_direct`](Self::eval_direct) is the direct formula of the module
/// docs. [`Basis::eval`] gives each input that has evenly spaced means, one
/// width, at most 32 Gaussians and a grid no wider than about `7 s` (the
/// paper's do) by the accelerated evenly spaced row while `x_i` lies within
/// about `4 s sqrt(2)` of the first mean: within `1e-13` relative of the
/// direct formula, with the same bits on every CPU. Every other input, and
/// non-finite `x_i` (NaN propagates, infinities give 0), takes the direct
/// formula.
///
/// ```
/// use rbf_net::{Basis, SeparableGaussian};
///
/// // One input, three Gaussians at -1, 0, 1 of width s = 1.
/// let basis = SeparableGaussian::uniform_grid(1, -1.0, 1.0, 3, 1.0)?;
/// let mut y = [0.0; 3];
/// basis.eval(&[0.0], &mut y);
/// let side = (-0.5f64).exp(); // exp(-(0 - 1)^2 / (2 * 1^2))
/// for (got, want) in y.iter().zip([side, 1.0, side]) {
///     assert!((got - want).abs() < 1e-13);
/// }
/// // The paper's basis: 11 Gaussians per input.
/// assert_eq!(SeparableGaussian::paper(8).n_basis(), 88);
/// # Ok::<(), rbf_net::RbfError>(())
/// ```
#[derive(Debug, Clone)]
pub struct SeparableGaussian {
    means: Vec<Vec<f64>>,
    widths: Vec<Vec<f64>>,
    /// `-(1/(2 s_ij^2))`, the direct formula's factors.
    neg_inv: Vec<Vec<f64>>,
    /// Where each input's row starts in `Y`.
    offsets: Vec<usize>,
    n_basis: usize,
    /// The accelerated evaluation's data.
    rows: Rows,
}

impl SeparableGaussian {
    /// A separable basis from per-input means `c_ij` and widths (standard
    /// deviations `s_ij`, same shape as `means`). Input `i` contributes
    /// `means[i].len()` Gaussians; `Y` stacks them input-major.
    ///
    /// Errors: no inputs or an input without Gaussians ([`RbfError::InvalidSize`]),
    /// shapes of `widths` and `means` differ ([`RbfError::DimensionMismatch`]),
    /// a non-finite mean or an invalid width ([`RbfError::InvalidParameter`]).
    pub fn new(means: Vec<Vec<f64>>, widths: Vec<Vec<f64>>) -> Result<Self, RbfError> {
        if means.is_empty() {
            return Err(RbfError::InvalidSize {
                field: "means",
                value: 0,
                reason: "at least one input is needed",
            });
        }
        if widths.len() != means.len() {
            return Err(RbfError::DimensionMismatch {
                field: "widths",
                expected: means.len(),
                found: widths.len(),
            });
        }
        for (m, w) in means.iter().zip(&widths) {
            if m.is_empty() {
                return Err(RbfError::InvalidSize {
                    field: "means",
                    value: 0,
                    reason: "every input needs at least one Gaussian",
                });
            }
            if w.len() != m.len() {
                return Err(RbfError::DimensionMismatch {
                    field: "widths",
                    expected: m.len(),
                    found: w.len(),
                });
            }
            for &c in m {
                check_mean("means", c)?;
            }
            for &s in w {
                check_width("widths", s)?;
            }
        }
        let neg_inv: Vec<Vec<f64>> = widths
            .iter()
            .map(|w| w.iter().map(|&s| neg_inv_two_s2(s)).collect())
            .collect();
        let mut n_basis = 0;
        let offsets = means
            .iter()
            .map(|m| {
                let at = n_basis;
                n_basis += m.len();
                at
            })
            .collect();
        let rows = Rows::new(&means, &widths, &neg_inv);
        Ok(SeparableGaussian {
            means,
            widths,
            neg_inv,
            offsets,
            n_basis,
            rows,
        })
    }

    /// `n_per_input` Gaussians per input with means evenly spaced over
    /// `lo..=hi` (endpoints exact; a single mean sits at the midpoint) and one
    /// width `s` (standard deviation) for all.
    ///
    /// Errors: `n_inputs == 0` or `n_per_input == 0` ([`RbfError::InvalidSize`]),
    /// non-finite `lo`/`hi`, `hi <= lo` with more than one mean, invalid `s`
    /// ([`RbfError::InvalidParameter`]).
    pub fn uniform_grid(
        n_inputs: usize,
        lo: f64,
        hi: f64,
        n_per_input: usize,
        s: f64,
    ) -> Result<Self, RbfError> {
        if n_inputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_inputs",
                value: 0,
                reason: "at least one input is needed",
            });
        }
        let means = linspace("lo", lo, hi, n_per_input)?;
        check_width("s", s)?;
        let widths = vec![s; n_per_input];
        Self::new(vec![means; n_inputs], vec![widths; n_inputs])
    }

    /// The paper's basis: `uniform_grid(n_inputs, -5.0, 5.0, 11, 3.0)`,
    /// eleven Gaussians per input with means `-5, -4, ..., 5` and standard
    /// deviation `s = 3`.
    ///
    /// The paper states the width (3) and the count (eleven per input); its
    /// table of means is missing from the text, and these means are this
    /// project's reconstruction (`docs/theory/controller.md`).
    ///
    /// # Panics
    /// Panics if `n_inputs == 0` (the only invalid input here). Paper: 8 for
    /// NN1, 4 for NN2.
    pub fn paper(n_inputs: usize) -> Self {
        match Self::uniform_grid(n_inputs, -5.0, 5.0, 11, 3.0) {
            Ok(b) => b,
            Err(e) => panic!("SeparableGaussian::paper({n_inputs}): {e}"),
        }
    }

    /// Means `c_ij`, one `Vec` per input.
    pub fn means(&self) -> &[Vec<f64>] {
        &self.means
    }

    /// Widths (standard deviations `s_ij`), one `Vec` per input.
    pub fn widths(&self) -> &[Vec<f64>] {
        &self.widths
    }

    /// Number of Gaussians of input `i` (`None` if `i >= n_inputs`).
    pub fn n_per_input(&self, i: usize) -> Option<usize> {
        self.means.get(i).map(Vec::len)
    }

    /// `Y(x)` by the direct formula only (module docs): the reference the
    /// accelerated [`Basis::eval`] is tested against. Does not allocate.
    pub fn eval_direct(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.means.len());
        debug_assert_eq!(out.len(), self.n_basis);
        for (i, &xi) in x.iter().enumerate() {
            let n = self.means[i].len();
            let at = self.offsets[i];
            self.direct_row(i, xi, &mut out[at..at + n]);
        }
    }

    /// Input `i`'s Gaussians at `x` by the direct formula into `row`.
    #[inline]
    fn direct_row(&self, i: usize, x: f64, row: &mut [f64]) {
        for ((o, &c), &k) in row.iter_mut().zip(&self.means[i]).zip(&self.neg_inv[i]) {
            *o = gauss(x, c, k);
        }
    }

    /// The accelerated evaluation's data.
    pub(crate) fn rows(&self) -> &Rows {
        &self.rows
    }
}

impl Basis for SeparableGaussian {
    fn n_inputs(&self) -> usize {
        self.means.len()
    }

    fn n_basis(&self) -> usize {
        self.n_basis
    }

    /// The evenly spaced row where it applies, the direct formula elsewhere
    /// (type docs). Does not allocate.
    #[inline]
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.means.len());
        debug_assert_eq!(out.len(), self.n_basis);
        self.rows
            .eval(x, out, |i, xi, row| self.direct_row(i, xi, row));
    }

    fn as_separable(&self, _: Sealed) -> Option<&SeparableGaussian> {
        Some(self)
    }
}
