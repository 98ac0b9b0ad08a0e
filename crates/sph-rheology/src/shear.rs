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
