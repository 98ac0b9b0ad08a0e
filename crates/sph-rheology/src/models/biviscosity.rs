use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, non_negative, ordered, positive};

/// Bi-viscosity Bingham model (O'Donovan & Tanner 1984, J. Non-Newt. Fluid Mech. 15:75):
/// `eta = eta0` for `gdot < gdot_c = tau_B / (eta0 - eta_B)`, else `eta_B + tau_B / gdot`
/// (exact Bingham above the switch; continuous at it).
///
/// Parameters: `eta0` (Pa s, > eta_B), `eta_b` plastic viscosity (Pa s, > 0), `tau_b` yield
/// stress (Pa, >= 0; 0 gives Newtonian eta_B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiViscosity<T> {
    eta0: T,
    eta_b: T,
    tau_b: T,
}

impl<T: Real> BiViscosity<T> {
    /// The model; errors name the bad parameter.
    pub fn new(eta0: T, eta_b: T, tau_b: T) -> Result<Self, RheologyError> {
        positive("eta_B", eta_b.to_f64())?;
        positive("eta0", eta0.to_f64())?;
        ordered("eta_B <= eta0", eta_b.to_f64(), eta0.to_f64())?;
        non_negative("tau_B", tau_b.to_f64())?;
        Ok(Self { eta0, eta_b, tau_b })
    }
}

impl<T: Real> Rheology<T> for BiViscosity<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        if self.tau_b == T::ZERO {
            return self.eta_b;
        }
        // gdot < tau_B / (eta0 - eta_B)  <=>  gdot (eta0 - eta_B) < tau_B.
        if gdot * (self.eta0 - self.eta_b) < self.tau_b { self.eta0 } else { self.eta_b + self.tau_b / gdot }
    }
    fn max_viscosity(&self) -> T {
        if self.tau_b == T::ZERO { self.eta_b } else { self.eta0 }
    }
}
