//! The evenly spaced row: one input's Gaussians from two exponentials.
//!
//! For means `c_j = c_0 + j h` (`j = 0..n`), one width (`a = 1/(2 s^2)`)
//! and `v = x - c_0`:
//!
//! ```text
//! y_j = exp(-a (v - j h)^2) = A B^j g_j,
//! A = exp(-a v^2),  B = exp(2 a h v),  g_j = exp(-a h^2 j^2) (a table)
//! ```
//!
//! `A` and `B` come from [`super::exp`], four inputs per vector. The powers
//! are formed four lanes at a time: `P_0 = [A, A B, A B^2, B (A B^2)]`,
//! `P_v = P_0 b_(4v)` with `b_(4v)` the power `B^(4v)` by squarings
//! (`b_4 = (B B)(B B)`, `b_8 = b_4 b_4`, `b_12 = b_8 b_4`, `b_16 = b_8 b_8`,
//! ...), and `y_(4v+l) = P_v[l] g_(4v+l)`.
//!
//! # Where it applies, and its accuracy
//!
//! At construction ([`Recurrence::detect`]): `2..=32` Gaussians, one width,
//! evenly spaced means whose exact deviation from `c_0 + j h` moves no
//! exponent by more than `1e-14`, and a grid no wider than the Gaussians
//! allow, `a h^2 (n-1)^2 <= 25` (a span up to about `7 s`; the paper's
//! basis: `100/18`). At evaluation: `a v^2 <= 16` (the paper's basis: `-22 <
//! x < 12`); other inputs, NaN and infinities take the direct formula.
//!
//! Relative error against the exact Gaussian, in units of `u = 2^-53`,
//! with `V = 16`, `G = 25`: the rounding of `v` and of the exponents of `A`
//! and `B` (`2 a |v| |x - c_j| + 2 a v^2 + 4 a h |v| j <= 4 V + 6 sqrt(V
//! G)`), the kernels (within 4 ulp of `exp`, so about `5 u` each, `B`
//! counted `j` times) and the products (`j + 2`), `g_j` (`2 G + 1`): at most
//! `4V + 6 sqrt(VG) + 2G + 6 (n-1) + 13 <= 433 u = 4.8e-14` for `n <= 32`.
//! The direct formula itself is within `4 a (x - c_j)^2 u + 1 ulp <= 325 u`
//! of the exact value here, and the means' deviation adds at most `1e-14`:
//! below `1e-13` of the direct formula in all (observed on the paper's
//! basis: `1.1e-14`).

use super::exp::exp;
use super::lanes::Lanes;

/// Most Gaussians per input (eight vectors of four).
pub(crate) const MAX_N: usize = 32;
/// Bound `V` on `a v^2` at evaluation (module docs).
const V_BOUND: f64 = 16.0;
/// Bound `G` on `a h^2 (n-1)^2` at construction (module docs).
const G_BOUND: f64 = 25.0;
/// Largest accepted perturbation of an exponent by the means' deviation
/// from the progression `c_0 + j h`.
const MEAN_DEVIATION_TOL: f64 = 1e-14;

/// The data of one evenly spaced input.
#[derive(Debug, Clone)]
pub(crate) struct Recurrence {
    /// First mean `c_0`.
    pub(crate) c0: f64,
    /// `-a`, the direct formula's factor `-(1/(2 s^2))`.
    pub(crate) neg_a: f64,
    /// `2 a h`, so that `B = exp(two_a_h v)`.
    pub(crate) two_a_h: f64,
    /// Largest `|v|` accepted at evaluation (`a v^2 <= V`).
    pub(crate) v_max: f64,
    /// Number of Gaussians `n`.
    pub(crate) n: usize,
    /// `g_j`, padded with zeros to a multiple of four.
    pub(crate) g: Vec<f64>,
}

impl Recurrence {
    /// The data if the input qualifies (module docs), else `None`. `neg_a`
    /// is the direct formula's `-(1/(2 s^2))` of the (single) width.
    pub(crate) fn detect(means: &[f64], widths: &[f64], neg_a: f64) -> Option<Self> {
        let n = means.len();
        if !(2..=MAX_N).contains(&n) {
            return None;
        }
        if widths.iter().any(|w| w.to_bits() != widths[0].to_bits()) {
            return None;
        }
        let c0 = means[0];
        let h = (means[n - 1] - c0) / (n - 1) as f64;
        let a = -neg_a;
        let span = h * (n - 1) as f64;
        if !(h.is_finite() && h > 0.0 && a.is_finite() && a * span * span <= G_BOUND) {
            return None;
        }
        let v_max = (V_BOUND / a).sqrt();
        // The exact deviation of each mean from c_0 + j h moves exponent j by
        // about 2 a |x - c_j| |dev|, with |x - c_j| <= v_max + span.
        let dev = (0..n)
            .map(|j| exact_residual(c0, j as f64, h, means[j]).abs())
            .fold(0.0f64, f64::max);
        if 2.0 * a * (v_max + span) * dev > MEAN_DEVIATION_TOL || dev.is_nan() {
            return None;
        }
        let mut g = vec![0.0; n.div_ceil(4) * 4];
        for (j, gj) in g.iter_mut().take(n).enumerate() {
            let jh = j as f64 * h;
            *gj = libm::exp(jh * jh * neg_a);
        }
        Some(Recurrence {
            c0,
            neg_a,
            two_a_h: -2.0 * neg_a * h,
            v_max,
            n,
            g,
        })
    }

    /// Number of vectors of four in a row.
    pub(crate) fn n_vectors(&self) -> usize {
        self.g.len() / 4
    }
}

/// `centre + k dc - c`, accurate to a few ulp of the result (exact terms by
/// Knuth's TwoSum and Dekker's product, double-double accumulation).
fn exact_residual(centre: f64, k: f64, dc: f64, c: f64) -> f64 {
    let two_sum = |a: f64, b: f64| {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    };
    // Veltkamp splitting; valid far from overflow (grid means and spacings).
    let split = |x: f64| {
        let t = 134_217_729.0 * x; // 2^27 + 1
        let hi = t - (t - x);
        (hi, x - hi)
    };
    let p = k * dc;
    let ((kh, kl), (dh, dl)) = (split(k), split(dc));
    let pe = ((kh * dh - p) + kh * dl + kl * dh) + kl * dl;
    let (s1, e1) = two_sum(centre, p);
    let (s2, e2) = two_sum(s1, -c);
    s2 + (e1 + e2 + pe)
}

/// The parameters of four consecutive inputs, one per lane. A lane
/// without recurrence data has `v_max = -1`, so that its gate always fails.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Group {
    pub(crate) c0: [f64; 4],
    pub(crate) neg_a: [f64; 4],
    pub(crate) two_a_h: [f64; 4],
    pub(crate) v_max: [f64; 4],
}

impl Group {
    /// The parameters of up to four inputs.
    pub(crate) fn new(inputs: &[Option<Recurrence>]) -> Self {
        let mut g = Group {
            c0: [0.0; 4],
            neg_a: [-0.5; 4],
            two_a_h: [0.0; 4],
            v_max: [-1.0; 4],
        };
        for (l, r) in inputs.iter().enumerate().take(4) {
            if let Some(r) = r {
                g.c0[l] = r.c0;
                g.neg_a[l] = r.neg_a;
                g.two_a_h[l] = r.two_a_h;
                g.v_max[l] = r.v_max;
            }
        }
        g
    }

    /// `(A, B, gate)` of the four inputs `x`: bit `l` of the gate is set
    /// where lane `l` is inside the recurrence's range.
    #[inline(always)]
    pub(crate) fn kernels<S: Lanes>(&self, s: S, x: S::V) -> (S::V, S::V, u32) {
        let v = s.sub(x, s.set(self.c0));
        let gate = s.abs_le(v, s.set(self.v_max));
        let ta = s.mul(s.mul(v, v), s.set(self.neg_a));
        let tb = s.mul(v, s.set(self.two_a_h));
        (exp(s, ta), exp(s, tb), gate)
    }
}

/// The `NV` vectors of the row `y_j = A B^j g_j` from `A` and `B` in every
/// lane and the padded `g_j` (`4 NV` values). Lanes past the row's end are
/// `P 0 = 0` for finite `P`.
#[inline(always)]
pub(crate) fn row<S: Lanes, const NV: usize>(s: S, g: &[f64], a: S::V, b: S::V) -> [S::V; NV] {
    let g = &g[..4 * NV];
    let b2 = s.mul(b, b);
    let ab2 = s.mul(a, b2);
    let t1 = s.blend::<0b1010>(s.splat(1.0), b);
    let t2 = s.blend::<0b1100>(a, ab2);
    // [A, B A, A B^2, B (A B^2)] (1 A and 1 A B^2 are exact).
    let p0 = s.mul(t1, t2);
    let b4 = s.mul(b2, b2);
    let b8 = s.mul(b4, b4);
    let b16 = s.mul(b8, b8);
    // A loop, not `array::from_fn`: its closure would be a function of its
    // own, outside the caller's vector context.
    let mut y = [p0; NV];
    for (v, yv) in y.iter_mut().enumerate() {
        let p = match v {
            0 => p0,
            1 => s.mul(p0, b4),
            2 => s.mul(p0, b8),
            3 => s.mul(p0, s.mul(b8, b4)),
            4 => s.mul(p0, b16),
            5 => s.mul(p0, s.mul(b16, b4)),
            6 => s.mul(p0, s.mul(b16, b8)),
            _ => s.mul(p0, s.mul(b16, s.mul(b8, b4))),
        };
        *yv = s.mul(p, s.load(&g[4 * v..]));
    }
    y
}
