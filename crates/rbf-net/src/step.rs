//! The fused sampled-data pass: network output, weight rate and one forward
//! Euler step of the weights, reading and writing each weight once.
//!
//! For column `j` and basis function `i` (old weight `t = Theta_ij`), with
//! `g_i = ts eta_i`:
//!
//! ```text
//! out_j    += t * y_i                        (four accumulators, as `dot`)
//! Theta_ij  = a_i * t + b_ij * y_i,   a_i = 1 - g_i c,  b_ij = g_i e_j
//! Theta_ij  = t + b_ij * y_i                 (no leakage)
//! ```
//!
//! The output has the operations and order of `network_output` (same bits);
//! the update is the forward-Euler step `t + ts eta_i (y_i e_j - c t)` of the
//! law's rate in factored form: three operations per weight instead of six,
//! equal to `w += ts * rate` up to rounding (a few ulp; tested). For a
//! scalar `eta`, `a` and `b_j` are computed once per column. The rate-only
//! pass (`rate_dense`) is `eta_i * (y_i e_j - c t)`, exactly as `weight_rate`.
//! The AVX version (chosen at run time) performs the same IEEE operations
//! four lanes at a time (lane `l` is accumulator `l`; no fused multiply-add),
//! so both versions give the same bits.

use crate::law::LearningRate;

/// The rate of one weight: `eta_i * (y_i e_j - c t)` (leakage) or
/// `eta_i * (y_i e_j)`.
#[derive(Clone, Copy)]
pub(crate) enum RateForm<'a> {
    /// Scalar `eta`, leakage `c`.
    ScalarLeak { h: f64, c: f64 },
    /// Scalar `eta`, no leakage.
    Scalar { h: f64 },
    /// Diagonal `eta`, leakage `c`.
    DiagLeak { d: &'a [f64], c: f64 },
    /// Diagonal `eta`, no leakage.
    Diag { d: &'a [f64] },
}

impl<'a> RateForm<'a> {
    pub(crate) fn new(eta: &'a LearningRate, c: Option<f64>) -> Self {
        match (eta, c) {
            (LearningRate::Scalar(h), Some(c)) => RateForm::ScalarLeak { h: *h, c },
            (LearningRate::Scalar(h), None) => RateForm::Scalar { h: *h },
            (LearningRate::Diagonal(d), Some(c)) => RateForm::DiagLeak { d, c },
            (LearningRate::Diagonal(d), None) => RateForm::Diag { d },
        }
    }
}

/// One column, portable: returns `sum_i t_i y_i` (association of `dot`) and
/// replaces each `t_i` by `update(i, y_i, t_i)`.
#[inline(always)]
fn step_col(y: &[f64], th: &mut [f64], update: impl Fn(usize, f64, f64) -> f64) -> f64 {
    let n = y.len();
    let (y, th) = (&y[..n], &mut th[..n]);
    let n4 = n / 4 * 4;
    let (y4, yr) = y.split_at(n4);
    let (t4, tr) = th.split_at_mut(n4);
    let mut s = [0.0f64; 4];
    for (k, (yc, tc)) in y4.chunks_exact(4).zip(t4.chunks_exact_mut(4)).enumerate() {
        for l in 0..4 {
            let t = tc[l];
            s[l] += t * yc[l];
            tc[l] = update(4 * k + l, yc[l], t);
        }
    }
    let mut tail = 0.0;
    for (k, (&yi, ti)) in yr.iter().zip(tr.iter_mut()).enumerate() {
        let t = *ti;
        tail += t * yi;
        *ti = update(n4 + k, yi, t);
    }
    ((s[0] + s[1]) + (s[2] + s[3])) + tail
}

/// The portable pass over a dense column-major `n x m` weight slice.
fn step_dense_portable(
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    ts: f64,
    w: &mut [f64],
    out_output: &mut [f64],
) {
    let n = y.len();
    for ((&ej, r), th) in e_f
        .iter()
        .zip(out_output.iter_mut())
        .zip(w.chunks_exact_mut(n))
    {
        // `form`, `ts` and `ej` are loop invariants: the compiler hoists the
        // match and the per-column factors out of the column loop.
        *r = step_col(y, th, |i, yi, t| update_one(form, ts, ej, i, yi, t));
    }
}

/// The factored Euler update of one weight (module docs), for the portable
/// dense pass and the strided pass; the AVX pass performs the same
/// operations.
#[inline]
fn update_one(form: RateForm<'_>, ts: f64, ej: f64, i: usize, yi: f64, t: f64) -> f64 {
    match form {
        RateForm::ScalarLeak { h, c } => {
            let g = ts * h;
            (1.0 - g * c) * t + (g * ej) * yi
        }
        RateForm::Scalar { h } => t + (ts * h * ej) * yi,
        RateForm::DiagLeak { d, c } => {
            let g = ts * d[i];
            (1.0 - g * c) * t + (g * ej) * yi
        }
        RateForm::Diag { d } => t + (ts * d[i] * ej) * yi,
    }
}

/// The fused pass for any view (row and column strides arbitrary): the output
/// by [`crate::network_output`] (same association as the dense pass), then
/// the factored update of every weight. Same bits as [`step_dense`].
pub(crate) fn step_strided(
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    ts: f64,
    mut weights: faer::MatMut<'_, f64>,
    out_output: &mut [f64],
) {
    crate::network_output(weights.as_ref(), y, out_output);
    for (j, &ej) in e_f.iter().enumerate() {
        for (i, &yi) in y.iter().enumerate() {
            let t = weights[(i, j)];
            weights[(i, j)] = update_one(form, ts, ej, i, yi, t);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use core::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd,
        _mm256_storeu_pd, _mm256_sub_pd,
    };

    use super::RateForm;

    /// One column with AVX; see [`super::step_col`] (same operations, lane
    /// `l` of `acc` is accumulator `l`). Reads the weights at `tp`; writes
    /// the stepped weights (`STEP`) or the rate (`!STEP`) at `op`, which may
    /// equal `tp` (each element is read before it is written).
    ///
    /// # Safety
    /// The CPU must support AVX; `tp` and `op` are valid for `y.len()`
    /// reads and writes, nothing else accesses `op`'s elements meanwhile, and
    /// for a diagonal form `d.len() >= y.len()`.
    #[target_feature(enable = "avx")]
    #[inline]
    #[allow(clippy::too_many_arguments)]
    unsafe fn col<const DIAG: bool, const LEAK: bool, const STEP: bool>(
        h: f64,
        d: &[f64],
        c: f64,
        ej: f64,
        ts: f64,
        y: &[f64],
        tp: *const f64,
        op: *mut f64,
    ) -> f64 {
        let n = y.len();
        debug_assert!(!DIAG || d.len() >= n);
        let n4 = n / 4 * 4;
        let (yp, dp) = (y.as_ptr(), d.as_ptr());
        // Scalar eta, step: a = 1 - (ts h) c, b = (ts h) e_j once per column.
        let g = ts * h;
        let (a, b) = (1.0 - g * c, g * ej);
        let (hv, cv, ev, tsv, av, bv, one) = (
            _mm256_set1_pd(h),
            _mm256_set1_pd(c),
            _mm256_set1_pd(ej),
            _mm256_set1_pd(ts),
            _mm256_set1_pd(a),
            _mm256_set1_pd(b),
            _mm256_set1_pd(1.0),
        );
        let mut acc = _mm256_setzero_pd();
        let mut i = 0;
        while i < n4 {
            // SAFETY: i + 4 <= n4 <= n; y, tp, op (and d when DIAG) hold n.
            let (yv, tv) = unsafe { (_mm256_loadu_pd(yp.add(i)), _mm256_loadu_pd(tp.add(i))) };
            acc = _mm256_add_pd(acc, _mm256_mul_pd(tv, yv));
            // SAFETY: as above.
            let dv = if DIAG {
                unsafe { _mm256_loadu_pd(dp.add(i)) }
            } else {
                hv
            };
            let v = if STEP {
                // a t + b y (LEAK) or t + b y, with per-element a, b for DIAG.
                let (av, bv) = if DIAG {
                    let gv = _mm256_mul_pd(tsv, dv);
                    (
                        _mm256_sub_pd(one, _mm256_mul_pd(gv, cv)),
                        _mm256_mul_pd(gv, ev),
                    )
                } else {
                    (av, bv)
                };
                if LEAK {
                    _mm256_add_pd(_mm256_mul_pd(av, tv), _mm256_mul_pd(bv, yv))
                } else {
                    _mm256_add_pd(tv, _mm256_mul_pd(bv, yv))
                }
            } else {
                let inner = if LEAK {
                    _mm256_sub_pd(_mm256_mul_pd(yv, ev), _mm256_mul_pd(cv, tv))
                } else {
                    _mm256_mul_pd(yv, ev)
                };
                _mm256_mul_pd(dv, inner)
            };
            // SAFETY: as above; `op` is exclusively ours (caller).
            unsafe { _mm256_storeu_pd(op.add(i), v) };
            i += 4;
        }
        let mut s = [0.0f64; 4];
        // SAFETY: `s` holds four f64.
        unsafe { _mm256_storeu_pd(s.as_mut_ptr(), acc) };
        let mut tail = 0.0;
        for (i, &yi) in y.iter().enumerate().skip(n4) {
            // SAFETY: i < n, see above.
            let t = unsafe { *tp.add(i) };
            tail += t * yi;
            let eta = if DIAG { d[i] } else { h };
            let v = if STEP {
                let (a, b) = if DIAG {
                    let g = ts * eta;
                    (1.0 - g * c, g * ej)
                } else {
                    (a, b)
                };
                if LEAK { a * t + b * yi } else { t + b * yi }
            } else {
                let inner = if LEAK { yi * ej - c * t } else { yi * ej };
                eta * inner
            };
            // SAFETY: as above.
            unsafe { *op.add(i) = v };
        }
        ((s[0] + s[1]) + (s[2] + s[3])) + tail
    }

    /// Call [`col`] for `form`.
    ///
    /// # Safety
    /// As [`col`].
    #[target_feature(enable = "avx")]
    #[inline]
    #[allow(clippy::too_many_arguments)]
    unsafe fn col_for<const STEP: bool>(
        form: RateForm<'_>,
        ej: f64,
        ts: f64,
        y: &[f64],
        tp: *const f64,
        op: *mut f64,
    ) -> f64 {
        // SAFETY: forwarded from the caller.
        unsafe {
            match form {
                RateForm::ScalarLeak { h, c } => {
                    col::<false, true, STEP>(h, &[], c, ej, ts, y, tp, op)
                }
                RateForm::Scalar { h } => col::<false, false, STEP>(h, &[], 0.0, ej, ts, y, tp, op),
                RateForm::DiagLeak { d, c } => {
                    col::<true, true, STEP>(0.0, d, c, ej, ts, y, tp, op)
                }
                RateForm::Diag { d } => col::<true, false, STEP>(0.0, d, 0.0, ej, ts, y, tp, op),
            }
        }
    }

    /// Output and rate (no step) over dense column-major `w` and `o`.
    ///
    /// # Safety
    /// The CPU must support AVX; `w.len() == o.len() == y.len() * e_f.len()`,
    /// a diagonal rate has `y.len()` entries.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn rate_dense(
        form: RateForm<'_>,
        y: &[f64],
        e_f: &[f64],
        w: &[f64],
        o: &mut [f64],
        out_output: &mut [f64],
    ) {
        let n = y.len();
        for (((&ej, r), th), oj) in e_f
            .iter()
            .zip(out_output.iter_mut())
            .zip(w.chunks_exact(n))
            .zip(o.chunks_exact_mut(n))
        {
            // SAFETY: AVX (caller); both columns hold n entries, `oj` is
            // borrowed mutably and does not overlap `th` (a shared borrow).
            *r = unsafe { col_for::<false>(form, ej, 0.0, y, th.as_ptr(), oj.as_mut_ptr()) };
        }
    }

    /// [`super::step_dense_portable`] with AVX.
    ///
    /// # Safety
    /// The CPU must support AVX; `w.len() == y.len() * e_f.len()`, a
    /// diagonal rate has `y.len()` entries.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn step_dense(
        form: RateForm<'_>,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        w: &mut [f64],
        out_output: &mut [f64],
    ) {
        let n = y.len();
        for ((&ej, r), th) in e_f
            .iter()
            .zip(out_output.iter_mut())
            .zip(w.chunks_exact_mut(n))
        {
            // SAFETY: AVX is available (caller); every column has n entries
            // and a diagonal has n entries (caller); the column is borrowed
            // mutably and read before written element by element.
            let p = th.as_mut_ptr();
            *r = unsafe { col_for::<true>(form, ej, ts, y, p, p) };
        }
    }
}

/// The fused pass over a dense column-major weight slice `w` (`n x m`,
/// `n = y.len()`, `m = e_f.len()`), AVX when the CPU has it. Same bits either
/// way.
pub(crate) fn step_dense(
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    ts: f64,
    w: &mut [f64],
    out_output: &mut [f64],
) {
    let n = y.len();
    assert_eq!(w.len(), n * e_f.len());
    assert_eq!(out_output.len(), e_f.len());
    if let RateForm::DiagLeak { d, .. } | RateForm::Diag { d } = form {
        assert_eq!(d.len(), n);
    }
    if n == 0 {
        out_output.fill(0.0);
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available (checked just above); the lengths were
            // asserted above.
            unsafe { avx::step_dense(form, y, e_f, ts, w, out_output) };
            return;
        }
    }
    step_dense_portable(form, y, e_f, ts, w, out_output);
}

/// Output and rate without the step (the fused `output_and_rate`) over dense
/// column-major `w` and `o` with AVX, if the CPU has it; `false` (nothing
/// written) otherwise, for the caller's portable pass. Same bits.
pub(crate) fn rate_dense(
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    w: &[f64],
    o: &mut [f64],
    out_output: &mut [f64],
) -> bool {
    let n = y.len();
    assert_eq!(w.len(), n * e_f.len());
    assert_eq!(o.len(), n * e_f.len());
    assert_eq!(out_output.len(), e_f.len());
    if let RateForm::DiagLeak { d, .. } | RateForm::Diag { d } = form {
        assert_eq!(d.len(), n);
    }
    #[cfg(target_arch = "x86_64")]
    {
        if n > 0 && std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available (checked just above); the lengths
            // were asserted above.
            unsafe { avx::rate_dense(form, y, e_f, w, o, out_output) };
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    //! The AVX pass and the portable pass give the same bits, and both equal
    //! the output and the factored Euler step done separately, which is the
    //! Euler step of the rate to a few ulp.
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn avx_portable_and_separate_passes_agree_bitwise() {
        let mut seed = 7;
        for n in [1usize, 3, 4, 5, 11, 44, 88, 91] {
            for m in [1usize, 2, 3] {
                let y: Vec<f64> = (0..n).map(|_| lcg(&mut seed).abs()).collect();
                let e: Vec<f64> = (0..m).map(|_| 3.0 * lcg(&mut seed)).collect();
                let w0: Vec<f64> = (0..n * m).map(|_| 10.0 * lcg(&mut seed)).collect();
                let d: Vec<f64> = (0..n).map(|_| 0.1 + lcg(&mut seed).abs()).collect();
                let etas = [LearningRate::Scalar(0.109), LearningRate::Diagonal(d)];
                for eta in &etas {
                    for c in [None, Some(0.37)] {
                        let ts = 1e-4;
                        let form = RateForm::new(eta, c);
                        // Separate: output (dot), factored Euler step; and
                        // the Euler step of the rate, `t + ts r`.
                        let mut out_ref = vec![0.0; m];
                        let mut w_ref = w0.clone();
                        let mut w_rate = w0.clone();
                        let mut scale = vec![0.0; n * m];
                        for j in 0..m {
                            let col = &w0[j * n..(j + 1) * n];
                            out_ref[j] = crate::net::dot(col, &y);
                            for i in 0..n {
                                let t = col[i];
                                let g = ts * eta.get(i);
                                w_ref[j * n + i] = match c {
                                    Some(c) => (1.0 - g * c) * t + (g * e[j]) * y[i],
                                    None => t + (g * e[j]) * y[i],
                                };
                                let inner = match c {
                                    Some(c) => y[i] * e[j] - c * t,
                                    None => y[i] * e[j],
                                };
                                w_rate[j * n + i] = t + ts * (eta.get(i) * inner);
                                scale[j * n + i] = t.abs()
                                    + ts * eta.get(i)
                                        * ((y[i] * e[j]).abs() + c.unwrap_or(0.0) * t.abs());
                            }
                        }
                        for k in 0..n * m {
                            let d = (w_ref[k] - w_rate[k]).abs();
                            assert!(
                                d <= 4.0 * f64::EPSILON * scale[k],
                                "factored vs rate step: {d:e}"
                            );
                        }
                        let mut out_p = vec![0.0; m];
                        let mut w_p = w0.clone();
                        step_dense_portable(form, &y, &e, ts, &mut w_p, &mut out_p);
                        let mut out_f = vec![0.0; m];
                        let mut w_f = w0.clone();
                        step_dense(form, &y, &e, ts, &mut w_f, &mut out_f);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&out_p), bits(&out_ref), "output n={n} m={m}");
                        assert_eq!(bits(&w_p), bits(&w_ref), "weights n={n} m={m}");
                        assert_eq!(bits(&out_f), bits(&out_ref), "output n={n} m={m}");
                        assert_eq!(bits(&w_f), bits(&w_ref), "weights n={n} m={m}");
                    }
                }
            }
        }
    }
}
