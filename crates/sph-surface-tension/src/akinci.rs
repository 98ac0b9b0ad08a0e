//! Cohesion, curvature and adhesion after Akinci, Akinci & Teschner (2013).

use sph_core::{NeighborList, Real, Space, Vector};
use sph_kernels::Kernel;

use crate::{
    Calibration, SurfaceContext, SurfaceLimits, SurfaceTension, SurfaceTensionError, check_sigma,
    column_pair_sum,
};

/// Akinci's cohesion spline in `q = r / r_e`, scaled to peak at 1:
/// `64 (1 - q)^3 q^3` for `1/2 < q <= 1`, `64 [2 (1 - q)^3 q^3 - 1/64]` for `0 < q <= 1/2`,
/// 0 otherwise (Akinci et al. 2013, Eq. 2, without its normalisation constant, which the
/// calibration absorbs). Positive attracts; negative (below `q = 0.27`) repels.
pub fn akinci_cohesion_shape(q: f64) -> f64 {
    if q <= 0.0 || q > 1.0 {
        0.0
    } else {
        let c = (1.0 - q).powi(3) * q.powi(3);
        if q > 0.5 { 64.0 * c } else { 64.0 * (2.0 * c - 1.0 / 64.0) }
    }
}

/// Akinci's adhesion spline in `q = r / r_e`: `(-4 q^2 + 6 q - 2)^(1/4)` for `1/2 < q <= 1`,
/// 0 otherwise (Akinci et al. 2013, Eq. 7, without its normalisation constant); peaks at
/// `2^(-1/2)` at `q = 3/4`. Attractive only.
pub fn akinci_adhesion_shape(q: f64) -> f64 {
    if q <= 0.5 || q > 1.0 { 0.0 } else { (-4.0 * q * q + 6.0 * q - 2.0).max(0.0).powf(0.25) }
}

/// `int_q^1 c(t) dt` of [`akinci_cohesion_shape`] (closed form).
fn cohesion_binding(q: f64) -> f64 {
    // P(t) = int (1 - t)^3 t^3 dt = t^4/4 - 3 t^5/5 + t^6/2 - t^7/7.
    let p = |t: f64| t.powi(4) / 4.0 - 3.0 * t.powi(5) / 5.0 + t.powi(6) / 2.0 - t.powi(7) / 7.0;
    if q >= 1.0 {
        0.0
    } else if q > 0.5 {
        64.0 * (p(1.0) - p(q))
    } else {
        64.0 * (p(1.0) - p(0.5) + 2.0 * (p(0.5) - p(q)) - (0.5 - q) / 64.0)
    }
}

/// `int_q^1 a(t) dt` of [`akinci_adhesion_shape`]. With `u = 4t - 3 = sin theta`,
/// `a = 2^(-1/2) (1 - u^2)^(1/4)` and the integral is `2^(-1/2)/4 int_theta0^(pi/2)
/// cos^(3/2) theta d theta`; the endpoint behaviour `(pi/2 - theta)^(3/2)` is removed by
/// `pi/2 - theta = s^2` (integrand `2 s sin(s^2)^(3/2)`, smooth) and Simpson's rule with 128
/// intervals then gives about 1e-10 relative; `theta0 < 0` folds onto `theta0 > 0` by
/// symmetry.
fn adhesion_binding(q: f64) -> f64 {
    use core::f64::consts::FRAC_PI_2;
    let a = q.max(0.5);
    if a >= 1.0 {
        return 0.0;
    }
    // int_theta0^(pi/2) cos^(3/2) for theta0 in [0, pi/2].
    let upper = |theta0: f64| {
        let s0 = (FRAC_PI_2 - theta0).max(0.0).sqrt();
        let f = |s: f64| 2.0 * s * (s * s).sin().max(0.0).powf(1.5);
        let n = 128;
        let h = s0 / n as f64;
        let mut sum = f(0.0) + f(s0);
        for k in 1..n {
            sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
        }
        sum * h / 3.0
    };
    let theta0 = (4.0 * a - 3.0).clamp(-1.0, 1.0).asin();
    let full = if theta0 >= 0.0 { upper(theta0) } else { 2.0 * upper(0.0) - upper(-theta0) };
    core::f64::consts::FRAC_1_SQRT_2 / 4.0 * full
}

/// Surface tension after Akinci, Akinci & Teschner (2013), ACM TOG 32(6):182, with the
/// coefficients calibrated from sigma by the lattice-energy argument of Kondo et al. (2007).
///
/// Per pair (`q = r / r_e`, `e_ij = (x_i - x_j)/r`, `K_ij = 2 rho0 / (rho_i + rho_j)`):
///
/// - cohesion `F_ij = -gamma K_ij c(q) / r_e e_ij` ([`akinci_cohesion_shape`]);
/// - curvature `F_ij = -w gamma K_ij (n_i - n_j) / r_e`, with the normal
///   `n_i = r_e sum_j V_j grad_i W_ij` (dimensionless, pointing into the liquid, `|n| ~ 1` at a
///   surface, 0 inside) and the weight `w` ([`Akinci::with_curvature_weight`], default 0.1);
/// - adhesion to a wall particle `b`: `F_ib = -beta a(q) / r_e e_ib`
///   ([`akinci_adhesion_shape`]).
///
/// `a_i = sum F / m_i`. `gamma` (J in 3D, J/m in 2D) makes the cohesion binding energy across a
/// plane equal `2 sigma` per unit area: `gamma = 2 sigma d^(D-1) / S_c`, `S_c` the column sum
/// ([`column_pair_sum`]) of `int_r^{r_e} c / r_e`. `beta = delta_fs beta_1`, with `beta_1` making
/// a fully wetting wall (`delta_fs = 1`) bind like the liquid itself and `delta_fs` the wall's
/// Young factor `(1 + cos theta)/2`. The original scales the cohesion by particle masses and a
/// kernel normalisation (so its weight against the curvature term depends on the unit system);
/// here both are absorbed into `gamma` and the curvature term has the explicit weight `w`.
/// Cohesion and curvature are pairwise antisymmetric (momentum conserving).
///
/// Measured (2D square drop, R/d = 10, c = 20 m/s, h/d = 1.15): without the curvature term the
/// cohesion alone freezes the square (particles lock at the spline's peak near `r = d`); with
/// `w = 1` or `0.3` the explicit scheme blows up within 0.01 s; `w = 0.1` rounds the drop and
/// stays stable. Pointing the normals out of the liquid instead expels surface particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Akinci {
    sigma: f64,
    curvature_weight: f64,
    calibrated: Option<(f64, f64, Calibration)>,
}

impl Akinci {
    /// The model for surface tension `sigma` (N/m, finite, >= 0).
    ///
    /// Errors: [`SurfaceTensionError::InvalidSigma`].
    pub fn new(sigma: f64) -> Result<Self, SurfaceTensionError> {
        Ok(Self { sigma: check_sigma(sigma)?, curvature_weight: 0.1, calibrated: None })
    }

    /// Sets the curvature term's weight `w` (dimensionless, finite, >= 0; default 0.1; see the
    /// type's docs for what larger values do).
    ///
    /// Errors: [`SurfaceTensionError::InvalidWeight`].
    pub fn with_curvature_weight(mut self, w: f64) -> Result<Self, SurfaceTensionError> {
        if !(w.is_finite() && w >= 0.0) {
            return Err(SurfaceTensionError::InvalidWeight { weight: w });
        }
        self.curvature_weight = w;
        Ok(self)
    }

    /// The calibrated `(gamma, beta_1)`: cohesion (J, J/m in 2D) and full-wetting adhesion
    /// coefficients; `None` before calibration.
    pub fn coefficients(&self) -> Option<(f64, f64)> {
        self.calibrated.map(|(g, b, _)| (g, b))
    }
}

impl Akinci {
    /// One sweep over the fluid: for each particle `i`, the total pair force `F_i` (N) and the
    /// virial `sum_j x_ij . F_ij` (J), handed to `finish(i, out_i, F_i, virial)`. False before
    /// calibration.
    fn sweep<S: Space, K: Kernel<S>, O: Send>(
        &self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [O],
        finish: impl Fn(usize, &mut O, S::Vector, S::Real) + Sync,
    ) -> bool {
        let Some((gamma, beta1, cal)) = self.calibrated else { return false };
        let n = ctx.pos.len();
        let re = S::Real::from_f64(cal.cutoff);
        let rho0 = S::Real::from_f64(cal.rest_density);
        // Normals n_i = r_e sum_j V_j grad_i W_ij (pointing into the liquid).
        let mut normals = vec![S::Vector::ZERO; n];
        ctx.par.for_each_mut(&mut normals, |i, out| {
            let x_i = ctx.pos[i];
            let mut s = S::Vector::ZERO;
            for &j in ctx.neighbors.neighbors(i) {
                let j = j as usize;
                let x_ij = ctx.periodic.displacement(x_i, ctx.pos[j]);
                let r = x_ij.length();
                if r > S::Real::ZERO {
                    s += x_ij * (kernel.grad_factor(r) * ctx.mass[j] / ctx.density[j]);
                }
            }
            *out = s * re;
        });
        let g = S::Real::from_f64(gamma) / re;
        let w = S::Real::from_f64(self.curvature_weight);
        let betas: Vec<S::Real> =
            ctx.walls.iter().map(|w| S::Real::from_f64(beta1 * w.wetting.young_factor()) / re).collect();
        let normals = &normals;
        ctx.par.for_each_mut(out, |i, o| {
            let x_i = ctx.pos[i];
            let n_i = normals[i];
            let mut f = S::Vector::ZERO;
            let mut virial = S::Real::ZERO;
            for &j in ctx.neighbors.neighbors(i) {
                let j = j as usize;
                let x_ij = ctx.periodic.displacement(x_i, ctx.pos[j]);
                let r = x_ij.length();
                if r == S::Real::ZERO || r > re {
                    continue;
                }
                let k_ij = S::Real::TWO * rho0 / (ctx.density[i] + ctx.density[j]);
                let c = S::Real::from_f64(akinci_cohesion_shape((r / re).to_f64()));
                let f_ij = (x_ij * (c / r) + (n_i - normals[j]) * w) * (-g * k_ij);
                f += f_ij;
                virial += x_ij.dot(f_ij);
            }
            for (wall, &beta) in ctx.walls.iter().zip(&betas) {
                if beta == S::Real::ZERO {
                    continue;
                }
                for &j in wall.neighbors.neighbors(i) {
                    let x_ij = ctx.periodic.displacement(x_i, wall.pos[j as usize]);
                    let r = x_ij.length();
                    if r == S::Real::ZERO || r > re {
                        continue;
                    }
                    let a_s = S::Real::from_f64(akinci_adhesion_shape((r / re).to_f64()));
                    let f_ij = x_ij * (-beta * a_s / r);
                    f += f_ij;
                    virial += x_ij.dot(f_ij);
                }
            }
            finish(i, o, f, virial);
        });
        true
    }
}

impl<S: Space> SurfaceTension<S> for Akinci {
    fn name(&self) -> &'static str {
        "akinci"
    }

    fn sigma(&self) -> f64 {
        self.sigma
    }

    fn calibrate(&mut self, cal: &Calibration) -> Result<(), SurfaceTensionError> {
        let re = cal.cutoff;
        let s_c = column_pair_sum(cal.dim, cal.spacing, re, |r| cohesion_binding(r / re));
        let s_a = column_pair_sum(cal.dim, cal.spacing, re, |r| adhesion_binding(r / re));
        for sum in [s_c, s_a] {
            if sum.is_nan() || sum <= 0.0 {
                return Err(SurfaceTensionError::DegenerateLatticeSum { sum });
            }
        }
        let gamma = 2.0 * self.sigma * cal.column_area() / s_c;
        self.calibrated = Some((gamma, gamma * s_c / s_a, *cal));
        Ok(())
    }

    fn accelerate<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [S::Vector]) {
        self.sweep(kernel, ctx, acc, |i, a, f, _| *a += f / ctx.mass[i]);
    }

    fn virial_pressure_into<K: Kernel<S>>(
        &mut self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [S::Real],
    ) -> bool {
        let half_over_dim = S::Real::from_f64(0.5 / S::DIM as f64);
        self.sweep(kernel, ctx, out, |i, p, _, v| *p = v * half_over_dim * ctx.density[i] / ctx.mass[i])
    }

    /// The cohesion's and adhesion's potential at the current densities (physics.md §B.10):
    /// `U = -sum_pairs gamma K_ij int_q^1 c(t) dt - sum_(fluid, wall) beta int_q^1 a(t) dt`,
    /// so that each of those forces is `-grad U` while the densities are held fixed. Not in
    /// `U`: the curvature term, which depends on the normals rather than on the distance and
    /// has no pair potential, and the work done through the density factor `K_ij` as densities
    /// change; an energy audit of this model therefore does not close to round-off.
    fn potential_energy<K: Kernel<S>>(&mut self, _kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        let (gamma, beta1, cal) = self.calibrated?;
        let re = cal.cutoff;
        let rho0 = cal.rest_density;
        let betas: Vec<f64> = ctx.walls.iter().map(|w| beta1 * w.wetting.young_factor()).collect();
        let q_of = |x_ij: S::Vector| x_ij.length().to_f64() / re;
        let sum = crate::sum_over_fluid(ctx, |i| {
            let x_i = ctx.pos[i];
            let rho_i = ctx.density[i].to_f64();
            let mut e = 0.0;
            for &j in ctx.neighbors.neighbors(i) {
                let j = j as usize;
                let q = q_of(ctx.periodic.displacement(x_i, ctx.pos[j]));
                if q > 0.0 && q <= 1.0 {
                    let k_ij = 2.0 * rho0 / (rho_i + ctx.density[j].to_f64());
                    e -= 0.5 * gamma * k_ij * cohesion_binding(q);
                }
            }
            for (w, &beta) in ctx.walls.iter().zip(&betas) {
                if beta != 0.0 {
                    for &j in w.neighbors.neighbors(i) {
                        let q = q_of(ctx.periodic.displacement(x_i, w.pos[j as usize]));
                        if q > 0.0 && q <= 1.0 {
                            e -= beta * adhesion_binding(q);
                        }
                    }
                }
            }
            e
        });
        Some(sum)
    }

    fn limits(&self) -> SurfaceLimits {
        match self.calibrated {
            Some((gamma, _, cal)) => {
                // Stiffness |dF/dr| at r = d by a central difference of the cohesion force.
                let (re, d) = (cal.cutoff, cal.spacing);
                let dq = 1e-4;
                let q = d / re;
                let slope = (akinci_cohesion_shape(q + dq) - akinci_cohesion_shape(q - dq)) / (2.0 * dq);
                let k = gamma * slope.abs() / (re * re);
                SurfaceLimits::evaluate(self.sigma, cal.smoothing_length(), cal.rest_density, k, cal.mass())
            }
            None => SurfaceLimits::NONE,
        }
    }
}
