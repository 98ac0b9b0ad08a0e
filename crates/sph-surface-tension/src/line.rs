//! A constant line tension along the chain of free-surface particles (2D), with a surface
//! viscosity and a Young force where the chain meets a wall.

use sph_core::glam::DVec2;
use sph_core::{D2, NeighborList};
use sph_kernels::Kernel;

use crate::{
    Calibration, FreeSurfaceTest, SurfaceContext, SurfaceLimits, SurfaceTension, SurfaceTensionError,
    WallContact, check_sigma,
};

type S = D2<f64>;

/// A particle whose nearest wall particle is closer than this many spacings touches the wall.
pub const LINE_WALL_TOUCH: f64 = 1.5;
/// `|e . n|` below which an edge between two particles touching a wall runs along it (and is
/// solid-liquid interface, not free surface).
pub const LINE_ALONG_WALL: f64 = 0.5;
/// A particle touching a wall whose outward normal lies within this angle (rad, 30 deg) of
/// the inward wall normal faces the wall, not the gas: the liquid's bottom row.
pub const LINE_INTO_WALL: f64 = core::f64::consts::FRAC_PI_6;
/// Cone half-angle (rad, 35 deg) of the surface test for a particle that was on the chain at
/// the previous evaluation: it stays on the surface until a neighbour lies within 35 deg of
/// its normal and joins only when none lies within the default test's 45 deg. Without this
/// hysteresis a neighbour sitting on the 45 deg cone (the straight run of a staircase facet)
/// flips a particle in and out of the chain from step to step; at R/d = 40 those flips broke
/// the chain of the mode-2 drop.
pub const LINE_KEEP_CONE: f64 = 35.0 * core::f64::consts::PI / 180.0;
/// Stiffness of the wall's hold on a contact-line particle, `sigma / d` per spacing of height
/// off its resting height `d` above the first wall row.
pub const LINE_HOLD_STIFFNESS: f64 = 10.0;

/// Constant line tension `sigma` along the chain of free-surface particles, for 2D (`D2<f64>`).
///
/// **The tension.** At each evaluation a fluid particle is on the free surface when the
/// default [`FreeSurfaceTest`] passes it (colour gradient `|g| h >= 0.2`, no neighbour farther
/// than 0.6 d within 45 deg of its outward normal; [`LINE_KEEP_CONE`] for a particle already
/// on the chain). Each surface particle picks its nearest surface neighbour on either side
/// along its tangent; a pair that picks each other is an edge, and each edge pulls its two
/// ends together with the force `sigma` (N/m: force per unit depth). Between changes of the
/// chain the tension is the potential `U = sigma L` of the chain's length `L`: central, equal
/// and opposite pair forces, and a closed chain pulls `2 sigma` across any diameter, so the
/// interior carries `sigma / R` whatever the arrangement inside. There is no force between
/// bulk particles, unlike [`Kondo`](crate::Kondo) and [`Akinci`](crate::Akinci), whose bulk
/// cohesion must be carried by a pressure of order `sigma / d` and makes the drop an
/// elastoplastic solid at R/d >= 20 (docs/verification.md). An edge of the previous
/// evaluation whose two ends both lack an edge now, and are still within `2h`, is kept, so a
/// particle the surface test drops for a step does not break the chain.
///
/// **The surface viscosity** (ratio `beta`, [`with_damping`](Self::with_damping), default 3):
/// on every edge `-gamma ((v_i - v_j) . e) e`, and on every chain particle `k` between `a`
/// and `b` `-gamma (v_k - (v_a + v_b) / 2)` with half the reaction on each of `a` and `b`;
/// `gamma = beta sqrt(2 sigma rho0 d)`, so that `gamma / m = beta omega_d` with `omega_d =
/// sqrt(2 sigma / (rho0 d^3))` the normal frequency of one chain particle. Both parts conserve
/// linear momentum, leave a translation alone and a rigid rotation to `O(d^2 / R)`, and only
/// dissipate: the chain's particle-scale modes are damped within a period, the drop's modes
/// hardly at all. It reads [`SurfaceContext::vel`] (none without it).
///
/// **At a wall** (the contact line). A particle touching a wall ([`LINE_WALL_TOUCH`]) whose
/// normal faces the wall ([`LINE_INTO_WALL`]) is not free surface, and an edge between two
/// wall-touching particles running along the wall ([`LINE_ALONG_WALL`]) is no edge. A chain
/// end touching a wall is on the contact line and feels: the Young force `sigma cos(theta) t`
/// along the wall away from the liquid (`theta` the wall's [`Wetting`](sph_boundary::Wetting)
/// contact angle, read by [`SurfaceContext::wall_contact`]); the wall's hold, `-sigma (e . n)
/// n` (the normal part of its edge's pull taken up) plus a spring
/// `LINE_HOLD_STIFFNESS sigma (1 - z / d) n` on its height `z` above the nearest wall particle,
/// damped by `-gamma (v . n) n`; and a line friction `-gamma_l (v . t) t` with `gamma_l =
/// beta_l sqrt(2 sigma rho0 d)` ([`with_line_friction`](Self::with_line_friction), default
/// 6). So the end feels `sigma (cos theta - cos phi)` along the wall, `phi` its edge's angle
/// inside the liquid, and the line moves until Young's equation holds. The Young force is
/// one per contact point: wall-touching chain ends closer than `2h` to each other (a chain
/// broken at the line, or two ends closed onto one spot) share it equally. Counted once per
/// end, such a pair pushed the 60 deg drop's line with twice the force, and at R/d = 20 the
/// drop blew up at step 14,435; shared, it settles within 1.8 deg (docs/verification.md).
/// The spring's resting height of one spacing is that of an Adami wall
/// (`WallTreatment::Adami2012`); on dynamic boundary particles the fluid rests further off
/// and the angles read +11.0 / +8.8 / +1.7 / -5.5 / -11.7 deg off 60-160 deg at R/d = 10.
///
/// **Particle spacing.** The model puts no force between bulk particles, so only the pressure
/// keeps their spacing, and the continuity density barely sees a pair close in: on the plain
/// scheme, where a lattice start relaxes, particles settle to 0.55-0.58 d of a neighbour (at
/// sigma = 1 and 10 N/m alike; a quarter of the strong-tension drop's particles within 0.8 d
/// of another). Run it with particle shifting: the verification cases use the Fickian shift
/// with a free-surface band (`sph_sim::Shifting::FreeSurface`, A = 2), which leaves no
/// particle of that drop within 0.8 d of another. The plain Fickian shift
/// (`Shifting::Fickian`) does that too, but it pushes the rows beneath a fast surface out
/// through it and throws a particle off every `contact-angle` drop at R/d = 20.
///
/// **Measured** (docs/verification.md; h/d = 1.15, Wendland C4, the default density scheme
/// with `Shifting::FreeSurface`, A = 2, c = 20 m/s, f64): Laplace jump -3.0 / -0.7 / -0.3 %
/// of `sigma / R` at R/d = 10 / 20 / 40; mode-2 period -0.6 / -1.2 % of Rayleigh's at
/// R/d = 10 / 20; static angles on an Adami floor within 1.3 deg of 60-160 deg at R/d = 20
/// (4.9 deg at R/d = 8); under ten times the tension no particle within 0.8 d of another
/// (the smallest distance 0.89 d at R/d = 8).
/// Without shifting: Laplace -4.1 / -2.1 / -1.2 %, period -2.1 %, angles within 1.8 deg at
/// R/d = 20, and the clumping above.
///
/// **Limits.** 2D only (a 3D form, a membrane on the triangulated surface, is the workspace's
/// `examples/surface_tension_3d.rs`). The model keeps the previous chain by particle index;
/// the `sph-sim` solver hands it every reordering and removal through
/// [`SurfaceTension::permute`], and a restored checkpoint (which does not carry the chain)
/// starts it afresh, so a restored run need not be bit for bit the one that went on. The
/// wall terms are not in [`virial_pressure_into`](SurfaceTension::virial_pressure_into) or
/// [`potential_energy`](SurfaceTension::potential_energy) (the free surface only), and the
/// Young force and the hold act on the fluid alone, so a drop on a wall exchanges momentum
/// with it.
///
/// ```
/// use sph_surface_tension::{LineTension, SurfaceTensionError};
/// let st = LineTension::new(0.07)?.with_damping(3.0)?.with_line_friction(6.0)?;
/// assert_eq!(st.damping(), 3.0);
/// assert!(matches!(LineTension::new(0.07)?.with_damping(-1.0), Err(SurfaceTensionError::InvalidRatio { .. })));
/// # Ok::<(), SurfaceTensionError>(())
/// ```
#[derive(Clone, Debug)]
pub struct LineTension {
    sigma: f64,
    damping: f64,
    line_friction: f64,
    lattice: Option<Calibration>,
    /// The chain's edges `(i, j)` of the last force evaluation.
    edges: Vec<(usize, usize)>,
}

/// The chain an evaluation finds.
struct Chain {
    edges: Vec<(usize, usize)>,
    /// Each fluid particle's wall contact where it touches a wall.
    touching: Vec<Option<WallContact<S>>>,
}

fn check_ratio(what: &'static str, value: f64) -> Result<f64, SurfaceTensionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SurfaceTensionError::InvalidRatio { what, value })
    }
}

impl LineTension {
    /// Line tension `sigma` (N/m, the liquid's surface tension; finite and >= 0), surface
    /// viscosity ratio 3 and line friction ratio 6. Errors:
    /// [`SurfaceTensionError::InvalidSigma`].
    pub fn new(sigma: f64) -> Result<Self, SurfaceTensionError> {
        Ok(Self {
            sigma: check_sigma(sigma)?,
            damping: 3.0,
            line_friction: 6.0,
            lattice: None,
            edges: Vec::new(),
        })
    }

    /// The surface viscosity's ratio `beta` (dimensionless, finite and >= 0; default 3, 0
    /// switches it off; without it the lattice ellipse of the mode-2 case stops within 500
    /// steps at R/d = 20). Errors: [`SurfaceTensionError::InvalidRatio`].
    pub fn with_damping(mut self, beta: f64) -> Result<Self, SurfaceTensionError> {
        self.damping = check_ratio("surface viscosity ratio", beta)?;
        Ok(self)
    }

    /// The contact line's friction ratio `beta_l` (dimensionless, finite and >= 0; default
    /// 6). Without friction the line runs ahead of the liquid and the drop breaks up; more
    /// friction slows the spreading (with 15 the 160 deg drop has not settled by the
    /// `contact-angle` case's 0.15 s at R/d = 8 and 10; docs/verification.md). Errors: [`SurfaceTensionError::InvalidRatio`].
    pub fn with_line_friction(mut self, beta_l: f64) -> Result<Self, SurfaceTensionError> {
        self.line_friction = check_ratio("line friction ratio", beta_l)?;
        Ok(self)
    }

    /// The surface viscosity's ratio `beta`.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The contact line's friction ratio `beta_l`.
    pub fn line_friction(&self) -> f64 {
        self.line_friction
    }

    /// The chain's edges `(i, j)` (fluid indices) of the last force evaluation; empty before
    /// the first.
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.edges
    }

    /// `sqrt(2 sigma rho0 d)`, kg/(m s) in 2D: the damping scale (0 before calibration).
    fn damping_scale(&self) -> f64 {
        self.lattice.map_or(0.0, |l| (2.0 * self.sigma * l.rest_density * l.spacing).sqrt())
    }

    /// The surface viscosity's forces on the chain `edges`, added to `acc` (m/s^2).
    fn damp(&self, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec2]) {
        let Some(vel) = ctx.vel else { return };
        if self.damping == 0.0 {
            return;
        }
        let gamma = self.damping * self.damping_scale();
        let n = ctx.pos.len();
        let (mut before, mut after) = (vec![None; n], vec![None; n]);
        for &(i, j) in &self.edges {
            let e = ctx.periodic.displacement(ctx.pos[i], ctx.pos[j]).normalize();
            let f = e * (-gamma * (vel[i] - vel[j]).dot(e));
            acc[i] += f / ctx.mass[i];
            acc[j] -= f / ctx.mass[j];
            (after[i], before[j]) = (Some(j), Some(i));
        }
        for k in 0..n {
            if let (Some(a), Some(b)) = (before[k], after[k]) {
                let f = (vel[k] - (vel[a] + vel[b]) * 0.5) * (-gamma);
                acc[k] += f / ctx.mass[k];
                acc[a] -= f * 0.5 / ctx.mass[a];
                acc[b] -= f * 0.5 / ctx.mass[b];
            }
        }
    }

    /// The wall's part at the contact line (the Young force, the hold, the line friction),
    /// added to `acc` (m/s^2) on every chain end touching a wall (`touching`, from the chain).
    fn contact_line<K: Kernel<S>>(
        &self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        touching: &[Option<WallContact<S>>],
        acc: &mut [DVec2],
    ) {
        let Some(lattice) = self.lattice else { return };
        let n = ctx.pos.len();
        let (mut degree, mut partner) = (vec![0u8; n], vec![0usize; n]);
        for &(i, j) in &self.edges {
            (degree[i], degree[j]) = (degree[i] + 1, degree[j] + 1);
            (partner[i], partner[j]) = (j, i);
        }
        let d = lattice.spacing;
        let scale = self.damping_scale();
        let ends: Vec<usize> = (0..n).filter(|&i| degree[i] == 1 && touching[i].is_some()).collect();
        let shares =
            young_shares(&ends.iter().map(|&i| ctx.pos[i]).collect::<Vec<_>>(), lattice.cutoff, |a, b| {
                ctx.periodic.displacement(a, b).length()
            });
        for (&i, share) in ends.iter().zip(shares) {
            let x_i = ctx.pos[i];
            let Some(contact) = touching[i] else { continue };
            let normal = contact.normal;
            // The fluid colour gradient points into the liquid; t points away from it.
            let g_fluid: DVec2 = ctx
                .neighbors
                .neighbors(i)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j != i)
                .map(|j| {
                    let x = ctx.periodic.displacement(x_i, ctx.pos[j]);
                    x * (kernel.grad_factor(x.length()) * ctx.mass[j] / ctx.density[j])
                })
                .sum();
            let mut t = DVec2::new(-normal.y, normal.x);
            if g_fluid.dot(t) > 0.0 {
                t = -t;
            }
            let e = ctx.periodic.displacement(ctx.pos[partner[i]], x_i).normalize();
            let hold =
                -self.sigma * e.dot(normal) + LINE_HOLD_STIFFNESS * self.sigma * (1.0 - contact.height / d);
            let mut f = t * (share * self.sigma * contact.cos_theta) + normal * hold;
            if let Some(vel) = ctx.vel {
                f -= normal * (self.damping * scale * vel[i].dot(normal));
                f -= t * (self.line_friction * scale * vel[i].dot(t));
            }
            acc[i] += f / ctx.mass[i];
        }
    }

    /// The chain at the current positions, with the last evaluation's edges as the previous
    /// chain (the hysteresis and the kept edges): what the next force evaluation will use.
    /// Does not change the model.
    fn chain<K: Kernel<S>>(&self, kernel: &K, ctx: &SurfaceContext<'_, S>) -> Chain {
        let n = ctx.pos.len();
        let Some(lattice) = self.lattice else { return Chain { edges: Vec::new(), touching: vec![None; n] } };
        let touch = LINE_WALL_TOUCH * lattice.spacing;
        let wall_volume = lattice.mass() / lattice.rest_density;
        let touching: Vec<Option<WallContact<S>>> =
            (0..n).map(|i| ctx.wall_contact(kernel, wall_volume, i).filter(|c| c.distance < touch)).collect();
        let previous: Vec<(usize, usize)> =
            self.edges.iter().copied().filter(|&(i, j)| i < n && j < n).collect();
        let mut was = vec![false; n];
        for k in previous.iter().flat_map(|&(i, j)| [i, j]) {
            was[k] = true;
        }
        // Surface normals: the default test, the narrower keep cone for a particle on the
        // chain, and no particle facing a wall it touches.
        let cos_into = LINE_INTO_WALL.cos();
        let join = FreeSurfaceTest::default();
        let (gate, _, cover) = join.parameters();
        let keep = FreeSurfaceTest::new(gate, LINE_KEEP_CONE, cover).unwrap_or(join);
        let normals: Vec<Option<DVec2>> = (0..n)
            .map(|i| {
                let test = if was[i] { &keep } else { &join };
                let normal = ctx.free_surface_normal(kernel, lattice.spacing, test, i)?;
                match touching[i] {
                    Some(c) if normal.dot(c.normal) < -cos_into => None,
                    _ => Some(normal),
                }
            })
            .collect();
        // The nearest surface neighbour of i with a positive (side = 1) or negative tangential
        // coordinate.
        let pick = |i: usize, side: f64| -> Option<usize> {
            let normal = normals[i]?;
            let t = DVec2::new(-normal.y, normal.x);
            let mut best: Option<(f64, usize)> = None;
            for &j in ctx.neighbors.neighbors(i) {
                let j = j as usize;
                if j == i || normals[j].is_none() {
                    continue;
                }
                let x = ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]);
                if x.dot(t) * side > 0.0 && best.is_none_or(|(r, _)| x.length() < r) {
                    best = Some((x.length(), j));
                }
            }
            best.map(|(_, j)| j)
        };
        let left: Vec<Option<usize>> = (0..n).map(|i| pick(i, -1.0)).collect();
        // A pair along a wall, both ends touching it, is solid-liquid interface.
        let along_wall = |i: usize, j: usize| match (touching[i], touching[j]) {
            (Some(c), Some(_)) => {
                ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).normalize().dot(c.normal).abs()
                    < LINE_ALONG_WALL
            }
            _ => false,
        };
        let mut edges = Vec::new();
        for i in 0..n {
            if let Some(j) = pick(i, 1.0)
                && left[j] == Some(i)
                && !along_wall(i, j)
            {
                edges.push((i, j));
            }
        }
        // Bridge a dropout: a previous edge whose ends both lack one now (neither has two
        // edges) and are still within the support comes back.
        let mut degree = vec![0u8; n];
        for &(i, j) in &edges {
            degree[i] += 1;
            degree[j] += 1;
        }
        for &(i, j) in &previous {
            if degree[i] < 2
                && degree[j] < 2
                && !edges.iter().any(|&e| e == (i, j) || e == (j, i))
                && ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length() < lattice.cutoff
            {
                edges.push((i, j));
                degree[i] += 1;
                degree[j] += 1;
            }
        }
        Chain { edges, touching }
    }
}

/// Each contact-line end's share of the Young force: `1 / (1 + k)` for an end with `k` other
/// ends (wall-touching chain ends) closer than `reach` (m; the cut-off `2h`) by `distance`,
/// so that a contact point where the chain has broken into two ends, or where two ends have
/// closed onto one spot, pulls with `sigma cos(theta)` once, not twice.
fn young_shares(ends: &[DVec2], reach: f64, distance: impl Fn(DVec2, DVec2) -> f64) -> Vec<f64> {
    ends.iter()
        .enumerate()
        .map(|(k, &x)| {
            let others = ends.iter().enumerate().filter(|&(j, &y)| j != k && distance(x, y) < reach).count();
            1.0 / (1 + others) as f64
        })
        .collect()
}

impl SurfaceTension<S> for LineTension {
    fn name(&self) -> &'static str {
        "line-tension"
    }

    fn sigma(&self) -> f64 {
        self.sigma
    }

    fn calibrate(&mut self, lattice: &Calibration) -> Result<(), SurfaceTensionError> {
        // Nothing to fit: the tension is sigma itself.
        self.lattice = Some(*lattice);
        Ok(())
    }

    fn accelerate<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec2]) {
        let Chain { edges, touching } = self.chain(kernel, ctx);
        self.edges = edges;
        for &(i, j) in &self.edges {
            let x_ji = ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]);
            let f = x_ji * (self.sigma / x_ji.length());
            acc[i] += f / ctx.mass[i];
            acc[j] -= f / ctx.mass[j];
        }
        self.contact_line(kernel, ctx, &touching, acc);
        self.damp(ctx, acc);
    }

    /// The capillary-wave limit, and as the pair-spring limit the smaller of
    /// `0.1 * 2 pi / sqrt(2 k / m)` for the wall hold's stiffness `k = LINE_HOLD_STIFFNESS
    /// sigma / d` and `1 / (beta_max omega_d)` for the damping (`beta_max` the larger ratio,
    /// `omega_d = sqrt(2 sigma / (rho0 d^3))`; an explicit damper is stable below `2 /
    /// (beta omega_d)`).
    fn limits(&self) -> SurfaceLimits {
        let Some(l) = self.lattice else { return SurfaceLimits::NONE };
        let stiffness = LINE_HOLD_STIFFNESS * self.sigma / l.spacing;
        let mut limits =
            SurfaceLimits::evaluate(self.sigma, l.smoothing_length(), l.rest_density, stiffness, l.mass());
        let beta = self.damping.max(self.line_friction);
        let omega_d = self.damping_scale() / l.mass();
        if beta > 0.0 && omega_d > 0.0 {
            limits.pair_spring = limits.pair_spring.min(1.0 / (beta * omega_d));
        }
        limits
    }

    /// `p_v,i = (1 / (2 D V_i)) sum_j x_ij . F_ij` with `x_ij . F_ij = -sigma r_ij` for each
    /// edge end, on the chain the next evaluation would use (the model is not changed).
    fn virial_pressure_into<K: Kernel<S>>(
        &mut self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [f64],
    ) -> bool {
        out.fill(0.0);
        for (i, j) in self.chain(kernel, ctx).edges {
            let r = ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length();
            for k in [i, j] {
                out[k] -= self.sigma * r * ctx.density[k] / (4.0 * ctx.mass[k]);
            }
        }
        true
    }

    /// `sigma L`, `L` the length of the chain the next evaluation would use, J/m.
    fn potential_energy<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        let length: f64 = self
            .chain(kernel, ctx)
            .edges
            .iter()
            .map(|&(i, j)| ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length())
            .sum();
        Some(self.sigma * length)
    }

    fn permute(&mut self, perm: &[u32], kept: usize) {
        let mut new_index = vec![usize::MAX; perm.len()];
        for (k, &old) in perm.iter().enumerate() {
            if let Some(slot) = new_index.get_mut(old as usize) {
                *slot = k;
            }
        }
        let map = |i: usize| new_index.get(i).copied().filter(|&k| k < kept);
        self.edges = self.edges.iter().filter_map(|&(i, j)| Some((map(i)?, map(j)?))).collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_young_force_is_shared_by_the_ends_at_one_contact_point() {
        let d = 1e-3;
        let reach = 2.3 * d;
        let dist = |a: DVec2, b: DVec2| (a - b).length();
        // A drop's two contact points, 20 d apart: one end each, a full share each.
        assert_eq!(young_shares(&[DVec2::ZERO, DVec2::new(20.0 * d, 0.0)], reach, dist), vec![1.0, 1.0]);
        // The chain broken at the left contact point (two ends 0.3 d apart): they share the
        // force, so each contact point pulls with sigma cos(theta) once.
        let ends = [DVec2::ZERO, DVec2::new(0.3 * d, 0.0), DVec2::new(20.0 * d, 0.0)];
        let shares = young_shares(&ends, reach, dist);
        assert_eq!(shares, vec![0.5, 0.5, 1.0]);
        assert_eq!(shares[0] + shares[1], 1.0);
        // Beyond the cut-off two ends are two contact points.
        assert_eq!(young_shares(&[DVec2::ZERO, DVec2::new(2.4 * d, 0.0)], reach, dist), vec![1.0, 1.0]);
    }
}
