//! The crate's 2D `LineTension` in 3D, written outside the crate against the trait: a
//! constant surface tension `sigma` on a triangulated free surface (a membrane of surface
//! particles), in one `impl SurfaceTension`, run on the `laplace-3d` case's cube of liquid relaxing to a sphere
//! (physics.md §B.8(a) in 3D), with `--oscillate` on the l = 2 oscillation of a spheroid
//! released at rest (§B.8(b) in 3D), and with `--contact` on a drop on a wetting floor
//! (§B.8(c) in 3D; a first try, far from the target at high angles).
//!
//! ```sh
//! cargo run --release --example surface_tension_3d                    # Laplace, R/d = 10, ~10 min
//! cargo run --release --example surface_tension_3d -- --resolution 6  # ~1 min
//! cargo run --release --example surface_tension_3d -- --oscillate     # l = 2 period, R/d = 10, ~2 min
//! cargo run --release --example surface_tension_3d -- --contact       # five angles, R/d = 10, ~15 min
//! ```
//!
//! **The model.** Each step, a fluid particle is a surface particle when its colour gradient
//! `g_i = sum_j V_j grad_i W_ij` has `|g_i| h >= 0.2` and no neighbour farther than 0.6 d lies
//! within 45 deg of its outward normal `n_i = -g_i / |g_i|` (`LineTension`'s test). Each
//! surface particle `i` builds its umbrella: the surface neighbours within the support,
//! projected on its tangent plane, and among them its Delaunay neighbours there (the vertices
//! of the convex hull of the projections inverted in the unit circle, in angular order); the
//! fan of triangles `(i, a, b)` over consecutive neighbours is its share of the surface. The
//! surface energy is
//!
//! `U = sigma sum_i (1/3) sum_{(i, a, b) in fan(i)} A(i, a, b)`,
//!
//! which is `sigma` times the area of the surface triangulation wherever the umbrellas agree
//! (each triangle lies in its three vertices' fans). Its gradient between changes of the
//! umbrellas, `F_v = -(sigma/3) grad_v A` with `grad_i A = (x_a - x_b) x n / 2` for the
//! triangle's unit normal `n`, is the membrane force: it sums to zero, has no net torque,
//! leaves the interior alone and pulls a closed surface in with `2 sigma / R` whatever the
//! arrangement inside, as the chain does in 2D. An umbrella needs no agreement with its
//! neighbours' to be whole, so a surface particle the test drops for a step leaves no hole:
//! its neighbours' umbrellas bridge it. The topology is found on positions moved by 1e-3 d in
//! a fixed pseudo-random direction per particle, so that a square lattice (the cube's faces)
//! is cut into triangles the same way by every umbrella instead of into overlapping
//! diagonals.
//!
//! **The spread.** Each surface particle's membrane force is handed to its fluid neighbours
//! (itself included) in kernel-weighted shares, as a continuum surface force is spread over
//! the interface's band. Applied to the outer row alone, the load compresses that
//! row against the next (the Hu-Adams pressure pairs of the compressed row, which reach two
//! rows in, then carry part of it past the interior): at R/d = 6 the outer shell's pressure
//! rose to 493 Pa against 205 Pa inside, and the Laplace jump read -34.4 % at R/d = 10 (the
//! l = 2 period +25.4 %, an effective tension of 0.64 sigma). The spread keeps the total force
//! and its line of action: the shares are `W_ij (alpha + beta . y_ij)`, `y_ij` the part of
//! `x_j - x_i` across the force, with `sum_j s_ij = 1` and `sum_j s_ij y_ij = 0`, so linear and
//! angular momentum are kept to round-off (plain Shepard shares moved the point of
//! application and left a net torque of 5e-4 of `sum |F| |x|` on a disordered ball).
//!
//! **At a wall** (`--contact`; `LineTension`'s wall terms per length of line). A particle touching
//! a wall (nearest wall particle within 1.5 d) whose normal lies within 30 deg of the inward
//! wall normal faces the wall: the liquid's bottom layer, not surface; and a fan triangle of three wall-touching particles
//! lying along the wall (`|n . n_wall| > 0.5`) is none. A wall-touching surface particle whose
//! umbrella is open is on the contact line, with the share `L` of it (half the distances along
//! the wall to the ring neighbours either side of the gap): it feels the Young force `sigma
//! cos(theta) L t` along the wall away from the liquid (spread with its membrane force), the
//! wall's hold (the normal part of its membrane force taken up, a spring of `10 sigma L / d`
//! per spacing keeping it one spacing above the first wall row, normal damping) and a line
//! friction `-beta_l sqrt(2 sigma rho0 d^3) (L / d) (v . t) t` (`--line-friction`, beta_l = 6).
//!
//! The surface viscosity (ratio `--damping`, default 3) damps the membrane's particle-scale
//! modes and leaves rigid motion alone: on every umbrella edge `-gamma ((v_i - v_j) . e) e`,
//! and on every surface particle with a full umbrella `-gamma (v_i - <v>_ring)`, with the
//! reaction spread evenly over the ring; `gamma = beta sqrt(4 sigma rho0 d^3)`, so that
//! `gamma / m = beta omega_d` for the normal frequency `omega_d = sqrt(4 sigma / (rho0 d^3))` of
//! one particle of a square membrane.
//!
//! **What it shows** (docs/verification.md, the surface-tension findings; f64, h/d = 1.15,
//! Wendland C4, the crate's default density scheme, c = 20 m/s):
//! - Laplace drop (the `laplace-3d` case's cube, L = 10 mm, R = 6.20 mm, sigma = 1 N/m,
//!   nu = 1e-4, 0.3 s, interior virial pressure over the second half against 2 sigma/R =
//!   322.4 Pa): -8.4 / -11.8 / -11.1 % at R/d = 6 / 10 / 14 (Kondo +22.0 % at R/d = 10). The
//!   deficit is the membrane's inset, which counts twice in 3D: the surface particles sit
//!   0.60 / 0.72 / 0.88 d inside R at R/d = 6 / 10 / 14, the membrane through them encloses
//!   0.81 / 0.86 / 0.88 of the sphere's area, and by the virial theorem the drop's mean
//!   pressure is `2 sigma A / (3 V)`, `2 sigma R_s^2 / R^3` for a membrane of radius `R_s`
//!   (-15.4 % at R/d = 10; the interior reads above the mean). The gap grows with the drop
//!   in spacings, so the deficit shrinks only slowly. Moving the membrane out by d/2 raises
//!   the mean pressure but not the interior's (-10.2 % at R/d = 10; the outer shell takes
//!   the rest): docs/verification.md.
//! - l = 2 drop (R = 10 mm, e = 0.1, nu = 1e-5, the prolate spheroid cut from the lattice at
//!   rest): period +5.7 % of Rayleigh's at R/d = 10, swinging to -0.53 / +0.35 / -0.26 of the
//!   starting moment.
//! - Contact angle (`--contact`, R/d = 10), requested 60 / 90 / 120 / 150 / 160 deg, measured
//!   by the sphere the free surface lies on (`fitted_cap_angle`: a least-squares sphere through
//!   the surface particles, widened about its centre to hold the liquid's volume; rms
//!   distance 0.05-0.12 d): 64.1 / 92.0 / 121.1 / 133.0 / 138.4 deg, so 60, 90 and 120 deg
//!   are within the 2D case's 10 deg and 150 and 160 deg miss by 17 and 22 deg (the sphere
//!   through the particles' centres itself: 61.7 / 92.2 / 125.2 / 139.9 / 147.0). The 2D
//!   case's cap measure `2 atan(h_c / a)` reads 49.8 / 89.8 / 116.0 / 127.3 / 112.8 deg:
//!   above 90 deg the bottom layer's centres, d/2 up the overhanging surface, overstate the
//!   base of a drop a few spacings across.
//!
//! **What it does not do** (why it is an example): a contact line that holds the angle above
//! 120 deg;
//! a Laplace jump within 10 % at R/d >= 10; a liquid thinner than the support (a film of two
//! rows); the wall terms in `virial_pressure_into` and `potential_energy` (the free surface
//! only); and the umbrellas of neighbouring particles can disagree on a near-cocircular
//! quadrilateral, so the area is the triangulation's only up to such local overlaps.

use clap::Parser;
use sph_sim::core::{D3, lattice};
use sph_sim::glam::{DMat3, DVec2, DVec3};
use sph_sim::prelude::*;
use sph_sim::surface_tension::{
    Calibration, FreeSurfaceTest, SurfaceContext, SurfaceLimits, SurfaceTensionError, WallContact,
};
use sph_verify::cases::{fitted_cap_angle, print_mode_crossings};

type S = D3<f64>;

/// Size of the fixed per-particle displacement the topology is found on, in spacings.
const JITTER: f64 = 1e-3;
/// A fan triangle whose normal makes more than this angle's cosine with the particle's normal
/// is a fold, not surface, and is left out.
const FOLD_COS: f64 = 0.3;

/// A particle whose nearest wall particle is closer than this many spacings touches the wall.
const WALL_TOUCH: f64 = 1.5;
/// A particle touching a wall whose outward normal lies within this angle of the inward wall
/// normal (rad) faces the wall, not the gas: the liquid's bottom layer, not a free surface.
const INTO_WALL: f64 = core::f64::consts::FRAC_PI_6;
/// `|n_tri . n_wall|` above which a fan triangle of three wall-touching particles lies along
/// the wall (solid-liquid interface, not free surface).
const ALONG_WALL: f64 = 0.5;
/// Stiffness of the wall's hold on a contact-line particle, sigma/d per spacing of height off
/// its resting height d above the first wall row, per spacing of line.
const HOLD_STIFFNESS: f64 = 10.0;

/// A fixed pseudo-random vector in the unit cube about zero for particle `i` (splitmix64).
fn jitter(i: usize) -> DVec3 {
    let mut z = (i as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut next = || {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    DVec3::new(next(), next(), next())
}

/// Two unit vectors completing `n` to an orthonormal basis.
fn tangents(n: DVec3) -> (DVec3, DVec3) {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t1 = n.cross(a).normalize();
    (t1, n.cross(t1))
}

/// The convex hull of `points` (counter-clockwise, collinear points left out), as indices
/// into `points` (Andrew's monotone chain).
fn hull(points: &[DVec2]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x).then(points[a].y.total_cmp(&points[b].y)));
    if order.len() < 3 {
        return order;
    }
    let turn = |o: usize, a: usize, b: usize| (points[a] - points[o]).perp_dot(points[b] - points[o]);
    let mut out: Vec<usize> = Vec::with_capacity(2 * order.len());
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &usize>> =
            if pass == 0 { Box::new(order.iter()) } else { Box::new(order.iter().rev()) };
        for &p in iter {
            while out.len() >= start + 2 && turn(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

/// The forces `-tension grad_v A` (N) on the vertices `(i, a, b)` of a triangle with `x_a -
/// x_i = xa` and `x_b - x_i = xb` (m), `tension` in N/m: `grad_i A = (x_a - x_b) x n / 2` and
/// cyclically, `n` the triangle's unit normal. They sum to zero and, as the gradient of a
/// rotation-invariant area, have no net torque.
fn fan_forces(tension: f64, xa: DVec3, xb: DVec3) -> [DVec3; 3] {
    let normal = xa.cross(xb).normalize();
    let k = -0.5 * tension;
    [(xa - xb).cross(normal) * k, xb.cross(normal) * k, -xa.cross(normal) * k]
}

/// Constant surface tension on the triangulated free surface (3D).
#[derive(Clone, Debug)]
struct AreaTension {
    /// Surface tension, N/m.
    sigma: f64,
    /// The lattice the solver calibrated the model on (spacing, cut-off, rest density).
    lattice: Option<Calibration>,
    /// Damping ratio beta of the surface viscosity (dimensionless, >= 0; 3 here, 0 for none).
    damping: f64,
    /// Damping ratio of the contact line's friction along the wall (dimensionless, >= 0; 6
    /// here, `LineTension`'s).
    line_friction: f64,
    /// Each fluid particle's wall contact where it touches a wall (nearest wall particle
    /// within `WALL_TOUCH` d), rebuilt with the umbrellas.
    touching: Vec<Option<WallContact<S>>>,
    /// The contact line: `(i, a, b)` for every wall-touching surface particle `i` whose
    /// umbrella is open, `a` and `b` the ring neighbours either side of the gap.
    lines: Vec<(usize, usize, usize)>,
    /// The fan triangles `[i, a, b]` of every surface particle `i`'s umbrella, rebuilt at
    /// every evaluation.
    fans: Vec<[usize; 3]>,
    /// Each surface particle's ring `(i, first, count)` into `ring` (its umbrella
    /// neighbours), for the surface viscosity; only particles with a closed umbrella.
    rings: Vec<(usize, usize, usize)>,
    /// The ring neighbours, concatenated.
    ring: Vec<usize>,
    /// How many particles the last evaluation found on the surface.
    surface: usize,
}

impl AreaTension {
    fn new(sigma: f64, damping: f64, line_friction: f64) -> Self {
        Self {
            sigma,
            damping,
            line_friction,
            touching: Vec::new(),
            lines: Vec::new(),
            lattice: None,
            fans: Vec::new(),
            rings: Vec::new(),
            ring: Vec::new(),
            surface: 0,
        }
    }

    /// Outward unit normal of each surface particle, `None` for the others: the crate's
    /// default [`FreeSurfaceTest`], and a particle touching a wall does not face it.
    fn surface_normals<K: Kernel<S>>(
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        lattice: &Calibration,
        touching: &[Option<WallContact<S>>],
    ) -> Vec<Option<DVec3>> {
        let cos_into = INTO_WALL.cos();
        (0..ctx.pos.len())
            .map(|i| {
                let n = ctx.free_surface_normal(kernel, lattice.spacing, &FreeSurfaceTest::default(), i)?;
                // The liquid's bottom layer along a wall faces the wall, not the gas.
                match touching[i] {
                    Some(c) if n.dot(c.normal) < -cos_into => None,
                    _ => Some(n),
                }
            })
            .collect()
    }

    /// The surface particles with at least one fan triangle, in index order.
    fn surface_particles(&self) -> Vec<usize> {
        let mut ids: Vec<usize> = self.fans.iter().map(|f| f[0]).collect();
        ids.dedup();
        ids
    }

    /// Rebuilds every surface particle's umbrella.
    fn rebuild<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) {
        self.fans.clear();
        self.rings.clear();
        self.ring.clear();
        self.lines.clear();
        let Some(lattice) = self.lattice else { return };
        let touch = WALL_TOUCH * lattice.spacing;
        let wall_volume = lattice.mass() / lattice.rest_density;
        self.touching = if ctx.walls.is_empty() {
            vec![None; ctx.pos.len()]
        } else {
            (0..ctx.pos.len())
                .map(|i| ctx.wall_contact(kernel, wall_volume, i).filter(|c| c.distance < touch))
                .collect()
        };
        let normals = Self::surface_normals(kernel, ctx, &lattice, &self.touching);
        self.surface = normals.iter().flatten().count();
        let shake = JITTER * lattice.spacing;
        let mut ids = Vec::new();
        let mut projected = Vec::new();
        for i in 0..ctx.pos.len() {
            let Some(n) = normals[i] else { continue };
            let (t1, t2) = tangents(n);
            let x_i = ctx.pos[i] + jitter(i) * shake;
            ids.clear();
            projected.clear();
            for &j in ctx.neighbors.neighbors(i) {
                let j = j as usize;
                if j == i || normals[j].is_none() {
                    continue;
                }
                let x = ctx.periodic.displacement(ctx.pos[j] + jitter(j) * shake, x_i);
                let p = DVec2::new(x.dot(t1), x.dot(t2));
                let r2 = p.length_squared();
                if r2 > 0.0 {
                    ids.push(j);
                    // Inverted in the unit circle: the hull's vertices are the Delaunay
                    // neighbours of the origin.
                    projected.push(p / r2);
                }
            }
            let ring = hull(&projected);
            if ring.len() < 3 {
                continue;
            }
            let mut closed = true;
            let mut gap = None;
            for k in 0..ring.len() {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                let (ja, jb) = (ids[a], ids[b]);
                // The origin must lie inside the edge a -> b, else the gap between a and b
                // is a boundary of the surface (or a hole), not a triangle.
                if projected[a].perp_dot(projected[b]) <= 0.0 {
                    closed = false;
                    gap.get_or_insert((ja, jb));
                    continue;
                }
                let xa = ctx.periodic.displacement(ctx.pos[ja], ctx.pos[i]);
                let xb = ctx.periodic.displacement(ctx.pos[jb], ctx.pos[i]);
                let normal = xa.cross(xb);
                if normal.length() == 0.0 || normal.normalize().dot(n).abs() < FOLD_COS {
                    closed = false;
                    continue;
                }
                // Three particles touching a wall, in a triangle along it: solid-liquid
                // interface, not free surface; the gap it leaves is the contact line.
                if let (Some(c), Some(_), Some(_)) = (self.touching[i], self.touching[ja], self.touching[jb])
                    && normal.normalize().dot(c.normal).abs() > ALONG_WALL
                {
                    closed = false;
                    gap.get_or_insert((ja, jb));
                    continue;
                }
                self.fans.push([i, ja, jb]);
            }
            if let (Some((a, b)), Some(_)) = (gap, self.touching[i]) {
                self.lines.push((i, a, b));
            }
            if closed {
                self.rings.push((i, self.ring.len(), ring.len()));
                self.ring.extend(ring.iter().map(|&k| ids[k]));
            }
        }
    }

    /// The fan triangle `[i, a, b]`'s vertices relative to `i` (periodic wrap taken), m.
    fn triangle(ctx: &SurfaceContext<'_, S>, [i, a, b]: [usize; 3]) -> (DVec3, DVec3) {
        (ctx.periodic.displacement(ctx.pos[a], ctx.pos[i]), ctx.periodic.displacement(ctx.pos[b], ctx.pos[i]))
    }

    /// The membrane force `-grad U` on every particle, N (zero off the surface): `-(sigma/3)
    /// grad_v A` from every fan triangle on each of its vertices `v`, with `grad_i A = (x_a -
    /// x_b) x n / 2` and cyclically for the triangle `(i, a, b)` with unit normal `n`.
    fn membrane(&self, ctx: &SurfaceContext<'_, S>) -> Vec<DVec3> {
        let mut force = vec![DVec3::ZERO; ctx.pos.len()];
        for &fan in &self.fans {
            let (xa, xb) = Self::triangle(ctx, fan);
            for (v, f) in fan.into_iter().zip(fan_forces(self.sigma / 3.0, xa, xb)) {
                force[v] += f;
            }
        }
        force
    }

    /// Hands each surface particle `i`'s membrane force `force[i]` (N) to its fluid neighbours
    /// `j` (itself included) in the shares `s_ij = W_ij (alpha + beta . y_ij)`, `y_ij` the part
    /// of `x_j - x_i` across the force, with `alpha` and `beta` such that `sum_j s_ij = 1` and
    /// `sum_j s_ij y_ij = 0`: the shares keep the force and its line of action, so they add no
    /// torque (Shepard shares `W_ij / sum_k W_ik` where that 3x3 system is singular). Calls
    /// `apply(j, i, f)` with each share `f` (N).
    fn spread<K: Kernel<S>>(
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        force: &[DVec3],
        mut apply: impl FnMut(usize, usize, DVec3),
    ) {
        let h = kernel.smoothing_length();
        for (i, &f) in force.iter().enumerate() {
            if f == DVec3::ZERO {
                continue;
            }
            let (t1, t2) = tangents(f.normalize());
            let near = ctx.neighbors.neighbors(i);
            // Weights and the offsets across the force, in units of h.
            let terms: Vec<(f64, DVec2)> = near
                .iter()
                .map(|&j| {
                    let x = ctx.periodic.displacement(ctx.pos[j as usize], ctx.pos[i]);
                    (kernel.w(x.length()), DVec2::new(x.dot(t1), x.dot(t2)) / h)
                })
                .collect();
            // [sum w, sum w y^T; sum w y, sum w y y^T] (alpha, beta) = (1, 0).
            let mut m = DMat3::ZERO;
            for &(w, y) in &terms {
                let v = DVec3::new(1.0, y.x, y.y);
                m += DMat3::from_cols(v * (w * v.x), v * (w * v.y), v * (w * v.z));
            }
            let total: f64 = terms.iter().map(|t| t.0).sum();
            let c = if m.determinant().abs() > 1e-9 * total.powi(3) {
                m.inverse() * DVec3::X
            } else {
                DVec3::new(1.0 / total, 0.0, 0.0)
            };
            for (&j, &(w, y)) in near.iter().zip(&terms) {
                apply(j as usize, i, f * (w * (c.x + c.y * y.x + c.z * y.y)));
            }
        }
    }

    /// The wall's part at the contact line: on every contact-line particle `i` (see `lines`),
    /// with `n` the wall normal, `t` the direction along the wall away from the liquid (against
    /// the fluid colour gradient's part along the wall) and `L` its share of the line (half the
    /// distances along the wall to the ring neighbours either side of its umbrella's gap):
    /// - the Young force `sigma cos(theta) L t`, added to `force[i]` (N), the membrane force,
    ///   for the caller to spread with it;
    /// - the wall's hold, added to `acc` (m/s^2) like the rest: `-(F_i . n) n` for its membrane
    ///   force `F_i`, plus the spring
    ///   `HOLD_STIFFNESS sigma L / d (d - z) n` on its height `z` above the first wall row, with
    ///   damping `-beta gamma_L (v . n) n`;
    /// - the line's friction `-beta_l gamma_L (v . t) t`,
    ///
    /// with `gamma_L = sqrt(2 sigma rho0 d^3) L / d`, `LineTension`'s wall terms per length of line.
    fn contact_line<K: Kernel<S>>(
        &self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        force: &mut [DVec3],
        acc: &mut [DVec3],
    ) {
        let Some(lattice) = self.lattice else { return };
        let d = lattice.spacing;
        let scale = (2.0 * self.sigma * lattice.rest_density * d.powi(3)).sqrt();
        for &(i, a, b) in &self.lines {
            let Some(contact) = self.touching[i] else { continue };
            let n = contact.normal;
            let along = |x: DVec3| x - n * x.dot(n);
            let x_i = ctx.pos[i];
            let g_fluid: DVec3 = ctx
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
            let t = -along(g_fluid).normalize_or_zero();
            let length = 0.5
                * (along(ctx.periodic.displacement(ctx.pos[a], x_i)).length()
                    + along(ctx.periodic.displacement(ctx.pos[b], x_i)).length());
            let hold = -force[i].dot(n) + HOLD_STIFFNESS * self.sigma * length * (1.0 - contact.height / d);
            force[i] += t * (self.sigma * contact.cos_theta * length);
            let mut f = n * hold;
            if let Some(vel) = ctx.vel {
                let gamma = scale * length / d;
                f -= n * (self.damping * gamma * vel[i].dot(n));
                f -= t * (self.line_friction * gamma * vel[i].dot(t));
            }
            acc[i] += f / ctx.mass[i];
        }
    }

    /// The surface viscosity's forces, added to `acc` (m/s^2); see the module docs.
    fn damp(&self, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec3]) {
        let (Some(vel), Some(lattice)) = (ctx.vel, self.lattice) else { return };
        if self.damping == 0.0 {
            return;
        }
        let gamma = self.damping * (4.0 * self.sigma * lattice.rest_density * lattice.spacing.powi(3)).sqrt();
        for &(i, first, count) in &self.rings {
            let ring = &self.ring[first..first + count];
            for &j in ring {
                // Each mutual umbrella edge is met twice; half the force each time.
                let e = ctx.periodic.displacement(ctx.pos[i], ctx.pos[j]).normalize();
                let f = e * (-0.5 * gamma * (vel[i] - vel[j]).dot(e));
                acc[i] += f / ctx.mass[i];
                acc[j] -= f / ctx.mass[j];
            }
            let mean = ring.iter().map(|&j| vel[j]).sum::<DVec3>() / count as f64;
            let f = (vel[i] - mean) * (-gamma);
            acc[i] += f / ctx.mass[i];
            for &j in ring {
                acc[j] -= f / (count as f64 * ctx.mass[j]);
            }
        }
    }
}

impl SurfaceTension<S> for AreaTension {
    fn name(&self) -> &'static str {
        "area-tension"
    }
    fn sigma(&self) -> f64 {
        self.sigma
    }
    fn calibrate(&mut self, lattice: &Calibration) -> Result<(), SurfaceTensionError> {
        // Nothing to fit: the tension is sigma itself.
        self.lattice = Some(*lattice);
        Ok(())
    }
    fn accelerate<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec3]) {
        self.rebuild(kernel, ctx);
        let mut force = self.membrane(ctx);
        // The contact line's Young force is spread with the membrane's; its hold, friction and
        // damping act on the line particles themselves.
        self.contact_line(kernel, ctx, &mut force, acc);
        Self::spread(kernel, ctx, &force, |j, _, f| acc[j] += f / ctx.mass[j]);
        self.damp(ctx, acc);
    }
    fn limits(&self) -> SurfaceLimits {
        // The capillary-wave limit; a constant tension has no pair stiffness.
        self.lattice.map_or(SurfaceLimits::NONE, |l| {
            SurfaceLimits::evaluate(self.sigma, l.smoothing_length(), l.rest_density, 0.0, l.mass())
        })
    }
    fn virial_pressure_into<K: Kernel<S>>(
        &mut self,
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        out: &mut [f64],
    ) -> bool {
        // sum_k p_v,k V_k = (1/D) sum_k x_k . F_k, and with the spread F_k = sum_i s_ik F_i
        // that is (1/D) [sum_i x_i . F_i + sum_i sum_k s_ik (x_k - x_i) . F_i]: the first
        // sum is -(sigma/3) 2 A per fan triangle (A is homogeneous of degree 2 in the
        // positions), a third of it to each vertex; each term of the second goes to its k.
        self.rebuild(kernel, ctx);
        out.fill(0.0);
        for &fan in &self.fans {
            let (xa, xb) = Self::triangle(ctx, fan);
            let area = 0.5 * xa.cross(xb).length();
            for k in fan {
                out[k] -= 2.0 * self.sigma * area * ctx.density[k] / (27.0 * ctx.mass[k]);
            }
        }
        let membrane = self.membrane(ctx);
        Self::spread(kernel, ctx, &membrane, |k, i, f| {
            out[k] += ctx.periodic.displacement(ctx.pos[k], ctx.pos[i]).dot(f) * ctx.density[k]
                / (3.0 * ctx.mass[k]);
        });
        true
    }
    fn potential_energy<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        self.rebuild(kernel, ctx);
        let area: f64 = self
            .fans
            .iter()
            .map(|&fan| {
                let (xa, xb) = Self::triangle(ctx, fan);
                0.5 * xa.cross(xb).length()
            })
            .sum();
        Some(self.sigma * area / 3.0)
    }
}

#[derive(Parser, Debug)]
#[command(about = "A user-written 3D surface-tension model (membrane area tension) on the 3D Laplace drop")]
struct Args {
    /// Sphere radius over particle spacing, R/d (4 to 20).
    #[arg(long, default_value_t = 10)]
    resolution: usize,
    /// Damping ratio of the surface viscosity (>= 0; 0 for none).
    #[arg(long, default_value_t = 3.0)]
    damping: f64,
    /// Run the l = 2 oscillation of a spheroid released at rest instead of the Laplace drop.
    #[arg(long)]
    oscillate: bool,
    /// Print the Laplace drop's end state, its virial pressure in shells of one spacing.
    #[arg(long)]
    profile: bool,
    /// Run the static contact angle instead: a block of a hemisphere's volume (R = 5 mm)
    /// released on an Adami floor, for 60, 90, 120, 150 and 160 deg.
    #[arg(long)]
    contact: bool,
    /// With `--contact`, only this angle (0 to 180 deg), traced every 0.025 s.
    #[arg(long)]
    angle: Option<f64>,
    /// Damping ratio of the contact line's friction along the wall (>= 0).
    #[arg(long, default_value_t = 6.0)]
    line_friction: f64,
}

const RHO0: f64 = 1000.0;
const SIGMA: f64 = 1.0;
/// Side of the starting cube, m (the `laplace-3d` case's).
const SIDE: f64 = 0.01;
/// Run time, s (the `laplace-3d` case's); the pressure is averaged over the second half.
const T_END: f64 = 0.3;

/// A zero-gravity 3D drop of `fluid` particles at spacing `d` (m) with viscosity `eta` (Pa s)
/// and the area tension with surface-viscosity ratio `damping`: h/d = 1.15, Wendland C4, the
/// crate's default density scheme, c = 20 m/s.
fn drop(d: f64, eta: f64, damping: f64, fluid: &[DVec3]) -> Result<Drop, BuildError> {
    scene(d, eta, fluid).surface_tension(AreaTension::new(SIGMA, damping, 0.0)).build()
}

/// The drops' scene without its surface model: h/d = 1.15, Wendland C4, the crate's default
/// density scheme, c = 20 m/s, zero gravity, `fluid` at spacing `d` (m), viscosity `eta`
/// (Pa s).
fn scene(d: f64, eta: f64, fluid: &[DVec3]) -> SimulationBuilder<S> {
    SimulationBuilder::<S>::new(d)
        .smoothing_ratio(1.15)
        .reference_density(RHO0)
        .sound_speed(20.0)
        .viscosity(eta)
        .fluid_positions(fluid)
}

/// Radius of the contact-angle drop's hemisphere, m (the 2D case's half-disc radius).
const CAP_R: f64 = 0.005;
/// The contact-angle run time, s (the 2D case's).
const CAP_T: f64 = 0.15;

/// The static contact angle `2 atan(h_c / a)`, degrees, of particles at spacing `d` (m)
/// resting on the wall z = 0 (exact for a spherical cap): the cap height `h_c` is the top
/// particle's centre plus d/2, the base radius `a` the largest distance of a particle within
/// d of the wall from their centroid, plus d/2; 180 when none is within d of the wall. Above
/// 90 deg it reads low: the bottom layer's centres sit d/2 up, where the overhanging surface
/// is wider than at the wall by `(d/2) cot(pi - theta)` (0.87 d at 150 deg), and the base of
/// a drop at a high angle is a few spacings across.
fn cap_angle(pos: &[DVec3], d: f64) -> f64 {
    let top = pos.iter().map(|x| x.z).fold(f64::MIN, f64::max) + 0.5 * d;
    let base: Vec<DVec2> = pos.iter().filter(|x| x.z < d).map(|x| DVec2::new(x.x, x.y)).collect();
    if base.is_empty() {
        return 180.0;
    }
    let c = base.iter().copied().sum::<DVec2>() / base.len() as f64;
    let a = base.iter().map(|x| (*x - c).length()).fold(0.0, f64::max) + 0.5 * d;
    2.0 * (top / a).atan().to_degrees()
}

/// The static contact angle in 3D: a square block of a hemisphere's volume (R = 5 mm at
/// R/d = `n`, about `R (2 pi / 3)^(1/3)` wide and high) released on an Adami floor (3 layers,
/// 2R either side) with wetting `theta`, zero gravity, nu = 1e-4 m^2/s, 0.15 s; the angle
/// from the sphere the free surface lies on ([`fitted_cap_angle`], its rms distance reported
/// beside it) and, beside
/// it, from the 2D case's cap measure [`cap_angle`]. Each angle's run is reported, a blow-up
/// included; with one angle, the angles every 0.025 s too.
fn contact(
    n: usize,
    damping: f64,
    line_friction: f64,
    angles: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    use sph_sim::boundary::Wetting;
    let d = CAP_R / n as f64;
    // k x k columns of `high` particles, k d about R (2 pi / 3)^(1/3): the hemisphere's volume
    // to the nearest layer.
    let k = (CAP_R * (2.0 * core::f64::consts::PI / 3.0).cbrt() / d).round() as usize;
    let high =
        ((2.0 / 3.0) * core::f64::consts::PI * CAP_R.powi(3) / (k * k) as f64 / d.powi(3)).round() as usize;
    let half = 0.5 * k as f64 * d;
    let fluid = lattice::cell_centred_lattice::<S>(DVec3::new(-half, -half, 0.0), [k, k, high], d);
    let (wide, layers) = (2 * n, 3);
    let floor = lattice::cell_centred_lattice::<S>(
        DVec3::new(-(wide as f64) * d, -(wide as f64) * d, -(layers as f64) * d),
        [2 * wide, 2 * wide, layers],
        d,
    );
    println!(
        "3D contact angle: block of a hemisphere's volume, R = {:.1} mm at R/d = {n}, {} particles on an Adami floor, {CAP_T} s",
        1e3 * CAP_R,
        fluid.len()
    );
    let volume = fluid.len() as f64 * d.powi(3);
    println!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "requested", "sphere", "error", "rms/d", "cap", "steps"
    );
    let measure = |sim: &Drop| {
        let x = sim.fluid().pos();
        let surface: Vec<DVec3> =
            sim.surface_tension().surface_particles().into_iter().map(|i| x[i]).collect();
        (fitted_cap_angle(&surface, d, volume), cap_angle(x, d))
    };
    for &theta in angles {
        let wall = WallSet::new(floor.clone())?.with_wetting(Wetting::ContactAngle(theta))?;
        let mut sim = scene(d, 1e-4 * RHO0, &fluid)
            .wall(wall)
            .surface_tension(AreaTension::new(SIGMA, damping, line_friction))
            .build()?;
        let mut next_print = 0.0;
        while sim.time() < CAP_T {
            if let Err(e) = sim.step() {
                println!(
                    "{theta:>10.0} {:>10} {:>10} {:>10} {:>10} {:>8}  ({e})",
                    "-",
                    "-",
                    "-",
                    "-",
                    sim.steps()
                );
                break;
            }
            if angles.len() == 1 && sim.time() >= next_print {
                let m = sim.surface_tension();
                let (sphere, cap) = measure(&sim);
                println!(
                    "    t = {:.3} s: {:.1} deg (cap {cap:.1} deg; {} surface particles, {} on the contact line)",
                    sim.time(),
                    sphere.map_or(f64::NAN, |s| s.angle),
                    m.surface,
                    m.lines.len()
                );
                next_print += 0.025;
            }
        }
        if sim.time() >= CAP_T {
            let (sphere, cap) = measure(&sim);
            let Some(s) = sphere else {
                println!(
                    "{theta:>10.0} {:>10} {:>10} {:>10} {cap:>10.1} {:>8}  (no sphere fit)",
                    "-",
                    "-",
                    "-",
                    sim.steps()
                );
                continue;
            };
            println!(
                "{theta:>10.0} {:>10.1} {:>+10.1} {:>10.3} {cap:>10.1} {:>8}",
                s.angle,
                s.angle - theta,
                s.rms / d,
                sim.steps()
            );
            if angles.len() == 1 {
                println!(
                    "    sphere: centre {:.2} d above the wall, {:.2} d through the surface particles, the liquid's {:.2} d",
                    s.centre_height / d,
                    s.fitted / d,
                    s.liquid / d
                );
            }
        }
    }
    Ok(())
}

/// The drop simulation: the crate's defaults with the area tension as the surface model.
type Drop = Simulation<S, WendlandC4<S>, Tait<f64>, (), sph_sim::rheology::Newtonian<f64>, AreaTension>;

/// The l = 2 oscillation of a drop (R = 10 mm at R/d = `n`, sigma = 1 N/m, nu = 1e-5 m^2/s as
/// in the 2D `oscillating-drop` case): the prolate spheroid `a = R (1 + e)`, `b = c =
/// R / sqrt(1 + e)` (e = 0.1, the sphere's volume) cut from the lattice and released at rest;
/// the period from the zero crossings of `Q = sum (x^2 - (y^2 + z^2) / 2)` over 2.3 periods of
/// Rayleigh's `omega^2 = l (l - 1) (l + 2) sigma / (rho R^3) = 8 sigma / (rho R^3)`.
fn oscillate(n: usize, damping: f64) -> Result<(), Box<dyn std::error::Error>> {
    let (radius, e) = (0.01, 0.1);
    let d = radius / n as f64;
    let (a, b) = (radius * (1.0 + e), radius / (1.0 + e).sqrt());
    let m = (a / d).ceil() as usize + 1;
    let block = lattice::cell_centred_lattice::<S>(DVec3::splat(-(m as f64) * d), [2 * m, 2 * m, 2 * m], d);
    let fluid: Vec<DVec3> = block
        .into_iter()
        .filter(|x| (x.x / a).powi(2) + (x.y.powi(2) + x.z.powi(2)) / (b * b) < 1.0)
        .collect();
    let mut sim = drop(d, 1e-5 * RHO0, damping, &fluid)?;
    let period = 2.0 * core::f64::consts::PI * (RHO0 * radius.powi(3) / (8.0 * SIGMA)).sqrt();
    println!(
        "3D mode-2 drop: R = 10 mm, R/d = {n}, e = {e}, {} particles; Rayleigh period {:.2} ms",
        fluid.len(),
        1e3 * period
    );
    let moment = |x: &[DVec3]| {
        let c = x.iter().copied().sum::<DVec3>() / x.len() as f64;
        x.iter().map(|x| (x.x - c.x).powi(2) - 0.5 * ((x.y - c.y).powi(2) + (x.z - c.z).powi(2))).sum::<f64>()
    };
    let q0 = moment(sim.fluid().pos());
    print_mode_crossings(q0, period, 2.3 * period, || {
        sim.step()?;
        Ok::<_, Box<dyn std::error::Error>>((sim.time(), moment(sim.fluid().pos()), sim.steps()))
    })?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if !(4..=20).contains(&args.resolution) {
        return Err(format!("--resolution {} must be within 4..=20", args.resolution).into());
    }
    if !(args.damping.is_finite() && args.damping >= 0.0) {
        return Err(format!("--damping {} must be finite and >= 0", args.damping).into());
    }
    if !(args.line_friction.is_finite() && args.line_friction >= 0.0) {
        return Err(format!("--line-friction {} must be finite and >= 0", args.line_friction).into());
    }
    if args.contact {
        let angles = args.angle.map_or(vec![60.0, 90.0, 120.0, 150.0, 160.0], |a| vec![a]);
        if angles.iter().any(|a| !(0.0..=180.0).contains(a)) {
            return Err(format!("--angle {:?} must be within 0..=180 degrees", args.angle).into());
        }
        contact(args.resolution, args.damping, args.line_friction, &angles)
    } else if args.oscillate {
        oscillate(args.resolution, args.damping)
    } else {
        laplace(args.resolution, args.damping, args.profile)
    }
}

/// The `laplace-3d` case's drop with the area tension: the cube of side 10 mm at R/d = `n`
/// relaxing to a sphere (R = 6.20 mm) over 0.3 s (nu = 1e-4 m^2/s), the virial pressure of the
/// particles further than 2h inside R averaged over the second half against `2 sigma / R`;
/// with `profile`, the end state's virial pressure in shells one spacing thick.
fn laplace(n: usize, damping: f64, profile: bool) -> Result<(), Box<dyn std::error::Error>> {
    let radius = SIDE * (3.0 / (4.0 * core::f64::consts::PI)).cbrt();
    let side = (n as f64 * SIDE / radius).round() as usize;
    let d = SIDE / side as f64;
    let h = 1.15 * d;
    let cube = lattice::cell_centred_lattice::<S>(DVec3::ZERO, [side, side, side], d);
    let mut sim = drop(d, 1e-4 * RHO0, damping, &cube)?;
    let want = 2.0 * SIGMA / radius;
    let sphere = 4.0 * core::f64::consts::PI * radius * radius;
    println!(
        "3D Laplace drop: cube {side}^3 = {} particles, R = {:.2} mm, R/d = {:.1}; 2 sigma/R = {want:.1} Pa",
        cube.len(),
        1e3 * radius,
        radius / d
    );
    println!(
        "{:>8} {:>16} {:>12} {:>12} {:>8} {:>8}",
        "t (s)", "interior p (Pa)", "U/(4 pi R^2 sigma)", "kinetic (J)", "surface", "fans"
    );
    let (mut sum, mut samples, mut next_print) = (0.0, 0usize, 0.0);
    while sim.time() < T_END {
        sim.step()?;
        if sim.steps() % 10 != 0 {
            continue;
        }
        let p = sim.virial_pressure().ok_or("no virial pressure")?;
        let x = sim.fluid().pos();
        let c = x.iter().copied().sum::<DVec3>() / x.len() as f64;
        let inside: Vec<f64> = x
            .iter()
            .zip(&p)
            .filter(|(x, _)| (**x - c).length() < radius - 2.0 * h)
            .map(|(_, p)| *p)
            .collect();
        let mean = inside.iter().sum::<f64>() / inside.len().max(1) as f64;
        if sim.time() >= next_print {
            let e = sim.energy();
            let m = sim.surface_tension();
            println!(
                "{:>8.3} {:>16.1} {:>18.4} {:>12.3e} {:>8} {:>8}",
                sim.time(),
                mean,
                e.surface.unwrap_or(0.0) / (SIGMA * sphere),
                e.kinetic,
                m.surface,
                m.fans.len()
            );
            next_print += 0.025;
        }
        if sim.time() > 0.5 * T_END {
            sum += mean;
            samples += 1;
        }
    }
    if profile {
        let p = sim.virial_pressure().ok_or("no virial pressure")?;
        let x = sim.fluid().pos();
        let c = x.iter().copied().sum::<DVec3>() / x.len() as f64;
        let shells = (radius / d).ceil() as usize + 3;
        let mut acc = vec![(0.0, 0usize); shells];
        for (x, p) in x.iter().zip(&p) {
            let k = (((*x - c).length() / d) as usize).min(shells - 1);
            acc[k].0 += p;
            acc[k].1 += 1;
        }
        for (k, (s, n)) in acc.iter().enumerate().filter(|(_, (_, n))| *n > 0) {
            println!(
                "r/d in [{k}, {}): {n:>6} particles, mean virial pressure {:>8.1} Pa",
                k + 1,
                s / *n as f64
            );
        }
    }
    let mean = sum / samples.max(1) as f64;
    println!(
        "mean over {:.2}-{T_END} s: {mean:.1} Pa, {:+.1} % of 2 sigma/R ({} steps)",
        0.5 * T_END,
        100.0 * (mean / want - 1.0),
        sim.steps()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_sim::core::{Csr, Par, Periodicity};

    #[test]
    fn fan_forces_are_minus_the_area_gradient() {
        // A scalene triangle off the axes; central differences of its area, step 1e-7 m.
        let (xi, xa, xb) =
            (DVec3::new(0.1, -0.2, 0.3), DVec3::new(1.3, 0.1, -0.2), DVec3::new(0.2, 0.9, 0.5));
        let area = |p: [DVec3; 3]| 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        let forces = fan_forces(0.7, xa - xi, xb - xi);
        let (eps, base) = (1e-7, [xi, xa, xb]);
        for v in 0..3 {
            for axis in 0..3 {
                let (mut up, mut down) = (base, base);
                up[v][axis] += eps;
                down[v][axis] -= eps;
                let gradient = (area(up) - area(down)) / (2.0 * eps);
                assert!((forces[v][axis] + 0.7 * gradient).abs() < 1e-8, "vertex {v}, axis {axis}");
            }
        }
        let torque: DVec3 = base.iter().zip(&forces).map(|(x, f)| x.cross(*f)).sum();
        assert!(forces.iter().sum::<DVec3>().length() < 1e-15 && torque.length() < 1e-15);
    }

    #[test]
    fn inverted_hull_is_the_delaunay_ring() {
        // A triangular lattice about the origin: the six neighbours at d are its Delaunay
        // ring; the six at sqrt(3) d, between them, are not.
        let mut points = Vec::new();
        for k in 0..6 {
            let a = k as f64 * core::f64::consts::FRAC_PI_3;
            points.push(DVec2::from_angle(a));
            points.push(DVec2::from_angle(a + core::f64::consts::FRAC_PI_6) * 3f64.sqrt());
        }
        let inverted: Vec<DVec2> = points.iter().map(|p| *p / p.length_squared()).collect();
        let ring = hull(&inverted);
        assert_eq!(ring.len(), 6);
        assert!(ring.iter().all(|&k| (points[k].length() - 1.0).abs() < 1e-12));
        // Counter-clockwise: every consecutive pair turns left about the origin.
        assert!((0..6).all(|k| inverted[ring[k]].perp_dot(inverted[ring[(k + 1) % 6]]) > 0.0));
    }

    /// A ball of radius 5 d cut from the lattice (d = 1 mm) with each particle moved by up to
    /// `shake` d along each axis, the model calibrated on it and evaluated there with fluid
    /// neighbour lists within 2h (self included): the positions, the model, the force on every
    /// particle (N) and the virial pressure (Pa).
    fn evaluated_ball(shake: f64) -> (Vec<DVec3>, AreaTension, Vec<DVec3>, Vec<f64>) {
        let d = 1e-3;
        let block = lattice::cell_centred_lattice::<S>(DVec3::splat(-6.0 * d), [12, 12, 12], d);
        let pos: Vec<DVec3> = block
            .into_iter()
            .enumerate()
            .map(|(k, x)| x + jitter(k + 1000) * (2.0 * shake * d))
            .filter(|x| x.length() < 5.0 * d)
            .collect();
        let cutoff = 2.3 * d;
        let lists: Vec<Vec<u32>> = pos
            .iter()
            .map(|x| (0..pos.len() as u32).filter(|&j| (pos[j as usize] - *x).length() < cutoff).collect())
            .collect();
        let csr = Csr::from_lists(&lists);
        let mut model = AreaTension::new(SIGMA, 3.0, 6.0);
        model.calibrate(&Calibration::new::<S>(d, cutoff, RHO0).unwrap()).unwrap();
        let kernel = WendlandC4::<S>::new(0.5 * cutoff).unwrap();
        let n = pos.len();
        let (mass, density) = (vec![RHO0 * d.powi(3); n], vec![RHO0; n]);
        let periodic = Periodicity::<S>::none();
        let ctx = SurfaceContext::new(&pos, &mass, &density, &csr, &[], &periodic, Par::Seq);
        let mut acc = vec![DVec3::ZERO; n];
        model.accelerate(&kernel, &ctx, &mut acc);
        let force = acc.iter().zip(&mass).map(|(a, m)| *a * *m).collect();
        let mut virial = vec![0.0; n];
        assert!(model.virial_pressure_into(&kernel, &ctx, &mut virial));
        (pos, model, force, virial)
    }

    #[test]
    fn ball_feels_no_net_force_and_the_virial_matches_the_forces() {
        let (pos, model, force, virial) = evaluated_ball(0.0);
        let scale: f64 = force.iter().map(|f| f.length()).sum();
        assert!(model.surface > 0 && scale > 0.0);
        // Linear momentum to round-off: the spread keeps the fan forces' zero sum.
        assert!(force.iter().sum::<DVec3>().length() < 1e-13 * scale);
        // The surface pulls the ball in.
        assert!(pos.iter().zip(&force).map(|(x, f)| x.dot(*f)).sum::<f64>() < 0.0);
        // The virial pressure hands out (1/3) sum_k x_k . F_k over the volumes V_k = d^3.
        let from_pressure: f64 = virial.iter().map(|p| 3.0 * p * 1e-9).sum();
        let from_forces: f64 = pos.iter().zip(&force).map(|(x, f)| x.dot(*f)).sum();
        assert!(
            (from_pressure - from_forces).abs() < 1e-10 * from_forces.abs(),
            "{from_pressure} {from_forces}"
        );
    }

    #[test]
    fn spread_membrane_forces_have_no_net_torque() {
        // A disordered ball (each particle moved by up to 0.3 d per axis), no symmetry to help.
        let (pos, model, force, _) = evaluated_ball(0.3);
        let c = pos.iter().copied().sum::<DVec3>() / pos.len() as f64;
        let scale: f64 = force.iter().zip(&pos).map(|(f, x)| f.length() * (*x - c).length()).sum();
        let torque: DVec3 = force.iter().zip(&pos).map(|(f, x)| (*x - c).cross(*f)).sum();
        assert!(model.fans.len() > 100 && scale > 0.0);
        assert!(torque.length() < 1e-12 * scale, "torque {:e} of {scale:e}", torque.length());
        assert!(force.iter().sum::<DVec3>().length() * 5e-3 < 1e-12 * scale);
    }
}
