//! The linear equation of state.

use sph_core::Real;

use crate::{EosError, EquationOfState, check_common};

/// The linear equation `p = c0^2 (rho - rho0)`, constant sound speed c0.
///
/// Reference: J.P. Morris, P.J. Fox, Y. Zhu (1997), J. Comput. Phys. 136:214 (quasi-
/// incompressible flows at low Reynolds number). Parameters: rho0, kg/m^3, finite and > 0;
/// c0, m/s, finite and > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear<T: Real> {
    rho0: T,
    c0: T,
    c2: T,
}

impl<T: Real> Linear<T> {
    /// A linear law with reference density `rho0` (kg/m^3) and sound speed `c0` (m/s).
    pub fn new(rho0: T, c0: T) -> Result<Self, EosError> {
        check_common(rho0.to_f64(), c0.to_f64())?;
        Ok(Self { rho0, c0, c2: c0 * c0 })
    }
}

impl<T: Real> EquationOfState<T> for Linear<T> {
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
        self.c2 * (rho - self.rho0)
    }
    fn density(&self, p: T) -> Result<T, EosError> {
        let rho = self.rho0 + p / self.c2;
        if !(p.is_finite() && rho > T::ZERO) {
            return Err(EosError::PressureOutOfRange {
                pressure: p.to_f64(),
                min: -(self.c2 * self.rho0).to_f64(),
            });
        }
        Ok(rho)
    }
    #[inline]
    fn sound_speed(&self, _rho: T) -> T {
        self.c0
    }

    /// Specific internal energy relative to the reference state, J/kg (closed form):
    /// `u(rho) = c0^2 [ln(rho/rho0) + rho0/rho - 1]`, so that `du/drho = p/rho^2`; evaluated as
    /// `c0^2 [ln_1p(x) - x/(1 + x)]`, `x = rho/rho0 - 1`.
    fn internal_energy(&self, rho: T) -> T {
        let x = rho / self.rho0 - T::ONE;
        self.c2 * (x.ln_1p() - x / (T::ONE + x))
    }
}
