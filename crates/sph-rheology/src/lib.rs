//! # sph-rheology
//!
//! Apparent-viscosity models (physics.md §A.5) behind one small trait, [`Rheology`], and the
//! shear rate `gdot = sqrt(2 D:D)` from the SPH velocity gradient ([`shear_rate`]).
//!
//! Models: [`Newtonian`]; [`Cross`] (Cross 1965, general exponent m), which with
//! [`Cross::bingham`] stands in for a Bingham plastic through the Shao & Lo (2003) mapping as in
//! Natsui et al. (2020); [`BinghamPapanastasiou`]; [`HerschelBulkley`] (Papanastasiou
//! regularised); [`CarreauYasuda`]; [`PowerLaw`] (clipped); [`BiViscosity`]. Every model is
//! bounded: [`Rheology::max_viscosity`] is what the solver's viscous time-step limit uses.
//!
//! A model whose viscosity does not depend on the shear rate says so with
//! [`Rheology::CONSTANT`]` = true`; a solver then never computes a shear rate.
//!
//! [`pair_shear_rate`] is the shear rate of one pair of particles (the pair's mean gradient
//! scaled to the velocity difference the pair has), for a pair viscosity evaluated at the
//! pair's own rate: at a yield surface it reads the pair's finite-volume face rate where the
//! particles' own rates carry the sheared side's rate into the plug.
//!
//! ## Example: a model of your own
//!
//! ```
//! use sph_rheology::{Cross, Rheology};
//! /// Casson: sqrt(tau) = sqrt(tau_y) + sqrt(eta_c gdot), regularised at low shear.
//! #[derive(Clone, Copy, Debug)]
//! struct Casson { tau_y: f64, eta_c: f64, eta_max: f64 }
//! impl Rheology<f64> for Casson {
//!     fn viscosity(&self, gdot: f64) -> f64 {
//!         if gdot <= 0.0 { return self.eta_max; }
//!         let eta = ((self.tau_y / gdot).sqrt() + self.eta_c.sqrt()).powi(2);
//!         eta.min(self.eta_max)
//!     }
//!     fn max_viscosity(&self) -> f64 { self.eta_max }
//! }
//! let c = Casson { tau_y: 10.0, eta_c: 0.1, eta_max: 1e3 };
//! assert!((c.viscosity(100.0) - (0.1f64.sqrt() + 0.1f64.sqrt()).powi(2)).abs() < 1e-12);
//! // The paper's slag: eta_B = 0.1 Pa s, tau_B = 20 Pa, eta0 = 1000 eta_B.
//! let slag = Cross::<f64>::bingham(0.1, 20.0)?;
//! assert!((slag.viscosity(0.0) - 100.0).abs() < 1e-12);
//! # Ok::<(), sph_rheology::RheologyError>(())
//! ```

mod error;
mod models;
mod shear;

pub use error::RheologyError;
pub use models::{
    BiViscosity, BinghamPapanastasiou, CarreauYasuda, Cross, CrossMapping, HerschelBulkley, Newtonian,
    PowerLaw,
};
pub use shear::{
    PAIR_RATE_MAX_RATIO, PAIR_RATE_REGULARISER, pair_shear_rate, shear_rate, velocity_gradient_at,
};

use sph_core::Real;

/// An apparent-viscosity model `eta(gdot)`: dynamic viscosity (Pa s) as a function of the
/// shear rate `gdot = sqrt(2 D:D)` (1/s, >= 0).
///
/// Implementing a model is one `impl`: [`viscosity`](Self::viscosity) and
/// [`max_viscosity`](Self::max_viscosity). The solver evaluates it per particle in its inner
/// loop (generic, never `dyn`).
pub trait Rheology<T: Real>: Copy + Send + Sync + core::fmt::Debug {
    /// True when `viscosity` ignores the shear rate; a solver then skips the shear-rate sweep
    /// and allocates no shear-rate field. Default false.
    const CONSTANT: bool = false;
    /// Apparent viscosity at shear rate `gdot` (1/s, finite, >= 0), Pa s; finite and > 0.
    fn viscosity(&self, gdot: T) -> T;
    /// The largest viscosity the model can return, Pa s (e.g. eta0 for Cross): sets the viscous
    /// time-step limit `C h^2 rho / eta_max` (C about 0.14-0.16 for Wendland C4 at h/d = 1.15:
    /// `sph_sim::VISCOUS_SAFETY` times the viscous operator's stability bound).
    fn max_viscosity(&self) -> T;
}
