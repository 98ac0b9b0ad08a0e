use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, non_negative, positive};

/// Bingham plastic regularised by Papanastasiou (1987), J. Rheol. 31:385:
/// `eta = eta_B + tau_B (1 - exp(-M gdot)) / gdot`, `eta(0) = eta_B + M tau_B`.
///
/// Parameters: `eta_b` plastic viscosity (Pa s, > 0), `tau_b` yield stress (Pa, >= 0),
/// `m_reg` regularisation time M (s, > 0; comparable to the Cross K ~ eta0/tau_B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinghamPapanastasiou<T> {
    eta_b: T,
    tau_b: T,
    m_reg: T,
}

impl<T: Real> BinghamPapanastasiou<T> {
    /// The model; errors name the bad parameter.
    pub fn new(eta_b: T, tau_b: T, m_reg: T) -> Result<Self, RheologyError> {
        positive("eta_B", eta_b.to_f64())?;
        non_negative("tau_B", tau_b.to_f64())?;
        positive("M", m_reg.to_f64())?;
        Ok(Self { eta_b, tau_b, m_reg })
    }
}

/// `(1 - exp(-M gdot)) / gdot`, continuous at gdot = 0 (value M).
#[inline]
pub(crate) fn regularised_inverse<T: Real>(m_reg: T, gdot: T) -> T {
    let x = m_reg * gdot;
    if x < T::from_f64(1e-8) {
        // Series 1 - x/2: relative error below 1e-16.
        m_reg * (T::ONE - x * T::HALF)
    } else {
        (T::ONE - (-x).exp()) / gdot
    }
}

impl<T: Real> Rheology<T> for BinghamPapanastasiou<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        self.eta_b + self.tau_b * regularised_inverse(self.m_reg, gdot)
    }
    fn max_viscosity(&self) -> T {
        self.eta_b + self.m_reg * self.tau_b
    }
}
