//! The lattice a model is calibrated on, and the across-a-plane pair sum of Kondo et al. (2007).

use sph_core::Space;

use crate::SurfaceTensionError;

/// The lattice a surface-tension model is calibrated on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Dimension, 2 or 3.
    pub dim: usize,
    /// Initial particle spacing `d`, m (the equilibrium pair distance `l0` of Kondo et al.).
    pub spacing: f64,
    /// Cut-off radius `r_e`, m (the kernel support `2h`).
    pub cutoff: f64,
    /// Rest density, kg/m^3 (kg/m^2 in 2D).
    pub rest_density: f64,
}

impl Calibration {
    /// A calibration in the dimension of `S` for spacing `d` (m), cut-off `r_e` (m; the kernel
    /// support `2h`, so `h = r_e / 2`) and rest density `rho0` (kg/m^3).
    ///
    /// Errors: [`SurfaceTensionError::InvalidLengths`] unless `0 < d < r_e`, both finite;
    /// [`SurfaceTensionError::InvalidDensity`] unless `rho0` is finite and positive.
    pub fn new<S: Space>(spacing: f64, cutoff: f64, rest_density: f64) -> Result<Self, SurfaceTensionError> {
        if !(spacing.is_finite() && cutoff.is_finite() && spacing > 0.0 && cutoff > spacing) {
            return Err(SurfaceTensionError::InvalidLengths { spacing, cutoff });
        }
        if !(rest_density.is_finite() && rest_density > 0.0) {
            return Err(SurfaceTensionError::InvalidDensity { density: rest_density });
        }
        Ok(Self { dim: S::DIM, spacing, cutoff, rest_density })
    }

    /// Smoothing length `h = r_e / 2`, m.
    pub fn smoothing_length(&self) -> f64 {
        0.5 * self.cutoff
    }

    /// Particle mass `rho0 d^D`, kg (kg/m in 2D).
    pub fn mass(&self) -> f64 {
        self.rest_density * self.spacing.powi(self.dim as i32)
    }

    /// `d^(D-1)`: the area (3D, m^2) or length (2D, m) of one lattice column's cross-section.
    pub fn column_area(&self) -> f64 {
        self.spacing.powi(self.dim as i32 - 1)
    }
}

/// `S_f = sum_{i in one column above the plane} sum_{j below the plane} f(|x_i - x_j|)` on the
/// square (2D) or cubic (3D) lattice of spacing `d` (m), the plane half-way between two layers,
/// pairs closer than `cutoff` (m) only (Kondo et al. 2007). With `f` a pair potential's binding
/// energy, `S_f / d^(D-1)` is the work per unit area that separates two half-spaces, i.e.
/// `2 sigma`.
pub fn column_pair_sum(dim: usize, spacing: f64, cutoff: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = (cutoff / spacing).ceil() as i64 + 1;
    let mut sum = 0.0;
    // i = (0, .., (k + 1/2) d) above, j = (a d, b d, -(l + 1/2) d) below.
    for k in 0..n {
        for l in 0..n {
            let dz = (k + l + 1) as f64 * spacing;
            if dz >= cutoff {
                continue;
            }
            let lateral: &mut dyn FnMut(f64) = &mut |r2: f64| {
                let r = (r2 + dz * dz).sqrt();
                if r < cutoff {
                    sum += f(r);
                }
            };
            for a in -n..=n {
                let x = a as f64 * spacing;
                if dim == 2 {
                    lateral(x * x);
                } else {
                    for b in -n..=n {
                        let y = b as f64 * spacing;
                        lateral(x * x + y * y);
                    }
                }
            }
        }
    }
    sum
}
