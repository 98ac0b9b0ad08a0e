//! # sph-surface-tension
//!
//! Surface tension and wall wettability for SPH, behind one trait, [`SurfaceTension`]
//! (physics.md §A.3):
//!
//! - [`Kondo`] (default model, Natsui et al. 2020): the inter-particle potential force of Kondo,
//!   Koshizuka, Suzuki & Takimoto (2007), `F_ij = C delta_ij (r - d)(r - r_e) e_ij`, with
//!   `C = 2 sigma d^(D-1) / S_E` calibrated by the lattice sum [`kondo_lattice_sum`] for the
//!   dimension and `r_e = 2h` in use, and wall adhesion `delta_fs = (1 + cos theta) / 2`.
//! - [`Akinci`]: the cohesion, curvature and adhesion forces of Akinci, Akinci & Teschner (2013),
//!   calibrated from sigma by the same lattice-energy argument, for comparison.
//! - [`LineTension`] (2D): a constant tension sigma along the chain of free-surface particles,
//!   with a surface viscosity and a Young force where the chain meets a wall; no force
//!   between bulk particles.
//! - [`NoSurfaceTension`]: nothing; a solver skips the sweep entirely.
//!
//! ## How accurate the models are
//!
//! Measured in docs/verification.md (2D, h/d = 1.15, Wendland C4, the default density scheme):
//! the Kondo potential's Laplace jump is +4.4 % / -23 % / -48 % off `sigma / R` at R/d = 10 /
//! 20 / 40 and 22 % off `2 sigma / R` in 3D at R/d = 10; its mode-2 drop at R/d = 20 does not
//! oscillate, and its contact lines pin (11-54 deg off the requested angle at R/d = 20, by the
//! circle through the free-surface particles; the drop lets go at 150 and 160 deg). The Akinci-type
//! model is further off. Both are elastoplastic solids at these resolutions, not liquids: a
//! pairwise cohesion has to be balanced in the bulk by a pressure of order `sigma / d`, and a
//! particle arrangement under such a pressure holds shear stresses far above the capillary
//! `sigma / R` (the `kolmogorov` verification case measures this). [`LineTension`] acts on the
//! surface particles only and so leaves the bulk a liquid. Nothing but the pressure keeps its
//! particles apart, so the cases run it with the solver's particle shifting
//! (`Shifting::FreeSurface`, A = 2; without it, particles of a relaxing lattice settle to
//! about 0.57 d of a neighbour): its Laplace jump is within 3.1 % of `sigma / R` at R/d =
//! 10, 20 and 40 (0.3 % at R/d = 40), its mode-2 period within 1.2 % of Rayleigh's, its
//! static angles on an Adami floor within 1.3 deg of 60-160 deg at R/d = 20, and no particle
//! of a drop under ten times the tension comes within 0.8 d of another. Its 3D form,
//! a constant tension on the triangulated free surface, is the workspace's `examples/surface_tension_3d.rs`, written outside the crate
//! against this trait: the 3D Laplace jump 11-12 % low at R/d = 10 and 14 and the l = 2
//! period within 6 %, but its contact line misses at 150 and 160 deg.
//! So Kondo's capillary pressure is within 5 % only for 2D drops about ten spacings in radius
//! (22 % in 3D); read the pairwise cohesions as qualitative elsewhere.
//!
//! How a liquid wets each wall is a property of the wall
//! ([`Wetting`], set with `WallSet::with_wetting`); each model maps it
//! to its fluid-wall coefficient. A model with a contact line (a force along the wall where
//! the free surface meets it, as in [`LineTension`] and the 3D example) finds where each fluid particle meets the
//! walls with [`SurfaceContext::wall_contact`]: the walls' outward normal, the nearest wall
//! particle's distance and height, and the cosine of the contact angle. A model acting on the
//! free surface alone ([`LineTension`] and the 3D example) finds its particles and their outward normals
//! with [`SurfaceContext::free_surface_normal`] ([`FreeSurfaceTest`]: a colour-gradient gate
//! and an empty cone on the gas side); the verification's contact angles fit a circle
//! through the same particles.
//!
//! ## Example: the paper's slag calibration
//!
//! ```
//! use sph_surface_tension::{Calibration, Kondo, SurfaceTension};
//! use sph_core::D3;
//! // sigma = 0.5 N/m, d = 1 mm, h = 1.15 mm (r_e = 2h), rho = 2600 kg/m^3.
//! let mut st = Kondo::new(0.5)?;
//! let lattice = Calibration::new::<D3<f64>>(1e-3, 2.3e-3, 2600.0)?;
//! SurfaceTension::<D3<f64>>::calibrate(&mut st, &lattice)?;
//! let c = st.coefficient().unwrap();
//! assert!((c - 453.8).abs() < 0.1); // N/m^2, physics.md §A.3
//! # Ok::<(), sph_surface_tension::SurfaceTensionError>(())
//! ```

mod akinci;
mod calibration;
mod kondo;
mod line;

pub use akinci::{Akinci, akinci_adhesion_shape, akinci_cohesion_shape};
pub use calibration::{Calibration, column_pair_sum};
pub use kondo::{Kondo, kondo_lattice_sum, kondo_shape};
pub use line::{
    LINE_ALONG_WALL, LINE_HOLD_STIFFNESS, LINE_INTO_WALL, LINE_KEEP_CONE, LINE_WALL_TOUCH, LineTension,
};

use sph_boundary::Wetting;
use sph_core::{Csr, NeighborList, Par, Periodicity, Real, Space, Vector};
use sph_kernels::Kernel;

/// Errors of surface-tension models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SurfaceTensionError {
    /// The surface tension coefficient is negative or not finite.
    #[error("surface tension {sigma} N/m must be finite and >= 0")]
    InvalidSigma {
        /// The offending value, N/m.
        sigma: f64,
    },
    /// A calibration length (spacing or cut-off) is not finite and positive, or the cut-off
    /// does not exceed the spacing.
    #[error("calibration needs 0 < spacing ({spacing} m) < cut-off ({cutoff} m), both finite")]
    InvalidLengths {
        /// Particle spacing, m.
        spacing: f64,
        /// Cut-off radius, m.
        cutoff: f64,
    },
    /// A model weight is negative or not finite.
    #[error("weight {weight} must be finite and >= 0")]
    InvalidWeight {
        /// The offending value.
        weight: f64,
    },
    /// The rest density is not finite and positive.
    #[error("rest density {density} kg/m^3 must be finite and positive")]
    InvalidDensity {
        /// The offending value, kg/m^3.
        density: f64,
    },
    /// The lattice sum that calibrates the model is not positive (the cut-off is too short for
    /// any pair across a plane to interact).
    #[error("lattice sum {sum} across a plane is not positive: the cut-off is too short")]
    DegenerateLatticeSum {
        /// The sum found.
        sum: f64,
    },
    /// A dimensionless ratio of a model (a damping or friction ratio) is negative or not
    /// finite.
    #[error("{what} {value} must be finite and >= 0")]
    InvalidRatio {
        /// Which ratio.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter of a [`FreeSurfaceTest`] is out of its range.
    #[error("free-surface test: {what} = {value} is out of range ({range})")]
    InvalidSurfaceTest {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range.
        range: &'static str,
    },
}

/// The stability limits a surface-tension model adds to the time-step control, s
/// (`f64::INFINITY` where a limit does not apply). physics.md §A.6.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceLimits {
    /// Capillary-wave limit `0.25 sqrt(rho h^3 / (2 pi sigma))` (Brackbill et al. 1992;
    /// Morris 2000).
    pub capillary: f64,
    /// Pair-spring limit `0.1 * 2 pi / omega`, `omega = sqrt(2 k / m)` with `k` the pair force's
    /// stiffness `|dF/dr|` at `r = d` and `m` the particle mass (physics.md §A.6).
    pub pair_spring: f64,
}

impl SurfaceLimits {
    /// No limit.
    pub const NONE: Self = Self { capillary: f64::INFINITY, pair_spring: f64::INFINITY };

    /// The limits for surface tension `sigma` (N/m), smoothing length `h` (m), rest density
    /// `rho` (kg/m^3), pair stiffness `k` (N/m in 3D, N/m^2 in 2D) and particle mass `m`
    /// (kg, kg/m in 2D).
    pub fn evaluate(sigma: f64, h: f64, rho: f64, k: f64, m: f64) -> Self {
        let capillary = if sigma > 0.0 {
            0.25 * (rho * h * h * h / (2.0 * core::f64::consts::PI * sigma)).sqrt()
        } else {
            f64::INFINITY
        };
        let pair_spring = if k > 0.0 && m > 0.0 {
            0.1 * 2.0 * core::f64::consts::PI / (2.0 * k / m).sqrt()
        } else {
            f64::INFINITY
        };
        Self { capillary, pair_spring }
    }
}

/// A wall set as a surface-tension model sees it.
#[derive(Clone, Copy, Debug)]
pub struct WallView<'a, S: Space> {
    /// Wall particle positions, m.
    pub pos: &'a [S::Vector],
    /// Fluid targets -> this wall's particles (within the kernel support).
    pub neighbors: &'a Csr,
    /// How the liquid wets this wall.
    pub wetting: Wetting,
}

/// What a surface-tension model reads during a step.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct SurfaceContext<'a, S: Space> {
    /// Fluid positions, m.
    pub pos: &'a [S::Vector],
    /// Fluid masses, kg (kg/m in 2D).
    pub mass: &'a [S::Real],
    /// Fluid densities, kg/m^3 (kg/m^2 in 2D).
    pub density: &'a [S::Real],
    /// The fluid-fluid neighbor list (self included), within the kernel support `2h`.
    pub neighbors: &'a Csr,
    /// The wall sets.
    pub walls: &'a [WallView<'a, S>],
    /// Periodic axes.
    pub periodic: &'a Periodicity<S>,
    /// How sweeps run.
    pub par: Par,
    /// Fluid velocities, m/s, for models with dissipative (velocity-dependent) forces: set by
    /// [`with_velocities`](Self::with_velocities); the `sph-sim` solver sets them in every
    /// evaluation. `None` where the caller has none.
    pub vel: Option<&'a [S::Vector]>,
}

impl<'a, S: Space> SurfaceContext<'a, S> {
    /// A context; see the fields for units.
    pub fn new(
        pos: &'a [S::Vector],
        mass: &'a [S::Real],
        density: &'a [S::Real],
        neighbors: &'a Csr,
        walls: &'a [WallView<'a, S>],
        periodic: &'a Periodicity<S>,
        par: Par,
    ) -> Self {
        Self { pos, mass, density, neighbors, walls, periodic, par, vel: None }
    }

    /// The context with the fluid velocities `vel` (m/s, one per fluid particle).
    pub fn with_velocities(mut self, vel: &'a [S::Vector]) -> Self {
        self.vel = Some(vel);
        self
    }
}

/// Where a fluid particle meets the walls, as [`SurfaceContext::wall_contact`] finds it: what
/// a model with a contact line (a Young force along the wall, a hold against it) needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact<S: Space> {
    /// Unit normal out of the walls, `-g_w / |g_w|` for the walls' colour gradient
    /// `g_w = sum_k V_w grad_i W_ik` over the wall particles `k` in the support.
    pub normal: S::Vector,
    /// Distance to the nearest wall particle, m.
    pub distance: S::Real,
    /// Height above the nearest wall particle along [`normal`](Self::normal), m.
    pub height: S::Real,
    /// Cosine of the contact angle of the wall set with the most particles in the support,
    /// `2 f - 1` (clamped to [-1, 1]) for its Young factor `f = (1 + cos theta) / 2`
    /// ([`Wetting::young_factor`]).
    pub cos_theta: f64,
}

impl<S: Space> SurfaceContext<'_, S> {
    /// The walls near fluid particle `i`: their outward normal from the walls' colour
    /// gradient, the nearest wall particle's distance and height and the contact angle's
    /// cosine of the set with the most particles in the support ([`WallContact`]); `None`
    /// when no wall particle is within the support or their gradient vanishes (a particle
    /// centred in a symmetric wall cloud). `wall_volume` is one wall particle's volume, m^3
    /// (m^2 in 2D): `d^D` for walls laid at the fluid's spacing `d`
    /// ([`Calibration::mass`] over [`Calibration::rest_density`]).
    pub fn wall_contact<K: Kernel<S>>(
        &self,
        kernel: &K,
        wall_volume: S::Real,
        i: usize,
    ) -> Option<WallContact<S>> {
        let (mut gradient, mut wetting, mut most) = (S::Vector::ZERO, None, 0);
        let (mut distance, mut nearest) = (S::Real::INFINITY, S::Vector::ZERO);
        for w in self.walls {
            let near = w.neighbors.neighbors(i);
            for &k in near {
                let x = self.periodic.displacement(self.pos[i], w.pos[k as usize]);
                let r = x.length();
                gradient += x * (kernel.grad_factor(r) * wall_volume);
                if r < distance {
                    (distance, nearest) = (r, x);
                }
            }
            if near.len() > most {
                (most, wetting) = (near.len(), Some(w.wetting));
            }
        }
        let wetting: Wetting = wetting?;
        let normal = -gradient.normalize_or_zero();
        (normal != S::Vector::ZERO).then(|| WallContact {
            normal,
            distance,
            height: nearest.dot(normal),
            cos_theta: (2.0 * wetting.young_factor() - 1.0).clamp(-1.0, 1.0),
        })
    }
}

/// Which fluid particles lie on the free surface, as
/// [`SurfaceContext::free_surface_normal`] tests them: a particle is a candidate where its
/// colour gradient over the fluid, `g_i = sum_j V_j grad_i W_ij` (the fluid alone, walls not
/// counted), is large, `|g_i| h >= gradient_gate`, and it is on the surface when no fluid
/// neighbour farther than `cover_min` spacings lies within the cone of half-angle `cone`
/// about its outward normal `n_i = -g_i / |g_i|`: the gas side is empty. The cone test is
/// the scan-region idea of Marrone et al. (2010, Comput. Phys. Commun. 181, 1257) reduced
/// to one cone; the gradient gate spares the bulk the scan.
///
/// The defaults (0.2, 45 deg, 0.6) are those both surface-tension examples run with: on a
/// square lattice at h/d = 1.15 (Wendland C4) the outer row of a block has `|g| h` = 0.55
/// (0.68 at a corner) and the rows inside it below 1e-3, so the gate passes the outer row
/// with room for disorder; and a neighbour closer than 0.6 d sits where the particle itself
/// is (a pair closed up on a contact line), so it does not cover it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurfaceTest {
    gradient_gate: f64,
    cone: f64,
    cover_min: f64,
}

impl Default for FreeSurfaceTest {
    fn default() -> Self {
        Self { gradient_gate: 0.2, cone: core::f64::consts::FRAC_PI_4, cover_min: 0.6 }
    }
}

impl FreeSurfaceTest {
    /// A test with gradient gate `gradient_gate` (`|g| h`, dimensionless, finite and >= 0;
    /// default 0.2), cone half-angle `cone` (rad, in (0, pi/2]; default pi/4) and covering
    /// distance `cover_min` (spacings, finite and >= 0; default 0.6). Errors:
    /// [`SurfaceTensionError::InvalidSurfaceTest`] naming the bad value.
    pub fn new(gradient_gate: f64, cone: f64, cover_min: f64) -> Result<Self, SurfaceTensionError> {
        let bad = |what, value, range| Err(SurfaceTensionError::InvalidSurfaceTest { what, value, range });
        if !(gradient_gate.is_finite() && gradient_gate >= 0.0) {
            return bad("gradient gate", gradient_gate, "finite, >= 0");
        }
        if !(cone > 0.0 && cone <= core::f64::consts::FRAC_PI_2) {
            return bad("cone half-angle (rad)", cone, "(0, pi/2]");
        }
        if !(cover_min.is_finite() && cover_min >= 0.0) {
            return bad("covering distance (spacings)", cover_min, "finite, >= 0");
        }
        Ok(Self { gradient_gate, cone, cover_min })
    }

    /// `(gradient_gate, cone, cover_min)`: dimensionless, rad, spacings.
    pub fn parameters(&self) -> (f64, f64, f64) {
        (self.gradient_gate, self.cone, self.cover_min)
    }
}

impl<S: Space> SurfaceContext<'_, S> {
    /// The outward unit normal `-g_i / |g_i|` of fluid particle `i` if it lies on the free
    /// surface by `test` ([`FreeSurfaceTest`]), `None` otherwise; `spacing` is the particle
    /// spacing d, m, and `h` the kernel's smoothing length. Reads the fluid positions,
    /// masses, densities and neighbor list, not the walls: the liquid's row along a wall has
    /// a large gradient towards it, and a model that must not count it (a contact line)
    /// tests it with [`wall_contact`](Self::wall_contact).
    pub fn free_surface_normal<K: Kernel<S>>(
        &self,
        kernel: &K,
        spacing: S::Real,
        test: &FreeSurfaceTest,
        i: usize,
    ) -> Option<S::Vector> {
        let x_i = self.pos[i];
        let mut g = S::Vector::ZERO;
        for &j in self.neighbors.neighbors(i) {
            let j = j as usize;
            if j != i {
                let x = self.periodic.displacement(x_i, self.pos[j]);
                g += x * (kernel.grad_factor(x.length()) * (self.mass[j] / self.density[j]));
            }
        }
        if (g.length() * kernel.smoothing_length()).to_f64() < test.gradient_gate {
            return None;
        }
        let n = -g / g.length();
        // x is x_i - x_j: a neighbour in the cone has -x . n > |x| cos(cone).
        let (near, cos_cone) =
            (spacing * S::Real::from_f64(test.cover_min), S::Real::from_f64(test.cone.cos()));
        let covered = self.neighbors.neighbors(i).iter().map(|&j| j as usize).filter(|&j| j != i).any(|j| {
            let x = self.periodic.displacement(x_i, self.pos[j]);
            x.length() > near && -x.dot(n) > x.length() * cos_cone
        });
        (!covered).then_some(n)
    }
}

/// A surface-tension (cohesion and adhesion) model.
///
/// A solver calls [`calibrate`](Self::calibrate) once when it knows the particle spacing, cut-off
/// and rest density, then [`accelerate`](Self::accelerate) every time it evaluates forces, and
/// adds [`limits`](Self::limits) to its time-step control. Implementing a model is one `impl`;
/// the workspace's `examples/surface_tension_3d.rs` writes a 3D constant tension on the
/// triangulated free surface this way (with a surface viscosity that reads
/// [`SurfaceContext::vel`] and a Young force at walls) and measures its Laplace pressure,
/// l = 2 period and contact angles; [`LineTension`] is its 2D form in this crate.
pub trait SurfaceTension<S: Space>: Send + core::fmt::Debug {
    /// False for [`NoSurfaceTension`]: a solver then skips the sweep and its limits.
    const ACTIVE: bool = true;
    /// Short name for reports.
    fn name(&self) -> &'static str;
    /// The surface tension coefficient sigma, N/m.
    fn sigma(&self) -> f64;
    /// Fixes the model's coefficients for a lattice (spacing, cut-off, rest density).
    fn calibrate(&mut self, calibration: &Calibration) -> Result<(), SurfaceTensionError>;
    /// Adds the surface-tension acceleration (m/s^2) of every fluid particle to `acc`.
    /// Called only after [`calibrate`](Self::calibrate).
    fn accelerate<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [S::Vector]);
    /// The time-step limits this model imposes (after calibration).
    fn limits(&self) -> SurfaceLimits;
    /// Writes the pair forces' virial contribution to each fluid particle's pressure,
    /// `p_v,i = (1 / (2 D V_i)) sum_j x_ij . F_ij` (Pa; `V_i = m_i / rho_i`, `F_ij` the force on
    /// `i` from `j`, walls included), into `out`; negative where the pairs pull (tension).
    /// The liquid's mechanical pressure is the equation-of-state pressure plus this (Irving &
    /// Kirkwood 1950): in a resting liquid it is uniform, zero under a flat surface and the
    /// Laplace pressure inside a drop. Returns false, leaving `out` alone, where a model does not
    /// provide it (the default).
    fn virial_pressure_into<K: Kernel<S>>(
        &mut self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [S::Real],
    ) -> bool {
        let _ = (kernel, ctx, out);
        false
    }
    /// The potential energy of the model's pair forces, J (J/m in 2D), relative to particles
    /// out of each other's range: `U = sum_pairs phi(r_ij)` with `F_ij = -dphi/dr e_ij`, each
    /// fluid-fluid pair counted once and each fluid-wall pair once (physics.md §B.10:
    /// `E = sum_i m_i (|v_i|^2/2 + u(rho_i) - g . x_i) + U`). Models whose forces are not
    /// derivable from a pair potential return the part that is, and document what is left
    /// out. `None` where a model provides none (the default).
    fn potential_energy<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        let _ = (kernel, ctx);
        None
    }
    /// Follows a reordering of the fluid particles, for models that keep state by particle
    /// index (the default does nothing): the particle now at index `k` was at `perm[k]`
    /// (`new[k] = old[perm[k]]`), and only the first `kept` of the new order remain (the rest
    /// were removed; `kept = perm.len()` for a pure reordering; an empty `perm` with `kept =
    /// 0`: every particle is new to the model, so it forgets what it kept). The `sph-sim`
    /// solver calls it on every cell sort and every removal, and with `(&[], 0)` when it
    /// restores a checkpoint; particles it adds are appended, keeping the indices of the
    /// others.
    fn permute(&mut self, perm: &[u32], kept: usize) {
        let _ = (perm, kept);
    }
}

/// No surface tension: the solver runs no sweep and adds no limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoSurfaceTension;

impl<S: Space> SurfaceTension<S> for NoSurfaceTension {
    const ACTIVE: bool = false;
    fn name(&self) -> &'static str {
        "none"
    }
    fn sigma(&self) -> f64 {
        0.0
    }
    fn calibrate(&mut self, _calibration: &Calibration) -> Result<(), SurfaceTensionError> {
        Ok(())
    }
    fn accelerate<K: Kernel<S>>(
        &mut self,
        _kernel: &K,
        _ctx: &SurfaceContext<'_, S>,
        _acc: &mut [S::Vector],
    ) {
    }
    fn limits(&self) -> SurfaceLimits {
        SurfaceLimits::NONE
    }
    fn potential_energy<K: Kernel<S>>(&mut self, _kernel: &K, _ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        Some(0.0)
    }
}

/// `sum_i e_i` over the fluid particles, with `e_i` computed in parallel by `each(i)`
/// (J, J/m in 2D), summed in particle order (the same total whatever the thread count).
pub(crate) fn sum_over_fluid<S: Space>(
    ctx: &SurfaceContext<'_, S>,
    each: impl Fn(usize) -> f64 + Sync,
) -> f64 {
    let mut per = vec![0.0f64; ctx.pos.len()];
    ctx.par.for_each_mut(&mut per, |i, e| *e = each(i));
    per.iter().sum()
}

pub(crate) fn check_sigma(sigma: f64) -> Result<f64, SurfaceTensionError> {
    if sigma.is_finite() && sigma >= 0.0 {
        Ok(sigma)
    } else {
        Err(SurfaceTensionError::InvalidSigma { sigma })
    }
}
