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
//! [`SeparableGaussian`] may evaluate faster (see its docs); its result stays
//! within `1e-13` relative of the direct formula.

use crate::RbfError;
use crate::simd::F2;

/// A vector of basis functions `Y: R^n_inputs -> R^n_basis`.
/// `eval` must not allocate. Callers guarantee slice lengths (debug-asserted).
pub trait Basis {
    /// Number of inputs `x`.
    fn n_inputs(&self) -> usize;
    /// Number of basis functions (length of `Y`).
    fn n_basis(&self) -> usize;
    /// Evaluate `Y(x)` into `out` (length `n_basis`).
    fn eval(&self, x: &[f64], out: &mut [f64]);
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
    (d * d * neg_inv).exp()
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
const INV_FACT: [f64; 18] = {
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
    /// The standard library's `exp`.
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

/// [`exp_taylor`] on both lanes.
#[inline(always)]
fn exp_taylor_f2<const N: usize>(t: F2) -> F2 {
    let mut p = F2::splat(INV_FACT[N]);
    let mut k = N;
    while k > 0 {
        k -= 1;
        p = p.mul(t).add(F2::splat(INV_FACT[k]));
    }
    p
}

/// `(T_N(t), T_N(-t))` on both lanes through the even/odd split
/// `T_N(+-t) = E(t^2) +- t O(t^2)`: `exp(t)` and `exp(-t)` for the price of
/// one polynomial.
#[inline(always)]
fn exp_pair_f2<const N: usize>(t: F2) -> (F2, F2) {
    let s = t.mul(t);
    let ne = N / 2;
    let mut ev = F2::splat(INV_FACT[2 * ne]);
    let mut j = ne;
    while j > 0 {
        j -= 1;
        ev = ev.mul(s).add(F2::splat(INV_FACT[2 * j]));
    }
    let no = (N - 1) / 2;
    let mut od = F2::splat(INV_FACT[2 * no + 1]);
    let mut j = no;
    while j > 0 {
        j -= 1;
        od = od.mul(s).add(F2::splat(INV_FACT[2 * j + 1]));
    }
    let od = od.mul(t);
    (ev.add(od), ev.sub(od))
}

/// Call `$s.$f::<n>$args` for a run-time `n` in `2..=16`.
macro_rules! dispatch_block {
    ($n:expr, $s:expr, $f:ident, $args:tt) => {
        match $n {
            2 => $s.$f::<2> $args,
            3 => $s.$f::<3> $args,
            4 => $s.$f::<4> $args,
            5 => $s.$f::<5> $args,
            6 => $s.$f::<6> $args,
            7 => $s.$f::<7> $args,
            8 => $s.$f::<8> $args,
            9 => $s.$f::<9> $args,
            10 => $s.$f::<10> $args,
            11 => $s.$f::<11> $args,
            12 => $s.$f::<12> $args,
            13 => $s.$f::<13> $args,
            14 => $s.$f::<14> $args,
            15 => $s.$f::<15> $args,
            _ => $s.$f::<16> $args,
        }
    };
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
    /// The even/odd split evaluates the same polynomial `T_N(+-t)` with the
    /// same bound. Paper basis: `r = 1/72` gives `N = 6` (bound `2.0e-17`),
    /// `r = 1/18` gives `N = 8` (bound `1.6e-17`).
    fn for_max_arg(r: f64) -> Self {
        if !(0.0..=MAX_TAYLOR_ARG).contains(&r) {
            return ExpKernel::Libm;
        }
        let growth = (2.0 * r).exp();
        let mut rk = r; // r^(N+1) for N = 0
        for n in 1..=MAX_TAYLOR_DEGREE {
            rk *= r;
            if rk * growth * INV_FACT[usize::from(n) + 1] <= TRUNCATION_TOL {
                return ExpKernel::Taylor(n);
            }
        }
        ExpKernel::Libm
    }

    /// The Taylor degree, if any.
    fn degree(self) -> Option<u8> {
        match self {
            ExpKernel::Taylor(d) => Some(d),
            ExpKernel::Libm => None,
        }
    }

    /// `exp(t)`.
    #[inline(always)]
    fn exp(self, t: f64) -> f64 {
        match self {
            ExpKernel::Taylor(d) => dispatch_degree!(d, exp_taylor, (t)),
            ExpKernel::Libm => t.exp(),
        }
    }
}

/// `exp(t)` on both lanes by the Taylor polynomial of degree `d`.
#[inline(always)]
fn exp_f2(d: u8, t: F2) -> F2 {
    dispatch_degree!(d, exp_taylor_f2, (t))
}

/// `(exp(t), exp(-t))` on both lanes by the Taylor polynomial of degree `d`.
#[inline(always)]
fn exp_pair_f2_dyn(d: u8, t: F2) -> (F2, F2) {
    dispatch_degree!(d, exp_pair_f2, (t))
}

/// `2^52 + 2^51`: adding and subtracting it rounds `|r| < 2^51` to the
/// nearest integer (ties to even) in the current rounding mode.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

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
/// Most Gaussians per input on the lane path (straight-line code per size).
const BLOCK_MAX: usize = 16;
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
fn exact_residual(centre: f64, k: f64, dc: f64, c: f64) -> f64 {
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
    /// Spacing `dc`.
    dc: f64,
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
    /// Kernel for `E2 = exp(u dc / s^2)` (and `E2^-1`).
    e2: ExpKernel,
    /// For the lane path (`n <= BLOCK_MAX`, `k_rec = n - 1`): row `m` holds
    /// `g_|j-m|` for `j = 0..n`, rows padded to `BLOCK_MAX`; empty otherwise.
    gtab: Vec<f64>,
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
        // The recurrence centres Gaussian m+k at C_m + k dc, with C_m = c_m
        // (scalar path) or fl(c_0 + fl(m dc)) (lane path), instead of c_{m+k}.
        // The mismatch Delta = C_m + k dc - c_{m+k}, computed exactly below,
        // perturbs the exponent by about 2 a |x - c| |Delta| with
        // |x - c| <= (k_rec + 1/2) dc. (Sub-ulp mismatches matter for narrow
        // Gaussians: a |x - c| can be ~100.)
        let mut dev = 0.0f64;
        for m in 0..n {
            let lane_centre = means[0] + m as f64 * dc;
            for k in 0..=k_rec {
                for (centre, j) in [(means[m], m + k), (lane_centre, m + k)]
                    .into_iter()
                    .chain([
                        (means[m], m.wrapping_sub(k)),
                        (lane_centre, m.wrapping_sub(k)),
                    ])
                {
                    let Some(&c) = means.get(j) else {
                        continue;
                    };
                    let shift = if j >= m { k as f64 } else { -(k as f64) };
                    dev = dev.max(exact_residual(centre, shift, dc, c).abs());
                }
            }
        }
        if 2.0 * a * (k_rec as f64 + 0.5) * dc * dev > MEAN_DEVIATION_TOL {
            return None;
        }
        let g: Vec<f64> = (0..=k_rec)
            .map(|k| {
                let kd = k as f64 * dc;
                (kd * kd * neg_a).exp()
            })
            .collect();
        let gtab = if n <= BLOCK_MAX && k_rec == n - 1 {
            let mut t = vec![0.0; n * BLOCK_MAX];
            for m in 0..n {
                for j in 0..n {
                    t[m * BLOCK_MAX + j] = g[m.abs_diff(j)];
                }
            }
            t
        } else {
            Vec::new()
        };
        Some(UniformGrid {
            c0: means[0],
            dc,
            inv_dc: 1.0 / dc,
            r_max: n as f64 - 0.5,
            neg_a,
            b: dc / (s * s),
            g,
            k_rec,
            e1: ExpKernel::for_max_arg(0.25 * q * ARG_MARGIN),
            e2: ExpKernel::for_max_arg(q * ARG_MARGIN),
            gtab,
        })
    }

    /// Whether the lane path covers the whole input: Taylor kernels, at most
    /// [`BLOCK_MAX`] Gaussians and the recurrence reaching every Gaussian from
    /// any nearest mean.
    fn lane_ready(&self, n: usize) -> bool {
        self.e1.degree().is_some() && self.e2.degree().is_some() && !self.gtab.is_empty() && n >= 2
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
    /// `Y` rows for `x_i = -1, 0, 1` (3 n values), by the direct formula.
    cached: Vec<f64>,
    /// Recurrence data if the means are evenly spaced with one width.
    uniform: Option<UniformGrid>,
    /// The lane path applies (see [`UniformGrid::lane_ready`]).
    lane: bool,
    /// The uniform grid's `gtab` as rows of `BLOCK_MAX` (lane path: row `m`
    /// holds `g_|j-m|`), empty otherwise.
    gtab: Vec<[f64; BLOCK_MAX]>,
}

impl InputBlock {
    fn new(offset: usize, means: &[f64], widths: &[f64]) -> Self {
        let neg_inv: Vec<f64> = widths.iter().map(|&s| neg_inv_two_s2(s)).collect();
        let mut cached = Vec::with_capacity(3 * means.len());
        for x in [-1.0, 0.0, 1.0] {
            cached.extend(means.iter().zip(&neg_inv).map(|(&c, &k)| gauss(x, c, k)));
        }
        let uniform = UniformGrid::detect(means, widths);
        let lane = uniform
            .as_ref()
            .is_some_and(|ug| ug.lane_ready(means.len()));
        let gtab = match &uniform {
            Some(ug) if lane => ug
                .gtab
                .chunks_exact(BLOCK_MAX)
                .map(|r| r.try_into().expect("rows of BLOCK_MAX"))
                .collect(),
            _ => Vec::new(),
        };
        InputBlock {
            offset,
            means: means.to_vec(),
            neg_inv,
            cached,
            uniform,
            lane,
            gtab,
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

    /// The cached row for `x` in `{-1, 0, 1}` (the values of `sgn(qd)`).
    #[inline(always)]
    fn cached_row(&self, x: f64) -> Option<&[f64]> {
        let n = self.means.len();
        let start = if x == 0.0 {
            n
        } else if x == 1.0 {
            2 * n
        } else if x == -1.0 {
            0
        } else {
            return None;
        };
        Some(&self.cached[start..start + n])
    }

    /// Evaluate this input's Gaussians into `out` (length `n` of this input),
    /// one input at a time (scalar kernels).
    #[inline(always)]
    fn eval_scalar(&self, x: f64, out: &mut [f64]) {
        let n = self.means.len();
        debug_assert_eq!(out.len(), n);
        if let Some(row) = self.cached_row(x) {
            out.copy_from_slice(row);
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

    /// Lane-path row for `N = n` Gaussians:
    /// `y_j = (E1 E2^-m) g_|j-m| E2^j`, all `j` at once, two Gaussians per
    /// vector operation: `E2^-m` by binary powering of `E2^-1` (from the
    /// even/odd split), then `[E2^j, E2^(j+1)]` by a chain of `E2^2` steps.
    /// Straight-line code for a constant `N`. Requires
    /// [`UniformGrid::lane_ready`].
    #[inline(always)]
    fn lane_row<const N: usize>(&self, m: usize, e: [f64; 3], out: &mut [f64; N]) {
        let [e1, e2, e2_inv] = e;
        // E2^-m, m < 16 (4 bits).
        let mut pm = 1.0;
        let mut sq = e2_inv;
        let mut bits = m;
        for _ in 0..4 {
            pm *= if bits & 1 == 1 { sq } else { 1.0 };
            sq *= sq;
            bits >>= 1;
        }
        let bm = F2::splat(e1 * pm);
        let step = F2::splat(e2 * e2);
        let mut p = F2::new(1.0, e2);
        let g: &[f64; BLOCK_MAX] = &self.gtab[m];
        let mut j = 0;
        while j + 1 < N {
            bm.mul(F2::load(&g[j..])).mul(p).store(&mut out[j..]);
            p = p.mul(step);
            j += 2;
        }
        if j < N {
            out[j] = bm.mul(F2::load(&g[j..])).mul(p).lo();
        }
    }
}

/// The integer `m < 2^16` held in the low mantissa bits of `m + ROUND_MAGIC`.
#[inline(always)]
fn index_bits(bits: u64) -> usize {
    (bits & 0xffff) as usize
}

/// `x` is one of the cached values `-1, 0, 1`.
#[inline(always)]
fn is_cached_value(x: f64) -> bool {
    x == 0.0 || x.abs() == 1.0
}

impl InputBlock {
    /// [`InputBlock::eval_scalar`] into this input's part of the full `Y`.
    #[inline(always)]
    fn eval_scalar_into(&self, x: f64, y: &mut [f64]) {
        if self.lane && is_cached_value(x) {
            self.lane_cached_into(x, y);
            return;
        }
        let n = self.means.len();
        self.eval_scalar(x, &mut y[self.offset..self.offset + n]);
    }

    /// Copy the first `N` values of `src` into `dst` two at a time
    /// (straight-line code; avoids a `memcpy` call for short rows).
    #[inline(always)]
    fn copy_row<const N: usize>(src: &[f64], dst: &mut [f64]) {
        let (src, dst) = (&src[..N], &mut dst[..N]);
        Self::copy_array::<N>(src.try_into().expect("N"), dst.try_into().expect("N"));
    }

    /// [`InputBlock::copy_row`] on arrays.
    #[inline(always)]
    fn copy_array<const N: usize>(src: &[f64; N], dst: &mut [f64; N]) {
        let mut j = 0;
        while j + 1 < N {
            F2::load(&src[j..]).store(&mut dst[j..]);
            j += 2;
        }
        if j < N {
            dst[j] = src[j];
        }
    }

    /// One row of [`SeparableGaussian::eval_all_lane`]: the cached row if
    /// `cached`, the lane recurrence if `inside` (false for NaN), else the
    /// direct formula.
    #[inline(always)]
    fn lane_out<const N: usize>(
        &self,
        x: f64,
        cached: bool,
        inside: bool,
        bits: u64,
        e: [f64; 3],
        row: &mut [f64; N],
    ) {
        if cached {
            let k = if x == 0.0 {
                1
            } else if x == 1.0 {
                2
            } else {
                0
            };
            let src: &[f64; N] = self.cached[k * N..k * N + N].try_into().expect("row of N");
            Self::copy_array::<N>(src, row);
        } else if inside {
            self.lane_row::<N>(index_bits(bits), e, row);
        } else {
            self.eval_direct(x, row, 0..N);
        }
    }

    /// The cached row for `x` (which must be `-1`, `0` or `1`) into this
    /// input's part of the full `Y`; lane inputs only (`2 <= n <= 16`).
    #[inline(always)]
    fn lane_cached_into(&self, x: f64, y: &mut [f64]) {
        let n = self.means.len();
        let start = if x == 0.0 {
            n
        } else if x == 1.0 {
            2 * n
        } else {
            0
        };
        let src = &self.cached[start..];
        let out = &mut y[self.offset..];
        match n {
            2 => Self::copy_row::<2>(src, out),
            3 => Self::copy_row::<3>(src, out),
            4 => Self::copy_row::<4>(src, out),
            5 => Self::copy_row::<5>(src, out),
            6 => Self::copy_row::<6>(src, out),
            7 => Self::copy_row::<7>(src, out),
            8 => Self::copy_row::<8>(src, out),
            9 => Self::copy_row::<9>(src, out),
            10 => Self::copy_row::<10>(src, out),
            11 => Self::copy_row::<11>(src, out),
            12 => Self::copy_row::<12>(src, out),
            13 => Self::copy_row::<13>(src, out),
            14 => Self::copy_row::<14>(src, out),
            15 => Self::copy_row::<15>(src, out),
            _ => Self::copy_row::<16>(src, out),
        }
    }

    /// [`InputBlock::lane_row`] for this input's `n` (2..=16), into its part
    /// of the full `Y`.
    #[inline(always)]
    fn lane_row_into(&self, m: usize, e: [f64; 3], y: &mut [f64]) {
        let out = &mut y[self.offset..];
        macro_rules! row {
            ($n:literal) => {
                self.lane_row::<$n>(m, e, (&mut out[..$n]).try_into().expect("row"))
            };
        }
        match self.means.len() {
            2 => row!(2),
            3 => row!(3),
            4 => row!(4),
            5 => row!(5),
            6 => row!(6),
            7 => row!(7),
            8 => row!(8),
            9 => row!(9),
            10 => row!(10),
            11 => row!(11),
            12 => row!(12),
            13 => row!(13),
            14 => row!(14),
            15 => row!(15),
            _ => row!(16),
        }
    }
}

/// Pairs whose kernels the all-lane path computes before their rows.
const PAIR_GROUP: usize = 4;

/// The kernels of one pair of inputs (all-lane path): the inputs, which of
/// them are cached values (bit per lane), `r = (x - c_0)/dc`, the rounded
/// nearest-mean index (in the low mantissa bits) and `[E1, E2, E2^-1]`.
#[derive(Clone, Copy)]
struct Kernels {
    x: F2,
    mask: u32,
    r: F2,
    rounded: F2,
    e: [F2; 3],
}

impl Default for Kernels {
    fn default() -> Self {
        let z = F2::splat(0.0);
        Kernels {
            x: z,
            mask: 3,
            r: z,
            rounded: z,
            e: [z; 3],
        }
    }
}

/// Lane parameters of two inputs side by side (a dummy lane has zeros and
/// is never used).
#[derive(Debug, Clone, Copy)]
struct PairParams {
    c0: F2,
    inv_dc: F2,
    dc: F2,
    /// `n - 1`.
    nm1: F2,
    neg_a: F2,
    b: F2,
    /// `n - 1/2`, per lane.
    r_max: [f64; 2],
    /// The lane path applies to the lane.
    lane: [bool; 2],
}

impl PairParams {
    fn new(blocks: &[InputBlock]) -> Self {
        let get = |l: usize| -> ([f64; 7], bool) {
            match blocks.get(l) {
                Some(b) if b.lane => {
                    let ug = b.uniform.as_ref().expect("lane implies uniform");
                    (
                        [
                            ug.c0,
                            ug.inv_dc,
                            ug.dc,
                            (b.means.len() - 1) as f64,
                            ug.neg_a,
                            ug.b,
                            ug.r_max,
                        ],
                        true,
                    )
                }
                _ => ([0.0; 7], false),
            }
        };
        let (p0, l0) = get(0);
        let (p1, l1) = get(1);
        let f = |i: usize| F2::new(p0[i], p1[i]);
        PairParams {
            c0: f(0),
            inv_dc: f(1),
            dc: f(2),
            nm1: f(3),
            neg_a: f(4),
            b: f(5),
            r_max: [p0[6], p1[6]],
            lane: [l0, l1],
        }
    }
}

/// Per-input (separable) Gaussians, stacked input-major:
/// `Y = [y_11 .. y_1m, y_21 .. y_2m, ...]`, `y_ij = exp(-(x_i - c_ij)^2 / (2 s_ij^2))`.
/// The paper's basis: `SeparableGaussian::uniform_grid(8, -5.0, 5.0, 11, 3.0)`.
///
/// # Evaluation
///
/// Inputs are taken in pairs; for each input:
///
/// 1. **Cached rows.** If `x_i` is exactly `-1.0`, `0.0` or `1.0` (the values
///    of `sgn(qd)`), the row computed at construction by the direct formula is
///    copied (bit-identical to the direct formula).
/// 2. **Recurrence** (evenly spaced means, one width `s` per input, detected
///    at construction: every gap equals `dc` within `1e-12` relative, and the
///    means' exact deviation from the progression the recurrence assumes
///    moves no exponent by more than `1e-14`).
///    With `m` the mean nearest `x_i` and `u = x_i - c_m` (`|u| <= dc/2` inside
///    the grid), `y_{m+k} = E1 E2^k g_k` where `E1 = exp(-u^2/(2s^2))`,
///    `E2 = exp(u dc/s^2)` and `g_k = exp(-k^2 dc^2/(2s^2))` is precomputed.
///    For the small arguments `|u^2/(2s^2)| <= dc^2/(8s^2)` and
///    `|u dc/s^2| <= dc^2/(2s^2)` (paper: `1/72` and `1/18`) a Taylor
///    polynomial whose degree is chosen at construction replaces `exp`
///    (truncation below `2^-55`, see the proof at `ExpKernel::for_max_arg`),
///    and `E2^-1` comes with `E2` from the even/odd split of the same
///    polynomial.
///    * **Lane path** (Taylor kernels, `n <= 16`, every Gaussian within
///      reach of the recurrence): the nearest means and kernels of the two
///      inputs of a pair are computed side by side in SSE2 lanes, and each row
///      as `y_j = (E1 E2^-m) g_|j-m| E2^j`, two Gaussians per vector operation,
///      in straight-line code for the row length (`E2^-m` by binary powering,
///      `E2^j` by a chain of `E2^2` steps, `g_|j-m|` from a table per `m`).
///      When every input is such an input with the same `n` (the paper's
///      bases), a specialized loop computes the kernels of up to four pairs
///      before their rows (independent dependency chains the CPU overlaps);
///      the paper's case (`n = 11`, degrees 6 and 8) has a copy with the
///      degrees fixed and, on CPUs with AVX, one compiled with AVX (VEX
///      encoding of the same operations). All give the same bits as the
///      general path (tested).
///    * **Scalar path** otherwise: `exp` (or the polynomial) twice per input,
///      then the chains `E1 E2^k g_k` and `E1 E2^-k g_k` from `m`; Gaussians
///      with `k^2 dc^2 / (2 s^2) > 64` (values below about `e^-64`) or
///      `|k| > 64` use the direct formula.
/// 3. **Direct formula** otherwise (`x_i` outside the grid's cells, uneven
///    means, different widths, non-finite `x_i`: NaN propagates, infinities give 0).
///
/// # Accuracy of the recurrence (relative to the direct formula)
///
/// Worst-case sum, with `u = 2^-53`: the direct formula's own rounding
/// of its exponent `T <= 64 (1 + 1/(2k))^2 <= 144` (about `2 T u`, `<= 3.2e-14`),
/// the same for `g_k` (`<= 1.4e-14`); the power chains (scalar path:
/// `k (1.3 + 1) u` plus `E1`, `<= 1.7e-14` for `k <= 64`; lane path:
/// `(j + m) 1.3 u` plus about 12 roundings, `<= 6e-15` for `n <= 16`); and the
/// means' deviation from the assumed progression (gated at `1e-14`): below
/// `7.5e-14`, inside the `1e-13` the property tests check (observed: `4.4e-15`
/// on the paper basis, `3.6e-14` over random grids).
#[derive(Debug, Clone)]
pub struct SeparableGaussian {
    means: Vec<Vec<f64>>,
    widths: Vec<Vec<f64>>,
    inputs: Vec<InputBlock>,
    /// One per pair of inputs (the last may hold a dummy lane).
    pairs: Vec<PairParams>,
    /// Taylor degrees `[E1, E2]` of the lane path: the largest degree any lane
    /// input needs (a higher degree only lowers the truncation error).
    lane_degree: [u8; 2],
    /// `Some(n)` when every input is a lane input with the same `n`: the
    /// evaluation then runs a version specialized for that `n`.
    all_lane_n: Option<usize>,
    /// The CPU has AVX (detected at construction): the paper's case then
    /// runs a VEX-encoded copy of the same code.
    avx: bool,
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
        let pairs: Vec<PairParams> = inputs.chunks(2).map(PairParams::new).collect();
        let lane_inputs = || {
            inputs
                .iter()
                .filter(|b| b.lane)
                .filter_map(|b| b.uniform.as_ref())
        };
        let lane_degree = [
            lane_inputs()
                .filter_map(|ug| ug.e1.degree())
                .max()
                .unwrap_or(0),
            lane_inputs()
                .filter_map(|ug| ug.e2.degree())
                .max()
                .unwrap_or(0),
        ];
        let n0 = inputs[0].means.len();
        let all_lane_n = inputs
            .iter()
            .all(|b| b.lane && b.means.len() == n0)
            .then_some(n0);
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        Ok(SeparableGaussian {
            means,
            widths,
            inputs,
            pairs,
            lane_degree,
            all_lane_n,
            avx,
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

    /// Whether input `i` uses the evenly spaced recurrence (for tests and
    /// diagnostics; `false` also if `i >= n_inputs`).
    pub fn is_uniform(&self, i: usize) -> bool {
        self.inputs.get(i).is_some_and(|b| b.uniform.is_some())
    }

    /// [`Basis::eval`] when every input is a lane input with `N` Gaussians
    /// (the paper's bases): same arithmetic as the general path, with the row
    /// length known at compile time.
    #[inline(always)]
    fn eval_all_lane<const N: usize>(&self, x: &[f64], out: &mut [f64]) {
        self.eval_all_lane_deg::<N, 0, 0>(x, out);
    }

    /// [`SeparableGaussian::eval_all_lane`] with the Taylor degrees `D1`,
    /// `D2` known at compile time (`0`: read them from `lane_degree`).
    #[inline(always)]
    fn eval_all_lane_deg<const N: usize, const D1: usize, const D2: usize>(
        &self,
        x: &[f64],
        out: &mut [f64],
    ) {
        let [d1, d2] = self.lane_degree;
        let n_in = self.inputs.len();
        let x = &x[..n_in];
        let out = &mut out[..N * n_in];
        // Pairs in groups: first the kernels of every pair of the group
        // (independent dependency chains the CPU runs side by side), then
        // the rows, which depend on them.
        for (g, group) in self.pairs.chunks(PAIR_GROUP).enumerate() {
            let mut k = [Kernels::default(); PAIR_GROUP];
            for (q, (pp, kq)) in group.iter().zip(&mut k).enumerate() {
                let i0 = 2 * (g * PAIR_GROUP + q);
                let has1 = i0 + 1 < n_in;
                let x0 = x[i0];
                // A missing second input counts as cached (its lane is unused).
                let x1 = if has1 { x[i0 + 1] } else { 0.0 };
                let xs = F2::new(x0, x1);
                kq.x = xs;
                kq.mask = xs.sgn_value_mask();
                if kq.mask != 3 {
                    kq.r = xs.sub(pp.c0).mul(pp.inv_dc);
                    let magic = F2::splat(ROUND_MAGIC);
                    kq.rounded = kq.r.max(F2::splat(0.0)).min(pp.nm1).add(magic);
                    let u = xs.sub(pp.c0.add(kq.rounded.sub(magic).mul(pp.dc)));
                    let t1 = pp.neg_a.mul(u).mul(u);
                    let t2 = pp.b.mul(u);
                    let (e2, e2_inv) = if D2 == 0 {
                        exp_pair_f2_dyn(d2, t2)
                    } else {
                        exp_pair_f2::<D2>(t2)
                    };
                    let e1 = if D1 == 0 {
                        exp_f2(d1, t1)
                    } else {
                        exp_taylor_f2::<D1>(t1)
                    };
                    kq.e = [e1, e2, e2_inv];
                }
            }
            for (q, (pp, kq)) in group.iter().zip(&k).enumerate() {
                let i0 = 2 * (g * PAIR_GROUP + q);
                let (r, rounded, e) = (kq.r, kq.rounded, kq.e);
                let row: &mut [f64; N] =
                    (&mut out[i0 * N..i0 * N + N]).try_into().expect("row of N");
                self.inputs[i0].lane_out::<N>(
                    kq.x.lo(),
                    kq.mask & 1 != 0,
                    r.lo() >= -0.5 && r.lo() <= pp.r_max[0],
                    rounded.lo_bits(),
                    [e[0].lo(), e[1].lo(), e[2].lo()],
                    row,
                );
                let i1 = i0 + 1;
                if i1 < n_in {
                    let row: &mut [f64; N] =
                        (&mut out[i1 * N..i1 * N + N]).try_into().expect("row of N");
                    self.inputs[i1].lane_out::<N>(
                        kq.x.hi(),
                        kq.mask & 2 != 0,
                        r.hi() >= -0.5 && r.hi() <= pp.r_max[1],
                        rounded.hi_bits(),
                        [e[0].hi(), e[1].hi(), e[2].hi()],
                        row,
                    );
                }
            }
        }
    }

    /// The paper's case of [`SeparableGaussian::eval_all_lane_deg`] compiled
    /// with AVX: the same two-lane SSE2 operations, VEX-encoded (three-operand
    /// forms save the register copies), so the same bits.
    ///
    /// # Safety
    /// The CPU must support AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn eval_paper_avx(&self, x: &[f64], out: &mut [f64]) {
        self.eval_all_lane_deg::<11, 6, 8>(x, out);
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

    /// Inputs in pairs: the kernels `E1, E2, E2^-1` of both inputs of a pair
    /// side by side in two SIMD lanes, then each row (cached copy, lane
    /// recurrence, scalar recurrence or direct formula). Does not allocate.
    #[inline]
    fn eval(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.inputs.len());
        debug_assert_eq!(out.len(), self.n_basis);
        match self.all_lane_n {
            // The paper's basis (11 per input, s = 3 on a unit grid: Taylor
            // degrees 6 and 8), fully specialized.
            Some(11) if self.lane_degree == [6, 8] => {
                #[cfg(target_arch = "x86_64")]
                if self.avx {
                    // SAFETY: `self.avx` says the CPU has AVX.
                    return unsafe { self.eval_paper_avx(x, out) };
                }
                return self.eval_all_lane_deg::<11, 6, 8>(x, out);
            }
            Some(11) => return self.eval_all_lane::<11>(x, out),
            Some(n) if n <= BLOCK_MAX => {
                return dispatch_block!(n, self, eval_all_lane, (x, out));
            }
            _ => {}
        }
        let [d1, d2] = self.lane_degree;
        let n_in = self.inputs.len();
        let mut i = 0;
        while i < n_in {
            let pp = &self.pairs[i / 2];
            let has1 = i + 1 < n_in;
            let x0 = x[i];
            let x1 = if has1 { x[i + 1] } else { 0.0 };
            // Lanes that need the kernels: lane inputs not on a cached value.
            let want = [
                pp.lane[0] && !is_cached_value(x0),
                has1 && pp.lane[1] && !is_cached_value(x1),
            ];
            if !(want[0] || want[1]) {
                self.inputs[i].eval_scalar_into(x0, out);
                if has1 {
                    self.inputs[i + 1].eval_scalar_into(x1, out);
                }
                i += 2;
                continue;
            }
            let xs = F2::new(x0, x1);
            let r = xs.sub(pp.c0).mul(pp.inv_dc);
            // Nearest mean: clamp to [0, n-1] (NaN -> 0), then round by the
            // magic constant, whose low mantissa bits are then the index.
            let magic = F2::splat(ROUND_MAGIC);
            let rounded = r.max(F2::splat(0.0)).min(pp.nm1).add(magic);
            let mf = rounded.sub(magic);
            let u = xs.sub(pp.c0.add(mf.mul(pp.dc)));
            let t1 = pp.neg_a.mul(u).mul(u);
            let t2 = pp.b.mul(u);
            let e1 = exp_f2(d1, t1);
            let (e2, e2_inv) = exp_pair_f2_dyn(d2, t2);
            // Lane 0.
            let b = &self.inputs[i];
            let rl = r.lo();
            // Also false for NaN: the direct formula then propagates it.
            if want[0] && rl >= -0.5 && rl <= pp.r_max[0] {
                b.lane_row_into(
                    index_bits(rounded.lo_bits()),
                    [e1.lo(), e2.lo(), e2_inv.lo()],
                    out,
                );
            } else {
                b.eval_scalar_into(x0, out);
            }
            // Lane 1.
            if has1 {
                let b = &self.inputs[i + 1];
                let rh = r.hi();
                if want[1] && rh >= -0.5 && rh <= pp.r_max[1] {
                    b.lane_row_into(
                        index_bits(rounded.hi_bits()),
                        [e1.hi(), e2.hi(), e2_inv.hi()],
                        out,
                    );
                } else {
                    b.eval_scalar_into(x1, out);
                }
            }
            i += 2;
        }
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
            *o = (d2 * k).exp();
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
}
