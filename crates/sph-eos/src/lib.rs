//! # sph-eos
//!
//! Equations of state for weakly compressible SPH, behind one trait, [`EquationOfState`]:
//! pressure from density, its inverse, and the sound speed (physics.md §A.4).
//!
//! - [`Tait`]: `p = B [(rho/rho0)^gamma - 1]`, `B = c0^2 rho0 / gamma`, gamma = 7 by default
//!   (Natsui et al. 2020, Eq. 4; Monaghan 1994; Batchelor 1967).
//! - [`Linear`]: `p = c0^2 (rho - rho0)`.
//!
//! Parameters are validated at construction ([`EosError`] names the bad value). Densities are
//! in kg/m^3 (kg/m^2 in 2D), pressures in Pa (N/m in 2D), sound speeds in m/s; the formulas are
//! the same in both dimensions.
//!
//! Choosing c0: physics.md §A.4 recommends `c0 >= 10 v_max` (density variation <= 1 %) and the
//! Morris et al. (1997) viscous and body-force conditions; for the slag case 40-50 m/s.
//!
//! ## Example
//!
//! ```
//! use sph_eos::{EquationOfState, Tait};
//! let eos = Tait::<f64>::new(2600.0, 40.0)?; // slag, rho0 = 2600 kg/m^3, c0 = 40 m/s
//! assert_eq!(eos.pressure(2600.0), 0.0);
//! let rho = eos.density(1.0e4)?; // density that carries 10 kPa
//! assert!((eos.pressure(rho) - 1.0e4).abs() < 1e-7);
//! # Ok::<(), sph_eos::EosError>(())
//! ```

mod linear;
mod tait;

pub use linear::Linear;
pub use tait::Tait;

use sph_core::Real;

/// Errors constructing or inverting an equation of state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EosError {
    /// The reference density is zero, negative or not finite.
    #[error("reference density {rho0} kg/m^3 must be finite and positive")]
    ReferenceDensityNotPositive {
        /// The offending value, kg/m^3.
        rho0: f64,
    },
    /// The reference sound speed is zero, negative or not finite.
    #[error("sound speed {c0} m/s must be finite and positive")]
    SoundSpeedNotPositive {
        /// The offending value, m/s.
        c0: f64,
    },
    /// The Tait exponent is below 1 or not finite.
    #[error("tait exponent {gamma} must be finite and at least 1")]
    ExponentOutOfRange {
        /// The offending value.
        gamma: f64,
    },
    /// No positive density carries this pressure (`p <= -B` for Tait, `p <= -c0^2 rho0` for
    /// the linear law), or the pressure is not finite.
    #[error("no positive density gives pressure {pressure} Pa (lowest reachable: above {min} Pa)")]
    PressureOutOfRange {
        /// The requested pressure, Pa.
        pressure: f64,
        /// The infimum of reachable pressures, Pa.
        min: f64,
    },
}

/// A barotropic equation of state `p(rho)` for weakly compressible SPH.
pub trait EquationOfState<T: Real>: Copy + Send + Sync + core::fmt::Debug {
    /// Reference density rho0 (zero pressure), kg/m^3.
    fn reference_density(&self) -> T;
    /// Sound speed at the reference density, c0, m/s.
    fn reference_sound_speed(&self) -> T;
    /// Pressure at density `rho` (kg/m^3), Pa.
    fn pressure(&self, rho: T) -> T;
    /// Density (kg/m^3) that carries pressure `p` (Pa): the inverse of
    /// [`EquationOfState::pressure`].
    fn density(&self, p: T) -> Result<T, EosError>;
    /// Sound speed `sqrt(dp/drho)` at density `rho`, m/s.
    fn sound_speed(&self, rho: T) -> T;
    /// Specific internal energy relative to the reference state, J/kg:
    /// `u(rho) = int_{rho0}^{rho} p(s) / s^2 ds`, so that `du/drho = p/rho^2` and the work of
    /// the pressure forces reappears as `sum_i m_i u(rho_i)` in an energy audit (physics.md
    /// §A.4, §B.10). Non-negative for a pressure that has the sign of `rho - rho0`.
    ///
    /// The default integrates by 8-point Gauss-Legendre quadrature, which is exact for a
    /// polynomial integrand of degree 15 and, for the Tait law (gamma = 7), within 1e-14
    /// relative of the closed form for `|rho/rho0 - 1| <= 0.2`; [`Tait`] and [`Linear`]
    /// override it with their closed forms.
    fn internal_energy(&self, rho: T) -> T {
        gauss_legendre_internal_energy(self, rho)
    }
}

/// `int_{rho0}^{rho} p(s)/s^2 ds` by 8-point Gauss-Legendre quadrature (the default of
/// [`EquationOfState::internal_energy`]), J/kg.
pub fn gauss_legendre_internal_energy<T: Real, E: EquationOfState<T>>(eos: &E, rho: T) -> T {
    // Nodes and weights on [-1, 1] (Abramowitz & Stegun 25.4.30), symmetric pairs.
    const NODES: [(f64, f64); 4] = [
        (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
        (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
        (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
        (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    ];
    let rho0 = eos.reference_density();
    let half = (rho - rho0) * T::HALF;
    let mid = (rho + rho0) * T::HALF;
    let f = |s: T| eos.pressure(s) / (s * s);
    let mut sum = T::ZERO;
    for (x, w) in NODES {
        let dx = half * T::from_f64(x);
        sum += T::from_f64(w) * (f(mid - dx) + f(mid + dx));
    }
    sum * half
}

/// An equation of state that can be built from its reference density and sound speed alone,
/// so that a solver's builder can construct it from those two numbers.
///
/// [`Tait`] (gamma = 7) and [`Linear`] implement it.
pub trait FromReference<T: Real>: EquationOfState<T> + Sized {
    /// The equation of state with reference density `rho0` (kg/m^3, finite and > 0) and
    /// reference sound speed `c0` (m/s, finite and > 0).
    fn from_reference(rho0: T, c0: T) -> Result<Self, EosError>;
}

impl<T: Real> FromReference<T> for Tait<T> {
    fn from_reference(rho0: T, c0: T) -> Result<Self, EosError> {
        Self::new(rho0, c0)
    }
}

impl<T: Real> FromReference<T> for Linear<T> {
    fn from_reference(rho0: T, c0: T) -> Result<Self, EosError> {
        Self::new(rho0, c0)
    }
}

fn check_common(rho0: f64, c0: f64) -> Result<(), EosError> {
    if !(rho0.is_finite() && rho0 > 0.0) {
        return Err(EosError::ReferenceDensityNotPositive { rho0 });
    }
    if !(c0.is_finite() && c0 > 0.0) {
        return Err(EosError::SoundSpeedNotPositive { c0 });
    }
    Ok(())
}
