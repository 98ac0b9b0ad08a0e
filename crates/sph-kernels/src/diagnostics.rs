//! Kernel diagnostics: the integral of a kernel by radial quadrature, and sums over a regular
//! lattice (the discretisation bias at a given h/d).

use sph_core::{Real, Space, Vector, lattice};

use crate::Kernel;

/// Kernel sums over the square (2D) or cubic (3D) lattice of spacing d around a bulk particle
/// (physics.md §A.1). Each equals 1 (or 2 for the Laplacian) in the continuum limit; the
/// deviation is the lattice bias at the kernel's h/d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeSums<T> {
    /// Plain density sum `sum_j V_j W_ij` with `V_j = d^D` (dimensionless). Natsui's h/d = 1.15
    /// gives 1.0226 (2D) and 1.0213 (3D) for Wendland C2: with plain summation density, set
    /// rho0 (or the mass) from this value.
    pub density_sum: T,
    /// Gradient consistency `sum_j V_j (x_j - x_i) dW/dx_i` (x component), exact value 1.
    pub gradient_consistency: T,
    /// Morris Laplacian of `f = y^2`, `2 sum_j V_j (f_i - f_j) (x_ij . grad_i W_ij) / r^2`,
    /// exact value 2 (no regulariser).
    pub morris_laplacian_y2: T,
    /// Number of lattice points inside the support, the particle itself included.
    pub neighbors: usize,
}

/// Evaluates [`LatticeSums`] for `kernel` on the lattice of spacing `spacing` (d, m, > 0).
pub fn lattice_sums<S: Space, K: Kernel<S>>(kernel: &K, spacing: S::Real) -> LatticeSums<S::Real> {
    let n = (kernel.support_radius() / spacing).to_f64().ceil() as usize + 1;
    let volume = spacing.powi(S::DIM as i32);
    let mut sums = LatticeSums {
        density_sum: S::Real::ZERO,
        gradient_consistency: S::Real::ZERO,
        morris_laplacian_y2: S::Real::ZERO,
        neighbors: 0,
    };
    for x_j in lattice::centred_block::<S>(n, spacing) {
        let r = x_j.length();
        if r >= kernel.support_radius() {
            continue;
        }
        sums.neighbors += 1;
        sums.density_sum += volume * kernel.w(r);
        let x_ij = -x_j;
        let grad = kernel.grad_w(x_ij);
        sums.gradient_consistency += volume * x_j[0] * grad[0];
        if r > S::Real::ZERO {
            let f_ij = -x_j[1] * x_j[1];
            sums.morris_laplacian_y2 += S::Real::TWO * volume * f_ij * x_ij.dot(grad) / (r * r);
        }
    }
    sums
}

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points.
const GL8: [(f64, f64); 8] = [
    (-0.9602898564975363, 0.1012285362903763),
    (-0.7966664774136267, 0.2223810344533745),
    (-0.5255324099163290, 0.3137066458778873),
    (-0.1834346424956498, 0.3626837833783620),
    (0.1834346424956498, 0.3626837833783620),
    (0.5255324099163290, 0.3137066458778873),
    (0.7966664774136267, 0.2223810344533745),
    (0.9602898564975363, 0.1012285362903763),
];

/// The integral of W over the plane (2D) or space (3D), dimensionless, by radial quadrature:
/// `2 pi int_0^2h W r dr` or `4 pi int_0^2h W r^2 dr`, composite 8-point Gauss-Legendre on
/// 16 panels (exact up to round-off for piecewise polynomials of degree <= 15 with breaks at
/// multiples of h/8). A normalised kernel gives 1.
pub fn radial_integral<S: Space, K: Kernel<S>>(kernel: &K) -> f64 {
    let r_max = kernel.support_radius().to_f64();
    let panels = 16;
    let width = r_max / f64::from(panels);
    let mut total = 0.0;
    for p in 0..panels {
        let a = f64::from(p) * width;
        for &(x, weight) in &GL8 {
            let r = a + 0.5 * width * (x + 1.0);
            let w = kernel.w(S::Real::from_f64(r)).to_f64();
            let shell = if S::DIM == 2 {
                2.0 * core::f64::consts::PI * r
            } else {
                4.0 * core::f64::consts::PI * r * r
            };
            total += 0.5 * width * weight * w * shell;
        }
    }
    total
}
