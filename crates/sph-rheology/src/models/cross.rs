use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, non_negative, ordered, positive};

/// How [`Cross::bingham`] maps a Bingham plastic (eta_B, tau_B) onto the Cross constant K.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CrossMapping {
    /// `K = (eta0 - eta_B) / tau_B` (default): for `K gdot >> 1` the Cross law tends to
    /// `eta_B + tau_B / gdot`, the Bingham law (physics.md §A.5; Shao & Lo 2003).
    #[default]
    Matched,
    /// `K = eta_B / tau_B`, as printed in Natsui et al. (2020); it acts like a yield stress of
    /// `(eta0/eta_B) tau_B` (1000x), so the B.4 channel's plug creeps 250x too slowly. For
    /// reproducing the paper only.
    PaperLiteral,
}

/// Cross (1965) model, J. Colloid Sci. 20:417:
/// `eta = eta_inf + (eta0 - eta_inf) / (1 + (K gdot)^m)` (Natsui et al. 2020, Eq. 8; m = 1 is
/// their Eq. 10). Bounded in `[eta_inf, eta0]`.
///
/// Parameters: `eta0` zero-shear viscosity (Pa s, > 0), `eta_inf` infinite-shear viscosity
/// (Pa s, in (0, eta0]), `k` time constant K (s, >= 0), `m` exponent (dimensionless, > 0;
/// the paper's 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cross<T> {
    eta0: T,
    eta_inf: T,
    k: T,
    m: T,
}

impl<T: Real> Cross<T> {
    /// The general Cross model; errors name the bad parameter.
    pub fn new(eta0: T, eta_inf: T, k: T, m: T) -> Result<Self, RheologyError> {
        positive("eta0", eta0.to_f64())?;
        positive("eta_inf", eta_inf.to_f64())?;
        ordered("eta_inf <= eta0", eta_inf.to_f64(), eta0.to_f64())?;
        non_negative("K", k.to_f64())?;
        positive("m", m.to_f64())?;
        Ok(Self { eta0, eta_inf, k, m })
    }

    /// A Bingham plastic (plastic viscosity `eta_b` Pa s > 0, yield stress `tau_b` Pa >= 0)
    /// as the Cross model with m = 1, `eta_inf = eta_b`, `eta0 = 1000 eta_b` and the matched
    /// K (the paper's setup). `tau_b = 0` is Newtonian with `eta_b`.
    pub fn bingham(eta_b: T, tau_b: T) -> Result<Self, RheologyError> {
        Self::bingham_with(eta_b, tau_b, T::from_f64(1000.0), CrossMapping::Matched)
    }

    /// [`Cross::bingham`] with the ratio `eta0 / eta_b` (>= 1; 1e2..1e5 in physics.md §C.2)
    /// and the K mapping chosen.
    pub fn bingham_with(eta_b: T, tau_b: T, ratio: T, mapping: CrossMapping) -> Result<Self, RheologyError> {
        positive("eta_B", eta_b.to_f64())?;
        non_negative("tau_B", tau_b.to_f64())?;
        positive("eta0/eta_B", ratio.to_f64())?;
        ordered("1 <= eta0/eta_B", 1.0, ratio.to_f64())?;
        if tau_b == T::ZERO {
            return Ok(Self { eta0: eta_b, eta_inf: eta_b, k: T::ZERO, m: T::ONE });
        }
        let eta0 = eta_b * ratio;
        let k = match mapping {
            CrossMapping::PaperLiteral => eta_b / tau_b,
            _ => (eta0 - eta_b) / tau_b,
        };
        Ok(Self { eta0, eta_inf: eta_b, k, m: T::ONE })
    }

    /// Zero-shear viscosity, Pa s.
    pub fn eta0(&self) -> T {
        self.eta0
    }
    /// Infinite-shear viscosity, Pa s.
    pub fn eta_inf(&self) -> T {
        self.eta_inf
    }
    /// K, s.
    pub fn k(&self) -> T {
        self.k
    }
    /// The exponent m.
    pub fn m(&self) -> T {
        self.m
    }
}

impl<T: Real> Rheology<T> for Cross<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        let kg = self.k * gdot;
        let x = if self.m == T::ONE { kg } else { kg.powf(self.m) };
        self.eta_inf + (self.eta0 - self.eta_inf) / (T::ONE + x)
    }
    fn max_viscosity(&self) -> T {
        self.eta0
    }
}
