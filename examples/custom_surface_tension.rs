//! A surface-tension model that is not in the crate, in one `impl SurfaceTension`: a constant
//! line tension `sigma` along the chain of free-surface particles, with a surface viscosity
//! along the chain (2D), run on the Laplace drop of physics.md §B.8(a) and, with `--oscillate`,
//! on the mode-2 drop of the `oscillating-drop` case (§B.8(b)).
//!
//! ```sh
//! cargo run --release --example custom_surface_tension                 # Laplace, R/d = 10, ~15 s
//! cargo run --release --example custom_surface_tension -- --resolution 20
//! cargo run --release --example custom_surface_tension -- --oscillate  # mode-2 period, ~5 s
//! cargo run --release --example custom_surface_tension -- --oscillate --resolution 20 --damping 0
//! ```
//!
//! **The model.** Each step, a fluid particle is a surface particle when its colour gradient
//! `g_i = sum_j V_j grad_i W_ij` has `|g_i| h >= 0.2` and no neighbour lies within 45 deg of
//! its outward normal `n_i = -g_i / |g_i|`. Each surface particle picks its nearest surface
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
//! solver hands the model (`SurfaceContext::vel`).
//!
//! **What it shows** (docs/verification.md, the surface-tension findings; 2D, f64, h/d = 1.15,
//! Wendland C4, the crate's default density scheme, c = 20 m/s; Kondo's figures from the
//! verification cases):
//! - Laplace drop (L = 10 mm square, sigma = 1 N/m, nu = 1e-4, 0.3 s, interior virial pressure
//!   over the second half): -4.1 / -2.3 / -1.2 % of sigma/R at R/d = 10 / 20 / 40 (without the
//!   surface viscosity -0.7 / -1.1 % and a blow-up at step 5,814); Kondo +4.4 / -23.0 / -47.9 %.
//! - Mode-2 drop (R = 10 mm, e = 0.1, nu = 1e-5, the ellipse cut from the lattice at rest): the
//!   period is 0.2 % short of Rayleigh's at R/d = 20 and 1.3 % long at R/d = 10, swinging through
//!   the circle to -0.76 / +0.66 / -0.56 / +0.53 of its starting moment at R/d = 20; both Kondo
//!   and Akinci freeze there (no period). At R/d = 40 the run still stops early (step 659 with
//!   beta = 3; steps 688-1,039 with beta = 6-20). Without the surface viscosity the R/d = 20 run
//!   stops at step 481 with a particle at 0.5 rho0: the chain is 2.9 % longer than the ellipse, the released
//!   energy agitates the surface, the surface test drops particles and the broken chain's ends
//!   are pulled along it by an unbalanced sigma.
//!
//! **What it does not do** (why it is an example, not a crate model yet): it is 2D only (a 3D
//! version needs a surface triangulation or a network of surface pairs); it has no wall
//! adhesion, so no contact angles; its surface test and chain are rebuilt from scratch every
//! evaluation and have no fallback where the chain breaks (the R/d = 40 ellipse); and the
//! bending part of the surface viscosity conserves angular momentum only to `O(d^2 / R)`.

use clap::Parser;
use sph_sim::core::{D2, NeighborList, lattice};
use sph_sim::glam::DVec2;
use sph_sim::prelude::*;
use sph_sim::surface_tension::{Calibration, SurfaceContext, SurfaceLimits, SurfaceTensionError};
use sph_verify::cases::{DROP_ETA, drop_period, ellipse_scene};

type S = D2<f64>;

/// `|g| h` below which a particle is not a surface candidate.
const GRADIENT_GATE: f64 = 0.2;
/// Half-angle of the cone about the outward normal that must be free of neighbours, rad.
const CONE: f64 = core::f64::consts::FRAC_PI_4;

/// Constant line tension along the chain of surface particles (2D).
#[derive(Clone, Debug)]
struct LineTension {
    /// Line tension, N/m (2D: force per unit depth, the liquid's surface tension).
    sigma: f64,
    /// The lattice the solver calibrated the model on (spacing, cut-off, rest density).
    lattice: Option<Calibration>,
    /// Damping ratio beta of the surface viscosity (dimensionless, >= 0; 3 here, 0 for none).
    damping: f64,
    /// The chain's edges `(i, j)` (`j` follows `i`), rebuilt at every evaluation.
    edges: Vec<(usize, usize)>,
}

impl LineTension {
    fn new(sigma: f64, damping: f64) -> Self {
        Self { sigma, damping, lattice: None, edges: Vec::new() }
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

    /// Outward unit normal of each surface particle, `None` for the others.
    fn surface_normals<K: Kernel<S>>(
        kernel: &K,
        ctx: &SurfaceContext<'_, S>,
        lattice: &Calibration,
    ) -> Vec<Option<DVec2>> {
        let cos_cone = CONE.cos();
        let (h, wall_volume) = (lattice.smoothing_length(), lattice.mass() / lattice.rest_density);
        (0..ctx.pos.len())
            .map(|i| {
                let x_i = ctx.pos[i];
                let fluid = ctx.neighbors.neighbors(i).iter().map(|&j| j as usize).filter(|&j| j != i);
                let fluid =
                    fluid.map(|j| (ctx.periodic.displacement(x_i, ctx.pos[j]), ctx.mass[j] / ctx.density[j]));
                // Wall particles (of the lattice's volume) count as liquid: no surface along a wall.
                let walls = ctx.walls.iter().flat_map(|w| {
                    w.neighbors
                        .neighbors(i)
                        .iter()
                        .map(move |&j| (ctx.periodic.displacement(x_i, w.pos[j as usize]), wall_volume))
                });
                let all: Vec<(DVec2, f64)> = fluid.chain(walls).collect();
                let g: DVec2 = all.iter().map(|(x, v)| *x * (kernel.grad_factor(x.length()) * v)).sum();
                if g.length() * h < GRADIENT_GATE {
                    return None;
                }
                let n = -g / g.length();
                // x is x_i - x_j: a neighbour in the cone has -x . n > |x| cos(cone).
                let covered = all.iter().any(|(x, _)| -x.dot(n) > x.length() * cos_cone);
                (!covered).then_some(n)
            })
            .collect()
    }

    /// Rebuilds the chain: the mutual nearest surface neighbours along the tangent.
    fn rebuild<K: Kernel<S>>(&mut self, kernel: &K, ctx: &SurfaceContext<'_, S>) {
        self.edges.clear();
        let Some(lattice) = self.lattice else { return };
        let normals = Self::surface_normals(kernel, ctx, &lattice);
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
        for i in 0..n {
            if let Some(j) = pick(i, 1.0)
                && left[j] == Some(i)
            {
                self.edges.push((i, j));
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
}

/// The drop simulation: the crate's defaults with the line tension as the surface model.
type Drop = Simulation<S, WendlandC4<S>, Tait<f64>, (), sph_sim::rheology::Newtonian<f64>, LineTension>;

const RHO0: f64 = 1000.0;
const SIGMA: f64 = 1.0;

fn centroid(p: &[DVec2]) -> DVec2 {
    p.iter().copied().sum::<DVec2>() / p.len() as f64
}

/// A zero-gravity 2D drop of `fluid` particles at spacing `d` (m) with viscosity `eta` (Pa s)
/// and the line tension's surface-viscosity ratio `damping`.
fn drop(d: f64, eta: f64, damping: f64, fluid: &[DVec2]) -> Result<Drop, BuildError> {
    SimulationBuilder::<S>::new(d)
        .smoothing_ratio(1.15)
        .reference_density(RHO0)
        .sound_speed(20.0)
        .viscosity(eta)
        .fluid_positions(fluid)
        .surface_tension(LineTension::new(SIGMA, damping))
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
fn laplace(n: usize, damping: f64) -> Result<(), Box<dyn std::error::Error>> {
    let radius = 0.01 / core::f64::consts::PI.sqrt();
    let (fluid, d) = square(radius, n);
    let h = 1.15 * d;
    let mut sim = drop(d, 0.1, damping, &fluid)?;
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
fn oscillate(n: usize, damping: f64) -> Result<(), Box<dyn std::error::Error>> {
    // The case's own scene: the ellipse a = R (1 + e), b = R / (1 + e) (R = 10 mm, e = 0.1) cut
    // from the lattice at R/d = n, at rest, with the case's viscosity.
    let e = 0.1;
    let mut sim = ellipse_scene(n, DROP_ETA).surface_tension(LineTension::new(SIGMA, damping)).build()?;
    let period = drop_period();
    println!("Mode-2 drop: R = 10 mm, R/d = {n}, e = {e}; Rayleigh period {:.2} ms", 1e3 * period);
    let moment = |x: &[DVec2]| {
        let c = centroid(x);
        x.iter().map(|x| (x.x - c.x).powi(2) - (x.y - c.y).powi(2)).sum::<f64>()
    };
    let q0 = moment(sim.fluid().pos());
    let (mut t_prev, mut q_prev, mut extreme) = (0.0, q0, 0.0f64);
    let mut crossings = Vec::new();
    while sim.time() < 2.3 * period {
        sim.step()?;
        let q = moment(sim.fluid().pos());
        if q.signum() != q_prev.signum() {
            let t = t_prev + (sim.time() - t_prev) * q_prev / (q_prev - q);
            println!(
                "mode-2 moment crosses zero at t = {:.3} T (extreme since the last crossing: {:+.2} of the start)",
                t / period,
                extreme / q0
            );
            crossings.push(t);
            extreme = 0.0;
        }
        if q.abs() > extreme.abs() {
            extreme = q;
        }
        (t_prev, q_prev) = (sim.time(), q);
    }
    if crossings.len() < 2 {
        println!("fewer than two zero crossings: no period");
        return Ok(());
    }
    let measured = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    println!(
        "period {:.2} ms, {:+.1} % of Rayleigh's ({} steps)",
        1e3 * measured,
        100.0 * (measured / period - 1.0),
        sim.steps()
    );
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
    if args.oscillate {
        oscillate(args.resolution, args.damping)
    } else {
        laplace(args.resolution, args.damping)
    }
}
