//! A surface-tension model that is not in the crate, in one `impl SurfaceTension`: a constant
//! line tension `sigma` along the chain of free-surface particles, with a surface viscosity
//! along the chain and a Young force where the chain meets a wall (2D), run on the Laplace
//! drop of physics.md §B.8(a), with `--oscillate` on the mode-2 drop of the `oscillating-drop`
//! case (§B.8(b)), and with `--contact` on the `contact-angle` case's drop on a wetting floor
//! (§B.8(c)).
//!
//! ```sh
//! cargo run --release --example custom_surface_tension                 # Laplace, R/d = 10, ~15 s
//! cargo run --release --example custom_surface_tension -- --resolution 20
//! cargo run --release --example custom_surface_tension -- --oscillate  # mode-2 period, ~5 s
//! cargo run --release --example custom_surface_tension -- --oscillate --resolution 20 --damping 0
//! cargo run --release --example custom_surface_tension -- --contact   # five angles, R/d = 10, ~2 min
//! cargo run --release --example custom_surface_tension -- --contact --angle 150 --resolution 20
//! ```
//!
//! **The model.** Each step, a fluid particle is a surface particle when its colour gradient
//! `g_i = sum_j V_j grad_i W_ij` has `|g_i| h >= 0.2` and no neighbour farther than 0.6 d
//! lies within 45 deg of its outward normal `n_i = -g_i / |g_i|` (the crate's
//! `SurfaceContext::free_surface_normal` with the default `FreeSurfaceTest`). Each surface particle picks its nearest surface
//! neighbour on either side along the tangent; a pair that picks each other is an edge, and
//! each edge pulls its two ends together with the force `sigma` (N/m in 2D, the force per unit
//! depth). So, between changes of the chain, the tension is the potential `U = sigma L` of the
//! chain's length `L`: central, equal and opposite pair forces, and over a closed chain the
//! inward pull adds up to `2 sigma` across any diameter, so the interior carries `sigma / R`
//! whatever the particle arrangement inside. There is no force between bulk particles, unlike
//! the crate's pairwise cohesions ([`Kondo`](sph_sim::prelude::Kondo) and
//! [`Akinci`](sph_sim::prelude::Akinci)), whose bulk tension of order sigma/d the pressure must
//! carry. The surface viscosity (`LineTension::damp`, ratio `--damping`, default 3) damps the
//! chain's particle-scale modes and leaves rigid motion alone; it reads the velocities the
//! solver hands the model (`SurfaceContext::vel`). An edge of the previous evaluation whose
//! two ends both lack an edge now, and are still within 2h, is kept, so a particle the surface
//! test drops for a step (hidden by a pair closer than 0.6 d, say) does not break the chain;
//! and a particle on the chain stays a surface particle until a neighbour lies within 35 deg
//! of its normal (`KEEP_CONE`; 45 deg to join), so that a neighbour sitting on the cone does
//! not flip it in and out of the chain from step to step. The model thus keeps state by
//! particle index (the solver must not reorder the fluid,
//! `SimulationBuilder::sort_every` at its default 0).
//!
//! **At a wall** (`LineTension::contact_line`). The surface test takes the fluid's colour
//! gradient alone and drops a particle touching a wall whose normal lies within 30 deg of the
//! wall (the liquid's bottom row), and an edge between two particles touching a wall and
//! running along it is no edge. A chain end touching a wall is a contact line: it feels the
//! Young force `sigma cos(theta) t` along the wall, away from the liquid (`theta` the wall's
//! `Wetting::ContactAngle`), the wall's hold (the normal part of the end edge's pull taken up,
//! and a stiff spring keeping the end one spacing above the first wall row, so that it does
//! not creep into an Adami wall), and a contact-line friction `-gamma_l (v . t) t` with
//! `gamma_l = beta_l sqrt(2 sigma rho0 d)` (`--line-friction`, beta_l = 6). So the end feels
//! `sigma (cos theta - cos phi)` along the wall, `phi` the angle of the end edge inside the
//! liquid, and the line moves until Young's equation holds.
//!
//! **What it shows** (docs/verification.md, the surface-tension findings; 2D, f64, h/d = 1.15,
//! Wendland C4, the crate's default density scheme, c = 20 m/s; Kondo's figures from the
//! verification cases):
//! - Laplace drop (L = 10 mm square, sigma = 1 N/m, nu = 1e-4, 0.3 s, interior virial pressure
//!   over the second half): -4.1 / -2.1 / -1.2 % of sigma/R at R/d = 10 / 20 / 40 (without
//!   the surface viscosity -0.7 / -1.1 % and a blow-up at step 5,814); Kondo +4.4 / -23.0 /
//!   -47.9 %.
//! - Mode-2 drop (R = 10 mm, e = 0.1, nu = 1e-5, the ellipse cut from the lattice at rest): the
//!   period is 1.1 % short of Rayleigh's at R/d = 40, 2.1 % short at R/d = 20 and 1.3 % long at
//!   R/d = 10, swinging through the circle to -0.81 / +0.73 / -0.68 / +0.63 of its starting
//!   moment at R/d = 40 (-0.76 / +0.65 / -0.59 / +0.50 at R/d = 20); both Kondo and Akinci
//!   freeze at R/d = 20 (no period). Before the surface test's hysteresis the R/d = 40 run
//!   stopped at step 8,848 (a particle at 1.52 rho0; 659 before the kept edges): at 0.31 T a
//!   chain particle's neighbour along a straight facet sat on the 45 deg cone (44.999 deg),
//!   the particle left the chain, and the re-linked chain split in four places; R/d = 20
//!   then read 0.2 % short. Without the surface viscosity the R/d = 20 run stops at step 481
//!   with a particle at 0.5 rho0: the chain is 2.9 % longer than the ellipse, the released
//!   energy agitates the surface, the surface test drops particles and the broken chain's
//!   ends are pulled along it by an unbalanced sigma.
//! - Contact angle (the case's half-disc block, R = 5 mm, released on an Adami floor, 0.15 s),
//!   requested 60 / 90 / 120 / 150 / 160 deg, by the circle the chain lies on
//!   (`fitted_cap_angle`, widened to hold the liquid's area): 59.6 / 92.5 / 122.2 / 148.2 /
//!   158.6 deg at R/d = 10, all within 2.5 deg (the case's cap measure: 60.8 / 92.2 / 121.1 /
//!   145.4 / 152.7, low past 90 deg); at R/d = 20 the 60 deg drop breaks up between 0.025
//!   and 0.05 s (particles 600 d off by 0.15 s, which the cap measure, before it learnt to
//!   refuse a drop that broke up, read as 64.8 deg; with the hysteresis it blows up at step
//!   14,435 instead) and the others read 90.9 / 120.7 / 150.2 / 158.6 deg. Kondo at R/d = 20
//!   is 54 / 36 / 12 deg off at 60 / 90 / 120 deg by the same circle and lets go of the wall
//!   at 150 and 160.
//!
//! **What it does not do** (why it is an example, not a crate model yet): it is 2D (its 3D
//! form, a membrane on the triangulated surface, is `surface_tension_3d.rs`, whose contact
//! line misses at 150 and 160 deg); the contact line is fragile where it must travel far:
//! the 60 deg drop, which spreads from the block's 90 deg, fails at R/d = 20 with the
//! default line friction of 6 (it blows up; before the hysteresis it broke up), and blew
//! up with 3, 10 and 20 and passed with 15 (62.5 deg, and all five within 4.7 deg; 15 with
//! the hysteresis: 62.5 deg again; but at R/d = 10 160 deg then reads 150.3, not settled
//! by 0.15 s). What breaks it (traced with the hysteresis at 0.038 s): the contact-line
//! particle, its normal pointing down along the wall, picks a second edge to the chain
//! particle above, the three close into a triangle, the chain above loses its last edge,
//! and its new end, off the wall, is pulled along the chain by an unbalanced sigma (1 m/s
//! within 200 steps). Without the kept edges the
//! 60 and 150 deg drops blew up with 6 or 15 (they passed with 10); the bending part of the
//! surface viscosity conserves angular momentum only to `O(d^2 / R)`; and the wall terms
//! are left out of `virial_pressure_into` and `potential_energy` (the free surface only).

use clap::Parser;
use sph_sim::boundary::WallTreatment;
use sph_sim::core::{D2, NeighborList, lattice};
use sph_sim::glam::DVec2;
use sph_sim::prelude::*;
use sph_sim::surface_tension::{
    Calibration, FreeSurfaceTest, SurfaceContext, SurfaceLimits, SurfaceTensionError, WallContact,
};
use sph_verify::cases::{
    ANGLES, CAP_R, CAP_T, DROP_ETA, ZeroCrossings, cap_angle, cap_scene_on, drop_broke_up, drop_period,
    ellipse_scene, fitted_cap_angle,
};

type S = D2<f64>;

/// A particle whose nearest wall particle is closer than this many spacings touches the wall.
const WALL_TOUCH: f64 = 1.5;
/// `|e . n|` below which an edge between two particles touching a wall runs along it.
const ALONG_WALL: f64 = 0.5;
/// A particle touching a wall whose outward normal lies within this angle of the inward wall
/// normal (rad) faces the wall, not the gas: the liquid's bottom row, not a free surface.
const INTO_WALL: f64 = core::f64::consts::FRAC_PI_6;
/// Cone half-angle (rad) of the surface test for a particle that was on the chain at the
/// previous evaluation, narrower than the default test's 45 deg: a particle stays on the
/// surface until a neighbour lies within 35 deg of its normal, and joins it only when none
/// lies within 45 deg. Without this hysteresis a neighbour sitting on the 45 deg cone (the
/// straight run of a staircase facet) flips the particle in and out of the chain from step
/// to step, and at R/d = 40 those flips broke the chain and stopped the mode-2 drop.
const KEEP_CONE: f64 = 35.0 * core::f64::consts::PI / 180.0;
/// Stiffness of the wall's hold on a contact-line particle, sigma/d per spacing of height
/// off its resting height d above the first wall row.
const HOLD_STIFFNESS: f64 = 10.0;

/// Constant line tension along the chain of surface particles (2D).
#[derive(Clone, Debug)]
struct LineTension {
    /// Line tension, N/m (2D: force per unit depth, the liquid's surface tension).
    sigma: f64,
    /// The lattice the solver calibrated the model on (spacing, cut-off, rest density).
    lattice: Option<Calibration>,
    /// Damping ratio beta of the surface viscosity (dimensionless, >= 0; 3 here, 0 for none).
    damping: f64,
    /// Damping ratio of the contact line's friction along the wall (dimensionless, >= 0; 6
    /// here).
    line_friction: f64,
    /// The chain's edges `(i, j)` (`j` follows `i`), rebuilt at every evaluation.
    edges: Vec<(usize, usize)>,
    /// The previous evaluation's edges (by particle index: the model assumes the solver does
    /// not reorder the fluid, `SimulationBuilder::sort_every` left at 0).
    previous: Vec<(usize, usize)>,
    /// Each fluid particle's wall contact where it touches a wall (nearest wall particle
    /// within `WALL_TOUCH` d), rebuilt with the chain.
    touching: Vec<Option<WallContact<S>>>,
}

impl LineTension {
    fn new(sigma: f64, damping: f64, line_friction: f64) -> Self {
        Self {
            sigma,
            damping,
            line_friction,
            lattice: None,
            edges: Vec::new(),
            previous: Vec::new(),
            touching: Vec::new(),
        }
    }

    /// The surface viscosity's forces, added to `acc` (m/s^2): on every edge
    /// `F_i = -gamma ((v_i - v_j) . e_ij) e_ij` (central: a rigid motion feels nothing), and on
    /// every chain particle `k` between `a` and `b`, `F_k = -gamma (v_k - (v_a + v_b) / 2)`
    /// with `-F_k / 2` on each of `a` and `b` (bending: a rigid rotation feels `O(d^2 / R)`).
    /// Both conserve linear momentum and only dissipate. `gamma = beta sqrt(2 sigma rho0 d)`
    /// (kg/(m s) in 2D) makes `gamma / m = beta omega_d`, with `omega_d = sqrt(2 sigma /
    /// (rho0 d^3))` the frequency of one chain particle's normal oscillation: the
    /// particle-scale modes are damped within a period, the drop's modes hardly at all.
    fn damp(&self, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec2]) {
        let (Some(vel), Some(lattice)) = (ctx.vel, self.lattice) else { return };
        if self.damping == 0.0 {
            return;
        }
        let gamma = self.damping * (2.0 * self.sigma * lattice.rest_density * lattice.spacing).sqrt();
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

    /// The wall's part at a contact line, added to `acc` (m/s^2). On every chain end touching
    /// a wall (its nearest wall particle within [`WALL_TOUCH`] d), with `n` the wall normal
    /// (from the walls' colour gradient), `t` the wall tangent pointing away from the liquid
    /// and `e` the unit vector along the end edge:
    /// - the Young force `sigma cos(theta) t`, the solid-gas less the solid-liquid tension,
    ///   with `theta` the wall's contact angle (`cos theta = 2 f - 1` from its Young factor
    ///   `f`, so `Wetting::ContactAngle(theta)` gives theta back);
    /// - the wall's hold on the line: `-sigma (e . n) n`, which takes up the normal part of
    ///   the end edge's pull, plus a stiff spring `HOLD_STIFFNESS sigma (1 - z/d) n` on the
    ///   end's height `z` above the first wall row, with damping `-gamma (v . n) n`, so that
    ///   the end rests one spacing above that row instead of creeping into the wall;
    /// - the contact line's friction along the wall, `-gamma_l (v . t) t`, with `gamma_l =
    ///   line_friction sqrt(2 sigma rho0 d)` (the surface viscosity's scale).
    ///
    /// So the end feels `sigma (cos theta - cos phi) t` plus the friction, with `phi` the angle
    /// between the end edge and the wall inside the liquid: the line moves until `phi = theta`
    /// (Young's equation), and the drop is held on the wall.
    fn contact_line<K: Kernel<S>>(&self, kernel: &K, ctx: &SurfaceContext<'_, S>, acc: &mut [DVec2]) {
        let Some(lattice) = self.lattice else { return };
        let n = ctx.pos.len();
        let (mut degree, mut partner) = (vec![0u8; n], vec![0usize; n]);
        for &(i, j) in &self.edges {
            (degree[i], degree[j]) = (degree[i] + 1, degree[j] + 1);
            (partner[i], partner[j]) = (j, i);
        }
        let d = lattice.spacing;
        let scale = (2.0 * self.sigma * lattice.rest_density * d).sqrt();
        for i in (0..n).filter(|&i| degree[i] == 1) {
            let x_i = ctx.pos[i];
            let Some(contact) = self.touching[i] else { continue };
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
            let hold = -self.sigma * e.dot(normal) + HOLD_STIFFNESS * self.sigma * (1.0 - contact.height / d);
            let mut f = t * (self.sigma * contact.cos_theta) + normal * hold;
            if let Some(vel) = ctx.vel {
                f -= normal * (self.damping * scale * vel[i].dot(normal));
                f -= t * (self.line_friction * scale * vel[i].dot(t));
            }
            acc[i] += f / ctx.mass[i];
        }
    }

    /// Outward unit normal of each surface particle, `None` for the others: the crate's
    /// default [`FreeSurfaceTest`] (the fluid colour gradient `g` has `|g| h >= 0.2`, and no
    /// fluid neighbour farther than 0.6 d lies in the 45 deg cone about `n = -g / |g|`; the
    /// 0.6 d floor, because a pair at 0.2 d on a contact line otherwise hides the line's
    /// particles and breaks the chain), and a particle touching a wall does not face it (`n`
    /// not within `INTO_WALL` of the inward wall normal: the liquid's bottom row is
    /// solid-liquid interface). A particle on the chain at the previous evaluation (`was`)
    /// is tested with the narrower cone `KEEP_CONE`.
    fn surface_normals<K: Kernel<S>>(
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        lattice: &Calibration,
        touching: &[Option<WallContact<S>>],
        was: &[bool],
    ) -> Vec<Option<DVec2>> {
        let cos_into = INTO_WALL.cos();
        let join = FreeSurfaceTest::default();
        let (gate, _, cover) = join.parameters();
        let keep = FreeSurfaceTest::new(gate, KEEP_CONE, cover).expect("a valid cone");
        (0..ctx.pos.len())
            .map(|i| {
                let test = if was[i] { &keep } else { &join };
                let n = ctx.free_surface_normal(kernel, lattice.spacing, test, i)?;
                // The liquid's bottom row along a wall faces the wall, not the gas.
                match touching[i] {
                    Some(c) if n.dot(c.normal) < -cos_into => None,
                    _ => Some(n),
                }
            })
            .collect()
    }

    /// Rebuilds the chain: the mutual nearest surface neighbours along the tangent.
    fn rebuild<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) {
        self.previous = core::mem::take(&mut self.edges);
        let Some(lattice) = self.lattice else { return };
        let touch = WALL_TOUCH * lattice.spacing;
        let wall_volume = lattice.mass() / lattice.rest_density;
        self.touching = (0..ctx.pos.len())
            .map(|i| ctx.wall_contact(kernel, wall_volume, i).filter(|c| c.distance < touch))
            .collect();
        let mut was = vec![false; ctx.pos.len()];
        for k in self.previous.iter().flat_map(|&(i, j)| [i, j]) {
            if let Some(w) = was.get_mut(k) {
                *w = true;
            }
        }
        let normals = Self::surface_normals(kernel, ctx, &lattice, &self.touching, &was);
        // The nearest surface neighbour of i with a positive (side = 1) or negative tangential
        // coordinate.
        let pick = |i: usize, side: f64| -> Option<usize> {
            let n = normals[i]?;
            let t = DVec2::new(-n.y, n.x);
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
        let n = ctx.pos.len();
        let left: Vec<Option<usize>> = (0..n).map(|i| pick(i, -1.0)).collect();
        // A pair along a wall, both ends touching it, is solid-liquid interface, not free surface.
        let along_wall = |i: usize, j: usize| match (self.touching[i], self.touching[j]) {
            (Some(c), Some(_)) => {
                ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).normalize().dot(c.normal).abs() < ALONG_WALL
            }
            _ => false,
        };
        for i in 0..n {
            if let Some(j) = pick(i, 1.0)
                && left[j] == Some(i)
                && !along_wall(i, j)
            {
                self.edges.push((i, j));
            }
        }
        // Bridge a dropout: an edge of the previous evaluation whose ends both lack one now
        // (neither has two edges) and are still within the support comes back, so a
        // particle the surface test drops for a step (hidden by a close pair, say) does
        // not break the chain.
        let mut degree = vec![0u8; n];
        for &(i, j) in &self.edges {
            degree[i] += 1;
            degree[j] += 1;
        }
        let reach = lattice.cutoff;
        for k in 0..self.previous.len() {
            let (i, j) = self.previous[k];
            if i < n
                && j < n
                && degree[i] < 2
                && degree[j] < 2
                && !self.edges.iter().any(|&e| e == (i, j) || e == (j, i))
                && ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length() < reach
            {
                self.edges.push((i, j));
                degree[i] += 1;
                degree[j] += 1;
            }
        }
    }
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
        self.rebuild(kernel, ctx);
        for &(i, j) in &self.edges {
            let x_ji = ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]);
            let f = x_ji * (self.sigma / x_ji.length());
            acc[i] += f / ctx.mass[i];
            acc[j] -= f / ctx.mass[j];
        }
        self.contact_line(kernel, ctx, acc);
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
        // p_v,i = (1 / (2 D V_i)) sum_j x_ij . F_ij, and x_ij . F_ij = -sigma r_ij per edge end.
        self.rebuild(kernel, ctx);
        out.fill(0.0);
        for &(i, j) in &self.edges {
            let r = ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length();
            for k in [i, j] {
                out[k] -= self.sigma * r * ctx.density[k] / (4.0 * ctx.mass[k]);
            }
        }
        true
    }
    fn potential_energy<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) -> Option<f64> {
        self.rebuild(kernel, ctx);
        let length: f64 =
            self.edges.iter().map(|&(i, j)| ctx.periodic.displacement(ctx.pos[j], ctx.pos[i]).length()).sum();
        Some(self.sigma * length)
    }
}

#[derive(Parser, Debug)]
#[command(about = "A user-written surface-tension model (2D line tension) on the Laplace drop")]
struct Args {
    /// Drop radius over particle spacing, R/d (5 to 40).
    #[arg(long, default_value_t = 10)]
    resolution: usize,
    /// Run the mode-2 oscillation (the `oscillating-drop` case's ellipse) instead of the
    /// Laplace drop.
    #[arg(long)]
    oscillate: bool,
    /// Damping ratio beta of the surface viscosity (>= 0; 0 switches it off).
    #[arg(long, default_value_t = 3.0)]
    damping: f64,
    /// Run the static contact angle (the `contact-angle` case's block on a wetting floor, for
    /// each of its requested angles) instead of the Laplace drop.
    #[arg(long, conflicts_with = "oscillate")]
    contact: bool,
    /// With `--contact`: run this one contact angle, degrees (0 to 180), instead of the
    /// case's five.
    #[arg(long, requires = "contact")]
    angle: Option<f64>,
    /// With `--contact`: damping ratio of the contact line's friction along the wall (>= 0).
    #[arg(long, default_value_t = 6.0)]
    line_friction: f64,
    /// With `--contact`: the case's own floor of dynamic boundary particles instead of Adami
    /// walls.
    #[arg(long, requires = "contact")]
    dynamic_walls: bool,
}

/// The drop simulation: the crate's defaults with the line tension as the surface model.
type Drop = Simulation<S, WendlandC4<S>, Tait<f64>, (), sph_sim::rheology::Newtonian<f64>, LineTension>;

const RHO0: f64 = 1000.0;
const SIGMA: f64 = 1.0;

fn centroid(p: &[DVec2]) -> DVec2 {
    p.iter().copied().sum::<DVec2>() / p.len() as f64
}

/// A zero-gravity 2D drop of `fluid` particles at spacing `d` (m) with viscosity `eta` (Pa s)
/// and the surface model `tension`.
fn drop(d: f64, eta: f64, tension: &LineTension, fluid: &[DVec2]) -> Result<Drop, BuildError> {
    SimulationBuilder::<S>::new(d)
        .smoothing_ratio(1.15)
        .reference_density(RHO0)
        .sound_speed(20.0)
        .viscosity(eta)
        .fluid_positions(fluid)
        .surface_tension(tension.clone())
        .build()
}

/// A square of `n sqrt(pi)` particles a side, the area of a disc of radius `radius` (m) at
/// R/d = `n`; also the spacing, m.
fn square(radius: f64, n: usize) -> (Vec<DVec2>, f64) {
    let side = (n as f64 * core::f64::consts::PI.sqrt()).round() as usize;
    let d = radius * core::f64::consts::PI.sqrt() / side as f64;
    (lattice::cell_centred_lattice::<S>(DVec2::ZERO, [side, side, 1], d), d)
}

/// The Laplace drop of physics.md §B.8(a): interior virial pressure against sigma / R.
fn laplace(n: usize, tension: &LineTension) -> Result<(), Box<dyn std::error::Error>> {
    let radius = 0.01 / core::f64::consts::PI.sqrt();
    let (fluid, d) = square(radius, n);
    let h = 1.15 * d;
    let mut sim = drop(d, 0.1, tension, &fluid)?;
    let (t_end, want) = (0.3, SIGMA / radius);
    println!(
        "Laplace drop: R = {:.2} mm, R/d = {n}, {} particles; sigma/R = {want:.1} Pa",
        1e3 * radius,
        fluid.len()
    );
    println!("{:>8} {:>16}", "t (s)", "interior p (Pa)");
    let (mut sum, mut samples, mut next_print) = (0.0, 0usize, 0.0);
    while sim.time() < t_end {
        sim.step()?;
        if sim.steps() % 10 != 0 {
            continue;
        }
        let p = sim.virial_pressure().ok_or("no virial pressure")?;
        let c = centroid(sim.fluid().pos());
        let inside: Vec<f64> = sim
            .fluid()
            .pos()
            .iter()
            .zip(&p)
            .filter(|(x, _)| (**x - c).length() < radius - 2.0 * h)
            .map(|(_, p)| *p)
            .collect();
        let mean = inside.iter().sum::<f64>() / inside.len().max(1) as f64;
        if sim.time() >= next_print {
            println!("{:>8.3} {:>16.1}", sim.time(), mean);
            next_print += 0.025;
        }
        if sim.time() > 0.5 * t_end {
            sum += mean;
            samples += 1;
        }
    }
    let mean = sum / samples.max(1) as f64;
    println!(
        "mean over {:.2}-{t_end} s: {mean:.1} Pa, {:+.1} % of sigma/R ({} steps)",
        0.5 * t_end,
        100.0 * (mean / want - 1.0),
        sim.steps()
    );
    Ok(())
}

/// The mode-2 oscillation of physics.md §B.8(b) from a smooth start.
fn oscillate(n: usize, tension: &LineTension) -> Result<(), Box<dyn std::error::Error>> {
    // The case's own scene: the ellipse a = R (1 + e), b = R / (1 + e) (R = 10 mm, e = 0.1) cut
    // from the lattice at R/d = n, at rest, with the case's viscosity.
    let e = 0.1;
    let mut sim = ellipse_scene(n, DROP_ETA).surface_tension(tension.clone()).build()?;
    let period = drop_period();
    println!("Mode-2 drop: R = 10 mm, R/d = {n}, e = {e}; Rayleigh period {:.2} ms", 1e3 * period);
    let moment = |x: &[DVec2]| {
        let c = centroid(x);
        x.iter().map(|x| (x.x - c.x).powi(2) - (x.y - c.y).powi(2)).sum::<f64>()
    };
    let q0 = moment(sim.fluid().pos());
    let mut crossings = ZeroCrossings::new(0.0, q0);
    while sim.time() < 2.3 * period {
        sim.step()?;
        if let Some((t, extreme)) = crossings.observe(sim.time(), moment(sim.fluid().pos())) {
            println!(
                "mode-2 moment crosses zero at t = {:.3} T (extreme since the last crossing: {:+.2} of the start)",
                t / period,
                extreme / q0
            );
        }
    }
    let Some(measured) = crossings.period() else {
        println!("fewer than two zero crossings: no period");
        return Ok(());
    };
    println!(
        "period {:.2} ms, {:+.1} % of Rayleigh's ({} steps)",
        1e3 * measured,
        100.0 * (measured / period - 1.0),
        sim.steps()
    );
    Ok(())
}

/// The static contact angle of physics.md §B.8(c) on the `contact-angle` case's scene (its
/// block on a floor, R = 5 mm, 0.15 s), on the walls `walls`: the cap measure [`cap_angle`]
/// and, beside it, the angle of the circle the chain lies on ([`fitted_cap_angle`] through
/// the chain's particles, the case's own measure through its free-surface particles); each
/// angle's run is reported, a blow-up included, and with one angle the angle every 0.025 s
/// too.
fn contact(
    n: usize,
    tension: &LineTension,
    walls: WallTreatment,
    angles: &[f64],
) -> Result<(), Box<dyn std::error::Error>> {
    let d = CAP_R / n as f64;
    println!(
        "Contact angle: half-disc R = {:.1} mm at R/d = {n} on {walls:?} walls, {CAP_T} s (the contact-angle case's scene)",
        1e3 * CAP_R
    );
    println!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "requested", "measured", "error", "circle", "error", "steps"
    );
    let circle = |sim: &Drop| {
        let x = sim.fluid().pos();
        let mut chain: Vec<usize> = sim.surface_tension().edges.iter().flat_map(|&(i, j)| [i, j]).collect();
        chain.sort_unstable();
        chain.dedup();
        let points: Vec<DVec2> = chain.into_iter().map(|i| x[i]).collect();
        let area = sim.fluid().mass().iter().sum::<f64>() / RHO0;
        if drop_broke_up(x, d) {
            return f64::NAN;
        }
        fitted_cap_angle(&points, d, area).map_or(f64::NAN, |f| f.angle)
    };
    for &theta in angles {
        let mut sim = cap_scene_on(n, theta, walls)?.surface_tension(tension.clone()).build()?;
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
                println!(
                    "    t = {:.3} s: {:.1} deg (circle {:.1} deg)",
                    sim.time(),
                    cap_angle(sim.fluid().pos(), d),
                    circle(&sim)
                );
                next_print += 0.025;
            }
        }
        if sim.time() >= CAP_T {
            let (angle, fitted) = (cap_angle(sim.fluid().pos(), d), circle(&sim));
            println!(
                "{theta:>10.0} {angle:>10.1} {:>+10.1} {fitted:>10.1} {:>+10.1} {:>8}{}",
                angle - theta,
                fitted - theta,
                sim.steps(),
                if angle.is_nan() { "  (the drop broke up)" } else { "" }
            );
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if !(5..=40).contains(&args.resolution) {
        return Err(format!("--resolution {} must be within 5..=40", args.resolution).into());
    }
    if !(args.damping.is_finite() && args.damping >= 0.0) {
        return Err(format!("--damping {} must be finite and >= 0", args.damping).into());
    }
    if !(args.line_friction.is_finite() && args.line_friction >= 0.0) {
        return Err(format!("--line-friction {} must be finite and >= 0", args.line_friction).into());
    }
    let tension = LineTension::new(SIGMA, args.damping, args.line_friction);
    if args.contact {
        let angles = args.angle.map_or(ANGLES.to_vec(), |a| vec![a]);
        if angles.iter().any(|a| !(0.0..=180.0).contains(a)) {
            return Err(format!("--angle {:?} must be within 0..=180 degrees", args.angle).into());
        }
        let walls = if args.dynamic_walls { WallTreatment::Dynamic } else { WallTreatment::Adami2012 };
        contact(args.resolution, &tension, walls, &angles)
    } else if args.oscillate {
        oscillate(args.resolution, &tension)
    } else {
        laplace(args.resolution, &tension)
    }
}
