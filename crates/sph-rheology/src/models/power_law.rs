use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, ordered, positive};

/// Power-law (Ostwald-de Waele) fluid clipped to a range:
/// `eta = clamp(k gdot^(n-1), eta_min, eta_max)` (physics.md §A.5, §B.5).
///
/// Parameters: `k` consistency (Pa s^n, > 0), `n` flow index (> 0), `eta_min` and `eta_max`
/// (Pa s, 0 < eta_min <= eta_max).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw<T> {
    k: T,
    n: T,
    eta_min: T,
    eta_max: T,
}

impl<T: Real> PowerLaw<T> {
    /// The model; errors name the bad parameter.
    pub fn new(k: T, n: T, eta_min: T, eta_max: T) -> Result<Self, RheologyError> {
        positive("k", k.to_f64())?;
        positive("n", n.to_f64())?;
        positive("eta_min", eta_min.to_f64())?;
        positive("eta_max", eta_max.to_f64())?;
        ordered("eta_min <= eta_max", eta_min.to_f64(), eta_max.to_f64())?;
        Ok(Self { k, n, eta_min, eta_max })
    }
}

impl<T: Real> Rheology<T> for PowerLaw<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        let eta = if gdot > T::ZERO {
            self.k * gdot.powf(self.n - T::ONE)
        } else if self.n < T::ONE {
            self.eta_max
        } else if self.n > T::ONE {
            self.eta_min
        } else {
            self.k
        };
        eta.max(self.eta_min).min(self.eta_max)
    }
    fn max_viscosity(&self) -> T {
        self.eta_max
    }
}
