//! Basis-function vectors `Y(x)`.
//!
//! # The direct formula
//!
//! Every Gaussian of this module is, by definition, the *direct formula*
//! evaluated in this order (so that it is reproducible to the bit):
//!
//! ```text
//! y = exp( (x - c)^2 * (-(1 / (2 s^2))) )        (separable, one input)
//! y = exp( sum_i (x_i - c_i)^2 * (-(1 / (2 s^2))) )   (joint, summed in input order)
//! ```
//!
//! with `exp` the `libm` crate's (not the C library's, whose last bits differ
//! between platforms), so the bits are the same on every 64-bit machine.
//!
//! [`SeparableGaussian`] may evaluate faster (see its docs); its result stays
//! within `1e-13` relative of the direct formula.

use crate::RbfError;
use crate::fast::{self, FastInput, Group, exp_kernel};

/// A vector of basis functions `Y: R^n_inputs -> R^n_basis`.
/// `eval` must not allocate. Callers guarantee slice lengths (debug-asserted).
pub trait Basis {
    /// Number of inputs `x`.
    fn n_inputs(&self) -> usize;
    /// Number of basis functions (length of `Y`).
    fn n_basis(&self) -> usize;
    /// Evaluate `Y(x)` into `out` (length `n_basis`).
    fn eval(&self, x: &[f64], out: &mut [f64]);
    /// This basis as a [`SeparableGaussian`], if it is one (for the fused
    /// kernels, [`FusedNets`](crate::FusedNets)). The default: `None`.
    fn as_separable(&self) -> Option<&SeparableGaussian> {
        None
    }
}

/// Smallest accepted squared width `s^2` of a Gaussian. Below it,
/// `1 / (2 s^2)` exceeds `5e11` and the basis is numerically a set of spikes:
/// almost certainly a unit mistake, so it is rejected.
pub const MIN_WIDTH_SQUARED: f64 = 1e-12;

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

/// The direct formula for one input (module docs).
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

// ---------------------------------------------------------------------------
// Fast exponentials for small arguments.
// ---------------------------------------------------------------------------

/// `1 / k!` for `k = 0..=17` (successive division; the rounding of the
/// higher coefficients is irrelevant because they multiply `t^k <= 8^-k`).
pub(crate) const INV_FACT: [f64; 18] = {
    let mut t = [1.0f64; 18];
    let mut k = 1;
    while k < 18 {
        t[k] = t[k - 1] / k as f64;
        k += 1;
    }
    t
};

/// Largest argument `|t|` for which a Taylor polynomial replaces `exp`.
/// Up to `1/8` the Horner evaluation `1 + t (1 + t/2 (...))` has a rounding
/// error of at most about one ulp (the last addition `1 + small` rounds once,
/// everything before it contributes at most `|t|` times a few ulp).
const MAX_TAYLOR_ARG: f64 = 0.125;

/// Bound on the relative truncation error accepted for a Taylor polynomial:
/// `2^-55`, a quarter of the unit roundoff.
const TRUNCATION_TOL: f64 = 2.7755575615628914e-17;

/// Highest Taylor degree considered.
const MAX_TAYLOR_DEGREE: u8 = 16;

/// How `exp(t)` is evaluated for arguments bounded by a known `r`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ExpKernel {
    /// Taylor polynomial of the given degree (1..=16), Horner scheme.
    Taylor(u8),
    /// `libm::exp`.
    Libm,
}

/// `T_N(t) = sum_{k<=N} t^k / k!` by Horner, fully unrolled.
#[inline(always)]
fn exp_taylor<const N: usize>(t: f64) -> f64 {
    let mut p = INV_FACT[N];
    let mut k = N;
    while k > 0 {
        k -= 1;
        p = p * t + INV_FACT[k];
    }
    p
}

macro_rules! dispatch_degree {
    ($d:expr, $f:ident, $args:tt) => {
        match $d {
            1 => $f::<1> $args,
            2 => $f::<2> $args,
            3 => $f::<3> $args,
            4 => $f::<4> $args,
            5 => $f::<5> $args,
            6 => $f::<6> $args,
            7 => $f::<7> $args,
            8 => $f::<8> $args,
            9 => $f::<9> $args,
            10 => $f::<10> $args,
            11 => $f::<11> $args,
            12 => $f::<12> $args,
            13 => $f::<13> $args,
            14 => $f::<14> $args,
            15 => $f::<15> $args,
            _ => $f::<16> $args,
        }
    };
}

impl ExpKernel {
    /// Choose the cheapest evaluation of `exp(t)` for `|t| <= r`.
    ///
    /// Lagrange remainder: for `|t| <= r`,
    /// `|exp(t) - T_N(t)| <= r^(N+1) / (N+1)! * e^r`, and `exp(t) >= e^-r`, so
    /// the relative truncation error is at most `r^(N+1) e^(2r) / (N+1)!`.
    /// The smallest `N <= 16` that brings this below [`TRUNCATION_TOL`]
    /// (`2^-55`) is chosen; with the rounding of Horner's scheme (about one
    /// ulp for `r <= 1/8`) the result is within about 1.3 ulp of `exp(t)`.
    /// Paper basis: `r = 1/72` gives `N = 6` (bound `2.0e-17`),
    /// `r = 1/18` gives `N = 8` (bound `1.6e-17`).
    fn for_max_arg(r: f64) -> Self {
        if !(0.0..=MAX_TAYLOR_ARG).contains(&r) {
            return ExpKernel::Libm;
        }
        let growth = libm::exp(2.0 * r);
        let mut rk = r; // r^(N+1) for N = 0
        for n in 1..=MAX_TAYLOR_DEGREE {
            rk *= r;
            if rk * growth * INV_FACT[usize::from(n) + 1] <= TRUNCATION_TOL {
                return ExpKernel::Taylor(n);
            }
        }
        ExpKernel::Libm
    }

    /// `exp(t)`.
    #[inline(always)]
    fn exp(self, t: f64) -> f64 {
        match self {
            ExpKernel::Taylor(d) => dispatch_degree!(d, exp_taylor, (t)),
            ExpKernel::Libm => libm::exp(t),
        }
    }
}

// ---------------------------------------------------------------------------
// Separable Gaussians.
// ---------------------------------------------------------------------------

/// Largest exponent `a dc^2 k^2` (with `a = 1/(2 s^2)`) of a factor `g_k` used by
/// the recurrence; farther Gaussians (values below about `e^-64`) are
/// evaluated by the direct formula. This caps the part of the error that grows
/// with the exponent (see [`SeparableGaussian`]).
const MAX_RECURRENCE_EXPONENT: f64 = 64.0;
/// Longest run `|k|` of the recurrence `E1 E2^k g_k` (its rounding error grows
/// linearly in `k`).
const MAX_RECURRENCE_STEPS: usize = 64;
/// Relative tolerance on the spacing for a grid to count as evenly spaced.
const SPACING_TOL: f64 = 1e-12;
/// Largest accepted perturbation of the exponent caused by the means deviating
/// from the progression `c_0 + j dc` (as computed in `f64`).
const MEAN_DEVIATION_TOL: f64 = 1e-14;
/// Safety factor on the bounds of `|u|` (rounding of the nearest-mean index).
const ARG_MARGIN: f64 = 1.0 + 1e-6;

/// `(s, e)` with `s = fl(a + b)` and `s + e = a + b` exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(p, e)` with `p = fl(a b)` and `p + e = a b` exactly (Dekker's product
/// with Veltkamp splitting; no fused multiply-add needed). Valid far from
/// overflow, which holds for grid means and spacings.
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let split = |x: f64| {
        let t = 134_217_729.0 * x; // 2^27 + 1
        let hi = t - (t - x);
        (hi, x - hi)
    };
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// `centre + k dc - c`, accurate to a few ulp of the result (exact terms,
/// double-double accumulation).
pub(crate) fn exact_residual(centre: f64, k: f64, dc: f64, c: f64) -> f64 {
    let (p, pe) = two_prod(k, dc);
    let (s1, e1) = two_sum(centre, p);
    let (s2, e2) = two_sum(s1, -c);
    s2 + (e1 + e2 + pe)
}

/// Precomputed data of the recurrence for one evenly spaced input.
#[derive(Debug, Clone)]
struct UniformGrid {
    /// First mean `c_0`.
    c0: f64,
    /// `1 / dc`.
    inv_dc: f64,
    /// `n - 1/2`: `x` is inside the grid's cells when `(x - c_0)/dc` lies in
    /// `[-1/2, n - 1/2]`.
    r_max: f64,
    /// `-(1/(2 s^2))`.
    neg_a: f64,
    /// `dc / s^2` (so `E2 = exp(b u)`).
    b: f64,
    /// `g_k = exp(-k^2 dc^2 / (2 s^2))`, `k = 0..=k_rec`.
    g: Vec<f64>,
    /// Longest run of the recurrence from the nearest mean.
    k_rec: usize,
    /// Kernel for `E1 = exp(-u^2/(2 s^2))`, `|u| <= dc/2`.
    e1: ExpKernel,
    /// Kernel for `E2 = exp(u dc / s^2)`.
    e2: ExpKernel,
}

impl UniformGrid {
    /// Detect an evenly spaced, equal-width input and precompute its data.
    fn detect(means: &[f64], widths: &[f64]) -> Option<Self> {
        let n = means.len();
        if n < 2 {
            return None;
        }
        let s = widths[0];
        if widths.iter().any(|w| w.to_bits() != s.to_bits()) {
            return None;
        }
        let span = means[n - 1] - means[0];
        let dc = span / (n - 1) as f64;
        if !(dc.is_finite() && dc > 0.0) {
            return None;
        }
        if means
            .windows(2)
            .any(|w| (w[1] - w[0] - dc).abs() > SPACING_TOL * dc)
        {
            return None;
        }
        let neg_a = neg_inv_two_s2(s);
        let a = -neg_a;
        let q = a * dc * dc;
        let k_exp = (MAX_RECURRENCE_EXPONENT / q).sqrt().floor();
        let k_rec = if k_exp.is_finite() {
            (k_exp.min(MAX_RECURRENCE_STEPS as f64) as usize).min(n - 1)
        } else {
            (n - 1).min(MAX_RECURRENCE_STEPS)
        };
        if k_rec == 0 {
            return None;
        }
        // The recurrence centres Gaussian m+k at c_m + k dc instead of c_{m+k}.
        // The mismatch Delta = c_m + k dc - c_{m+k}, computed exactly below,
        // perturbs the exponent by about 2 a |x - c| |Delta| with
        // |x - c| <= (k_rec + 1/2) dc. (Sub-ulp mismatches matter for narrow
        // Gaussians: a |x - c| can be ~100.)
        let mut dev = 0.0f64;
        for m in 0..n {
            for k in 0..=k_rec {
                for j in [m + k, m.wrapping_sub(k)] {
                    let Some(&c) = means.get(j) else {
                        continue;
                    };
                    let shift = if j >= m { k as f64 } else { -(k as f64) };
                    dev = dev.max(exact_residual(means[m], shift, dc, c).abs());
                }
            }
        }
        if 2.0 * a * (k_rec as f64 + 0.5) * dc * dev > MEAN_DEVIATION_TOL {
            return None;
        }
        let g: Vec<f64> = (0..=k_rec)
            .map(|k| {
                let kd = k as f64 * dc;
                libm::exp(kd * kd * neg_a)
            })
            .collect();
        Some(UniformGrid {
            c0: means[0],
            inv_dc: 1.0 / dc,
            r_max: n as f64 - 0.5,
            neg_a,
            b: dc / (s * s),
            g,
            k_rec,
            e1: ExpKernel::for_max_arg(0.25 * q * ARG_MARGIN),
            e2: ExpKernel::for_max_arg(q * ARG_MARGIN),
        })
    }
}

/// One input of a [`SeparableGaussian`].
#[derive(Debug, Clone)]
struct InputBlock {
    /// Index of this input's first Gaussian in `Y`.
    offset: usize,
    /// Means `c_ij`.
    means: Vec<f64>,
    /// `-(1/(2 s_ij^2))`.
    neg_inv: Vec<f64>,
    /// `Y` rows for `x_i = -1, 0, 1`, each padded with zeros to `stride` (a
    /// multiple of four, for whole-vector loads): the fast path's rows where
    /// it applies at that `x`, else the direct formula's.
    cached: Vec<f64>,
    /// Row stride of `cached`.
    stride: usize,
    /// Store mask of the last vector of a row (`-1` for the lanes `< n`).
    tail: [i64; 4],
    /// Fast-path data if the input qualifies ([`crate::fast`]).
    fast: Option<FastInput>,
    /// Recurrence data if the means are evenly spaced with one width (the
    /// scalar path, for inputs off the fast path).
    uniform: Option<UniformGrid>,
}

impl InputBlock {
    fn new(offset: usize, means: &[f64], widths: &[f64]) -> Self {
        let neg_inv: Vec<f64> = widths.iter().map(|&s| neg_inv_two_s2(s)).collect();
        let n = means.len();
        let stride = n.div_ceil(4) * 4;
        let fast = FastInput::detect(means, widths, neg_inv[0]);
        // What the evaluation would compute at x: the fast path where it
        // applies, else the direct formula. So a copy and a computation give
        // the same bits, and a kernel that computes every row (`FusedNets`)
        // agrees with one that copies.
        let mut cached = vec![0.0; 3 * stride];
        for (row, x) in cached.chunks_exact_mut(stride).zip([-1.0, 0.0, 1.0]) {
            match fast.as_ref().and_then(|f| Some((f, f.arguments(x)?))) {
                Some((f, (ta, tb))) => f.row(exp_kernel(ta), exp_kernel(tb), &mut row[..n]),
                None => {
                    for ((o, &c), &k) in row.iter_mut().zip(means).zip(&neg_inv) {
                        *o = gauss(x, c, k);
                    }
                }
            }
        }
        InputBlock {
            offset,
            means: means.to_vec(),
            fast,
            neg_inv,
            cached,
            stride,
            tail: fast::tail_mask(n),
            uniform: UniformGrid::detect(means, widths),
        }
    }

    /// Direct formula for Gaussians `range` of this input.
    #[inline(always)]
    fn eval_direct(&self, x: f64, out: &mut [f64], range: core::ops::Range<usize>) {
        for ((o, &c), &k) in out[range.clone()]
            .iter_mut()
            .zip(&self.means[range.clone()])
            .zip(&self.neg_inv[range])
        {
            *o = gauss(x, c, k);
        }
    }

    /// Start of the cached row for `x` in `{-1, 0, 1}` (the values of
    /// `sgn(qd)`) in `cached`.
    #[inline(always)]
    fn cached_start(&self, x: f64) -> Option<usize> {
        if x == 0.0 {
            Some(self.stride)
        } else if x == 1.0 {
            Some(2 * self.stride)
        } else if x == -1.0 {
            Some(0)
        } else {
            None
        }
    }

    /// Evaluate this input's Gaussians into `out` (length `n` of this input),
    /// portable code: cached row, fast path, scalar recurrence or direct
    /// formula, the first that applies.
    #[inline(always)]
    fn eval_portable(&self, x: f64, out: &mut [f64]) {
        if let (Some(f), None) = (&self.fast, self.cached_start(x))
            && let Some((ta, tb)) = f.arguments(x)
        {
            f.row(exp_kernel(ta), exp_kernel(tb), out);
            return;
        }
        self.eval_scalar(x, out);
    }

    /// Evaluate this input's Gaussians into `out` (length `n` of this input)
    /// off the fast path: cached row, scalar recurrence or direct formula.
    #[inline(always)]
    fn eval_scalar(&self, x: f64, out: &mut [f64]) {
        let n = self.means.len();
        debug_assert_eq!(out.len(), n);
        if let Some(start) = self.cached_start(x) {
            out.copy_from_slice(&self.cached[start..start + n]);
            return;
        }
        if let Some(ug) = &self.uniform {
            let r = (x - ug.c0) * ug.inv_dc;
            // Also false for NaN: the direct formula then propagates it.
            if r >= -0.5 && r <= ug.r_max {
                let m = ((r + 0.5) as usize).min(n - 1);
                let u = x - self.means[m];
                let e1 = ug.e1.exp(ug.neg_a * u * u);
                let e2 = ug.e2.exp(ug.b * u);
                self.recurrence(ug, x, m, e1, e2, out);
                return;
            }
        }
        self.eval_direct(x, out, 0..n);
    }

    /// Scalar recurrence `y_{m+k} = E1 E2^k g_k` around the nearest mean `m`
    /// (see [`SeparableGaussian`]), the direct formula beyond `k_rec`.
    #[inline(always)]
    fn recurrence(&self, ug: &UniformGrid, x: f64, m: usize, e1: f64, e2: f64, out: &mut [f64]) {
        let n = self.means.len();
        out[m] = e1;
        let kf = (n - 1 - m).min(ug.k_rec);
        let mut p = e1;
        for (o, &g) in out[m + 1..m + 1 + kf].iter_mut().zip(&ug.g[1..=kf]) {
            p *= e2;
            *o = p * g;
        }
        let kb = m.min(ug.k_rec);
        let e2_inv = 1.0 / e2;
        let mut p = e1;
        for (o, &g) in out[m - kb..m].iter_mut().rev().zip(&ug.g[1..=kb]) {
            p *= e2_inv;
            *o = p * g;
        }
        if m + kf + 1 < n {
            self.eval_direct(x, out, m + kf + 1..n);
        }
        if kb < m {
            self.eval_direct(x, out, 0..m - kb);
        }
    }
}

/// One input's entry in [`LaneTables`].
#[derive(Debug, Clone, Copy)]
struct LaneRow {
    /// Index of the input's first Gaussian in `Y`.
    offset: usize,
    /// Index of its `g_j` (padded to `stride`) in [`LaneTables::g`].
    g: usize,
    /// Index of its three cached rows (each padded to `stride`) in
    /// [`LaneTables::cached`].
    cached: usize,
    /// It has fast-path data.
    fast: bool,
    /// Store mask of the last vector of its row.
    tail: [i64; 4],
}

/// The data the vector lanes read, in contiguous tables (fewer loads and
/// bounds checks per row than going through each [`InputBlock`]).
#[derive(Debug, Clone)]
struct LaneTables {
    rows: Vec<LaneRow>,
    g: Vec<f64>,
    cached: Vec<f64>,
}

impl LaneTables {
    /// Invariants the unsafe vector code relies on: for input `i` with `n`
    /// Gaussians and `stride = 4 ceil(n/4)`, `rows[i].offset + n <= n_basis`,
    /// `cached[rows[i].cached..][..3 stride]` holds its rows `-1, 0, 1`,
    /// and (if `fast`) `g[rows[i].g..][..stride]` its `g_j`.
    fn new(inputs: &[InputBlock]) -> Self {
        let mut t = LaneTables {
            rows: Vec::with_capacity(inputs.len()),
            g: Vec::new(),
            cached: Vec::new(),
        };
        for b in inputs {
            let (g, cached) = (t.g.len(), t.cached.len());
            t.cached.extend_from_slice(&b.cached);
            if let Some(f) = &b.fast {
                t.g.extend_from_slice(&f.g);
            }
            t.rows.push(LaneRow {
                offset: b.offset,
                g,
                cached,
                fast: b.fast.is_some(),
                tail: b.tail,
            });
        }
        t
    }
}

/// Per-input (separable) Gaussians, stacked input-major:
/// `Y = [y_11 .. y_1m, y_21 .. y_2m, ...]`, `y_ij = exp(-(x_i - c_ij)^2 / (2 s_ij^2))`.
/// The paper's basis: `SeparableGaussian::uniform_grid(8, -5.0, 5.0, 11, 3.0)`.
///
/// # Evaluation
///
/// For each input, the first of these that applies:
///
/// 1. **Cached rows.** If `x_i` is exactly `-1.0`, `0.0` or `1.0` (the values
///    of `sgn(qd)`), the row computed at construction is copied: the fast
///    path's row where that path applies at `x_i`, else the direct
///    formula's. A copy therefore has the bits a computation would have.
/// 2. **Fast path** (evenly spaced means, one width, at most 32 Gaussians, a
///    grid no wider than about `7 s`, `x_i` within about `4 s sqrt(2)` of the
///    first mean; detected at construction, see `crate::fast`): with
///    `v = x_i - c_0`, `y_j = A B^j g_j`, `A = exp(-v^2/(2s^2))`,
///    `B = exp(v dc/s^2)`, `g_j = exp(-j^2 dc^2/(2s^2))` precomputed: two
///    exponentials per input (a range-reduced polynomial with fused
///    multiply-adds), then about one multiplication per Gaussian. On CPUs
///    with AVX2 and FMA (detected at construction) the kernels of four
///    inputs share a vector and each row is formed four Gaussians at a time;
///    the portable code performs the same IEEE operations, so the bits are
///    the same on every CPU (tested). The paper's bases take this path.
/// 3. **Scalar recurrence** (evenly spaced means, one width, detected at
///    construction: every gap equals `dc` within `1e-12` relative, and the
///    means' exact deviation from the progression moves no exponent by more
///    than `1e-14`). With `m` the mean nearest `x_i` and `u = x_i - c_m`
///    (`|u| <= dc/2` inside the grid), `y_{m+k} = E1 E2^k g_k` where
///    `E1 = exp(-u^2/(2s^2))`, `E2 = exp(u dc/s^2)` and
///    `g_k = exp(-k^2 dc^2/(2s^2))` is precomputed; for small arguments a
///    Taylor polynomial whose degree is chosen at construction replaces `exp`
///    (truncation below `2^-55`, see the proof at `ExpKernel::for_max_arg`).
///    Gaussians with `k^2 dc^2 / (2 s^2) > 64` (values below about `e^-64`) or
///    `|k| > 64` use the direct formula.
/// 4. **Direct formula** otherwise (`x_i` outside the grid's cells, uneven
///    means, different widths, non-finite `x_i`: NaN propagates, infinities give 0).
///
/// # Accuracy (relative to the direct formula)
///
/// Fast path: below `9e-14` (the bound is derived in `crate::fast`;
/// observed `1.1e-14`). Scalar recurrence, worst-case sum with `u = 2^-53`:
/// the direct formula's own rounding of its exponent
/// `T <= 64 (1 + 1/(2k))^2 <= 144` (about `2 T u`, `<= 3.2e-14`), the same for
/// `g_k` (`<= 1.4e-14`), the power chains (`k (1.3 + 1) u` plus `E1`,
/// `<= 1.7e-14` for `k <= 64`) and the means' deviation from the assumed
/// progression (gated at `1e-14`): below `7.5e-14`. Both are inside the
/// `1e-13` the property tests check.
#[derive(Debug, Clone)]
pub struct SeparableGaussian {
    means: Vec<Vec<f64>>,
    widths: Vec<Vec<f64>>,
    inputs: Vec<InputBlock>,
    /// Fast-path lane parameters, one per four consecutive inputs.
    groups: Vec<Group>,
    /// `ceil(n/4)` if every input has the same (at most 8), else 0: the
    /// vector lanes then run a copy with the row length fixed.
    common_nv: usize,
    /// Flat tables of the vector lanes.
    lanes: LaneTables,
    n_basis: usize,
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
        let mut offset = 0;
        let inputs: Vec<InputBlock> = means
            .iter()
            .zip(&widths)
            .map(|(m, w)| {
                let b = InputBlock::new(offset, m, w);
                offset += m.len();
                b
            })
            .collect();
        let groups = inputs
            .chunks(4)
            .map(|c| {
                let f: Vec<Option<&FastInput>> = c.iter().map(|b| b.fast.as_ref()).collect();
                Group::new(&f)
            })
            .collect();
        let nv0 = inputs[0].stride / 4;
        let common_nv = if nv0 <= 8 && inputs.iter().all(|b| b.stride / 4 == nv0) {
            nv0
        } else {
            0
        };
        let lanes = LaneTables::new(&inputs);
        Ok(SeparableGaussian {
            means,
            widths,
            inputs,
            groups,
            common_nv,
            lanes,
            n_basis: offset,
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

    /// The paper's basis (PAPER_SCENARIO.md "Basis"):
    /// `uniform_grid(n_inputs, -5.0, 5.0, 11, 3.0)`, i.e. eleven Gaussians per
    /// input with means `-5, -4, ..., 5` and standard deviation `s = 3`.
    ///
    /// The paper states the widths (3) and the count (eleven per input) but
    /// its table of means is missing from the text; these means are this
    /// project's reconstruction.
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

    /// Whether input `i` has evenly spaced means with one width, so that
    /// the scalar recurrence applies off the fast path (for tests and
    /// diagnostics; `false` also if `i >= n_inputs`).
    pub fn is_uniform(&self, i: usize) -> bool {
        self.inputs.get(i).is_some_and(|b| b.uniform.is_some())
    }

    /// Whether input `i` qualifies for the fast path (type docs; inputs
    /// farther than about `4 s sqrt(2)` from the first mean still leave it at
    /// evaluation). For tests and diagnostics; `false` also if
    /// `i >= n_inputs`.
    pub fn is_fast(&self, i: usize) -> bool {
        self.inputs.get(i).is_some_and(|b| b.fast.is_some())
    }

    /// For the fused kernels ([`crate::fused`]): the lane parameters of each
    /// group of four consecutive inputs.
    pub(crate) fn lane_groups(&self) -> &[Group] {
        &self.groups
    }

    /// For the fused kernels: input `i`'s fast-path data, if it qualifies.
    /// (They compute the rows of `-1`, `0` and `1` too: the cached rows hold
    /// the same bits.)
    pub(crate) fn input_fast(&self, i: usize) -> Option<&FastInput> {
        self.inputs[i].fast.as_ref()
    }

    /// [`Basis::eval`] in portable code (the reference for the vector lanes).
    pub(crate) fn eval_portable(&self, x: &[f64], out: &mut [f64]) {
        for (b, &xi) in self.inputs.iter().zip(x) {
            let n = b.means.len();
            b.eval_portable(xi, &mut out[b.offset..b.offset + n]);
        }
    }

    /// [`Basis::eval`] with AVX2 and FMA: the kernels of four inputs per
    /// vector, then each row (cached copy, fast row, or the scalar paths).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) unsafe fn eval_avx2(&self, x: &[f64], out: &mut [f64]) {
        // SAFETY (every arm): the caller guarantees AVX2 and FMA.
        unsafe {
            match self.common_nv {
                1 => self.eval_avx2_nv::<1>(x, out),
                2 => self.eval_avx2_nv::<2>(x, out),
                3 => self.eval_avx2_nv::<3>(x, out),
                4 => self.eval_avx2_nv::<4>(x, out),
                5 => self.eval_avx2_nv::<5>(x, out),
                6 => self.eval_avx2_nv::<6>(x, out),
                7 => self.eval_avx2_nv::<7>(x, out),
                8 => self.eval_avx2_nv::<8>(x, out),
                _ => self.eval_avx2_nv::<0>(x, out),
            }
        }
    }

    /// [`SeparableGaussian::eval_avx2`] with every row `NV` vectors long
    /// (`NV = 0`: rows of any length).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn eval_avx2_nv<const NV: usize>(&self, x: &[f64], out: &mut [f64]) {
        let n_in = self.inputs.len();
        let x = &x[..n_in];
        let out = &mut out[..self.n_basis];
        let lt = &self.lanes;
        let (gp, cp, op) = (lt.g.as_ptr(), lt.cached.as_ptr(), out.as_mut_ptr());
        for (gi, g) in self.groups.iter().enumerate() {
            let xg = &x[4 * gi..];
            // SAFETY: the caller guarantees AVX2 and FMA.
            let (a, b, gate, cached) = unsafe { fast::avx2::kernels(g, xg) };
            for (l, r) in lt.rows[4 * gi..n_in.min(4 * gi + 4)].iter().enumerate() {
                if NV > 0 && cached >> l & 1 != 0 {
                    // x is -1, 0 or 1 (either zero): rows -1, 0, 1 of the table.
                    let k = (xg[l] + 1.0) as usize;
                    // SAFETY: AVX2 as above. `LaneTables::new`: the input's
                    // three cached rows of `4 NV` values start at `r.cached`
                    // (k <= 2), and its row `out[r.offset..r.offset + n]` lies
                    // inside `out` (length `n_basis`), the vectors before the
                    // last covering `4 (NV - 1) < n` of it, `r.tail` the rest.
                    unsafe {
                        fast::avx2::copy_nv::<NV>(
                            cp.add(r.cached + k * 4 * NV),
                            &r.tail,
                            op.add(r.offset),
                        )
                    }
                } else if NV > 0 && r.fast && gate >> l & 1 != 0 {
                    // SAFETY: as above, with the input's `4 NV` values `g_j`
                    // at `r.g`.
                    unsafe {
                        fast::avx2::row_raw::<NV>(
                            gp.add(r.g),
                            &r.tail,
                            a[l],
                            b[l],
                            op.add(r.offset),
                        )
                    }
                } else {
                    let blk = &self.inputs[4 * gi + l];
                    let row = &mut out[blk.offset..blk.offset + blk.means.len()];
                    if let (Some(f), true) = (&blk.fast, gate >> l & 1 != 0 && cached >> l & 1 == 0)
                    {
                        // SAFETY: as above.
                        unsafe { fast::avx2::row(f, a[l], b[l], row) };
                    } else {
                        blk.eval_scalar(xg[l], row);
                    }
                }
            }
        }
    }

    /// `Y(x)` by the direct formula only (module docs): the reference the fast
    /// [`Basis::eval`] is tested against. Does not allocate.
    pub fn eval_direct(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.inputs.len());
        debug_assert_eq!(out.len(), self.n_basis);
        for (b, &xi) in self.inputs.iter().zip(x) {
            let n = b.means.len();
            b.eval_direct(xi, &mut out[b.offset..b.offset + n], 0..n);
        }
    }
}

impl Basis for SeparableGaussian {
    fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    fn n_basis(&self) -> usize {
        self.n_basis
    }

    /// The fast path with AVX2 lanes when the CPU has them, the same
    /// operations in portable code otherwise (type docs). Does not allocate.
    #[inline]
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.inputs.len());
        debug_assert_eq!(out.len(), self.n_basis);
        // Where the CPU has AVX2 and FMA (and `set_vector_kernels` allows
        // them) the fast path runs in vector lanes, with the same bits.
        #[cfg(target_arch = "x86_64")]
        if crate::kernels::vector_kernels() {
            // SAFETY: `vector_kernels` is true only if the CPU has AVX2 and FMA.
            return unsafe { self.eval_avx2(x, out) };
        }
        self.eval_portable(x, out);
    }

    fn as_separable(&self) -> Option<&SeparableGaussian> {
        Some(self)
    }
}

// ---------------------------------------------------------------------------
// Joint Gaussians.
// ---------------------------------------------------------------------------

/// Joint Gaussians over nodes with centre vectors:
/// `y_j = exp(-|x - c_j|^2 / (2 s_j^2))`.
///
/// Evaluated by the direct formula (module docs); `n_nodes * n_inputs`
/// subtractions and one `exp` per node.
#[derive(Debug, Clone)]
pub struct JointGaussian {
    centres: Vec<Vec<f64>>,
    widths: Vec<f64>,
    /// Centres node-major, `n_inputs` per node.
    flat: Vec<f64>,
    /// `-(1/(2 s_j^2))`.
    neg_inv: Vec<f64>,
    n_inputs: usize,
}

impl JointGaussian {
    /// Largest number of nodes accepted (`100_000`): a tensor grid grows as
    /// `n_per_axis^n_inputs` (the paper's 11 per input over 8 inputs would be
    /// `2.1e8` nodes, 1.7 GB of weights per output); beyond this bound the
    /// evaluation would dominate any control loop, so it is refused.
    pub const MAX_NODES: usize = 100_000;

    /// Nodes with centre vectors `centres[j]` (all of the same length
    /// `n_inputs >= 1`) and widths `widths[j]` (standard deviations).
    ///
    /// Errors: no nodes or zero-length centres ([`RbfError::InvalidSize`]),
    /// centres of different lengths or `widths.len() != centres.len()`
    /// ([`RbfError::DimensionMismatch`]), non-finite coordinates or invalid
    /// widths ([`RbfError::InvalidParameter`]), more than [`Self::MAX_NODES`]
    /// nodes ([`RbfError::TooManyNodes`]).
    pub fn new(centres: Vec<Vec<f64>>, widths: Vec<f64>) -> Result<Self, RbfError> {
        if centres.is_empty() {
            return Err(RbfError::InvalidSize {
                field: "centres",
                value: 0,
                reason: "at least one node is needed",
            });
        }
        if centres.len() > Self::MAX_NODES {
            return Err(RbfError::TooManyNodes {
                field: "centres",
                value: centres.len(),
                max: Self::MAX_NODES,
            });
        }
        if widths.len() != centres.len() {
            return Err(RbfError::DimensionMismatch {
                field: "widths",
                expected: centres.len(),
                found: widths.len(),
            });
        }
        let n_inputs = centres[0].len();
        if n_inputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "centres",
                value: 0,
                reason: "a centre needs at least one coordinate",
            });
        }
        let mut flat = Vec::with_capacity(centres.len() * n_inputs);
        for c in &centres {
            if c.len() != n_inputs {
                return Err(RbfError::DimensionMismatch {
                    field: "centres",
                    expected: n_inputs,
                    found: c.len(),
                });
            }
            for &v in c {
                check_mean("centres", v)?;
            }
            flat.extend_from_slice(c);
        }
        for &s in &widths {
            check_width("widths", s)?;
        }
        let neg_inv = widths.iter().map(|&s| neg_inv_two_s2(s)).collect();
        Ok(JointGaussian {
            centres,
            widths,
            flat,
            neg_inv,
            n_inputs,
        })
    }

    /// A tensor grid: `n_per_axis` evenly spaced values over `lo..=hi` on each
    /// of `n_inputs` axes, `n_per_axis^n_inputs` nodes, one width `s` for all.
    /// Node order is lexicographic with the **last** input varying fastest
    /// (node `j = sum_i k_i n_per_axis^(n_inputs-1-i)`).
    ///
    /// Errors: zero sizes ([`RbfError::InvalidSize`]), invalid `lo`, `hi`, `s`
    /// ([`RbfError::InvalidParameter`]), more than [`Self::MAX_NODES`] nodes
    /// ([`RbfError::TooManyNodes`]).
    pub fn grid(
        n_inputs: usize,
        lo: f64,
        hi: f64,
        n_per_axis: usize,
        s: f64,
    ) -> Result<Self, RbfError> {
        if n_inputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_inputs",
                value: 0,
                reason: "at least one input is needed",
            });
        }
        if n_per_axis == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_per_axis",
                value: 0,
                reason: "at least one node per axis is needed",
            });
        }
        let n_nodes = u32::try_from(n_inputs)
            .ok()
            .and_then(|p| n_per_axis.checked_pow(p))
            .unwrap_or(usize::MAX);
        if n_nodes > Self::MAX_NODES {
            return Err(RbfError::TooManyNodes {
                field: "n_per_axis",
                value: n_nodes,
                max: Self::MAX_NODES,
            });
        }
        let axis = linspace("lo", lo, hi, n_per_axis).map_err(|e| match e {
            RbfError::InvalidSize { value, reason, .. } => RbfError::InvalidSize {
                field: "n_per_axis",
                value,
                reason,
            },
            e => e,
        })?;
        check_width("s", s)?;
        let mut centres = Vec::with_capacity(n_nodes);
        let mut idx = vec![0usize; n_inputs];
        for _ in 0..n_nodes {
            centres.push(idx.iter().map(|&k| axis[k]).collect());
            // Increment the mixed-radix counter, last input fastest.
            for d in (0..n_inputs).rev() {
                idx[d] += 1;
                if idx[d] < n_per_axis {
                    break;
                }
                idx[d] = 0;
            }
        }
        Self::new(centres, vec![s; n_nodes])
    }

    /// Centre vectors `c_j`.
    pub fn centres(&self) -> &[Vec<f64>] {
        &self.centres
    }

    /// Widths (standard deviations `s_j`).
    pub fn widths(&self) -> &[f64] {
        &self.widths
    }
}

impl Basis for JointGaussian {
    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn n_basis(&self) -> usize {
        self.widths.len()
    }

    fn eval(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.n_inputs);
        debug_assert_eq!(out.len(), self.widths.len());
        for ((o, c), &k) in out
            .iter_mut()
            .zip(self.flat.chunks_exact(self.n_inputs))
            .zip(&self.neg_inv)
        {
            let mut d2 = 0.0;
            for (&xi, &ci) in x.iter().zip(c) {
                let d = xi - ci;
                d2 += d * d;
            }
            *o = libm::exp(d2 * k);
        }
    }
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

    fn as_separable(&self) -> Option<&SeparableGaussian> {
        match self {
            AnyBasis::Separable(b) => Some(b),
            AnyBasis::Joint(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    //! Law checked: the AVX2 lanes and the portable code give the same bits
    //! (same IEEE operations, fused multiply-adds included), on random grids
    //! and inputs including the cached values, NaN, infinities and inputs off
    //! the fast path.
    use proptest::prelude::*;

    use super::{Basis, SeparableGaussian};

    fn input() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -30.0f64..30.0,
            1 => Just(0.0),
            1 => Just(-1.0),
            1 => Just(1.0),
            1 => Just(-0.0),
            1 => Just(f64::NAN),
            1 => Just(f64::NEG_INFINITY),
            1 => -1e4f64..1e4,
        ]
    }

    proptest! {
        #[test]
        fn vector_lanes_equal_portable_code(
            n_in in 1usize..10,
            lo in -10.0f64..5.0,
            span in 0.5f64..20.0,
            n in 1usize..40,
            s in 0.2f64..10.0,
            xs in proptest::collection::vec(input(), 10),
        ) {
            let b = SeparableGaussian::uniform_grid(n_in, lo, lo + span, n, s).unwrap();
            let x = &xs[..n_in];
            let mut yp = vec![0.0; b.n_basis()];
            b.eval_portable(x, &mut yp);
            let mut y = vec![0.0; b.n_basis()];
            b.eval(x, &mut y);
            for (j, (p, v)) in yp.iter().zip(&y).enumerate() {
                prop_assert_eq!(p.to_bits(), v.to_bits(), "Y[{}], x = {:?}", j, x);
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                let mut ya = vec![0.0; b.n_basis()];
                // SAFETY: AVX2 and FMA detected just above.
                unsafe { b.eval_avx2(x, &mut ya) };
                for (j, (p, v)) in yp.iter().zip(&ya).enumerate() {
                    prop_assert_eq!(p.to_bits(), v.to_bits(), "Y[{}], x = {:?}", j, x);
                }
            }
        }
    }

    /// Rows of different lengths (the vector lanes' general path), the same
    /// comparison.
    #[test]
    fn mixed_row_lengths_equal_portable_code() {
        let grid = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
                .collect()
        };
        let means = vec![
            grid(-5.0, 5.0, 11),
            grid(-1.0, 1.0, 5),
            grid(-2.0, 2.0, 3),
            grid(0.0, 4.0, 17),
            grid(-3.0, 3.0, 7),
        ];
        let widths: Vec<Vec<f64>> = means.iter().map(|m| vec![1.5; m.len()]).collect();
        let b = SeparableGaussian::new(means, widths).unwrap();
        assert!((0..5).all(|i| b.is_fast(i)));
        for k in 0..200 {
            let x: Vec<f64> = (0..5)
                .map(|i| 6.0 * libm::sin((k * 5 + i) as f64 * 0.618))
                .collect();
            let x = if k % 10 == 0 {
                vec![1.0, 0.0, -1.0, x[3], f64::NAN]
            } else {
                x
            };
            let (mut yp, mut y) = (vec![0.0; b.n_basis()], vec![0.0; b.n_basis()]);
            b.eval_portable(&x, &mut yp);
            b.eval(&x, &mut y);
            for (p, v) in yp.iter().zip(&y) {
                assert_eq!(p.to_bits(), v.to_bits(), "x = {x:?}");
            }
        }
    }

    #[test]
    fn paper_inputs_take_the_fast_path() {
        let b = SeparableGaussian::paper(8);
        assert!((0..8).all(|i| b.is_fast(i)));
        // Too wide a grid for the Gaussians, too many Gaussians: not fast.
        let b = SeparableGaussian::uniform_grid(1, -5.0, 5.0, 11, 1.0).unwrap();
        assert!(!b.is_fast(0) && b.is_uniform(0));
        let b = SeparableGaussian::uniform_grid(1, -5.0, 5.0, 33, 30.0).unwrap();
        assert!(!b.is_fast(0) && b.is_uniform(0));
    }
}
