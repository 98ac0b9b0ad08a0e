//! The wall-state extrapolation of Adami, Hu & Adams (2012).

use sph_core::{Csr, NeighborList, Par, Periodicity, Real, Space, Vector};
use sph_kernels::Kernel;

/// The fluid that surrounds a wall set, as seen from the wall particles.
#[derive(Clone, Copy, Debug)]
pub struct FluidView<'a, S: Space> {
    /// Fluid positions, m.
    pub pos: &'a [S::Vector],
    /// Fluid velocities, m/s.
    pub vel: &'a [S::Vector],
    /// Fluid densities, kg/m^D.
    pub density: &'a [S::Real],
    /// Fluid pressures, Pa.
    pub pressure: &'a [S::Real],
    /// Neighbor list from the wall particles (targets) to the fluid (sources).
    pub neighbors: &'a Csr,
    /// Periodic axes, for minimum-image displacements.
    pub periodic: &'a Periodicity<S>,
}

/// The body acceleration and wall motion entering [`adami_extrapolate_into`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallMotion<S: Space> {
    /// Body acceleration g, m/s^2 (e.g. gravity `(0, -9.81)`).
    pub gravity: S::Vector,
    /// Wall acceleration a_w, m/s^2 (zero for fixed or uniformly moving walls).
    pub acceleration: S::Vector,
    /// Wall velocity v_wall, m/s.
    pub velocity: S::Vector,
}

/// Extrapolates pressure and viscous velocity onto every wall particle (Adami, Hu & Adams
/// 2012, J. Comput. Phys. 231:7057, Eqs. 22 and 27):
///
/// ```text
/// p_w  = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f x_wf W_wf ] / sum_f W_wf     x_wf = x_w - x_f
/// v~_w = sum_f v_f W_wf / sum_f W_wf,        v_w (viscous) = 2 v_wall - v~_w
/// ```
///
/// A wall particle with no fluid in its support gets `p_w = 0` and `v_w = v_wall`.
/// `pressure` (Pa) and `viscous_velocity` (m/s) must have one entry per wall particle.
pub fn adami_extrapolate_into<S: Space, K: Kernel<S>>(
    kernel: &K,
    wall_pos: &[S::Vector],
    fluid: &FluidView<'_, S>,
    motion: &WallMotion<S>,
    par: Par,
    pressure: &mut [S::Real],
    viscous_velocity: &mut [S::Vector],
) {
    let body = motion.gravity - motion.acceleration;
    let two = S::Real::TWO;
    par.for_each_mut2(pressure, viscous_velocity, |w, p_w, v_w| {
        let x_w = wall_pos[w];
        let mut sum_w = S::Real::ZERO;
        let mut sum_p = S::Real::ZERO;
        let mut sum_rho_x = S::Vector::ZERO;
        let mut sum_v = S::Vector::ZERO;
        for &f in fluid.neighbors.neighbors(w) {
            let f = f as usize;
            let x_wf = fluid.periodic.displacement(x_w, fluid.pos[f]);
            let wk = kernel.w(x_wf.length());
            sum_w += wk;
            sum_p += fluid.pressure[f] * wk;
            sum_rho_x += x_wf * (fluid.density[f] * wk);
            sum_v += fluid.vel[f] * wk;
        }
        if sum_w > S::Real::ZERO {
            let inv = sum_w.recip();
            *p_w = (sum_p + body.dot(sum_rho_x)) * inv;
            *v_w = motion.velocity * two - sum_v * inv;
        } else {
            *p_w = S::Real::ZERO;
            *v_w = motion.velocity;
        }
    });
}
