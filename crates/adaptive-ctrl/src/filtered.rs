//! The filtered tracking error (paper eq. 4) and the sign function.

/// The filtered error of one joint, `e_f = edot + lambda e` (paper eq. 4),
/// with `e = q - q_d` (eq. 3) and `edot = qd - qd_d`.
///
/// The single place where the formula is written, so that the slice version
/// and the controllers give bit-identical results.
#[inline(always)]
pub fn filtered_error_scalar(e: f64, edot: f64, lambda: f64) -> f64 {
    edot + lambda * e
}

/// The filtered error `e_f = edot + Lambda e` (paper eq. 4) for a diagonal
/// `Lambda = diag(lambda)`, written into `out`.
///
/// `e = q - q_d` is the tracking error (m or rad), `edot = qd - qd_d` its
/// rate, `lambda` the diagonal of `Lambda` (1/s). All four slices have the
/// same length (debug-asserted). Does not allocate.
pub fn filtered_error(e: &[f64], edot: &[f64], lambda: &[f64], out: &mut [f64]) {
    debug_assert_eq!(e.len(), out.len());
    debug_assert_eq!(edot.len(), out.len());
    debug_assert_eq!(lambda.len(), out.len());
    for (((o, &e), &edot), &l) in out.iter_mut().zip(e).zip(edot).zip(lambda) {
        *o = filtered_error_scalar(e, edot, l);
    }
}

/// The sign function with `sgn(0) = 0` (`docs/theory/controller.md`): `1` for
/// positive, `-1` for negative input, `0` for `+-0` and for NaN.
///
/// Unlike [`f64::signum`], which maps `+0.0` to `1.0`. Written as the
/// difference of two comparisons, which compiles without branches: the sign
/// of a chattering `e_f` flips from sample to sample, and a branch on it
/// would be mispredicted about half the time.
#[inline(always)]
pub fn sgn(x: f64) -> f64 {
    let pos = if x > 0.0 { 1.0 } else { 0.0 };
    let neg = if x < 0.0 { 1.0 } else { 0.0 };
    pos - neg
}
