//! Throughput of the peers' reference scene (shared/peers/README.md): the 3D dam break, a
//! 1 x 1 x 1 m water column in the corner of a 4 x 1.5 x 3 m tank, our WCSPH with Newtonian
//! viscosity (`sph-verify throughput`).

use std::time::Instant;

use serde::Serialize;
use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::{D3, Par, Real, Space, Vector, lattice};
use sph_sim::{NegativePressure, SimulationBuilder, StageTimes};

type Error = Box<dyn std::error::Error>;

/// Floating-point precision of a throughput run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// `f32` positions, velocities and sums.
    F32,
    /// `f64` throughout.
    F64,
}

/// The settings of a throughput run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThroughputOptions {
    /// Precision (default f32).
    pub precision: Precision,
    /// h/d (default 1.15, the paper's; 1.3 is comparable to the DualSPHysics row).
    pub h_ratio: f64,
    /// Particle spacing d, m (default 0.025: 40^3 = 64,000 fluid particles; 0.01 gives 1e6).
    pub spacing: f64,
    /// Threads of the rayon pool the run uses (>= 1).
    pub threads: usize,
    /// Steps before the timing starts.
    pub warm: u64,
    /// Timed steps.
    pub steps: u64,
    /// Steps between reorderings of the fluid into cell order
    /// ([`SimulationBuilder::sort_every`]; 0, the default: never).
    pub sort_every: u32,
    /// Verlet skin of the neighbor lists in h ([`SimulationBuilder::neighbor_skin`]; `None`,
    /// the default: the builder's default, [`sph_sim::DEFAULT_SKIN_OVER_H`]; 0: a cell
    /// query every step).
    pub skin_over_h: Option<f64>,
}

impl Default for ThroughputOptions {
    fn default() -> Self {
        Self {
            precision: Precision::F32,
            h_ratio: 1.15,
            spacing: 0.025,
            threads: 2,
            warm: 20,
            steps: 100,
            sort_every: 0,
            skin_over_h: None,
        }
    }
}

/// Seconds per stage over the timed steps (from [`sph_sim::Simulation::stage_times`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stages {
    /// Neighbor search, s.
    pub neighbors_s: f64,
    /// Of `neighbors_s`, the Verlet-list builds (cell queries at support + skin), s.
    pub list_builds_s: f64,
    /// Density, s.
    pub density_s: f64,
    /// Pressure and wall extrapolation, s.
    pub walls_s: f64,
    /// Accelerations, s.
    pub forces_s: f64,
    /// The rest of the step (integration, checks, limits), s.
    pub other_s: f64,
}

/// What one throughput run measured; one JSON line of `sph-verify throughput --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThroughputResult {
    /// The scene's name.
    pub scene: &'static str,
    /// Precision.
    pub precision: Precision,
    /// h/d.
    pub h_ratio: f64,
    /// Threads of the pool.
    pub threads: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Wall particles.
    pub wall_particles: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall-clock time of the timed steps, s.
    pub wall_s: f64,
    /// Simulated time at the end, s.
    pub sim_time: f64,
    /// Fluid particle-steps per second: `fluid_particles * steps / wall_s`.
    pub particle_steps_per_s: f64,
    /// Neighbor-pair evaluations per second, every pass counted
    /// ([`sph_sim::Simulation::pair_evaluations`]).
    pub pair_evals_per_s: f64,
    /// Fluid and wall neighbours per fluid particle (within 2h, itself included).
    pub neighbours_per_fluid: f64,
    /// Peak resident memory of the process above what it held before the scene was built,
    /// per particle (fluid and wall), bytes.
    pub bytes_per_particle: f64,
    /// Peak resident memory of the process, MiB.
    pub peak_rss_mib: f64,
    /// Seconds per stage over the timed steps.
    pub stages: Stages,
    /// Cell-query builds of the Verlet lists during the timed steps
    /// ([`sph_sim::Simulation::neighbor_rebuilds`]; 0 with no skin).
    pub list_builds: u64,
}

/// Resident memory of this process now and at its peak, bytes (Linux `/proc/self/status`;
/// `None` elsewhere).
fn rss() -> Option<(f64, f64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<f64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024.0)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Runs the dam break at `options` on a pool of `options.threads` threads.
pub fn throughput(options: &ThroughputOptions) -> Result<ThroughputResult, Error> {
    if !(options.h_ratio.is_finite() && (1.0..=2.0).contains(&options.h_ratio)) {
        return Err(format!("h/d {} is outside [1, 2]", options.h_ratio).into());
    }
    if !(options.spacing.is_finite() && options.spacing >= 0.004 && options.spacing <= 0.2) {
        return Err(format!("spacing {} m is outside [0.004, 0.2]", options.spacing).into());
    }
    if options.threads == 0 || options.steps == 0 {
        return Err("threads and steps must be at least 1".into());
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(options.threads).build()?;
    let run = || match options.precision {
        Precision::F32 => dam_break::<D3<f32>>(options),
        Precision::F64 => dam_break::<D3<f64>>(options),
    };
    pool.install(|| run().map_err(|e| e.to_string())).map_err(Into::into)
}

/// The peers' 3D dam break at `o`'s spacing and h/d (precision from `S`): z up, the tank
/// x in [-2, 2], y in [-0.75, 0.75], z in [0, 3] m with walls (layers covering the support) on
/// the floor and the four sides, the 1 m column x in [-2, -1], y in [-0.5, 0.5], z in [0, 1] on
/// a lattice of spacing d, rho0 = 1000 kg/m^3, c0 = 10 sqrt(2 g H) = 44.3 m/s, eta =
/// 1e-3 Pa s, negative pressure clamped to zero, adaptive dt, rayon. For benches.
pub fn dam_break_scene<S: Space>(o: &ThroughputOptions) -> Result<sph_sim::Simulation<S>, Error> {
    let d = o.spacing;
    let n = (1.0 / d).round() as usize;
    let v = |x: f64, y: f64, z: f64| {
        let mut p = S::Vector::ZERO;
        p[0] = S::Real::from_f64(x);
        p[1] = S::Real::from_f64(y);
        p[2] = S::Real::from_f64(z);
        p
    };
    let fluid = lattice::cell_centred_lattice::<S>(v(-2.0, -0.5, 0.0), [n, n, n], S::Real::from_f64(d));
    let layers = layers_for_support(2.0 * o.h_ratio * d, d)?;
    let walls = box_walls::<S>(
        v(-2.0, -0.75, 0.0),
        v(2.0, 0.75, 3.0),
        S::Real::from_f64(d),
        layers,
        Faces::open_top::<S>(),
    )?;
    let height = 1.0;
    let mut builder = SimulationBuilder::<S>::new(d);
    if let Some(skin) = o.skin_over_h {
        builder = builder.neighbor_skin(skin * o.h_ratio * d);
    }
    Ok(builder
        .smoothing_ratio(o.h_ratio)
        .sort_every(o.sort_every)
        .reference_density(1000.0)
        .sound_speed(10.0 * (2.0 * 9.81 * height).sqrt())
        .viscosity(1e-3)
        .gravity(v(0.0, 0.0, -9.81))
        .negative_pressure(NegativePressure::ClampToZero)
        .par(Par::Rayon)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls)?)
        .build()?)
}

fn dam_break<S: Space>(o: &ThroughputOptions) -> Result<ThroughputResult, Error> {
    let before = rss().map_or(0.0, |r| r.0);
    let mut sim = dam_break_scene::<S>(o)?;
    let nf = sim.fluid().len();
    let nw = sim.wall(0).map_or(0, sph_sim::core::Particles::len);
    for _ in 0..o.warm {
        sim.step()?;
    }
    sim.reset_stage_times();
    let builds = sim.neighbor_rebuilds();
    let mut pairs = 0u64;
    let start = Instant::now();
    for _ in 0..o.steps {
        sim.step()?;
        pairs += sim.pair_evaluations();
    }
    let wall_s = start.elapsed().as_secs_f64();
    crate::note_state(sim.state_hash());
    let t: StageTimes = sim.stage_times();
    let (ff, fw, _) = sim.neighbour_counts();
    let (_, peak) = rss().unwrap_or((0.0, f64::NAN));
    Ok(ThroughputResult {
        scene: "dam-break-3d",
        precision: o.precision,
        h_ratio: o.h_ratio,
        threads: o.threads,
        fluid_particles: nf,
        wall_particles: nw,
        steps: o.steps,
        wall_s,
        sim_time: sim.time(),
        particle_steps_per_s: nf as f64 * o.steps as f64 / wall_s,
        pair_evals_per_s: pairs as f64 / wall_s,
        neighbours_per_fluid: (ff + fw) as f64 / nf as f64,
        bytes_per_particle: (peak - before) / (nf + nw) as f64,
        peak_rss_mib: peak / (1024.0 * 1024.0),
        stages: Stages {
            neighbors_s: t.neighbors,
            list_builds_s: t.list_builds,
            density_s: t.density,
            walls_s: t.walls,
            forces_s: t.forces,
            other_s: (wall_s - t.total()).max(0.0),
        },
        list_builds: sim.neighbor_rebuilds() - builds,
    })
}
