//! Sums of sinusoids with analytic derivatives.

use std::f64::consts::TAU;

use crate::SimError;
use crate::plant::finite;

/// `sin` or `cos`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wave {
    /// `sin(2 pi t / period + phase)`.
    #[default]
    Sin,
    /// `cos(2 pi t / period + phase)`.
    Cos,
}

/// One term `amplitude * wave(2 pi t / period + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinusoidTerm {
    /// Amplitude (m or rad).
    pub amplitude: f64,
    /// Period (s), `> 0`.
    pub period: f64,
    /// Phase (rad).
    pub phase: f64,
    /// `sin` or `cos` (a cos term reproduces a formula written with cos
    /// bit-for-bit, where `sin(.. + pi/2)` would differ in the last bits).
    pub kind: Wave,
}

impl SinusoidTerm {
    /// Value, first and second time derivative at `t`.
    ///
    /// The argument is evaluated as `2 pi t / period + phase`, the order in
    /// which the paper writes it.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let (s, c) = libm::sincos(TAU * t / self.period + self.phase);
        self.eval_with(s, c)
    }

    /// As [`eval`](Self::eval) given `(sin, cos)` of this term's argument
    /// at `t` (so terms sharing period and phase share one `sin_cos`).
    #[inline]
    fn eval_with(&self, s: f64, c: f64) -> (f64, f64, f64) {
        let w = TAU / self.period;
        let a = self.amplitude;
        match self.kind {
            Wave::Sin => (a * s, a * w * c, -a * w * w * s),
            Wave::Cos => (a * c, -a * w * s, -a * w * w * c),
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        finite("sinusoid.amplitude", self.amplitude)?;
        finite("sinusoid.phase", self.phase)?;
        if !(self.period > 0.0 && self.period.is_finite()) {
            return Err(SimError::InvalidParameter {
                field: "sinusoid.period",
                value: self.period,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// `offset + sum_i terms_i(t)`: one coordinate of a path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SumOfSinusoids {
    /// Constant part (m or rad).
    pub offset: f64,
    /// The sinusoidal terms.
    pub terms: Vec<SinusoidTerm>,
}

impl SumOfSinusoids {
    /// A constant.
    pub fn constant(offset: f64) -> Self {
        Self {
            offset,
            terms: Vec::new(),
        }
    }

    /// `offset + amplitude * wave(2 pi t / period)`.
    pub fn single(offset: f64, amplitude: f64, period: f64, kind: Wave) -> Self {
        Self {
            offset,
            terms: vec![SinusoidTerm {
                amplitude,
                period,
                phase: 0.0,
                kind,
            }],
        }
    }

    /// Value, first and second time derivative at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        self.eval_cached(t, &mut SinCosCache::new())
    }

    /// As [`eval`](Self::eval), reusing `sin_cos` of the argument of the
    /// previous term seen by `cache` when period and phase are the same
    /// (bit-identical: the argument is the same expression of the same numbers).
    #[inline]
    pub(super) fn eval_cached(&self, t: f64, cache: &mut SinCosCache) -> (f64, f64, f64) {
        let mut v = self.offset;
        let (mut vd, mut vdd) = (0.0, 0.0);
        for term in &self.terms {
            let (s, c) = cache.get(t, term);
            let (a, b, c) = term.eval_with(s, c);
            v += a;
            vd += b;
            vdd += c;
        }
        (v, vd, vdd)
    }

    /// Check that every number is finite and every period positive.
    pub fn validate(&self) -> Result<(), SimError> {
        finite("sinusoid.offset", self.offset)?;
        self.terms.iter().try_for_each(SinusoidTerm::validate)
    }
}

/// The last `(period, phase) -> (sin, cos)` of a sinusoid argument at one `t`.
pub(super) struct SinCosCache {
    period: f64,
    phase: f64,
    sin: f64,
    cos: f64,
}

impl SinCosCache {
    #[inline]
    pub(super) fn new() -> Self {
        Self {
            period: f64::NAN,
            phase: f64::NAN,
            sin: 0.0,
            cos: 0.0,
        }
    }

    #[inline]
    pub(super) fn get(&mut self, t: f64, term: &SinusoidTerm) -> (f64, f64) {
        // NaN never compares equal, so the first call always computes.
        if term.period != self.period || term.phase != self.phase {
            let (s, c) = libm::sincos(TAU * t / term.period + term.phase);
            *self = Self {
                period: term.period,
                phase: term.phase,
                sin: s,
                cos: c,
            };
        }
        (self.sin, self.cos)
    }
}
