//! The inter-particle potential of Kondo, Koshizuka, Suzuki & Takimoto (2007).

use sph_core::{NeighborList, Real, Space, Vector};
use sph_kernels::Kernel;

use crate::{
    Calibration, SurfaceContext, SurfaceLimits, SurfaceTension, SurfaceTensionError, check_sigma,
    column_pair_sum,
};

/// Kondo's shape function ("potential", m^3):
/// `E(r) = (1/3) (r - 1.5 d + 0.5 r_e) (r - r_e)^2` for `r < r_e`, 0 beyond, with
/// `dE/dr = (r - d)(r - r_e)`. `r`, `d` (equilibrium spacing) and `r_e` (cut-off) in m.
pub fn kondo_shape(r: f64, d: f64, cutoff: f64) -> f64 {
    if r < cutoff { (r - 1.5 * d + 0.5 * cutoff) * (r - cutoff) * (r - cutoff) / 3.0 } else { 0.0 }
}

/// `S_E`: [`kondo_shape`] summed over one lattice column across a plane
/// ([`column_pair_sum`]), m^3. At `r_e = 2.3 d`: `2.2037 d^3` (3D), `1.0373 d^3` (2D);
/// at `r_e = 3.1 d`: `26.458 d^3`, `9.697 d^3` (physics.md §A.3).
pub fn kondo_lattice_sum(dim: usize, spacing: f64, cutoff: f64) -> f64 {
    column_pair_sum(dim, spacing, cutoff, |r| kondo_shape(r, spacing, cutoff))
}

/// Surface tension by the inter-particle potential force of Kondo et al. (2007), as used by
/// Natsui et al. (2020), Eq. 6:
///
/// `F_ij = C delta_ij (r - d)(r - r_e) e_ij`, `e_ij = (x_i - x_j)/r`, for `0 < r < r_e`,
///
/// attractive for `d < r < r_e`, repulsive below `d`, zero at `d` and beyond `r_e`;
/// `a_i = sum_j F_ij / m_i` over fluid and wall particles. Calibration (Kondo 2007): separating
/// two half-spaces creates two surfaces, so `2 sigma d^(D-1) = C S_E` and
/// `C = 2 sigma d^(D-1) / S_E` ([`kondo_lattice_sum`]); `C` is in N/m^2 (3D) or N/m^3 (2D).
/// `delta_ij = 1` between fluid particles and the wall's Young factor `(1 + cos theta)/2`
/// ([`Wetting::young_factor`](sph_boundary::Wetting::young_factor)) between fluid and wall.
///
/// Pairwise antisymmetric: fluid-fluid forces conserve linear momentum to round-off.
/// The paper's slag (sigma = 0.5 N/m, d = 1 mm, r_e = 2.3 mm, 3D) gives C = 453.8 N/m^2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kondo {
    sigma: f64,
    calibrated: Option<Calibrated>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Calibrated {
    c: f64,
    lattice: Calibration,
}

impl Kondo {
    /// The model for surface tension `sigma` (N/m, finite, >= 0; the paper's slag 0.5).
    ///
    /// Errors: [`SurfaceTensionError::InvalidSigma`].
    pub fn new(sigma: f64) -> Result<Self, SurfaceTensionError> {
        Ok(Self { sigma: check_sigma(sigma)?, calibrated: None })
    }

    /// The calibrated coefficient `C` (N/m^2 in 3D, N/m^3 in 2D), `None` before calibration.
    pub fn coefficient(&self) -> Option<f64> {
        self.calibrated.map(|c| c.c)
    }

    /// The pair force magnitude along `e_ij` at distance `r` (m), N (N/m in 2D), for
    /// `delta_ij = 1`: negative attracts. Zero before calibration.
    pub fn pair_force(&self, r: f64) -> f64 {
        match self.calibrated {
            Some(c) if r > 0.0 && r < c.lattice.cutoff => {
                c.c * (r - c.lattice.spacing) * (r - c.lattice.cutoff)
            }
            _ => 0.0,
        }
    }
}

impl Kondo {
    /// One sweep over the fluid: for each particle `i`, the total pair force over C, `F_i / C`,
    /// and the virial over C, `sum_j x_ij . F_ij / C`, walls included with their Young factors,
    /// handed to `finish(i, out_i, F_i / C, virial / C)`. False before calibration.
    fn sweep<S: Space, O: Send>(
        &self,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [O],
        finish: impl Fn(usize, &mut O, S::Vector, S::Real) + Sync,
    ) -> bool {
        let Some(cal) = self.calibrated else { return false };
        let d = S::Real::from_f64(cal.lattice.spacing);
        let re = S::Real::from_f64(cal.lattice.cutoff);
        let factors: Vec<S::Real> =
            ctx.walls.iter().map(|w| S::Real::from_f64(w.wetting.young_factor())).collect();
        // F_ij / C and x_ij . F_ij / C = (r - d)(r - r_e) r.
        let pair = |x_ij: S::Vector| -> (S::Vector, S::Real) {
            let r2 = x_ij.length_squared();
            if r2 == S::Real::ZERO || r2 >= re * re {
                return (S::Vector::ZERO, S::Real::ZERO);
            }
            let r = r2.sqrt();
            let k = (r - d) * (r - re);
            (x_ij * (k / r), k * r)
        };
        ctx.par.for_each_mut(out, |i, o| {
            let x_i = ctx.pos[i];
            let (mut f, mut v) = (S::Vector::ZERO, S::Real::ZERO);
            for &j in ctx.neighbors.neighbors(i) {
                let (fp, vp) = pair(ctx.periodic.displacement(x_i, ctx.pos[j as usize]));
                f += fp;
                v += vp;
            }
            for (w, &delta) in ctx.walls.iter().zip(&factors) {
                if delta == S::Real::ZERO {
                    continue;
                }
                let (mut fw, mut vw) = (S::Vector::ZERO, S::Real::ZERO);
                for &j in w.neighbors.neighbors(i) {
                    let (fp, vp) = pair(ctx.periodic.displacement(x_i, w.pos[j as usize]));
                    fw += fp;
                    vw += vp;
                }
                f += fw * delta;
                v += vw * delta;
            }
            finish(i, o, f, v);
        });
        true
    }
}

impl<S: Space> SurfaceTension<S> for Kondo {
    fn name(&self) -> &'static str {
        "kondo"
    }

    fn sigma(&self) -> f64 {
        self.sigma
    }

    fn calibrate(&mut self, calibration: &Calibration) -> Result<(), SurfaceTensionError> {
        let s_e = kondo_lattice_sum(calibration.dim, calibration.spacing, calibration.cutoff);
        if s_e.is_nan() || s_e <= 0.0 {
            return Err(SurfaceTensionError::DegenerateLatticeSum { sum: s_e });
        }
        let c = 2.0 * self.sigma * calibration.column_area() / s_e;
        self.calibrated = Some(Calibrated { c, lattice: *calibration });
        Ok(())
    }

    fn accelerate<K: Kernel<S>>(&mut self, _kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [S::Vector]) {
        let c = S::Real::from_f64(self.coefficient().unwrap_or(0.0));
        self.sweep(ctx, acc, |i, a, f, _| *a += f * (c / ctx.mass[i]));
    }

    fn virial_pressure_into<K: Kernel<S>>(
        &mut self,
        _kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [S::Real],
    ) -> bool {
        let c = S::Real::from_f64(self.coefficient().unwrap_or(0.0));
        let half_over_dim = S::Real::from_f64(0.5 / S::DIM as f64);
        self.sweep(ctx, out, |i, p, _, v| *p = v * c * half_over_dim * ctx.density[i] / ctx.mass[i])
    }

    /// `U = -C sum_pairs delta_ij E(r_ij)` ([`kondo_shape`]; physics.md §B.10), fluid-fluid
    /// pairs once, fluid-wall pairs with their Young factors. Exact: the force is `-grad U`.
    fn potential_energy<K: Kernel<S>>(&mut self, _kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        let cal = self.calibrated?;
        let (d, re) = (cal.lattice.spacing, cal.lattice.cutoff);
        let factors: Vec<f64> = ctx.walls.iter().map(|w| w.wetting.young_factor()).collect();
        let shape = |x_ij: S::Vector| {
            let r = x_ij.length().to_f64();
            if r > 0.0 { kondo_shape(r, d, re) } else { 0.0 }
        };
        let sum = crate::sum_over_fluid(ctx, |i| {
            let x_i = ctx.pos[i];
            let mut e = 0.0;
            for &j in ctx.neighbors.neighbors(i) {
                e += 0.5 * shape(ctx.periodic.displacement(x_i, ctx.pos[j as usize]));
            }
            for (w, &delta) in ctx.walls.iter().zip(&factors) {
                if delta != 0.0 {
                    for &j in w.neighbors.neighbors(i) {
                        e += delta * shape(ctx.periodic.displacement(x_i, w.pos[j as usize]));
                    }
                }
            }
            e
        });
        Some(-cal.c * sum)
    }

    fn limits(&self) -> SurfaceLimits {
        match self.calibrated {
            Some(cal) => {
                let l = cal.lattice;
                let k = cal.c * (l.cutoff - l.spacing);
                SurfaceLimits::evaluate(self.sigma, l.smoothing_length(), l.rest_density, k, l.mass())
            }
            None => SurfaceLimits::NONE,
        }
    }
}
