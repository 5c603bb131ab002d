//! The network: a basis plus weights.

use faer::{Mat, MatMut, MatRef};

use crate::{Basis, RbfError};

/// Dot product with four independent accumulators: element `i < 4
/// floor(n/4)` into `s[i mod 4]`, the rest into `tail` in order, then
/// `((s0 + s1) + (s2 + s3)) + tail` (a fixed order, so the result is
/// deterministic; the four chains pipeline). Index loops, so that it
/// inlines into the vector kernels whole.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let b = &b[..n];
    let n4 = n / 4 * 4;
    let mut s = [0.0f64; 4];
    let mut i = 0;
    while i < n4 {
        s[0] += a[i] * b[i];
        s[1] += a[i + 1] * b[i + 1];
        s[2] += a[i + 2] * b[i + 2];
        s[3] += a[i + 3] * b[i + 3];
        i += 4;
    }
    let mut tail = 0.0;
    while i < n {
        tail += a[i] * b[i];
        i += 1;
    }
    ((s[0] + s[1]) + (s[2] + s[3])) + tail
}

/// [`dot`] of column `j` of two equally shaped views by element access, with
/// the same association (so strided views give the same bits).
#[inline]
pub(crate) fn dot_cols(a: MatRef<'_, f64>, b: MatRef<'_, f64>, j: usize) -> f64 {
    let n = a.nrows();
    let n4 = n / 4 * 4;
    let mut s = [0.0f64; 4];
    for i in (0..n4).step_by(4) {
        for (l, sl) in s.iter_mut().enumerate() {
            *sl += a[(i + l, j)] * b[(i + l, j)];
        }
    }
    let mut tail = 0.0;
    for i in n4..n {
        tail += a[(i, j)] * b[(i, j)];
    }
    ((s[0] + s[1]) + (s[2] + s[3])) + tail
}

/// `out = weights^T y` (eq. 19): `weights` is `n_basis x n_outputs`, `y` has
/// `n_basis` entries, `out` has `n_outputs`. Does not allocate.
///
/// Each output is summed in a fixed order, so that every view and every
/// pass gives it the same bits: the rows `4k..4k+4` of the first
/// `4 floor(n/4)` go, by fused multiply-adds, into the accumulators
/// `s[k mod 4][0..4]`, the remaining rows into a scalar `tail` in order;
/// then `v_l = (s[0][l] + s[1][l]) + (s[2][l] + s[3][l])` and the output is
/// `((v_0 + v_1) + (v_2 + v_3)) + tail`. Views with contiguous columns take
/// the accelerated pass, which has these bits.
///
/// Panics if the shapes disagree (`weights.nrows() != y.len()` or
/// `weights.ncols() != out.len()`).
pub fn network_output(weights: MatRef<'_, f64>, y: &[f64], out: &mut [f64]) {
    assert_eq!(weights.nrows(), y.len(), "weights must have n_basis rows");
    assert_eq!(weights.ncols(), out.len(), "one output per weight column");
    if crate::accel::pass::output(weights, y, out) {
        return;
    }
    let n = y.len();
    let n4 = n / 4 * 4;
    for (j, o) in out.iter_mut().enumerate() {
        let mut s = [[0.0f64; 4]; 4];
        for i in 0..n4 {
            let (k, l) = (i / 4, i % 4);
            s[k % 4][l] = weights[(i, j)].mul_add(y[i], s[k % 4][l]);
        }
        let mut tail = 0.0f64;
        for i in n4..n {
            tail = weights[(i, j)].mul_add(y[i], tail);
        }
        let v: [f64; 4] = core::array::from_fn(|l| (s[0][l] + s[1][l]) + (s[2][l] + s[3][l]));
        *o = ((v[0] + v[1]) + (v[2] + v[3])) + tail;
    }
}

/// Frobenius norm `|A|_F = sqrt(tr(A A^T))` (paper Defn. I).
///
/// Sum of squares in column-major order, then `sqrt`. If that overflows
/// although every entry is finite (entries above about `1e154`), it is
/// recomputed with scaling by the largest magnitude, so the result is `inf`
/// only when it truly exceeds `f64::MAX` (and NaN only for NaN entries).
/// Does not allocate.
pub fn frobenius_norm(a: MatRef<'_, f64>) -> f64 {
    let plain = if let Some(c) = a.try_as_col_major() {
        let mut s = 0.0;
        for j in 0..c.ncols() {
            let col = c.col(j).as_slice();
            s += dot(col, col);
        }
        s
    } else {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            s += dot_cols(a, a, j);
        }
        s
    };
    if plain.is_finite() {
        return plain.sqrt();
    }
    let mut big = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)].abs();
            if v.is_nan() {
                return f64::NAN;
            }
            big = big.max(v);
        }
    }
    if big.is_infinite() {
        return f64::INFINITY;
    }
    let inv = 1.0 / big;
    let mut s = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)] * inv;
            s += v * v;
        }
    }
    big * s.sqrt()
}

/// A basis plus its own `n_basis x n_outputs` weight matrix.
#[derive(Debug, Clone)]
pub struct RbfNet<B> {
    basis: B,
    weights: Mat<f64>,
}

impl<B: Basis> RbfNet<B> {
    /// A network over `basis` with `n_outputs` outputs and zero weights
    /// (the paper's `Theta_hat(0) = 0`).
    ///
    /// Errors: `n_outputs == 0` ([`RbfError::InvalidSize`]).
    pub fn new(basis: B, n_outputs: usize) -> Result<Self, RbfError> {
        if n_outputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_outputs",
                value: 0,
                reason: "a network needs at least one output",
            });
        }
        let weights = Mat::zeros(basis.n_basis(), n_outputs);
        Ok(RbfNet { basis, weights })
    }

    /// The basis `Y(x)`.
    pub fn basis(&self) -> &B {
        &self.basis
    }

    /// Number of outputs (columns of the weights).
    pub fn n_outputs(&self) -> usize {
        self.weights.ncols()
    }

    /// The weights `Theta_hat` (`n_basis x n_outputs`).
    pub fn weights(&self) -> MatRef<'_, f64> {
        self.weights.as_ref()
    }

    /// The weights, mutable (e.g. for an Euler step of a learning law).
    pub fn weights_mut(&mut self) -> MatMut<'_, f64> {
        self.weights.as_mut()
    }

    /// `out = Theta_hat^T y` (eq. 19) for a basis vector `y` (`n_basis`)
    /// already evaluated; `out` has `n_outputs` entries. Does not allocate.
    pub fn output(&self, y: &[f64], out: &mut [f64]) {
        network_output(self.weights.as_ref(), y, out);
    }

    /// Evaluate `y = Y(x)` into the caller's `y` and then `out = Theta_hat^T y`.
    /// Does not allocate.
    pub fn forward(&self, x: &[f64], y: &mut [f64], out: &mut [f64]) {
        self.basis.eval(x, y);
        self.output(y, out);
    }

    /// `|Theta_hat|_F`.
    pub fn frobenius_norm(&self) -> f64 {
        frobenius_norm(self.weights.as_ref())
    }
}
