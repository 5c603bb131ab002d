//! The weight passes: network output alone, output plus weight rate, and
//! output plus one forward-Euler step of the weights, each reading (and
//! writing) every weight once.
//!
//! For column `j` and basis function `i` (old weight `t = Theta_ij`), with
//! `g_i = ts eta_i`:
//!
//! ```text
//! out_j    = sum_i t y_i             by fused multiply-adds, association below
//! rate     = eta_i (y_i e_j - c t)   (no leakage: eta_i (y_i e_j)), as `weight_rate`
//! Theta_ij = fma(a_i, t, b_ij y_i),  a_i = fma(-g_i, c, 1),  b_ij = g_i e_j
//! Theta_ij = fma(b_ij, y_i, t)       (no leakage)
//! ```
//!
//! **The output's association** (also [`crate::network_output`]'s, so every
//! pass gives the output the same bits): the rows `i < 4 floor(n/4)` form
//! chunks of four, chunk `k` (rows `4k..4k+4`) going to the four-lane
//! accumulator `S_{k mod 4}` (lane `l` takes row `4k + l`, by fused
//! multiply-add); the remaining rows go to a scalar `tail`, in order. With
//! `v = (S_0 + S_1) + (S_2 + S_3)` (lane by lane) the result is
//! `((v_0 + v_1) + (v_2 + v_3)) + tail`.
//!
//! The step is the forward-Euler step `t + ts eta_i (y_i e_j - c t)` of the
//! law's rate in factored form: two operations per weight instead of six,
//! equal to `t + ts * rate` up to rounding (a few ulp; tested). For a scalar
//! `eta`, `a` and `b_j` are computed once per column.
//!
//! **One source, two compilations.** The pass is written once over a
//! four-lane value type and compiled twice: with `__m256d` intrinsics in a
//! function with AVX2 and FMA enabled (chosen at run time), and with
//! `[f64; 4]` and `f64::mul_add` for the baseline target. Each operation is
//! an exactly rounded IEEE operation in a fixed order, so the two give the
//! same bits (tested); on a CPU without FMA the baseline's `mul_add` is a
//! correct but slow library call.
//! Columns are processed two at a time (sharing the loads of `y`); the
//! grouping does not change any column's operations.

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

    /// The `eta` diagonal, if any.
    fn diagonal(self) -> Option<&'a [f64]> {
        match self {
            RateForm::DiagLeak { d, .. } | RateForm::Diag { d } => Some(d),
            _ => None,
        }
    }
}

/// Pass mode: the output only.
const OUTPUT: u8 = 0;
/// Pass mode: the output, and the rate of every weight.
const RATE: u8 = 1;
/// Pass mode: the output, and every weight replaced by its Euler step.
const STEP: u8 = 2;

/// The leakage factor `a = fma(-g, c, 1) = 1 - g c` (one rounding).
#[inline(always)]
pub(crate) fn leak_factor(g: f64, c: f64) -> f64 {
    (-g).mul_add(c, 1.0)
}

/// The arithmetic the passes need, on one value (`f64`, the tails) or on
/// four lanes (`[f64; 4]` portable, `__m256d` with AVX2 and FMA): the same
/// IEEE operation in every lane, so every implementation gives the same bits.
trait Num: Copy {
    fn splat(v: f64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    /// `self * b + c` with one rounding.
    fn mul_add(self, b: Self, c: Self) -> Self;
}

impl Num for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self + o
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self - o
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self * o
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, c)
    }
}

/// Four lanes in memory order, loaded from and stored to `f64` pointers.
trait Lanes: Num {
    /// # Safety
    /// `p` is valid for four reads.
    unsafe fn load(p: *const f64) -> Self;
    /// # Safety
    /// `p` is valid for four writes.
    unsafe fn store(self, p: *mut f64);
    fn to_array(self) -> [f64; 4];
}

/// The portable lanes.
impl Num for [f64; 4] {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        [v; 4]
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        core::array::from_fn(|l| self[l] + o[l])
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        core::array::from_fn(|l| self[l] - o[l])
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        core::array::from_fn(|l| self[l] * o[l])
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        core::array::from_fn(|l| f64::mul_add(self[l], b[l], c[l]))
    }
}

impl Lanes for [f64; 4] {
    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        // SAFETY: the caller guarantees four reads.
        core::array::from_fn(|l| unsafe { *p.add(l) })
    }
    #[inline(always)]
    unsafe fn store(self, p: *mut f64) {
        for (l, v) in self.into_iter().enumerate() {
            // SAFETY: the caller guarantees four writes.
            unsafe { *p.add(l) = v };
        }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        self
    }
}

/// AVX2 + FMA lanes: only used inside [`columns_fma`], whose target features
/// these inlined intrinsics rely on.
#[cfg(target_arch = "x86_64")]
mod avx {
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_storeu_pd, _mm256_sub_pd,
    };

    use super::{Lanes, Num};

    // SAFETY (every `unsafe` block below): these run only inlined into
    // `columns_fma`, which requires AVX2 and FMA.
    impl Num for __m256d {
        #[inline(always)]
        fn splat(v: f64) -> Self {
            unsafe { _mm256_set1_pd(v) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { _mm256_add_pd(self, o) }
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { _mm256_sub_pd(self, o) }
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { _mm256_mul_pd(self, o) }
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            unsafe { _mm256_fmadd_pd(self, b, c) }
        }
    }

    impl Lanes for __m256d {
        #[inline(always)]
        unsafe fn load(p: *const f64) -> Self {
            // SAFETY: four reads (caller), CPU features as above.
            unsafe { _mm256_loadu_pd(p) }
        }
        #[inline(always)]
        unsafe fn store(self, p: *mut f64) {
            // SAFETY: four writes (caller), CPU features as above.
            unsafe { _mm256_storeu_pd(p, self) }
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            // SAFETY: `a` holds four f64; CPU features as above.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self) };
            a
        }
    }
}

/// One weight's new value (`STEP`) or rate (`RATE`), module docs, in every
/// lane. `a` and `b` are the scalar-`eta` column factors (unused for a
/// diagonal).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn weight_op<V: Num, const DIAG: bool, const LEAK: bool, const MODE: u8>(
    eta: V,
    c: V,
    ts: V,
    ej: V,
    a: V,
    b: V,
    yi: V,
    t: V,
) -> V {
    if MODE == STEP {
        let (a, b) = if DIAG {
            let g = ts.mul(eta);
            (V::splat(0.0).sub(g).mul_add(c, V::splat(1.0)), g.mul(ej))
        } else {
            (a, b)
        };
        if LEAK {
            a.mul_add(t, b.mul(yi))
        } else {
            b.mul_add(yi, t)
        }
    } else {
        let inner = if LEAK {
            yi.mul(ej).sub(c.mul(t))
        } else {
            yi.mul(ej)
        };
        eta.mul(inner)
    }
}

/// The factored Euler update of one weight for any form: the operations of
/// the dense pass (for the strided pass).
#[inline]
fn update_one(form: RateForm<'_>, ts: f64, ej: f64, i: usize, yi: f64, t: f64) -> f64 {
    match form {
        RateForm::ScalarLeak { h, c } => {
            let g = ts * h;
            weight_op::<f64, false, true, STEP>(h, c, ts, ej, leak_factor(g, c), g * ej, yi, t)
        }
        RateForm::Scalar { h } => {
            weight_op::<f64, false, false, STEP>(h, 0.0, ts, ej, 1.0, ts * h * ej, yi, t)
        }
        RateForm::DiagLeak { d, c } => {
            weight_op::<f64, true, true, STEP>(d[i], c, ts, ej, 0.0, 0.0, yi, t)
        }
        RateForm::Diag { d } => {
            weight_op::<f64, true, false, STEP>(d[i], 0.0, ts, ej, 0.0, 0.0, yi, t)
        }
    }
}

/// The pass over `M` consecutive columns of a dense column-major weight
/// block (module docs): writes `out[j]` for `j < M` and, by `MODE`, nothing
/// else, the rates at `op`, or the stepped weights at `op`.
///
/// # Safety
/// `tp` is valid for `M n` reads and `op` (unless `MODE == OUTPUT`) for
/// `M n` writes, `n = y.len()`; `op` is either `tp` or does not overlap it,
/// and nothing else accesses those elements meanwhile; `out.len() >= M`,
/// `e.len() >= M` (unless `MODE == OUTPUT`: `e` is not read), and a
/// diagonal `d` has `n` entries.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn pass<L: Lanes, const M: usize, const DIAG: bool, const LEAK: bool, const MODE: u8>(
    h: f64,
    d: &[f64],
    c: f64,
    ts: f64,
    e: &[f64],
    y: &[f64],
    tp: *const f64,
    op: *mut f64,
    out: &mut [f64],
) {
    let n = y.len();
    let out = &mut out[..M];
    debug_assert!(!DIAG || d.len() >= n);
    let n4 = n / 4 * 4;
    let ej: [f64; M] = core::array::from_fn(|j| if MODE == OUTPUT { 0.0 } else { e[j] });
    let g = ts * h;
    let a = leak_factor(g, c);
    let b: [f64; M] = core::array::from_fn(|j| g * ej[j]);
    let (yp, dp) = (y.as_ptr(), d.as_ptr());
    let (hv, cv, tsv, av) = (L::splat(h), L::splat(c), L::splat(ts), L::splat(a));
    let ejv: [L; M] = core::array::from_fn(|j| L::splat(ej[j]));
    let bv: [L; M] = core::array::from_fn(|j| L::splat(b[j]));
    // Four rows at `i` into accumulator `s` (one per column).
    let chunk = |i: usize, s: &mut [L; M]| {
        // SAFETY: i + 4 <= n: `y` (and `d` for DIAG) hold n entries.
        let yv = unsafe { L::load(yp.add(i)) };
        let etav = if DIAG {
            unsafe { L::load(dp.add(i)) }
        } else {
            hv
        };
        for j in 0..M {
            let k = j * n + i;
            // SAFETY: k + 4 <= M n (caller). All four are read before any
            // is written, so `op == tp` is fine.
            let tv = unsafe { L::load(tp.add(k)) };
            s[j] = tv.mul_add(yv, s[j]);
            if MODE != OUTPUT {
                let v = weight_op::<L, DIAG, LEAK, MODE>(etav, cv, tsv, ejv[j], av, bv[j], yv, tv);
                // SAFETY: as above; `op` is exclusively ours (caller).
                unsafe { v.store(op.add(k)) };
            }
        }
    };
    // Chunk `k` of four rows goes to accumulator `k mod 4`: four dependency
    // chains of fused multiply-adds instead of one.
    let mut acc = [[L::splat(0.0); M]; 4];
    let n16 = n / 16 * 16;
    let mut i = 0;
    while i < n16 {
        for (q, s) in acc.iter_mut().enumerate() {
            chunk(i + 4 * q, s);
        }
        i += 16;
    }
    for s in acc.iter_mut().take((n4 - n16) / 4) {
        chunk(i, s);
        i += 4;
    }
    let mut tail = [0.0f64; M];
    while i < n {
        // SAFETY: i < n, as above.
        let yi = unsafe { *yp.add(i) };
        let eta = if DIAG { unsafe { *dp.add(i) } } else { h };
        for j in 0..M {
            let k = j * n + i;
            // SAFETY: k < M n (caller).
            let t = unsafe { *tp.add(k) };
            tail[j] = t.mul_add(yi, tail[j]);
            if MODE != OUTPUT {
                let v = weight_op::<f64, DIAG, LEAK, MODE>(eta, c, ts, ej[j], a, b[j], yi, t);
                // SAFETY: as above.
                unsafe { *op.add(k) = v };
            }
        }
        i += 1;
    }
    for j in 0..M {
        let v = (acc[0][j].add(acc[1][j]))
            .add(acc[2][j].add(acc[3][j]))
            .to_array();
        out[j] = ((v[0] + v[1]) + (v[2] + v[3])) + tail[j];
    }
}

/// One pass's operands besides the rate form: `ts`, the `e_j`, `y`, the
/// weights at `tp`, the rates or stepped weights at `op`, the outputs. The
/// contract of [`pass`] holds for all `out.len()` columns.
struct Job<'a> {
    ts: f64,
    e: &'a [f64],
    y: &'a [f64],
    tp: *const f64,
    op: *mut f64,
    out: &'a mut [f64],
}

/// The parameters of one [`RateForm`]: `h` for a scalar rate, `d` for a
/// diagonal one, `c` the leakage coefficient (0 where the form has none).
#[derive(Clone, Copy)]
struct FormParams<'a> {
    h: f64,
    d: &'a [f64],
    c: f64,
}

/// Every column of `job`, two at a time, for one form (`DIAG`, `LEAK`).
///
/// # Safety
/// As [`pass`], for the `out.len()` columns of `job`.
#[inline(always)]
unsafe fn columns<L: Lanes, const MODE: u8, const DIAG: bool, const LEAK: bool>(
    p: FormParams<'_>,
    job: Job<'_>,
) {
    let FormParams { h, d, c } = p;
    let Job {
        ts,
        e,
        y,
        tp,
        op,
        out,
    } = job;
    let n = y.len();
    let m = out.len();
    let mut j = 0;
    while j < m {
        let ej = if MODE == OUTPUT { e } else { &e[j..] };
        let oj = &mut out[j..];
        // SAFETY: columns j (and j + 1) lie inside the caller's M n
        // elements; the offset pointers keep `op == tp` or disjointness.
        unsafe {
            let (t, o) = (tp.add(j * n), op.wrapping_add(j * n));
            if m - j >= 2 {
                pass::<L, 2, DIAG, LEAK, MODE>(h, d, c, ts, ej, y, t, o, oj);
                j += 2;
            } else {
                pass::<L, 1, DIAG, LEAK, MODE>(h, d, c, ts, ej, y, t, o, oj);
                j += 1;
            }
        }
    }
}

/// [`columns`] compiled with AVX2 and FMA.
///
/// # Safety
/// The CPU must support AVX2 and FMA; otherwise as [`columns`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn columns_fma<const MODE: u8, const DIAG: bool, const LEAK: bool>(
    p: FormParams<'_>,
    job: Job<'_>,
) {
    // SAFETY: forwarded from the caller; the CPU has AVX2 and FMA.
    unsafe { columns::<core::arch::x86_64::__m256d, MODE, DIAG, LEAK>(p, job) }
}

/// [`columns`] compiled for the baseline target.
///
/// # Safety
/// As [`columns`].
#[inline(never)]
unsafe fn columns_portable<const MODE: u8, const DIAG: bool, const LEAK: bool>(
    p: FormParams<'_>,
    job: Job<'_>,
) {
    // SAFETY: forwarded from the caller.
    unsafe { columns::<[f64; 4], MODE, DIAG, LEAK>(p, job) }
}

/// Which compilation of the passes runs. Both give the same bits.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Compiled {
    /// AVX2 + FMA when the CPU has them, else portable.
    Best,
    /// The portable compilation (for tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Portable,
}

/// Run [`columns`] for `form` in the compilation `which`. Each form has its
/// own compiled function (small, with its constants in registers); the OUTPUT
/// pass reads no rate parameters and has one.
///
/// # Safety
/// As [`columns`].
unsafe fn run<const MODE: u8>(which: Compiled, form: RateForm<'_>, job: Job<'_>) {
    /// The compiled `columns` for `DIAG`, `LEAK` in `which`.
    ///
    /// # Safety
    /// As [`columns`].
    #[inline(always)]
    unsafe fn go<const MODE: u8, const DIAG: bool, const LEAK: bool>(
        which: Compiled,
        p: FormParams<'_>,
        job: Job<'_>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if which == Compiled::Best && crate::kernels::vector_kernels() {
            // SAFETY: the CPU has AVX2 and FMA (just checked); the rest is
            // forwarded from the caller.
            return unsafe { columns_fma::<MODE, DIAG, LEAK>(p, job) };
        }
        let _ = which;
        // SAFETY: forwarded from the caller.
        unsafe { columns_portable::<MODE, DIAG, LEAK>(p, job) }
    }
    let none = FormParams {
        h: 0.0,
        d: &[],
        c: 0.0,
    };
    // SAFETY (every arm): forwarded from the caller.
    unsafe {
        if MODE == OUTPUT {
            return go::<MODE, false, false>(which, none, job);
        }
        match form {
            RateForm::ScalarLeak { h, c } => {
                go::<MODE, false, true>(which, FormParams { h, c, ..none }, job)
            }
            RateForm::Scalar { h } => {
                go::<MODE, false, false>(which, FormParams { h, ..none }, job)
            }
            RateForm::DiagLeak { d, c } => {
                go::<MODE, true, true>(which, FormParams { d, c, ..none }, job)
            }
            RateForm::Diag { d } => go::<MODE, true, false>(which, FormParams { d, ..none }, job),
        }
    }
}

/// Check the shapes shared by the dense passes.
fn check(form: RateForm<'_>, n: usize, m: usize, w: usize, out: usize) {
    assert_eq!(w, n * m, "weights must be n_basis x n_outputs, dense");
    assert_eq!(out, m, "one output per column");
    if let Some(d) = form.diagonal() {
        assert_eq!(d.len(), n, "a diagonal eta has n_basis entries");
    }
}

/// `out = w^T y` for a dense column-major `n x m` block `w` (`n = y.len()`,
/// `m = out.len()`), with the association of the module docs.
pub(crate) fn output_dense(which: Compiled, w: &[f64], y: &[f64], out: &mut [f64]) {
    let form = RateForm::Scalar { h: 0.0 };
    check(form, y.len(), out.len(), w.len(), out.len());
    let job = Job {
        ts: 0.0,
        e: &[],
        y,
        tp: w.as_ptr(),
        op: core::ptr::null_mut(),
        out,
    };
    // SAFETY: `w` holds the m n readable elements; the OUTPUT pass reads no
    // `e` and writes nothing through `op`.
    unsafe { run::<OUTPUT>(which, form, job) };
}

/// Output and rate over dense column-major `w` (read) and `o` (written),
/// both `n x m` with `n = y.len()`, `m = e_f.len()`: the fused
/// `output_and_rate`.
pub(crate) fn rate_dense(
    which: Compiled,
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    w: &[f64],
    o: &mut [f64],
    out_output: &mut [f64],
) {
    let (n, m) = (y.len(), e_f.len());
    check(form, n, m, w.len(), out_output.len());
    assert_eq!(o.len(), n * m);
    let job = Job {
        ts: 0.0,
        e: e_f,
        y,
        tp: w.as_ptr(),
        op: o.as_mut_ptr(),
        out: out_output,
    };
    // SAFETY: `w` and `o` hold the m n elements, `o` is borrowed mutably, so
    // it does not overlap `w`; shapes checked above.
    unsafe { run::<RATE>(which, form, job) };
}

/// The fused output + Euler step over a dense column-major weight block `w`
/// (`n x m`, `n = y.len()`, `m = e_f.len()`), in place.
pub(crate) fn step_dense(
    which: Compiled,
    form: RateForm<'_>,
    y: &[f64],
    e_f: &[f64],
    ts: f64,
    w: &mut [f64],
    out_output: &mut [f64],
) {
    let (n, m) = (y.len(), e_f.len());
    check(form, n, m, w.len(), out_output.len());
    let p = w.as_mut_ptr();
    let job = Job {
        ts,
        e: e_f,
        y,
        tp: p,
        op: p,
        out: out_output,
    };
    // SAFETY: `w` holds the m n elements and is borrowed mutably; the pass
    // reads and writes it in place (`op == tp`); shapes checked above.
    unsafe { run::<STEP>(which, form, job) };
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

#[cfg(test)]
mod tests {
    //! Both compilations give the same bits, and equal an independent
    //! reference written out from the module docs (output association,
    //! factored step, rate), for every form, column count and row count
    //! (including tails); the factored step is the Euler step of the rate to
    //! a few ulp.
    use super::*;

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

    #[test]
    #[allow(clippy::needless_range_loop)] // (i, j) index four arrays at once
    fn both_compilations_equal_the_reference_bitwise() {
        let mut seed = 7;
        for n in [1usize, 3, 4, 5, 11, 44, 88, 91] {
            for m in [1usize, 2, 3, 5] {
                let y: Vec<f64> = (0..n).map(|_| lcg(&mut seed).abs()).collect();
                let e: Vec<f64> = (0..m).map(|_| 3.0 * lcg(&mut seed)).collect();
                let w0: Vec<f64> = (0..n * m).map(|_| 10.0 * lcg(&mut seed)).collect();
                let d: Vec<f64> = (0..n).map(|_| 0.1 + lcg(&mut seed).abs()).collect();
                let etas = [LearningRate::Scalar(0.109), LearningRate::Diagonal(d)];
                let out_ref: Vec<f64> = (0..m)
                    .map(|j| reference_output(&w0[j * n..(j + 1) * n], &y))
                    .collect();
                for which in [Compiled::Best, Compiled::Portable] {
                    let mut out = vec![f64::NAN; m];
                    output_dense(which, &w0, &y, &mut out);
                    assert_eq!(bits(&out), bits(&out_ref), "output n={n} m={m}");
                }
                for eta in &etas {
                    for c in [None, Some(0.37)] {
                        let ts = 1e-4;
                        let form = RateForm::new(eta, c);
                        let (mut w_step, mut w_rate, mut rate) =
                            (w0.clone(), w0.clone(), w0.clone());
                        let mut scale = vec![0.0; n * m];
                        for j in 0..m {
                            for i in 0..n {
                                let k = j * n + i;
                                let (t, h) = (w0[k], eta.get(i));
                                let g = ts * h;
                                w_step[k] = match c {
                                    Some(c) => (-g).mul_add(c, 1.0).mul_add(t, (g * e[j]) * y[i]),
                                    None => (g * e[j]).mul_add(y[i], t),
                                };
                                rate[k] = match c {
                                    Some(c) => h * (y[i] * e[j] - c * t),
                                    None => h * (y[i] * e[j]),
                                };
                                w_rate[k] = t + ts * rate[k];
                                scale[k] = t.abs()
                                    + g * ((y[i] * e[j]).abs() + c.unwrap_or(0.0) * t.abs());
                            }
                        }
                        for k in 0..n * m {
                            let diff = (w_step[k] - w_rate[k]).abs();
                            assert!(
                                diff <= 4.0 * f64::EPSILON * scale[k],
                                "factored vs rate step: {diff:e}"
                            );
                        }
                        for which in [Compiled::Best, Compiled::Portable] {
                            let mut o = vec![f64::NAN; m];
                            let mut w = w0.clone();
                            step_dense(which, form, &y, &e, ts, &mut w, &mut o);
                            assert_eq!(bits(&o), bits(&out_ref), "step output n={n} m={m}");
                            assert_eq!(bits(&w), bits(&w_step), "step n={n} m={m}");
                            let mut o = vec![f64::NAN; m];
                            let mut r = vec![f64::NAN; n * m];
                            rate_dense(which, form, &y, &e, &w0, &mut r, &mut o);
                            assert_eq!(bits(&o), bits(&out_ref), "rate output n={n} m={m}");
                            assert_eq!(bits(&r), bits(&rate), "rate n={n} m={m}");
                        }
                        let mut w = w0.clone();
                        let mut o = vec![f64::NAN; m];
                        let view = faer::MatMut::from_column_major_slice_mut(&mut w, n, m);
                        step_strided(form, &y, &e, ts, view, &mut o);
                        assert_eq!(bits(&o), bits(&out_ref), "strided output n={n} m={m}");
                        assert_eq!(bits(&w), bits(&w_step), "strided step n={n} m={m}");
                    }
                }
            }
        }
    }
}
