//! Weight-adaptation laws: each gives `d(Theta_hat)/dt`.
//!
//! All laws share the row scaling by the learning rate `eta` (a scalar or a
//! diagonal, one entry per basis function) and are written as
//!
//! ```text
//! out_ij = eta_i * (y_i e_j - c * Theta_ij)
//! ```
//!
//! with `c = delta |e_f|_2` (e-modification), `c = sigma` (sigma-modification),
//! or without the second term (plain gradient); evaluated in exactly this order,
//! so the e-modification with `delta = 0` equals the gradient law.
//!
//! Column-contiguous matrix views (row stride 1) run plain loops over column
//! slices (LLVM vectorizes them); other views fall back to element access with
//! the same arithmetic (same bits).

use faer::{MatMut, MatRef};

use crate::RbfError;
use crate::net::{dot, dot_cols, frobenius_norm, network_output};

/// Learning rate `eta` (paper eq. 21): a positive scalar, or a positive
/// diagonal with one entry per basis function (`eta in R^{n_psi x n_psi}`).
#[derive(Debug, Clone, PartialEq)]
pub enum LearningRate {
    /// `eta = value * I`.
    Scalar(f64),
    /// `eta = diag(values)`, one entry per basis function.
    Diagonal(Vec<f64>),
}

impl LearningRate {
    /// Check that every entry is finite and `> 0` (and a diagonal is not empty).
    ///
    /// Errors: [`RbfError::InvalidParameter`] (field `eta`) for a bad entry,
    /// [`RbfError::InvalidSize`] for an empty diagonal.
    pub fn validate(&self) -> Result<(), RbfError> {
        let bad = |v: f64| RbfError::InvalidParameter {
            field: "eta",
            value: v,
            reason: "a learning rate must be finite and > 0",
        };
        match self {
            LearningRate::Scalar(v) => {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(bad(*v));
                }
            }
            LearningRate::Diagonal(d) => {
                if d.is_empty() {
                    return Err(RbfError::InvalidSize {
                        field: "eta",
                        value: 0,
                        reason: "a diagonal learning rate needs one entry per basis function",
                    });
                }
                if let Some(v) = d.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                    return Err(bad(*v));
                }
            }
        }
        Ok(())
    }

    /// Check that a diagonal has `n_basis` entries (a scalar fits any size).
    ///
    /// Errors: [`RbfError::DimensionMismatch`] (field `eta`).
    pub fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        match self {
            LearningRate::Diagonal(d) if d.len() != n_basis => Err(RbfError::DimensionMismatch {
                field: "eta",
                expected: n_basis,
                found: d.len(),
            }),
            _ => Ok(()),
        }
    }

    /// `eta_i`, the rate of basis function `i`.
    pub fn get(&self, i: usize) -> f64 {
        match self {
            LearningRate::Scalar(v) => *v,
            LearningRate::Diagonal(d) => d[i],
        }
    }
}

/// An adaptation law for the weights `Theta_hat` (`n_basis x n_outputs`).
///
/// `weight_rate` writes `d(Theta_hat)/dt` for the basis vector `y`
/// (`n_basis`), the filtered error `e_f` (`n_outputs`) and the current weights.
/// It must not allocate.
pub trait LearningLaw {
    /// Write `d(Theta_hat)/dt` into `out` (same shape as `weights`).
    fn weight_rate(&self, y: &[f64], e_f: &[f64], weights: MatRef<'_, f64>, out: MatMut<'_, f64>);
    /// Network output and rate in one call: `out_output = weights^T y`
    /// (eq. 19, as [`network_output`](crate::network_output)) and
    /// `out_rate = d(Theta_hat)/dt` (as [`weight_rate`](Self::weight_rate)).
    ///
    /// The default calls the two in turn. [`Gradient`], [`EModification`],
    /// [`SigmaModification`] (and [`AnyLaw`], [`Projection`], [`DeadZone`]
    /// around them) override it with a fused pass that reads each weight once
    /// for column-contiguous views; the results are bit-identical to the two
    /// separate calls (same summation order, same rate formula). Must not
    /// allocate.
    fn output_and_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        out_output: &mut [f64],
        out_rate: MatMut<'_, f64>,
    ) {
        network_output(weights, y, out_output);
        self.weight_rate(y, e_f, weights, out_rate);
    }
    /// The sampled-data update in one call: `out_output = weights^T y` for
    /// the weights on entry (eq. 19), then one forward-Euler step
    /// `weights += ts * d(Theta_hat)/dt` (rate as
    /// [`weight_rate`](Self::weight_rate), for the weights on entry) followed
    /// by [`project`](Self::project).
    ///
    /// The default does exactly that through
    /// [`output_and_rate`](Self::output_and_rate) into `rate_scratch` (same
    /// shape as `weights`; its contents on return are unspecified). The
    /// leakage laws ([`Gradient`], [`EModification`], [`SigmaModification`],
    /// and [`DeadZone`], [`AnyLaw`] around them) override it with one pass that
    /// reads and writes each weight once, without touching `rate_scratch`: the
    /// output has the same bits as the default's, and the step is the same
    /// forward-Euler step in factored form, `Theta (1 - ts eta c) + (ts eta
    /// e_f^T) Y` elementwise with fused multiply-adds (`c` the law's
    /// leakage; exact operations in `rbf_net`'s step module), which agrees with
    /// `weights + ts * rate` to a few ulp (tested) at half the arithmetic.
    /// Must not allocate.
    fn output_and_step(
        &self,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        mut weights: MatMut<'_, f64>,
        out_output: &mut [f64],
        mut rate_scratch: MatMut<'_, f64>,
    ) {
        self.output_and_rate(y, e_f, weights.as_ref(), out_output, rate_scratch.as_mut());
        axpy(ts, rate_scratch.as_ref(), weights.as_mut());
        self.project(weights);
    }
    /// After a discrete integration step, map the weights back onto the law's
    /// constraint set (only [`Projection`] has one: the Frobenius ball). The
    /// default does nothing. Must not allocate.
    fn project(&self, weights: MatMut<'_, f64>) {
        let _ = weights;
    }
    /// Check that the law fits a network with `n_basis` basis functions
    /// (a diagonal learning rate must have `n_basis` entries).
    fn check_dims(&self, n_basis: usize) -> Result<(), crate::RbfError>;
    /// The law as a member of the leakage family with a scalar learning
    /// rate, for the fused kernels ([`FusedNets`](crate::FusedNets)):
    /// `Some` only if [`output_and_step`](Self::output_and_step) is exactly
    /// the factored step of that family with the returned `eta` and leakage
    /// and nothing else (no projection, no dead zone). The default: `None`.
    fn scalar_leakage(&self) -> Option<ScalarLeakage> {
        None
    }
}

/// The leakage coefficient `c` of a law of the leakage family (module docs:
/// `Theta' = eta (Y e_f^T - c Theta)`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Leakage {
    /// No leakage term ([`Gradient`]).
    None,
    /// `c = sigma`, a constant ([`SigmaModification`]).
    Constant(f64),
    /// `c = delta |e_f|_2` ([`EModification`], paper eq. 28).
    ErrorNorm(f64),
}

/// A law of the leakage family with a scalar learning rate `eta`
/// ([`LearningLaw::scalar_leakage`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarLeakage {
    /// The scalar learning rate `eta` (`eta I`).
    pub eta: f64,
    /// The leakage coefficient.
    pub leakage: Leakage,
}

impl LearningRate {
    /// `Some(ScalarLeakage)` with `leakage` for a scalar rate, `None` for a
    /// diagonal one.
    fn scalar_leakage(&self, leakage: Leakage) -> Option<ScalarLeakage> {
        match self {
            LearningRate::Scalar(eta) => Some(ScalarLeakage { eta: *eta, leakage }),
            LearningRate::Diagonal(_) => None,
        }
    }
}

// ---------------------------------------------------------------------------
// Kernels.
// ---------------------------------------------------------------------------

/// Euclidean norm `|v|_2` (plain sum of squares in order, then `sqrt`).
#[inline]
pub(crate) fn norm2(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// `out_ij = eta_i * (y_i e_j - c Theta_ij)`, or `eta_i * (y_i e_j)` when
/// `c` is `None`.
#[inline]
fn rate_kernel(
    eta: &LearningRate,
    y: &[f64],
    e_f: &[f64],
    c: Option<f64>,
    weights: MatRef<'_, f64>,
    mut out: MatMut<'_, f64>,
) {
    let n = y.len();
    debug_assert_eq!(weights.nrows(), n);
    debug_assert_eq!(out.nrows(), n);
    debug_assert_eq!(weights.ncols(), e_f.len());
    debug_assert_eq!(out.ncols(), e_f.len());
    if let LearningRate::Diagonal(d) = eta {
        debug_assert_eq!(d.len(), n);
    }
    let fast = match (
        weights.try_as_col_major(),
        out.as_mut().try_as_col_major_mut(),
    ) {
        (Some(w), Some(mut o)) => {
            for (j, &ej) in e_f.iter().enumerate() {
                let th = &w.col(j).as_slice()[..n];
                let oj = &mut o.as_mut().col_mut(j).as_slice_mut()[..n];
                match (eta, c) {
                    (LearningRate::Scalar(h), Some(c)) => {
                        for ((o, &yi), &t) in oj.iter_mut().zip(y).zip(th) {
                            *o = h * (yi * ej - c * t);
                        }
                    }
                    (LearningRate::Scalar(h), None) => {
                        for (o, &yi) in oj.iter_mut().zip(y) {
                            *o = h * (yi * ej);
                        }
                    }
                    (LearningRate::Diagonal(d), Some(c)) => {
                        for (((o, &yi), &t), &h) in oj.iter_mut().zip(y).zip(th).zip(&d[..n]) {
                            *o = h * (yi * ej - c * t);
                        }
                    }
                    (LearningRate::Diagonal(d), None) => {
                        for ((o, &yi), &h) in oj.iter_mut().zip(y).zip(&d[..n]) {
                            *o = h * (yi * ej);
                        }
                    }
                }
            }
            true
        }
        _ => false,
    };
    if !fast {
        for (j, &ej) in e_f.iter().enumerate() {
            for (i, &yi) in y.iter().enumerate() {
                let h = eta.get(i);
                out[(i, j)] = match c {
                    Some(c) => h * (yi * ej - c * weights[(i, j)]),
                    None => h * (yi * ej),
                };
            }
        }
    }
}

/// `out_output = weights^T y` and the rate of [`rate_kernel`] in one pass
/// over the weights (column-contiguous views); other views take the two
/// separate kernels. Bit-identical to `network_output` + `rate_kernel`.
#[inline]
fn fused_kernel(
    eta: &LearningRate,
    y: &[f64],
    e_f: &[f64],
    c: Option<f64>,
    weights: MatRef<'_, f64>,
    out_output: &mut [f64],
    out_rate: MatMut<'_, f64>,
) {
    let (n, m) = (y.len(), e_f.len());
    debug_assert_eq!(out_output.len(), m);
    debug_assert_eq!((weights.nrows(), weights.ncols()), (n, m));
    debug_assert_eq!((out_rate.nrows(), out_rate.ncols()), (n, m));
    let contiguous = weights.row_stride() == 1
        && out_rate.row_stride() == 1
        && weights.col_stride() == n as isize
        && out_rate.col_stride() == n as isize
        && n > 0
        && m > 0;
    if !contiguous {
        network_output(weights, y, out_output);
        rate_kernel(eta, y, e_f, c, weights, out_rate);
        return;
    }
    // SAFETY: both views have row stride 1 and column stride exactly `n`,
    // so they are dense: their elements `(i, j)` are exactly the
    // `m n` consecutive elements `ptr + i + j n` starting at the base pointer,
    // and the slices cover nothing outside the views (a padded view, whose
    // gaps may belong to another live view, takes the separate kernels).
    // `out_rate` is borrowed mutably (exclusive) for the lifetime of the
    // slice, `weights` shared, so they do not alias mutably.
    let w = unsafe { core::slice::from_raw_parts(weights.as_ptr(), n * m) };
    let o = unsafe { core::slice::from_raw_parts_mut(out_rate.as_ptr_mut(), n * m) };
    let form = crate::step::RateForm::new(eta, c);
    crate::step::rate_dense(crate::step::Compiled::Best, form, y, e_f, w, o, out_output);
}

/// The fused output + factored Euler pass ([`crate::step`]): one pass with
/// AVX2 + FMA where available for dense views (row stride 1, column stride `n`), the
/// element-wise pass for other views. Same bits either way. The laws that use
/// it have no projection, so none is applied.
#[inline]
fn fused_step_kernel(
    eta: &LearningRate,
    y: &[f64],
    e_f: &[f64],
    c: Option<f64>,
    ts: f64,
    weights: MatMut<'_, f64>,
    out_output: &mut [f64],
) {
    let (n, m) = (y.len(), e_f.len());
    debug_assert_eq!(out_output.len(), m);
    debug_assert_eq!((weights.nrows(), weights.ncols()), (n, m));
    let form = crate::step::RateForm::new(eta, c);
    let dense = weights.row_stride() == 1 && (m <= 1 || weights.col_stride() == n as isize);
    if !dense || n == 0 || m == 0 {
        crate::step::step_strided(form, y, e_f, ts, weights, out_output);
        return;
    }
    // SAFETY: the view has row stride 1 and (for m > 1) column stride exactly
    // `n`, so its elements are exactly the `n m` consecutive elements from the
    // base pointer; it is borrowed mutably (exclusively) for the slice's life.
    let w = unsafe { core::slice::from_raw_parts_mut(weights.as_ptr_mut(), n * m) };
    crate::step::step_dense(crate::step::Compiled::Best, form, y, e_f, ts, w, out_output);
}

/// `<A, B>_F = sum_ij A_ij B_ij` (column-major order).
fn frobenius_inner(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    debug_assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    if let (Some(a), Some(b)) = (a.try_as_col_major(), b.try_as_col_major()) {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            s += dot(a.col(j).as_slice(), b.col(j).as_slice());
        }
        s
    } else {
        let mut s = 0.0;
        for j in 0..a.ncols() {
            s += dot_cols(a, b, j);
        }
        s
    }
}

/// `y += alpha x`.
fn axpy(alpha: f64, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    if let (Some(x), Some(mut y)) = (x.try_as_col_major(), y.as_mut().try_as_col_major_mut()) {
        for j in 0..x.ncols() {
            let xs = x.col(j).as_slice();
            let ys = y.as_mut().col_mut(j).as_slice_mut();
            for (yi, &xi) in ys.iter_mut().zip(xs) {
                *yi += alpha * xi;
            }
        }
        return;
    }
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            y[(i, j)] += alpha * x[(i, j)];
        }
    }
}

/// `a *= alpha`.
fn scale(alpha: f64, mut a: MatMut<'_, f64>) {
    if let Some(mut c) = a.as_mut().try_as_col_major_mut() {
        for j in 0..c.ncols() {
            for v in c.as_mut().col_mut(j).as_slice_mut() {
                *v *= alpha;
            }
        }
        return;
    }
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            a[(i, j)] *= alpha;
        }
    }
}

/// Validate a non-negative, finite gain.
fn check_nonneg(field: &'static str, v: f64) -> Result<(), RbfError> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(RbfError::InvalidParameter {
            field,
            value: v,
            reason: "must be finite and >= 0",
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Laws.
// ---------------------------------------------------------------------------

/// `LearningLaw` for a leakage law `Theta' = eta (Y e_f^T - c Theta)`: the
/// three passes share the kernels and differ only in the leakage `c`
/// (`None` for the gradient law), computed by `$leak` from the law and `e_f`.
macro_rules! leakage_law {
    ($ty:ty, |$law:ident, $e:ident| $leak:expr, |$flaw:ident| $form:expr) => {
        impl LearningLaw for $ty {
            fn scalar_leakage(&self) -> Option<ScalarLeakage> {
                let $flaw = self;
                self.eta.scalar_leakage($form)
            }

            #[inline]
            fn weight_rate(
                &self,
                y: &[f64],
                e_f: &[f64],
                weights: MatRef<'_, f64>,
                out: MatMut<'_, f64>,
            ) {
                let ($law, $e) = (self, e_f);
                rate_kernel(&self.eta, y, e_f, $leak, weights, out);
            }

            #[inline]
            fn output_and_rate(
                &self,
                y: &[f64],
                e_f: &[f64],
                weights: MatRef<'_, f64>,
                out_output: &mut [f64],
                out_rate: MatMut<'_, f64>,
            ) {
                let ($law, $e) = (self, e_f);
                fused_kernel(&self.eta, y, e_f, $leak, weights, out_output, out_rate);
            }

            #[inline]
            fn output_and_step(
                &self,
                y: &[f64],
                e_f: &[f64],
                ts: f64,
                weights: MatMut<'_, f64>,
                out_output: &mut [f64],
                _rate_scratch: MatMut<'_, f64>,
            ) {
                let ($law, $e) = (self, e_f);
                fused_step_kernel(&self.eta, y, e_f, $leak, ts, weights, out_output);
            }

            fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
                self.eta.check_dims(n_basis)
            }
        }
    };
}

/// Plain gradient law (eq. 21): `Theta' = eta Y e_f^T`.
///
/// Without a leakage term the weights can drift without bound when `Y` is not
/// persistently exciting (see the parameter-drift test); the paper uses it
/// only in the ideal analysis (Theorem I).
#[derive(Debug, Clone, PartialEq)]
pub struct Gradient {
    eta: LearningRate,
}

impl Gradient {
    /// The gradient law with learning rate `eta` (paper: `0.109 I`).
    ///
    /// Errors: an invalid `eta` (see [`LearningRate::validate`]).
    pub fn new(eta: LearningRate) -> Result<Self, RbfError> {
        eta.validate()?;
        Ok(Gradient { eta })
    }

    /// The learning rate `eta`.
    pub fn eta(&self) -> &LearningRate {
        &self.eta
    }
}

leakage_law!(Gradient, |_law, _e| None, |_law| Leakage::None);

/// e-modification (eq. 28): `Theta' = eta Y e_f^T - delta |e_f| eta Theta`.
///
/// `|e_f|` is the Euclidean norm of this network's own filtered error. The
/// leakage `delta |e_f|` vanishes with the error, so (unlike sigma-modification)
/// it does not bias the weights once tracking is perfect. Bound (forward Euler,
/// `|Y| <= Y_max`, `Ts eta delta |e_f| <= 1`):
/// `|Theta_k|_F <= max(|Theta_0|_F, Y_max / delta)`.
#[derive(Debug, Clone, PartialEq)]
pub struct EModification {
    eta: LearningRate,
    delta: f64,
}

impl EModification {
    /// The e-modification with learning rate `eta` and leakage gain `delta`
    /// (paper: `eta = 0.109 I`, `delta = 0.01`; `delta = 0` is the plain law).
    ///
    /// Errors: an invalid `eta`; `delta` negative or non-finite
    /// ([`RbfError::InvalidParameter`], field `delta`).
    pub fn new(eta: LearningRate, delta: f64) -> Result<Self, RbfError> {
        eta.validate()?;
        check_nonneg("delta", delta)?;
        Ok(EModification { eta, delta })
    }

    /// The learning rate `eta`.
    pub fn eta(&self) -> &LearningRate {
        &self.eta
    }

    /// The leakage gain `delta` (eq. 28, dimensionless per unit of `|e_f|`).
    pub fn delta(&self) -> f64 {
        self.delta
    }
}

leakage_law!(EModification, |law, e| Some(law.delta * norm2(e)), |law| {
    Leakage::ErrorNorm(law.delta)
});

/// sigma-modification: `Theta' = eta Y e_f^T - sigma eta Theta`.
///
/// Constant leakage: bounded weights regardless of excitation, at the price of
/// a bias toward zero. Bound (forward Euler, `|Y| <= Y_max`, `|e_f| <= E_max`,
/// `Ts eta sigma <= 1`): `|Theta_k|_F <= max(|Theta_0|_F, Y_max E_max / sigma)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SigmaModification {
    eta: LearningRate,
    sigma: f64,
}

impl SigmaModification {
    /// The sigma-modification with learning rate `eta` and leakage `sigma`
    /// (1/s per unit of `eta`; `sigma = 0` is the plain law).
    ///
    /// Errors: an invalid `eta`; `sigma` negative or non-finite
    /// ([`RbfError::InvalidParameter`], field `sigma`).
    pub fn new(eta: LearningRate, sigma: f64) -> Result<Self, RbfError> {
        eta.validate()?;
        check_nonneg("sigma", sigma)?;
        Ok(SigmaModification { eta, sigma })
    }

    /// The learning rate `eta`.
    pub fn eta(&self) -> &LearningRate {
        &self.eta
    }

    /// The leakage `sigma`.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

leakage_law!(SigmaModification, |law, _e| Some(law.sigma), |law| {
    Leakage::Constant(law.sigma)
});

/// Projection onto the Frobenius ball `|Theta|_F <= bound` around an inner law.
///
/// * **Rate** (continuous time): with `r` the inner law's rate, if
///   `|Theta|_F >= bound` and `<Theta, r>_F > 0` the outward component is
///   removed, `r - (<Theta, r>_F / |Theta|_F^2) Theta`; otherwise `r` unchanged.
///   The exact flow then never leaves the ball.
/// * **[`LearningLaw::project`]** (discrete time): a forward Euler step along
///   a tangent still leaves the ball at second order (`|Theta + Ts r|^2 =
///   |Theta|^2 + Ts^2 |r|^2`), so after each step the simulator calls
///   `project`, which first applies the inner law's projection and then maps
///   the weights radially back onto the ball if `|Theta|_F > bound`
///   (rescaled until the computed norm is `<= bound`, so rounding cannot leave
///   it outside).
#[derive(Debug, Clone, PartialEq)]
pub struct Projection<L> {
    inner: L,
    bound: f64,
}

impl<L: LearningLaw> Projection<L> {
    /// Project `inner` onto `|Theta|_F <= bound`.
    ///
    /// Errors: `bound` not finite or `<= 0` ([`RbfError::InvalidParameter`],
    /// field `bound`).
    pub fn new(inner: L, bound: f64) -> Result<Self, RbfError> {
        if !(bound.is_finite() && bound > 0.0) {
            return Err(RbfError::InvalidParameter {
                field: "bound",
                value: bound,
                reason: "the radius of the weight ball must be finite and > 0",
            });
        }
        Ok(Projection { inner, bound })
    }

    /// The inner law.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// The radius of the ball, in the units of the weights.
    pub fn bound(&self) -> f64 {
        self.bound
    }

    /// On or outside the ball, remove the outward component of `out`
    /// (the inner law's rate), see the type's docs.
    fn remove_outward(&self, weights: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        let n2 = frobenius_inner(weights, weights);
        if n2.sqrt() >= self.bound {
            let ip = frobenius_inner(weights, out.as_ref());
            if ip > 0.0 {
                axpy(-(ip / n2), weights, out);
            }
        }
    }
}

impl<L: LearningLaw> LearningLaw for Projection<L> {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        self.inner.weight_rate(y, e_f, weights, out.as_mut());
        self.remove_outward(weights, out);
    }

    fn output_and_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        out_output: &mut [f64],
        mut out_rate: MatMut<'_, f64>,
    ) {
        self.inner
            .output_and_rate(y, e_f, weights, out_output, out_rate.as_mut());
        self.remove_outward(weights, out_rate);
    }

    fn project(&self, mut weights: MatMut<'_, f64>) {
        self.inner.project(weights.as_mut());
        let nrm = frobenius_norm(weights.as_ref());
        if nrm > self.bound {
            scale(self.bound / nrm, weights.as_mut());
            // Rounding may leave the computed norm an ulp or two above the
            // bound; shrink by 4 ulp until it is inside (at most a few rounds).
            let shrink = 1.0 - 4.0 * f64::EPSILON;
            for _ in 0..64 {
                if frobenius_norm(weights.as_ref()) <= self.bound {
                    return;
                }
                scale(shrink, weights.as_mut());
            }
            // Not reached for finite weights; a last, larger margin.
            let nrm = frobenius_norm(weights.as_ref());
            if nrm > self.bound {
                scale(self.bound / nrm * (1.0 - 1e-12), weights.as_mut());
            }
        }
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.inner.check_dims(n_basis)
    }
}

/// Dead zone around an inner law: no adaptation while `|e_f| <= d0`.
///
/// Inside the dead zone the rate is written as `-0.0` in every entry, so the
/// Euler update `Theta + Ts * rate` leaves the weights bit-for-bit unchanged
/// (`x + (-0.0) == x` for every `x`, including `+-0`). Outside it the inner
/// rate is used; [`LearningLaw::project`] forwards to the inner law.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadZone<L> {
    inner: L,
    d0: f64,
}

impl<L: LearningLaw> DeadZone<L> {
    /// Freeze `inner` while `|e_f|_2 <= d0` (`d0` in the units of `e_f`).
    ///
    /// Errors: `d0` negative or non-finite ([`RbfError::InvalidParameter`],
    /// field `d0`).
    pub fn new(inner: L, d0: f64) -> Result<Self, RbfError> {
        check_nonneg("d0", d0)?;
        Ok(DeadZone { inner, d0 })
    }

    /// The inner law.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// The dead-zone radius `d0` on `|e_f|_2`.
    pub fn d0(&self) -> f64 {
        self.d0
    }
}

impl<L: LearningLaw> LearningLaw for DeadZone<L> {
    fn weight_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        mut out: MatMut<'_, f64>,
    ) {
        if norm2(e_f) <= self.d0 {
            out.fill(-0.0);
        } else {
            self.inner.weight_rate(y, e_f, weights, out);
        }
    }

    fn output_and_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        out_output: &mut [f64],
        mut out_rate: MatMut<'_, f64>,
    ) {
        if norm2(e_f) <= self.d0 {
            network_output(weights, y, out_output);
            out_rate.fill(-0.0);
        } else {
            self.inner
                .output_and_rate(y, e_f, weights, out_output, out_rate);
        }
    }

    fn output_and_step(
        &self,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        weights: MatMut<'_, f64>,
        out_output: &mut [f64],
        rate_scratch: MatMut<'_, f64>,
    ) {
        if norm2(e_f) <= self.d0 {
            // The rate is -0.0 and `w + ts * -0.0 == w` bit for bit (also for
            // signed zeros and NaN), so the Euler step leaves the weights.
            network_output(weights.as_ref(), y, out_output);
            self.project(weights);
        } else {
            self.inner
                .output_and_step(y, e_f, ts, weights, out_output, rate_scratch);
        }
    }

    fn project(&self, weights: MatMut<'_, f64>) {
        self.inner.project(weights);
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.inner.check_dims(n_basis)
    }
}

/// Any of the laws above, chosen at run time (a scenario file picks it);
/// dispatches by `match`, so the hot loop stays free of virtual calls.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLaw {
    /// eq. 21.
    Gradient(Gradient),
    /// eq. 28.
    EModification(EModification),
    /// sigma-modification.
    SigmaModification(SigmaModification),
    /// Projection around another law.
    Projection(Box<Projection<AnyLaw>>),
    /// Dead zone around another law.
    DeadZone(Box<DeadZone<AnyLaw>>),
}

impl From<Gradient> for AnyLaw {
    fn from(l: Gradient) -> Self {
        AnyLaw::Gradient(l)
    }
}

impl From<EModification> for AnyLaw {
    fn from(l: EModification) -> Self {
        AnyLaw::EModification(l)
    }
}

impl From<SigmaModification> for AnyLaw {
    fn from(l: SigmaModification) -> Self {
        AnyLaw::SigmaModification(l)
    }
}

impl From<Projection<AnyLaw>> for AnyLaw {
    fn from(l: Projection<AnyLaw>) -> Self {
        AnyLaw::Projection(Box::new(l))
    }
}

impl From<DeadZone<AnyLaw>> for AnyLaw {
    fn from(l: DeadZone<AnyLaw>) -> Self {
        AnyLaw::DeadZone(Box::new(l))
    }
}

impl LearningLaw for AnyLaw {
    #[inline]
    fn weight_rate(&self, y: &[f64], e_f: &[f64], weights: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        match self {
            AnyLaw::Gradient(l) => l.weight_rate(y, e_f, weights, out),
            AnyLaw::EModification(l) => l.weight_rate(y, e_f, weights, out),
            AnyLaw::SigmaModification(l) => l.weight_rate(y, e_f, weights, out),
            AnyLaw::Projection(l) => l.weight_rate(y, e_f, weights, out),
            AnyLaw::DeadZone(l) => l.weight_rate(y, e_f, weights, out),
        }
    }

    #[inline]
    fn output_and_rate(
        &self,
        y: &[f64],
        e_f: &[f64],
        weights: MatRef<'_, f64>,
        out_output: &mut [f64],
        out_rate: MatMut<'_, f64>,
    ) {
        match self {
            AnyLaw::Gradient(l) => l.output_and_rate(y, e_f, weights, out_output, out_rate),
            AnyLaw::EModification(l) => l.output_and_rate(y, e_f, weights, out_output, out_rate),
            AnyLaw::SigmaModification(l) => {
                l.output_and_rate(y, e_f, weights, out_output, out_rate)
            }
            AnyLaw::Projection(l) => l.output_and_rate(y, e_f, weights, out_output, out_rate),
            AnyLaw::DeadZone(l) => l.output_and_rate(y, e_f, weights, out_output, out_rate),
        }
    }

    #[inline]
    fn output_and_step(
        &self,
        y: &[f64],
        e_f: &[f64],
        ts: f64,
        weights: MatMut<'_, f64>,
        out_output: &mut [f64],
        scratch: MatMut<'_, f64>,
    ) {
        match self {
            AnyLaw::Gradient(l) => l.output_and_step(y, e_f, ts, weights, out_output, scratch),
            AnyLaw::EModification(l) => l.output_and_step(y, e_f, ts, weights, out_output, scratch),
            AnyLaw::SigmaModification(l) => {
                l.output_and_step(y, e_f, ts, weights, out_output, scratch)
            }
            AnyLaw::Projection(l) => l.output_and_step(y, e_f, ts, weights, out_output, scratch),
            AnyLaw::DeadZone(l) => l.output_and_step(y, e_f, ts, weights, out_output, scratch),
        }
    }

    fn project(&self, weights: MatMut<'_, f64>) {
        match self {
            AnyLaw::Gradient(l) => l.project(weights),
            AnyLaw::EModification(l) => l.project(weights),
            AnyLaw::SigmaModification(l) => l.project(weights),
            AnyLaw::Projection(l) => l.project(weights),
            AnyLaw::DeadZone(l) => l.project(weights),
        }
    }

    fn scalar_leakage(&self) -> Option<ScalarLeakage> {
        match self {
            AnyLaw::Gradient(l) => l.scalar_leakage(),
            AnyLaw::EModification(l) => l.scalar_leakage(),
            AnyLaw::SigmaModification(l) => l.scalar_leakage(),
            AnyLaw::Projection(_) | AnyLaw::DeadZone(_) => None,
        }
    }

    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        match self {
            AnyLaw::Gradient(l) => l.check_dims(n_basis),
            AnyLaw::EModification(l) => l.check_dims(n_basis),
            AnyLaw::SigmaModification(l) => l.check_dims(n_basis),
            AnyLaw::Projection(l) => l.check_dims(n_basis),
            AnyLaw::DeadZone(l) => l.check_dims(n_basis),
        }
    }
}
