//! The Tait equation of state.

use sph_core::Real;

use crate::{EosError, EquationOfState, check_common};

/// The Tait equation `p = B [(rho/rho0)^gamma - 1]`, `B = c0^2 rho0 / gamma`.
///
/// Reference: Natsui et al. (2020), ISIJ Int. 60:1445, Eq. 4 (gamma = 7); J.J. Monaghan (1994),
/// J. Comput. Phys. 110:399; G.K. Batchelor (1967), An Introduction to Fluid Dynamics.
///
/// Parameters: rho0, kg/m^3, finite and > 0 (slag: 2600, water: 1000); c0, m/s, finite and > 0
/// (no default: choose it from the flow, see the crate docs); gamma, dimensionless, >= 1,
/// default 7. The sound speed is `c(rho) = c0 (rho/rho0)^((gamma - 1)/2)`; the internal energy
/// per unit mass for energy audits is [`EquationOfState::internal_energy`] (closed form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait<T: Real> {
    rho0: T,
    c0: T,
    gamma: T,
    b: T,
    inv_rho0: T,
}

impl<T: Real> Tait<T> {
    /// Tait with gamma = 7: reference density `rho0` (kg/m^3) and sound speed `c0` (m/s).
    pub fn new(rho0: T, c0: T) -> Result<Self, EosError> {
        Self::with_exponent(rho0, c0, T::from_f64(7.0))
    }

    /// Tait with exponent `gamma` (>= 1, finite).
    pub fn with_exponent(rho0: T, c0: T, gamma: T) -> Result<Self, EosError> {
        check_common(rho0.to_f64(), c0.to_f64())?;
        let g = gamma.to_f64();
        if !(g.is_finite() && g >= 1.0) {
            return Err(EosError::ExponentOutOfRange { gamma: g });
        }
        Ok(Self { rho0, c0, gamma, b: c0 * c0 * rho0 / gamma, inv_rho0: rho0.recip() })
    }

    /// The exponent gamma.
    pub fn exponent(&self) -> T {
        self.gamma
    }

    /// The stiffness `B = c0^2 rho0 / gamma`, Pa.
    pub fn stiffness(&self) -> T {
        self.b
    }
}

impl<T: Real> EquationOfState<T> for Tait<T> {
    #[inline]
    fn reference_density(&self) -> T {
        self.rho0
    }
    #[inline]
    fn reference_sound_speed(&self) -> T {
        self.c0
    }
    #[inline]
    fn pressure(&self, rho: T) -> T {
        self.b * ((rho * self.inv_rho0).powf(self.gamma) - T::ONE)
    }
    fn density(&self, p: T) -> Result<T, EosError> {
        let base = p / self.b + T::ONE;
        if !(p.is_finite() && base > T::ZERO) {
            return Err(EosError::PressureOutOfRange { pressure: p.to_f64(), min: -self.b.to_f64() });
        }
        Ok(self.rho0 * base.powf(self.gamma.recip()))
    }
    #[inline]
    fn sound_speed(&self, rho: T) -> T {
        self.c0 * (rho * self.inv_rho0).powf((self.gamma - T::ONE) * T::HALF)
    }

    /// Specific internal energy relative to the reference state, J/kg:
    /// `u(rho) = B [(rho^(gamma-1) - rho0^(gamma-1)) / ((gamma-1) rho0^gamma) + 1/rho - 1/rho0]`
    /// (physics.md §A.4), so that `du/drho = p/rho^2` (the closed form of
    /// [`EquationOfState::internal_energy`]). For gamma = 1 the limit
    /// `B [ln(rho/rho0)/rho0 + 1/rho - 1/rho0]` is used. With `x = rho/rho0 - 1` it is
    /// evaluated as `(B/rho0) [expm1((gamma-1) ln_1p(x)) / (gamma-1) - x/(1 + x)]`, so that an
    /// exponent close to 1 does not amplify the round-off of `(rho/rho0)^(gamma-1) - 1` by
    /// `1/(gamma-1)`, and the two terms, each of order `x`, cancel to order `x^2` with a
    /// round-off of order `eps |x|` rather than `eps` (`1/rho - 1/rho0` taken directly).
    fn internal_energy(&self, rho: T) -> T {
        let g = self.gamma;
        let x = rho * self.inv_rho0 - T::ONE;
        let log_ratio = x.ln_1p();
        let first = if (g - T::ONE).abs() < T::EPSILON {
            log_ratio
        } else {
            ((g - T::ONE) * log_ratio).exp_m1() / (g - T::ONE)
        };
        self.b * self.inv_rho0 * (first - x / (T::ONE + x))
    }
}
