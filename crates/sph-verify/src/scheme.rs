//! The numerical choices that trade speed for accuracy, for the run-time-against-error runner
//! (`sph-verify pareto`, [`crate::pareto`]): precision, kernel, h/d, how often the density is
//! corrected, and explicit or implicit viscosity.

use serde::Serialize;
use sph_sim::core::{Real, Space, Vector};
use sph_sim::{DensityMode, ViscousIntegration};

pub use crate::throughput::Precision;

/// The kernel of a scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum KernelChoice {
    /// Wendland C2 (cheaper polynomial, more pairing-prone at large h/d).
    WendlandC2,
    /// Wendland C4 (the paper's; default).
    WendlandC4,
}

/// How often the continuity density is corrected by the MLS (CLS) re-initialisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum DensityCorrection {
    /// At each case's own interval (100 steps, the scheme default; 20 in `dam-break`).
    Periodic,
    /// Every step (one more neighbor pass per step).
    EveryStep,
}

/// One combination of the choices. The default is what the verification cases run: f64,
/// Wendland C4, h/d = 1.15, periodic density correction, explicit viscosity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Scheme {
    /// Precision of every particle quantity and sum.
    pub precision: Precision,
    /// Kernel.
    pub kernel: KernelChoice,
    /// Smoothing length over spacing h/d (1.15 the paper's; range [1, 3]).
    pub h_ratio: f64,
    /// Density correction interval.
    pub density: DensityCorrection,
    /// Backward-Euler viscosity ([`ViscousIntegration::implicit`]) instead of explicit.
    pub implicit_viscosity: bool,
}

impl Default for Scheme {
    fn default() -> Self {
        Self {
            precision: Precision::F64,
            kernel: KernelChoice::WendlandC4,
            h_ratio: 1.15,
            density: DensityCorrection::Periodic,
            implicit_viscosity: false,
        }
    }
}

impl Scheme {
    /// A short label, e.g. `f64-c4-h1.15-periodic-explicit`.
    pub fn label(&self) -> String {
        format!(
            "{}-{}-h{}-{}-{}",
            match self.precision {
                Precision::F32 => "f32",
                Precision::F64 => "f64",
            },
            match self.kernel {
                KernelChoice::WendlandC2 => "c2",
                KernelChoice::WendlandC4 => "c4",
            },
            self.h_ratio,
            match self.density {
                DensityCorrection::Periodic => "periodic",
                DensityCorrection::EveryStep => "every-step",
            },
            if self.implicit_viscosity { "implicit" } else { "explicit" }
        )
    }

    /// The density mode, with `interval` (steps) as the case's periodic interval.
    pub fn density_mode(&self, interval: u32) -> DensityMode {
        DensityMode::Continuity {
            reinit_every: match self.density {
                DensityCorrection::Periodic => interval,
                DensityCorrection::EveryStep => 1,
            },
        }
    }

    /// The viscous integration.
    pub fn viscous_integration(&self) -> ViscousIntegration {
        if self.implicit_viscosity { ViscousIntegration::implicit() } else { ViscousIntegration::Explicit }
    }

    /// Wall layers for this scheme's kernel support at spacing `d` (m).
    pub fn wall_layers(&self, d: f64) -> Result<usize, sph_sim::boundary::GeometryError> {
        sph_sim::boundary::sample::layers_for_support(2.0 * self.h_ratio * d, d)
    }
}

/// The 2D vector `(x, y)` (m or m/s) of any precision.
pub(crate) fn vec2<S: Space>(x: f64, y: f64) -> S::Vector {
    S::Vector::from_components([S::Real::from_f64(x), S::Real::from_f64(y), S::Real::ZERO])
}

/// Component `axis` of `v` as f64.
pub(crate) fn comp<S: Space>(v: S::Vector, axis: usize) -> f64 {
    v.to_components()[axis].to_f64()
}

/// Runs `$f::<S, K>($args)` for the precision and kernel of `$scheme` (2D).
macro_rules! dispatch_2d {
    ($scheme:expr, $f:ident ( $($arg:expr),* $(,)? )) => {{
        use sph_sim::core::D2;
        use sph_sim::kernels::{WendlandC2, WendlandC4};
        use $crate::scheme::{KernelChoice, Precision};
        match ($scheme.precision, $scheme.kernel) {
            (Precision::F64, KernelChoice::WendlandC4) => $f::<D2<f64>, WendlandC4<D2<f64>>>($($arg),*),
            (Precision::F64, KernelChoice::WendlandC2) => $f::<D2<f64>, WendlandC2<D2<f64>>>($($arg),*),
            (Precision::F32, KernelChoice::WendlandC4) => $f::<D2<f32>, WendlandC4<D2<f32>>>($($arg),*),
            (Precision::F32, KernelChoice::WendlandC2) => $f::<D2<f32>, WendlandC2<D2<f32>>>($($arg),*),
        }
    }};
}
pub(crate) use dispatch_2d;
