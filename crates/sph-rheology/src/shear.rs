//! The SPH velocity gradient and the shear rate (physics.md §A.5, Eq. 9).

use sph_core::{Matrix, NeighborList, Real, Space, Vector};
use sph_kernels::{Kernel, Neighborhood};

/// The velocity gradient `(grad v)_ab = d v_a / d x_b` at target `i`, 1/s.
///
/// `G_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij` over every source set (fluid and walls, with
/// the walls' velocities); with `correction = Some(L_i)` (`L_i = M_i^-1` from
/// [`sph_kernels::gradient_correction_at`]) the result `G_i L_i^T` is exact for linear velocity
/// fields (Randles & Libersky 1996; Bonet & Lok 1999); with `None` it is the plain `G_i` of the
/// paper. `velocities[s][j]` is the velocity of source `j` of set `s`; `v_i` the target's.
pub fn velocity_gradient_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    v_i: S::Vector,
    velocities: &[&[S::Vector]],
    correction: Option<S::Matrix>,
) -> S::Matrix {
    let x_i = hood.targets[i];
    let mut g = S::Matrix::ZERO;
    for (src, vel) in hood.sources.iter().zip(velocities) {
        for &j in src.neighbors.neighbors(i) {
            let j = j as usize;
            let x_ij = hood.periodic.displacement(x_i, src.pos[j]);
            let vol = src.mass[j] / src.density[j];
            g = g + S::Matrix::outer(vel[j] - v_i, kernel.grad_w(x_ij)).scale(vol);
        }
    }
    match correction {
        // (G L^T)_ab = sum_c G_ac L_bc.
        Some(l) => {
            let mut cols = [[S::Real::ZERO; 3]; 3];
            for a in 0..S::DIM {
                for b in 0..S::DIM {
                    let mut s = S::Real::ZERO;
                    for c in 0..S::DIM {
                        s += g.entry(a, c) * l.entry(b, c);
                    }
                    cols[b][a] = s;
                }
            }
            let col = |b: usize| S::Vector::from_components(cols[b]);
            let mut out = S::Matrix::ZERO;
            for b in 0..S::DIM {
                let mut e = [S::Real::ZERO; 3];
                e[b] = S::Real::ONE;
                out = out + S::Matrix::outer(col(b), S::Vector::from_components(e));
            }
            out
        }
        None => g,
    }
}

/// The shear rate `gdot = sqrt(2 D:D)`, `D = (grad v + grad v^T) / 2` (Natsui et al. 2020,
/// Eq. 9), 1/s: in 2D `gdot^2 = 2 (u_x^2 + v_y^2) + (u_y + v_x)^2`. Zero for a rigid rotation;
/// `S` for simple shear `v = (S y, 0)`; `2a` for `v = (a x, -a y)`.
pub fn shear_rate<M: Matrix>(grad: &M, dim: usize) -> M::Real {
    let mut sum = M::Real::ZERO;
    for a in 0..dim {
        for b in 0..dim {
            let d = (grad.entry(a, b) + grad.entry(b, a)) * M::Real::HALF;
            sum += d * d;
        }
    }
    (sum * M::Real::TWO).sqrt()
}

/// Relative regulariser `epsilon` of [`pair_shear_rate`]: `lambda^2 = (epsilon |L_ij|_F r)^2`
/// keeps the ratio finite for a pair along which the mean gradient predicts no velocity
/// change (a pair aligned with the streamlines of a shear flow), where it tends to 1.
pub const PAIR_RATE_REGULARISER: f64 = 1e-3;

/// Upper bound of the ratio `alpha_ij` of [`pair_shear_rate`]: a pair reads at most twice
/// the shear rate of its mean gradient.
pub const PAIR_RATE_MAX_RATIO: f64 = 2.0;

/// The shear rate of the pair `i`, `j` (1/s): the shear rate of the pair's mean velocity
/// gradient, scaled by how much of the velocity difference that gradient predicts the pair
/// actually has,
///
/// `gdot_ij = alpha_ij gdot(L_ij)`, `L_ij = (L_i + L_j) / 2`, `p = L_ij x_ij`,
/// `alpha_ij = min((|v_ij . p| + lambda^2) / (|p|^2 + lambda^2), 2)`,
/// `lambda^2 = (1e-3 |L_ij|_F |x_ij|)^2`
///
/// with `L_i` the (corrected) velocity gradient of [`velocity_gradient_at`] (1/s),
/// `x_ij = x_i - x_j` (m) and `v_ij = v_i - v_j` (m/s). For a linear velocity field
/// `v_ij = L x_ij`, so `alpha_ij = 1` and the pair reads the field's shear rate; for a rigid
/// rotation it reads zero like [`shear_rate`]. Where the gradient has a kink inside the pair,
/// as at the yield surface of a Bingham plug, the two-point difference `v_ij` is what the
/// pair's flux sees: in the shear flow `v = (u(y), 0)` the pair reads
/// `|u_i - u_j| / |y_i - y_j|`, its own finite-volume face rate, whatever its orientation,
/// where the mean of the two particles' gradients (and any mean of their viscosities)
/// carries the sheared side's rate half a spacing into the plug (docs/verification.md,
/// `bingham-poiseuille`). The viscous sum then takes the model's viscosity at this rate
/// (`ViscosityMean::PairRate` in `sph-sim`). `dim` is the space dimension (2 or 3).
pub fn pair_shear_rate<M: Matrix>(l_i: &M, l_j: &M, v_ij: M::Vector, x_ij: M::Vector, dim: usize) -> M::Real {
    let l = (*l_i + *l_j).scale(M::Real::HALF);
    let rate = shear_rate(&l, dim);
    if rate == M::Real::ZERO {
        return rate;
    }
    let p = l * x_ij;
    let lambda = M::Real::from_f64(PAIR_RATE_REGULARISER) * l.frobenius_norm();
    let lambda2 = lambda * lambda * x_ij.length_squared();
    let denominator = p.length_squared() + lambda2;
    if denominator.partial_cmp(&M::Real::ZERO) != Some(core::cmp::Ordering::Greater) {
        // A pair at zero distance (no force) or a non-finite gradient (reported by the step).
        return rate;
    }
    let alpha = (v_ij.dot(p).abs() + lambda2) / denominator;
    rate * alpha.min(M::Real::from_f64(PAIR_RATE_MAX_RATIO))
}
