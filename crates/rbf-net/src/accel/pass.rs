//! The weight passes: the network output `Theta^T Y` alone, and the output
//! together with the factored Euler step of the weights, reading (and
//! writing) each weight once, four rows per vector and two columns per pass
//! (sharing the loads of `Y`).
//!
//! **The output** has the association of [`crate::network_output`] (the
//! reference, element by element): the rows `i < 4 floor(n/4)` form chunks
//! of four, chunk `k` going to the four-lane accumulator `S_{k mod 4}` by
//! fused multiply-adds; the remaining rows go to a scalar `tail` in order;
//! then `v = (S_0 + S_1) + (S_2 + S_3)` and `((v_0 + v_1) + (v_2 + v_3)) +
//! tail`. So it has the reference's bits.
//!
//! **The step** of [`GradientLaw`](crate::GradientLaw) (rate `eta_i (y_i
//! e_j - c t)`, old weight `t`, `g_i = ts eta_i`) in factored form, two
//! operations per weight instead of six:
//!
//! ```text
//! Theta_ij = fma(a_i, t, b_ij y_i),  a_i = fma(-g_i, c, 1),  b_ij = g_i e_j
//! Theta_ij = fma(b_ij, y_i, t)       (no leakage)
//! ```
//!
//! It is the forward-Euler step `t + ts * rate` up to rounding: within
//! `4 eps (|t| + g_i (|y_i e_j| + c |t|))` of it (tested). For a scalar
//! `eta`, `a` and `b_j` are computed once per column. Views whose columns are
//! not contiguous take the same operations element by element.

use faer::{ContiguousFwd, MatMut, MatRef};

use super::lanes::{Lanes, Scalar};
use super::{Kernel, dispatch};
use crate::law::LearningRate;

/// The factored step's parameters: scalar or diagonal `eta`, with or
/// without a leakage coefficient `c`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Form<'a> {
    /// Scalar `eta`, leakage `c`.
    ScalarLeak { h: f64, c: f64 },
    /// Scalar `eta`, no leakage.
    Scalar { h: f64 },
    /// Diagonal `eta`, leakage `c`.
    DiagLeak { d: &'a [f64], c: f64 },
    /// Diagonal `eta`, no leakage.
    Diag { d: &'a [f64] },
}

impl<'a> Form<'a> {
    /// The form of `eta` with leakage coefficient `c` (`None`: no leakage).
    pub(crate) fn new(eta: &'a LearningRate, c: Option<f64>) -> Self {
        match (eta, c) {
            (LearningRate::Scalar(h), Some(c)) => Form::ScalarLeak { h: *h, c },
            (LearningRate::Scalar(h), None) => Form::Scalar { h: *h },
            (LearningRate::Diagonal(d), Some(c)) => Form::DiagLeak { d, c },
            (LearningRate::Diagonal(d), None) => Form::Diag { d },
        }
    }

    /// `(h, d, c)`: the scalar rate (0 for a diagonal), the diagonal (empty
    /// for a scalar), the leakage (0 without).
    fn parts(self) -> (f64, &'a [f64], f64) {
        match self {
            Form::ScalarLeak { h, c } => (h, &[], c),
            Form::Scalar { h } => (h, &[], 0.0),
            Form::DiagLeak { d, c } => (0.0, d, c),
            Form::Diag { d } => (0.0, d, 0.0),
        }
    }
}

/// The leakage factor `a = fma(-g, c, 1) = 1 - g c` (one rounding).
#[inline(always)]
pub(crate) fn leak_factor(g: f64, c: f64) -> f64 {
    (-g).mul_add(c, 1.0)
}

/// One weight's factored step in every lane (module docs). `a` and `b`
/// are the scalar-`eta` column factors (unused for a diagonal `eta`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_op<S: Lanes, const DIAG: bool, const LEAK: bool>(
    s: S,
    eta: S::V,
    c: S::V,
    ts: S::V,
    ej: S::V,
    a: S::V,
    b: S::V,
    yi: S::V,
    t: S::V,
) -> S::V {
    let (a, b) = if DIAG {
        let g = s.mul(ts, eta);
        (
            s.mul_add(s.sub(s.splat(0.0), g), c, s.splat(1.0)),
            s.mul(g, ej),
        )
    } else {
        (a, b)
    };
    if LEAK {
        s.mul_add(a, t, s.mul(b, yi))
    } else {
        s.mul_add(b, yi, t)
    }
}

/// The columns a pass reads and, when it steps, writes.
trait Block<const M: usize> {
    fn col(&self, j: usize) -> &[f64];
    /// `None` for a read-only block (the output pass).
    fn col_mut(&mut self, j: usize) -> Option<&mut [f64]>;
}

impl<const M: usize> Block<M> for [&[f64]; M] {
    #[inline(always)]
    fn col(&self, j: usize) -> &[f64] {
        self[j]
    }
    #[inline(always)]
    fn col_mut(&mut self, _: usize) -> Option<&mut [f64]> {
        None
    }
}

impl<const M: usize> Block<M> for [&mut [f64]; M] {
    #[inline(always)]
    fn col(&self, j: usize) -> &[f64] {
        self[j]
    }
    #[inline(always)]
    fn col_mut(&mut self, j: usize) -> Option<&mut [f64]> {
        Some(&mut *self[j])
    }
}

/// Four rows at `i` of every column: accumulator `acc` takes `t y` by a
/// fused multiply-add and, if `STEP`, each weight is replaced by its step.
#[inline(always)]
fn chunk<S: Lanes, const M: usize, const DIAG: bool, const LEAK: bool, const STEP: bool>(
    s: S,
    k: &Factors<S, M>,
    d: &[f64],
    y: &[f64],
    cols: &mut impl Block<M>,
    i: usize,
    acc: &mut [S::V; M],
) {
    let yv = s.load(&y[i..]);
    let eta = if DIAG { s.load(&d[i..]) } else { k.h };
    for (j, a) in acc.iter_mut().enumerate() {
        let t = s.load(&cols.col(j)[i..]);
        *a = s.mul_add(t, yv, *a);
        if STEP && let Some(col) = cols.col_mut(j) {
            let new = step_op::<S, DIAG, LEAK>(s, eta, k.c, k.ts, k.e[j], k.a, k.b[j], yv, t);
            s.store(new, &mut col[i..]);
        }
    }
}

/// A pass's constants in every lane: the scalar rate `h`, the leakage `c`,
/// `ts`, the scalar-rate factors `a` and `b_j`, and the errors `e_j`.
struct Factors<S: Lanes, const M: usize> {
    h: S::V,
    c: S::V,
    ts: S::V,
    a: S::V,
    b: [S::V; M],
    e: [S::V; M],
}

/// One pass over `M` columns of `n = y.len()` rows: returns their outputs
/// and, if `STEP`, replaces each weight by its factored step.
#[inline(always)]
fn pass<S: Lanes, const M: usize, const DIAG: bool, const LEAK: bool, const STEP: bool>(
    s: S,
    (h, d, c): (f64, &[f64], f64),
    ts: f64,
    e: [f64; M],
    y: &[f64],
    mut cols: impl Block<M>,
) -> [f64; M] {
    let n = y.len();
    let (n4, n16) = (n / 4 * 4, n / 16 * 16);
    let g = ts * h;
    let a = leak_factor(g, c);
    let mut b = [0.0; M];
    for j in 0..M {
        b[j] = g * e[j];
    }
    let hv = s.splat(h);
    let mut k = Factors::<S, M> {
        h: hv,
        c: s.splat(c),
        ts: s.splat(ts),
        a: s.splat(a),
        b: [hv; M],
        e: [hv; M],
    };
    for j in 0..M {
        k.b[j] = s.splat(b[j]);
        k.e[j] = s.splat(e[j]);
    }
    // Chunk `q` of four rows goes to accumulator `q mod 4`: four dependency
    // chains of fused multiply-adds instead of one.
    let zero = s.splat(0.0);
    let mut acc = [[zero; M]; 4];
    let mut i = 0;
    while i < n16 {
        for (q, a) in acc.iter_mut().enumerate() {
            chunk::<S, M, DIAG, LEAK, STEP>(s, &k, d, y, &mut cols, i + 4 * q, a);
        }
        i += 16;
    }
    for a in acc.iter_mut().take((n4 - n16) / 4) {
        chunk::<S, M, DIAG, LEAK, STEP>(s, &k, d, y, &mut cols, i, a);
        i += 4;
    }
    let mut tail = [0.0f64; M];
    while i < n {
        let (yi, eta) = (y[i], if DIAG { d[i] } else { h });
        for j in 0..M {
            let t = cols.col(j)[i];
            tail[j] = t.mul_add(yi, tail[j]);
            if STEP && let Some(col) = cols.col_mut(j) {
                col[i] = step_op::<Scalar, DIAG, LEAK>(Scalar, eta, c, ts, e[j], a, b[j], yi, t);
            }
        }
        i += 1;
    }
    let mut out = [0.0; M];
    for j in 0..M {
        let v = s.to_array(s.add(s.add(acc[0][j], acc[1][j]), s.add(acc[2][j], acc[3][j])));
        out[j] = ((v[0] + v[1]) + (v[2] + v[3])) + tail[j];
    }
    out
}

/// A view whose columns are contiguous.
type Cols<'a> = MatRef<'a, f64, usize, usize, ContiguousFwd>;
/// A mutable view whose columns are contiguous.
type ColsMut<'a> = MatMut<'a, f64, usize, usize, ContiguousFwd>;

/// `out = w^T y` (module docs) if the columns of `w` are contiguous;
/// otherwise `false`, with nothing written.
pub(crate) fn output(w: MatRef<'_, f64>, y: &[f64], out: &mut [f64]) -> bool {
    /// [`output`] as a [`Kernel`].
    struct Output<'a> {
        w: Cols<'a>,
        y: &'a [f64],
        out: &'a mut [f64],
    }
    impl Kernel for Output<'_> {
        type Output = ();
        #[inline(always)]
        fn run<S: Lanes>(self, s: S) {
            output_with(s, self.w, self.y, self.out);
        }
    }
    let Some(w) = w.try_as_col_major() else {
        return false;
    };
    dispatch(Output { w, y, out });
    true
}

/// [`output`] in the lanes `s`, two columns per pass.
#[inline(always)]
fn output_with<S: Lanes>(s: S, w: Cols<'_>, y: &[f64], out: &mut [f64]) {
    let p = (0.0, &[][..], 0.0);
    let m = out.len();
    let mut j = 0;
    while j + 2 <= m {
        let cols = [w.col(j).as_slice(), w.col(j + 1).as_slice()];
        let o = pass::<S, 2, false, false, false>(s, p, 0.0, [0.0; 2], y, cols);
        out[j..j + 2].copy_from_slice(&o);
        j += 2;
    }
    if j < m {
        let o = pass::<S, 1, false, false, false>(s, p, 0.0, [0.0], y, [w.col(j).as_slice()]);
        out[j] = o[0];
    }
}

/// The output for the weights on entry, then every weight replaced by its
/// factored step (module docs), for any view; `e` has one entry per
/// column, a diagonal `eta` one per row.
pub(crate) fn step(
    form: Form<'_>,
    y: &[f64],
    e: &[f64],
    ts: f64,
    w: MatMut<'_, f64>,
    out: &mut [f64],
) {
    assert_eq!(
        (w.nrows(), w.ncols()),
        (y.len(), e.len()),
        "weights n_basis x n_outputs"
    );
    assert_eq!(out.len(), e.len(), "one output per column");
    let p = form.parts();
    assert!(
        p.1.is_empty() || p.1.len() == y.len(),
        "a diagonal eta has n_basis entries"
    );
    if w.row_stride() != 1 {
        return step_strided(form, y, e, ts, w, out);
    }
    /// [`step`] for one form as a [`Kernel`].
    struct Step<'a, const DIAG: bool, const LEAK: bool> {
        p: (f64, &'a [f64], f64),
        ts: f64,
        e: &'a [f64],
        y: &'a [f64],
        w: ColsMut<'a>,
        out: &'a mut [f64],
    }
    impl<const DIAG: bool, const LEAK: bool> Kernel for Step<'_, DIAG, LEAK> {
        type Output = ();
        #[inline(always)]
        fn run<S: Lanes>(self, s: S) {
            step_with::<S, DIAG, LEAK>(s, self.p, self.ts, self.e, self.y, self.w, self.out);
        }
    }
    let w = w.try_as_col_major_mut().expect("row stride 1");
    // One compiled pass per form, each with its constants in registers.
    match form {
        Form::ScalarLeak { .. } => dispatch(Step::<false, true> {
            p,
            ts,
            e,
            y,
            w,
            out,
        }),
        Form::Scalar { .. } => dispatch(Step::<false, false> {
            p,
            ts,
            e,
            y,
            w,
            out,
        }),
        Form::DiagLeak { .. } => dispatch(Step::<true, true> {
            p,
            ts,
            e,
            y,
            w,
            out,
        }),
        Form::Diag { .. } => dispatch(Step::<true, false> {
            p,
            ts,
            e,
            y,
            w,
            out,
        }),
    }
}

/// [`step`] in the lanes `s` for contiguous columns, two per pass.
#[inline(always)]
fn step_with<S: Lanes, const DIAG: bool, const LEAK: bool>(
    s: S,
    p: (f64, &[f64], f64),
    ts: f64,
    e: &[f64],
    y: &[f64],
    mut w: ColsMut<'_>,
    out: &mut [f64],
) {
    let m = out.len();
    let mut j = 0;
    while j + 2 <= m {
        let (left, right) = w.as_mut().subcols_mut(j, 2).split_at_col_mut(1);
        let cols = [
            left.col_mut(0).as_slice_mut(),
            right.col_mut(0).as_slice_mut(),
        ];
        let o = pass::<S, 2, DIAG, LEAK, true>(s, p, ts, [e[j], e[j + 1]], y, cols);
        out[j..j + 2].copy_from_slice(&o);
        j += 2;
    }
    if j < m {
        let col = [w.as_mut().col_mut(j).as_slice_mut()];
        out[j] = pass::<S, 1, DIAG, LEAK, true>(s, p, ts, [e[j]], y, col)[0];
    }
}

/// [`step`] element by element, for views whose columns are strided: the
/// output by [`crate::network_output`], then the same operations per weight.
fn step_strided(
    form: Form<'_>,
    y: &[f64],
    e: &[f64],
    ts: f64,
    mut w: MatMut<'_, f64>,
    out: &mut [f64],
) {
    crate::network_output(w.as_ref(), y, out);
    let (h, d, c) = form.parts();
    let one = |diag: bool, leak: bool, i: usize, ej: f64, t: f64| {
        let (eta, g) = if diag { (d[i], 0.0) } else { (h, ts * h) };
        let (a, b) = (leak_factor(g, c), g * ej);
        let yi = y[i];
        match (diag, leak) {
            (false, true) => step_op::<Scalar, false, true>(Scalar, eta, c, ts, ej, a, b, yi, t),
            (false, false) => step_op::<Scalar, false, false>(Scalar, eta, c, ts, ej, a, b, yi, t),
            (true, true) => step_op::<Scalar, true, true>(Scalar, eta, c, ts, ej, a, b, yi, t),
            (true, false) => step_op::<Scalar, true, false>(Scalar, eta, c, ts, ej, a, b, yi, t),
        }
    };
    let (diag, leak) = match form {
        Form::ScalarLeak { .. } => (false, true),
        Form::Scalar { .. } => (false, false),
        Form::DiagLeak { .. } => (true, true),
        Form::Diag { .. } => (true, false),
    };
    for (j, &ej) in e.iter().enumerate() {
        for i in 0..y.len() {
            w[(i, j)] = one(diag, leak, i, ej, w[(i, j)]);
        }
    }
}

#[cfg(test)]
mod tests {
    //! Law checked: both compilations give the same bits, and equal an
    //! independent reference written out from the module docs (the
    //! output's association, the factored step), for every form, column
    //! count and row count (tails included); the factored step is the Euler
    //! step of the rate within the stated bound; strided views give the
    //! same bits.
    use super::*;
    #[cfg(target_arch = "x86_64")]
    use crate::accel::lanes::Avx2;
    use crate::accel::lanes::Portable;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The output of one column by the documented association.
    fn reference_output(t: &[f64], y: &[f64]) -> f64 {
        let n4 = y.len() / 4 * 4;
        let mut s = [[0.0f64; 4]; 4];
        for i in 0..n4 {
            let (k, l) = (i / 4, i % 4);
            s[k % 4][l] = t[i].mul_add(y[i], s[k % 4][l]);
        }
        let mut tail = 0.0f64;
        for i in n4..y.len() {
            tail = t[i].mul_add(y[i], tail);
        }
        let v: Vec<f64> = (0..4)
            .map(|l| (s[0][l] + s[1][l]) + (s[2][l] + s[3][l]))
            .collect();
        ((v[0] + v[1]) + (v[2] + v[3])) + tail
    }

    /// Output and step in the lanes `s` (`None`: the dispatching entry).
    fn run<S: Lanes>(
        s: S,
        form: Form<'_>,
        y: &[f64],
        e: &[f64],
        ts: f64,
        w: &mut [f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let (n, m) = (y.len(), e.len());
        let mut out = vec![f64::NAN; m];
        output_with(
            s,
            MatRef::from_column_major_slice(w, n, m)
                .try_as_col_major()
                .unwrap(),
            y,
            &mut out,
        );
        let p = form.parts();
        let mut so = vec![f64::NAN; m];
        let wm = MatMut::from_column_major_slice_mut(w, n, m)
            .try_as_col_major_mut()
            .unwrap();
        match form {
            Form::ScalarLeak { .. } => step_with::<S, false, true>(s, p, ts, e, y, wm, &mut so),
            Form::Scalar { .. } => step_with::<S, false, false>(s, p, ts, e, y, wm, &mut so),
            Form::DiagLeak { .. } => step_with::<S, true, true>(s, p, ts, e, y, wm, &mut so),
            Form::Diag { .. } => step_with::<S, true, false>(s, p, ts, e, y, wm, &mut so),
        }
        assert_eq!(bits(&out), bits(&so), "the step's output is the output");
        (out, w.to_vec())
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // (i, j) index four arrays at once
    fn both_compilations_equal_the_reference_bitwise() {
        let mut seed = 7;
        for n in [1usize, 3, 4, 5, 11, 16, 44, 88, 91] {
            for m in [1usize, 2, 3, 5] {
                let y: Vec<f64> = (0..n).map(|_| lcg(&mut seed).abs()).collect();
                let e: Vec<f64> = (0..m).map(|_| 3.0 * lcg(&mut seed)).collect();
                let w0: Vec<f64> = (0..n * m).map(|_| 10.0 * lcg(&mut seed)).collect();
                let d: Vec<f64> = (0..n).map(|_| 0.1 + lcg(&mut seed).abs()).collect();
                let etas = [LearningRate::Scalar(0.109), LearningRate::Diagonal(d)];
                let out_ref: Vec<f64> = (0..m)
                    .map(|j| reference_output(&w0[j * n..(j + 1) * n], &y))
                    .collect();
                for eta in &etas {
                    for c in [None, Some(0.37)] {
                        let ts = 1e-4;
                        let form = Form::new(eta, c);
                        let mut w_step = w0.clone();
                        for j in 0..m {
                            for i in 0..n {
                                let k = j * n + i;
                                let (t, h) = (w0[k], eta.get(i));
                                let g = ts * h;
                                w_step[k] = match c {
                                    Some(c) => (-g).mul_add(c, 1.0).mul_add(t, (g * e[j]) * y[i]),
                                    None => (g * e[j]).mul_add(y[i], t),
                                };
                                // Within the stated bound of the Euler step of the rate.
                                let rate = match c {
                                    Some(c) => h * (y[i] * e[j] - c * t),
                                    None => h * (y[i] * e[j]),
                                };
                                let scale = t.abs()
                                    + g * ((y[i] * e[j]).abs() + c.unwrap_or(0.0) * t.abs());
                                let diff = (w_step[k] - (t + ts * rate)).abs();
                                assert!(diff <= 4.0 * f64::EPSILON * scale, "{diff:e}");
                            }
                        }
                        let mut w = w0.clone();
                        let (o, ws) = run(Portable, form, &y, &e, ts, &mut w);
                        assert_eq!(bits(&o), bits(&out_ref), "portable output n={n} m={m}");
                        assert_eq!(bits(&ws), bits(&w_step), "portable step n={n} m={m}");
                        #[cfg(all(target_arch = "x86_64", vector_cpu))]
                        {
                            let simd = pulp::x86::V3::try_new().expect("cfg vector_cpu");
                            let mut w = w0.clone();
                            let (o, ws) =
                                simd.vectorize(|| run(Avx2(simd), form, &y, &e, ts, &mut w));
                            assert_eq!(bits(&o), bits(&out_ref), "vector output n={n} m={m}");
                            assert_eq!(bits(&ws), bits(&w_step), "vector step n={n} m={m}");
                        }
                        let mut w = w0.clone();
                        let mut o = vec![f64::NAN; m];
                        let view = MatMut::from_column_major_slice_mut(&mut w, n, m);
                        step_strided(form, &y, &e, ts, view, &mut o);
                        assert_eq!(bits(&o), bits(&out_ref), "strided output n={n} m={m}");
                        assert_eq!(bits(&w), bits(&w_step), "strided step n={n} m={m}");
                    }
                }
            }
        }
    }
}
