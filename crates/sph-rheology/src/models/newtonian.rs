use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, positive};

/// Constant viscosity: `eta(gdot) = eta`. [`Rheology::CONSTANT`], so no shear rate is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Newtonian<T> {
    eta: T,
}

impl<T: Real> Newtonian<T> {
    /// Dynamic viscosity `eta`, Pa s (finite, > 0; water 1e-3, the paper's slag eta_B 0.1).
    pub fn new(eta: T) -> Result<Self, RheologyError> {
        positive("eta", eta.to_f64())?;
        Ok(Self { eta })
    }
    /// Zero viscosity (inviscid); a solver skips the viscous sum.
    pub fn inviscid() -> Self {
        Self { eta: T::ZERO }
    }
    /// The viscosity, Pa s.
    pub fn eta(&self) -> T {
        self.eta
    }
}

impl<T: Real> Rheology<T> for Newtonian<T> {
    const CONSTANT: bool = true;
    #[inline]
    fn viscosity(&self, _gdot: T) -> T {
        self.eta
    }
    fn max_viscosity(&self) -> T {
        self.eta
    }
}
