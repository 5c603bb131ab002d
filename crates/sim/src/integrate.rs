//! Fixed-step ODE integrators behind one trait.
//!
//! An [`OdeSystem`] is a pure rate function `dx/dt = f(t, x)`; an
//! [`Integrator`] advances `x` in place by one step `h`. Each integrator owns
//! its stage buffers, sized once at construction for a given dimension, so a
//! step never allocates and never clones the state. [`Rk4`] keeps the stages
//! of 4- and 6-dimensional states (robots of two and three joints) in local
//! arrays instead, which the compiler keeps in registers when the rate
//! function is inlined: the same operations, the same bits, about a fifth
//! less time for the paper's plant.

use std::fmt;
use std::str::FromStr;

use crate::SimError;

/// A first-order ODE `dx/dt = f(t, x)` of fixed dimension.
pub trait OdeSystem {
    /// Dimension of the state `x`.
    fn dim(&self) -> usize;
    /// Write `f(t, x)` into `dxdt` (both of length [`dim`](Self::dim)).
    /// Must not allocate.
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]);
}

/// A one-step method advancing the state of an [`OdeSystem`] in place.
pub trait Integrator {
    /// Advance `x` from `t` to `t + h`. `x.len()` must equal the dimension the
    /// integrator was built for and `sys.dim()` (debug-asserted). Does not
    /// allocate.
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]);
}

/// Classical fourth-order Runge-Kutta (global error `O(h^4)`).
///
/// `k1 = f(t, x)`, `k2 = f(t + h/2, x + h/2 k1)`, `k3 = f(t + h/2, x + h/2 k2)`,
/// `k4 = f(t + h, x + h k3)`, `x += h/6 (k1 + 2 k2 + 2 k3 + k4)`.
///
/// States of dimension 4 and 6 take a step with its stages in local arrays
/// (module docs); every other dimension uses the buffers sized by
/// [`new`](Self::new). Both do the same operations (tested bit for bit).
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Stage buffers for states of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            tmp: vec![0.0; dim],
        }
    }

    /// The state dimension this integrator is sized for.
    pub fn dim(&self) -> usize {
        self.k1.len()
    }
}

impl Rk4 {
    /// The step with the stages in local arrays of the state's exact size
    /// `N`: with the rate function inlined the compiler keeps them in
    /// registers instead of making a round trip through memory at every
    /// stage. The operations are [`stages`](Self::stages), as for the
    /// general step.
    #[inline(always)]
    fn step_fixed<const N: usize, S: OdeSystem + ?Sized>(
        sys: &mut S,
        t: f64,
        h: f64,
        x: &mut [f64; N],
    ) {
        let [mut k1, mut k2, mut k3, mut k4, mut tmp] = [[0.0; N]; 5];
        Self::stages(sys, t, h, x, [&mut k1, &mut k2, &mut k3, &mut k4], &mut tmp);
    }

    /// The step for any dimension, stages in the owned buffers.
    #[inline(always)]
    fn step_general<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        let n = self.k1.len();
        let k = [&mut self.k1[..], &mut self.k2, &mut self.k3, &mut self.k4];
        Self::stages(sys, t, h, &mut x[..n], k, &mut self.tmp);
    }

    /// The classical step (type docs) with stage buffers `k` and `tmp`, each
    /// of the state's length.
    #[inline(always)]
    fn stages<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t: f64,
        h: f64,
        x: &mut [f64],
        k: [&mut [f64]; 4],
        tmp: &mut [f64],
    ) {
        let [k1, k2, k3, k4] = k;
        let half = 0.5 * h;
        sys.rhs(t, x, k1);
        for ((tmp, &xi), &k) in tmp.iter_mut().zip(x.iter()).zip(k1.iter()) {
            *tmp = xi + half * k;
        }
        sys.rhs(t + half, tmp, k2);
        for ((tmp, &xi), &k) in tmp.iter_mut().zip(x.iter()).zip(k2.iter()) {
            *tmp = xi + half * k;
        }
        sys.rhs(t + half, tmp, k3);
        for ((tmp, &xi), &k) in tmp.iter_mut().zip(x.iter()).zip(k3.iter()) {
            *tmp = xi + h * k;
        }
        sys.rhs(t + h, tmp, k4);
        let sixth = h / 6.0;
        for ((((xi, &a), &b), &c), &d) in x
            .iter_mut()
            .zip(k1.iter())
            .zip(k2.iter())
            .zip(k3.iter())
            .zip(k4.iter())
        {
            *xi += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
    }
}

impl Integrator for Rk4 {
    #[inline]
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        let n = self.k1.len();
        debug_assert_eq!(x.len(), n);
        debug_assert_eq!(sys.dim(), n);
        // Robots of three and two joints (the paper's: 6 states).
        if let Ok(x) = <&mut [f64; 6]>::try_from(&mut *x) {
            return Self::step_fixed(sys, t, h, x);
        }
        if let Ok(x) = <&mut [f64; 4]>::try_from(&mut *x) {
            return Self::step_fixed(sys, t, h, x);
        }
        self.step_general(sys, t, h, x);
    }
}

/// Explicit (forward) Euler, `x += h f(t, x)` (global error `O(h)`).
#[derive(Debug, Clone)]
pub struct Euler {
    k: Vec<f64>,
}

impl Euler {
    /// One rate buffer for states of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self { k: vec![0.0; dim] }
    }

    /// The state dimension this integrator is sized for.
    pub fn dim(&self) -> usize {
        self.k.len()
    }
}

impl Integrator for Euler {
    #[inline]
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        debug_assert_eq!(x.len(), self.k.len());
        debug_assert_eq!(sys.dim(), self.k.len());
        sys.rhs(t, x, &mut self.k);
        for (xi, &k) in x.iter_mut().zip(&self.k) {
            *xi += h * k;
        }
    }
}

/// Which integrator a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum IntegratorKind {
    /// Classical RK4 (the paper scenario's plant integrator).
    #[default]
    Rk4,
    /// Forward Euler (for comparison; first order).
    Euler,
}

impl IntegratorKind {
    /// The lowercase name: `"rk4"` or `"euler"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Euler => "euler",
        }
    }

    /// Build the integrator for states of dimension `dim`.
    pub fn build(self, dim: usize) -> AnyIntegrator {
        match self {
            Self::Rk4 => AnyIntegrator::Rk4(Rk4::new(dim)),
            Self::Euler => AnyIntegrator::Euler(Euler::new(dim)),
        }
    }
}

impl fmt::Display for IntegratorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for IntegratorKind {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "rk4" => Ok(Self::Rk4),
            "euler" => Ok(Self::Euler),
            other => Err(SimError::UnknownName {
                field: "integrator",
                value: other.to_owned(),
                expected: "rk4, euler",
            }),
        }
    }
}

/// Either integrator, chosen at run time; dispatches by `match`.
#[derive(Debug, Clone)]
pub enum AnyIntegrator {
    /// Classical RK4.
    Rk4(Rk4),
    /// Forward Euler.
    Euler(Euler),
}

impl AnyIntegrator {
    /// The kind of this integrator.
    pub fn kind(&self) -> IntegratorKind {
        match self {
            Self::Rk4(_) => IntegratorKind::Rk4,
            Self::Euler(_) => IntegratorKind::Euler,
        }
    }
}

impl Integrator for AnyIntegrator {
    #[inline]
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        match self {
            Self::Rk4(i) => i.step(sys, t, h, x),
            Self::Euler(i) => i.step(sys, t, h, x),
        }
    }
}

#[cfg(test)]
mod tests {
    //! The fixed-size RK4 step (states of 4 and 6) performs the operations of
    //! the general step: same bits, step after step, on a nonlinear system.
    use super::*;

    /// A nonlinear, time-varying, coupled system of any dimension.
    struct Coupled(usize);
    impl OdeSystem for Coupled {
        fn dim(&self) -> usize {
            self.0
        }
        fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
            let n = self.0;
            for i in 0..n {
                dxdt[i] =
                    libm::sin(x[(i + 1) % n]) * (1.0 + t) - 0.3 * x[i] * x[i] + 0.1 * i as f64;
            }
        }
    }

    #[test]
    fn fixed_size_step_equals_general_step_bitwise() {
        for n in [4usize, 6] {
            let mut sys = Coupled(n);
            let mut fixed = Rk4::new(n);
            let mut general = Rk4::new(n);
            let mut a: Vec<f64> = (0..n).map(|i| 0.2 * i as f64 - 0.5).collect();
            let mut b = a.clone();
            let mut moved = false;
            for k in 0..200 {
                let t = k as f64 * 0.01;
                fixed.step(&mut sys, t, 0.01, &mut a);
                general.step_general(&mut sys, t, 0.01, &mut b);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "n = {n}, step {k}");
                moved |= a
                    .iter()
                    .zip((0..n).map(|i| 0.2 * i as f64 - 0.5))
                    .any(|(x, x0)| (x - x0).abs() > 0.1);
            }
            assert!(moved, "the state must actually evolve (n = {n})");
        }
    }
}
