//! The adaptive sliding gain (paper eqs. 14, 15, 22) and its switching function.

use crate::CtrlError;
use crate::filtered::sgn;

/// The function used in place of `sgn` in the sliding term
/// `-eps_hat switch(e_f)` of the torque (paper eq. 14).
///
/// The paper uses the discontinuous sign; a boundary layer of half-width
/// `phi` (same unit as `e_f`, i.e. m/s or rad/s) trades a small residual
/// error for less chattering. The adaptation law (eq. 22) always uses
/// `|e_f|_1`, whichever switch is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SwitchFn {
    /// `sgn(s)` with `sgn(0) = 0` (the paper; the default).
    #[default]
    Sign,
    /// Saturation `clamp(s / phi, -1, 1)`.
    Sat {
        /// Boundary-layer half-width `phi > 0`.
        phi: f64,
    },
    /// `tanh(s / phi)`.
    Tanh {
        /// Boundary-layer width `phi > 0`.
        phi: f64,
    },
}

impl SwitchFn {
    /// Evaluate the switching function at `s`.
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        match *self {
            SwitchFn::Sign => sgn(s),
            SwitchFn::Sat { phi } => (s / phi).clamp(-1.0, 1.0),
            SwitchFn::Tanh { phi } => libm::tanh(s / phi),
        }
    }

    fn validate(&self) -> Result<(), CtrlError> {
        match *self {
            SwitchFn::Sign => Ok(()),
            SwitchFn::Sat { phi } | SwitchFn::Tanh { phi } => {
                if phi > 0.0 && phi.is_finite() {
                    Ok(())
                } else {
                    Err(CtrlError::InvalidParameter {
                        field: "phi",
                        value: phi,
                        reason: "boundary-layer width must be positive and finite",
                    })
                }
            }
        }
    }
}

/// Adaptation law of the sliding gain estimate `eps_hat` (paper eq. 22):
///
/// `d(eps_hat)/dt = eta_eps ( |e_f|_1 + sigma (eps_0 - eps_hat) )`,
///
/// where `|e_f|_1` is the 1-norm of the owning controller's own filtered
/// error. The estimate replaces the unknown bound `eps_m` in the sliding
/// term `-eps_hat switch(e_f)` of the torque (eqs. 14, 15).
///
/// Validated at construction: `eta_eps > 0`, `sigma >= 0`, `eps_0 >= 0`,
/// `eps_init >= 0`, all finite; a boundary layer needs `phi > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingGainLaw {
    eta_eps: f64,
    sigma: f64,
    eps_0: f64,
    eps_init: f64,
    switch: SwitchFn,
}

fn check(field: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<(), CtrlError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(CtrlError::InvalidParameter {
            field,
            value,
            reason,
        })
    }
}

impl SlidingGainLaw {
    /// A sliding gain law (eq. 22) with
    /// - `eta_eps > 0`: adaptation rate; `eps_hat` (N or N m) grows by
    ///   `eta_eps |e_f|_1` per second, so its unit is N/m (N m/rad) for
    ///   `e_f` in m/s (rad/s). Paper: 0.5.
    /// - `sigma >= 0`: leakage; `sigma (eps_0 - eps_hat)` is added to
    ///   `|e_f|_1`, so its unit is (m/s)/N. Paper: 0.01. `sigma = 0` gives
    ///   the pure integral law (eps_hat never decreases).
    /// - `eps_0 >= 0`: the value the leakage pulls `eps_hat` towards
    ///   (N or N m). Paper: 0.05.
    /// - `switch`: what replaces `sgn` in the torque (paper: [`SwitchFn::Sign`]).
    ///
    /// The initial estimate `eps_hat(0)` is 0 (the paper); change it with
    /// [`with_eps_init`](Self::with_eps_init).
    pub fn new(eta_eps: f64, sigma: f64, eps_0: f64, switch: SwitchFn) -> Result<Self, CtrlError> {
        check(
            "eta_eps",
            eta_eps,
            eta_eps > 0.0,
            "must be positive and finite",
        )?;
        check(
            "sigma",
            sigma,
            sigma >= 0.0,
            "must be non-negative and finite",
        )?;
        check(
            "eps_0",
            eps_0,
            eps_0 >= 0.0,
            "must be non-negative and finite",
        )?;
        switch.validate()?;
        Ok(Self {
            eta_eps,
            sigma,
            eps_0,
            eps_init: 0.0,
            switch,
        })
    }

    /// The same law with initial estimate `eps_hat(0) = eps_init`
    /// (N or N m; must be finite and non-negative, paper: 0).
    pub fn with_eps_init(mut self, eps_init: f64) -> Result<Self, CtrlError> {
        check(
            "eps_init",
            eps_init,
            eps_init >= 0.0,
            "must be non-negative and finite",
        )?;
        self.eps_init = eps_init;
        Ok(self)
    }

    /// Adaptation rate `eta_eps` (eq. 22).
    pub fn eta_eps(&self) -> f64 {
        self.eta_eps
    }
    /// Leakage coefficient `sigma` (eq. 22).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// Leakage target `eps_0` (eq. 22).
    pub fn eps_0(&self) -> f64 {
        self.eps_0
    }
    /// Initial estimate `eps_hat(0)`.
    pub fn eps_init(&self) -> f64 {
        self.eps_init
    }
    /// The switching function of the torque's sliding term.
    pub fn switch(&self) -> SwitchFn {
        self.switch
    }

    /// `d(eps_hat)/dt` (eq. 22) for the 1-norm `e_f_l1 = |e_f|_1` of the
    /// controller's filtered error and the current estimate `eps_hat`.
    #[inline]
    pub fn rate(&self, e_f_l1: f64, eps_hat: f64) -> f64 {
        self.eta_eps * (e_f_l1 + self.sigma * (self.eps_0 - eps_hat))
    }
}
