use sph_core::Real;

use super::papanastasiou::regularised_inverse;
use crate::Rheology;
use crate::error::{RheologyError, non_negative, positive};

/// Herschel & Bulkley (1926) fluid, `tau = tau_y + k gdot^n`, Papanastasiou-regularised and
/// capped: `eta = min(k gdot^(n-1) + tau_y (1 - exp(-M gdot))/gdot, eta_max)`.
///
/// Parameters: `k` consistency (Pa s^n, > 0), `n` flow index (> 0; < 1 shear thinning),
/// `tau_y` yield stress (Pa, >= 0), `m_reg` regularisation time M (s, > 0), `eta_max` cap
/// (Pa s, > 0; needed for n < 1, where `k gdot^(n-1)` diverges at rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HerschelBulkley<T> {
    k: T,
    n: T,
    tau_y: T,
    m_reg: T,
    eta_max: T,
}

impl<T: Real> HerschelBulkley<T> {
    /// The model; errors name the bad parameter.
    pub fn new(k: T, n: T, tau_y: T, m_reg: T, eta_max: T) -> Result<Self, RheologyError> {
        positive("k", k.to_f64())?;
        positive("n", n.to_f64())?;
        non_negative("tau_y", tau_y.to_f64())?;
        positive("M", m_reg.to_f64())?;
        positive("eta_max", eta_max.to_f64())?;
        Ok(Self { k, n, tau_y, m_reg, eta_max })
    }
}

impl<T: Real> Rheology<T> for HerschelBulkley<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        let power = if gdot > T::ZERO { self.k * gdot.powf(self.n - T::ONE) } else { T::MAX };
        let eta = power + self.tau_y * regularised_inverse(self.m_reg, gdot);
        eta.min(self.eta_max)
    }
    fn max_viscosity(&self) -> T {
        self.eta_max
    }
}
