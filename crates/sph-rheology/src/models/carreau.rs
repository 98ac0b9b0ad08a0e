use sph_core::Real;

use crate::Rheology;
use crate::error::{RheologyError, non_negative, ordered, positive};

/// Carreau-Yasuda model (Carreau 1972; Yasuda, Armstrong & Cohen 1981, Rheol. Acta 20:163):
/// `eta = eta_inf + (eta0 - eta_inf) (1 + (lambda gdot)^a)^((n-1)/a)`; a = 2 is Carreau.
///
/// Parameters: `eta0` (Pa s, > 0), `eta_inf` (Pa s, in [0, eta0]), `lambda` time constant (s,
/// >= 0), `n` power index (in (0, 1] for shear thinning), `a` Yasuda exponent (> 0; 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarreauYasuda<T> {
    eta0: T,
    eta_inf: T,
    lambda: T,
    n: T,
    a: T,
}

impl<T: Real> CarreauYasuda<T> {
    /// The model; errors name the bad parameter.
    pub fn new(eta0: T, eta_inf: T, lambda: T, n: T, a: T) -> Result<Self, RheologyError> {
        positive("eta0", eta0.to_f64())?;
        non_negative("eta_inf", eta_inf.to_f64())?;
        ordered("eta_inf <= eta0", eta_inf.to_f64(), eta0.to_f64())?;
        non_negative("lambda", lambda.to_f64())?;
        positive("n", n.to_f64())?;
        ordered("n <= 1", n.to_f64(), 1.0)?;
        positive("a", a.to_f64())?;
        Ok(Self { eta0, eta_inf, lambda, n, a })
    }
}

impl<T: Real> Rheology<T> for CarreauYasuda<T> {
    #[inline]
    fn viscosity(&self, gdot: T) -> T {
        let x = (self.lambda * gdot).powf(self.a);
        let eta = self.eta_inf + (self.eta0 - self.eta_inf) * (T::ONE + x).powf((self.n - T::ONE) / self.a);
        // eta_inf = 0 with n < 1 tends to zero at infinite shear; keep it positive.
        eta.max(T::EPSILON * self.eta0)
    }
    fn max_viscosity(&self) -> T {
        self.eta0
    }
}
