//! The appendix case of Natsui et al. (2020) (physics.md §A.8): silicone oil, with or without
//! polyethylene beads, draining from a conical glass funnel through an 8 mm outlet, and where
//! the outflowing column breaks.
//!
//! The funnel: a cone 75 mm high with an 8 mm outlet; its top diameter is not given (physics.md
//! assumes a 60 deg laboratory funnel: 30 deg half-angle, top radius 47.3 mm). The liquid fills
//! it to [`FunnelConfig::fill_height`] and the outlet is open at t = 0 (instant stopper
//! removal). Liquid: rho 970 kg/m^3, sigma 0.021 N/m; fs = 0 is Newtonian with eta 1 Pa s;
//! fs = 0.45 is a Bingham suspension with tau_B = 2.3 Pa, eta_B 1 Pa s (the paper gives only
//! ">= 1 Pa s") and the Cross regularisation eta0 = 100 eta_B (physics.md's advice for this
//! case; 1000 would need 6e6 steps per simulated second).
//!
//! The column: at each output the liquid below the outlet is split into connected components
//! (link 2h). The component joined to the liquid in the funnel is the attached column; its
//! lowest point is where the column ends. Liquid below the outlet that is not attached (at
//! least [`FunnelConfig::min_drop`] particles; single spray particles are ignored) means the
//! column has broken, at the attached column's end.

use std::path::PathBuf;
use std::time::Instant;

use sph_sim::boundary::sample::layers_for_support;
use sph_sim::boundary::shapes::{FluidSide, cone};
use sph_sim::boundary::{WallSet, Wetting};
use sph_sim::core::{D3, Periodicity};
use sph_sim::glam::DVec3;
use sph_sim::post::droplets;
use sph_sim::post::output::{write_csv, write_text};
use sph_sim::post::plot::Chart;
use sph_sim::rheology::{Cross, CrossMapping};
use sph_sim::surface_tension::Kondo;
use sph_sim::{NegativePressure, SimulationBuilder};

type S = D3<f64>;
type Error = Box<dyn std::error::Error>;

/// The funnel run's settings; [`FunnelConfig::default`] is the reduced case the example runs.
#[derive(Clone, Debug, PartialEq)]
pub struct FunnelConfig {
    /// Solid fraction of beads: 0 (Newtonian oil) or 0.45 (Bingham, tau_B 2.3 Pa); other values
    /// are refused.
    pub solid_fraction: f64,
    /// Surface tension, N/m (paper 0.021; sensitivity runs 0, 0.021, 0.042, 0.084).
    pub sigma: f64,
    /// Oil/glass contact angle, degrees (default 90: the Kondo wall pull at small angles draws
    /// liquid into Adami walls, docs/verification.md).
    pub contact_angle: f64,
    /// Particle spacing d, m (paper 1e-3).
    pub spacing: f64,
    /// Liquid fill height above the outlet, m (the funnel is 0.075 m high).
    pub fill_height: f64,
    /// Simulated time, s (the paper compares at 1 s).
    pub end_time: f64,
    /// Interval between outputs, s.
    pub output_every: f64,
    /// Sound speed, m/s (about 10x the outflow speed).
    pub sound_speed: f64,
    /// Smallest detached component, particles, that counts as a broken-off drop.
    pub min_drop: usize,
    /// Output folder (created).
    pub out: PathBuf,
}

impl Default for FunnelConfig {
    fn default() -> Self {
        Self {
            solid_fraction: 0.0,
            sigma: 0.021,
            contact_angle: 90.0,
            spacing: 2e-3,
            fill_height: 0.04,
            end_time: 0.5,
            output_every: 0.01,
            sound_speed: 15.0,
            min_drop: 3,
            out: PathBuf::from("funnel_output"),
        }
    }
}

/// Funnel height, m.
pub const FUNNEL_HEIGHT: f64 = 0.075;
/// Outlet radius, m.
pub const OUTLET_RADIUS: f64 = 0.004;
/// Top radius of the assumed 60 deg funnel, m.
pub const TOP_RADIUS: f64 = OUTLET_RADIUS + FUNNEL_HEIGHT * 0.577_350_269_189_625_8;
/// Depth below the outlet at which the outflowing liquid is removed, m.
pub const SINK_DEPTH: f64 = 0.15;

/// The column at one output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnState {
    /// Time, s.
    pub time: f64,
    /// Length of the attached column below the outlet, m (0: nothing hangs out).
    pub attached_length: f64,
    /// Broken-off drops below the outlet (components of at least `min_drop` particles).
    pub drops: usize,
    /// Where the column broke: height of the attached column's end, m below the outlet
    /// (negative z); `None` while the stream is continuous.
    pub break_z: Option<f64>,
    /// Liquid volume still in the funnel (z > 0), m^3.
    pub funnel_volume: f64,
    /// Liquid volume below the outlet (the stream and its drops), m^3.
    pub stream_volume: f64,
    /// Liquid volume removed at the sink so far, m^3.
    pub drained_volume: f64,
}

/// The run's result.
#[derive(Clone, Debug, PartialEq)]
pub struct FunnelSummary {
    /// Fluid and wall particles.
    pub particles: (usize, usize),
    /// Steps taken and wall time, s.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// The column at every output.
    pub history: Vec<ColumnState>,
    /// First time the column was seen broken, s.
    pub first_break: Option<f64>,
    /// [`sph_sim::Simulation::state_hash`] of the final state.
    pub state_hash: u64,
}

/// The liquid's rheology for the solid fraction.
fn liquid(fs: f64) -> Result<Cross<f64>, Error> {
    if fs == 0.0 {
        Ok(Cross::bingham_with(1.0, 0.0, 100.0, CrossMapping::Matched)?)
    } else if (fs - 0.45).abs() < 1e-12 {
        Ok(Cross::bingham_with(1.0, 2.3, 100.0, CrossMapping::Matched)?)
    } else {
        Err(format!("solid fraction {fs}: the paper's cases are 0 and 0.45").into())
    }
}

/// Fluid lattice points inside the cone up to the fill height, half a spacing from its wall.
fn fill(d: f64, height: f64) -> Vec<DVec3> {
    let slope = (TOP_RADIUS - OUTLET_RADIUS) / FUNNEL_HEIGHT;
    let n = (TOP_RADIUS / d).ceil() as i64;
    let mut out = Vec::new();
    for k in 0..(height / d).round() as i64 {
        let z = (k as f64 + 0.5) * d;
        // The wall's inner surface is at r(z); keep half a spacing normal to it.
        let r = OUTLET_RADIUS + slope * z - 0.5 * d * (1.0 + slope * slope).sqrt();
        for i in -n..n {
            for j in -n..n {
                let (x, y) = ((i as f64 + 0.5) * d, (j as f64 + 0.5) * d);
                if x * x + y * y < r * r {
                    out.push(DVec3::new(x, y, z));
                }
            }
        }
    }
    out
}

/// Runs the funnel, calling `progress` at each output.
pub fn run_funnel(
    cfg: &FunnelConfig,
    mut progress: impl FnMut(&ColumnState),
) -> Result<FunnelSummary, Error> {
    if !(cfg.fill_height > 0.0 && cfg.fill_height <= FUNNEL_HEIGHT) {
        return Err(format!("fill height {} m must lie in (0, {FUNNEL_HEIGHT}] m", cfg.fill_height).into());
    }
    std::fs::create_dir_all(&cfg.out)?;
    let d = cfg.spacing;
    let h = 1.15 * d;
    let layers = layers_for_support(2.0 * h, d)?;
    let wall = cone::<S>(
        DVec3::ZERO,
        DVec3::Z,
        FUNNEL_HEIGHT,
        [OUTLET_RADIUS, TOP_RADIUS],
        FluidSide::Inside,
        d,
        layers,
    )?;
    let walls = wall.len();
    let oil = fill(d, cfg.fill_height);
    let r = TOP_RADIUS + 0.02;
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(970.0)
        .sound_speed(cfg.sound_speed)
        .gravity(DVec3::new(0.0, 0.0, -9.81))
        .negative_pressure(NegativePressure::ClampToZero)
        .artificial_viscosity(0.02)
        .rheology(liquid(cfg.solid_fraction)?)
        .domain(DVec3::new(-r, -r, -SINK_DEPTH - 0.05), DVec3::new(r, r, FUNNEL_HEIGHT + 0.05))
        .fluid_positions(&oil)
        .wall(WallSet::new(wall)?.with_wetting(Wetting::ContactAngle(cfg.contact_angle))?)
        .surface_tension(Kondo::new(cfg.sigma)?)
        .build()?;
    let start = Instant::now();
    let (mut next, mut history, mut drained) = (0.0, Vec::new(), 0.0);
    loop {
        let t = sim.time();
        if t >= next - 1e-12 || t >= cfg.end_time {
            let vol: Vec<f64> =
                sim.fluid().mass().iter().zip(sim.fluid().density()).map(|(m, r)| m / r).collect();
            let state = column(sim.fluid().pos(), &vol, 2.0 * h, cfg.min_drop, t, drained)?;
            progress(&state);
            history.push(state);
            next += cfg.output_every;
        }
        if t >= cfg.end_time * (1.0 - 1e-12) || sim.fluid().is_empty() {
            break;
        }
        sim.step()?;
        let f = sim.fluid();
        if f.pos().iter().any(|x| x.z < -SINK_DEPTH) {
            drained += f
                .pos()
                .iter()
                .zip(f.mass().iter().zip(f.density()))
                .filter(|(x, _)| x.z < -SINK_DEPTH)
                .map(|(_, (m, r))| m / r)
                .sum::<f64>();
            sim.remove_fluid(|_, x| x.z < -SINK_DEPTH);
        }
    }
    let first_break = history.iter().find(|s| s.break_z.is_some()).map(|s| s.time);
    let summary = FunnelSummary {
        particles: (oil.len(), walls),
        steps: sim.steps(),
        wall_s: start.elapsed().as_secs_f64(),
        history,
        first_break,
        state_hash: sim.state_hash(),
    };
    write_outputs(cfg, &summary)?;
    Ok(summary)
}

/// The column at one instant: components of the liquid (link `link`, m), the one reaching into
/// the funnel (z > 0) is attached.
pub fn column(
    pos: &[DVec3],
    vol: &[f64],
    link: f64,
    min_drop: usize,
    time: f64,
    drained_volume: f64,
) -> Result<ColumnState, Error> {
    let drops = droplets::<S>(pos, vol, link, &Periodicity::none())?;
    let n = drops.droplets.len();
    let mut attached = vec![false; n];
    for (x, &l) in pos.iter().zip(&drops.label) {
        if x.z > 0.0 {
            attached[l as usize] = true;
        }
    }
    let mut lowest = 0.0f64;
    let mut below = vec![0usize; n];
    for (x, &l) in pos.iter().zip(&drops.label) {
        if attached[l as usize] {
            lowest = lowest.min(x.z);
        } else if x.z < 0.0 {
            below[l as usize] += 1;
        }
    }
    let broken = below.iter().filter(|&&c| c >= min_drop.max(1)).count();
    let funnel_volume = pos.iter().zip(vol).filter(|(x, _)| x.z > 0.0).map(|(_, v)| v).sum();
    let stream_volume = pos.iter().zip(vol).filter(|(x, _)| x.z <= 0.0).map(|(_, v)| v).sum();
    Ok(ColumnState {
        time,
        attached_length: if lowest < 0.0 { -lowest } else { 0.0 },
        drops: broken,
        break_z: (broken > 0).then_some(lowest),
        funnel_volume,
        stream_volume,
        drained_volume,
    })
}

fn write_outputs(cfg: &FunnelConfig, s: &FunnelSummary) -> Result<(), Error> {
    let rows: Vec<Vec<f64>> = s
        .history
        .iter()
        .map(|c| {
            vec![
                c.time,
                c.attached_length,
                c.drops as f64,
                // CSV cells must be finite: a continuous column writes its break height as 0.
                c.break_z.unwrap_or(0.0),
                c.funnel_volume,
                c.drained_volume,
            ]
        })
        .collect();
    write_csv(
        &cfg.out.join("column.csv"),
        &["t_s", "attached_length_m", "drops", "break_z_m", "funnel_volume_m3", "drained_volume_m3"],
        &rows,
    )?;
    let pts = |k: usize| rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    let title = format!("Funnel, fs = {}, sigma = {} N/m", cfg.solid_fraction, cfg.sigma);
    Chart::new(&title, "t (s)", "attached column below the outlet (m)")
        .line("attached length", &pts(1))
        .points("broken-off drops x 1 mm", &rows.iter().map(|r| (r[0], r[2] * 1e-3)).collect::<Vec<_>>())
        .write_png(&cfg.out.join("column.png"), 900, 560)?;
    let json = serde_json::json!({
        "solid_fraction": cfg.solid_fraction,
        "sigma_n_m": cfg.sigma,
        "spacing_m": cfg.spacing,
        "fluid_particles": s.particles.0,
        "wall_particles": s.particles.1,
        "steps": s.steps,
        "wall_s": s.wall_s,
        "first_break_s": s.first_break,
        "final_attached_length_m": s.history.last().map_or(0.0, |c| c.attached_length),
        "state_hash": format!("{:016x}", s.state_hash),
    });
    let json = format!("{json}\n");
    write_text(&cfg.out.join("summary.json"), &json)?;
    Ok(())
}
