//! Hydrostatic column at rest in a tank, 2D and 3D (physics.md §B.2).

use sph_sim::SimulationBuilder;
use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::{D2, D3, ParticleInit, Real, Space, Vector, lattice};
use sph_sim::eos::{EquationOfState, Tait};

use super::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

/// Water depth H, m.
pub(crate) const DEPTH: f64 = 0.1;
/// Tank width (2D) or side (3D), m.
pub(crate) const WIDTH_2D: f64 = 0.1;
const WIDTH_3D: f64 = 0.05;
pub(crate) const RHO0: f64 = 1000.0;
pub(crate) const G: f64 = 9.81;
/// Kinematic viscosity, m^2/s (physics.md allows 1e-3 "to damp faster").
const NU: f64 = 1e-3;
/// Settling time, s.
const T_END_2D: f64 = 2.0;
const T_END_3D: f64 = 1.0;

struct Outcome {
    pressure_e2: f64,
    max_speed: f64,
    level_drift: f64,
    penetration: f64,
    particles: usize,
    steps: u64,
}

/// A column scene's builder and its wall particles.
pub(crate) type Column<S> = (SimulationBuilder<S>, Vec<<S as Space>::Vector>);

/// The column scene: `n` particles over the depth H = 0.1 m in an open tank of width `width`
/// (m), hydrostatic initial densities, c = 10 sqrt(2 g H), nu = 1e-3 m^2/s; returns the builder
/// and the wall particles.
pub(crate) fn column<S: Space>(n: usize, width: f64) -> Result<Column<S>, Box<dyn std::error::Error>> {
    let d = DEPTH / n as f64;
    let nw = (width / d).round() as usize;
    let sound = 10.0 * (2.0 * G * DEPTH).sqrt();
    let eos = Tait::new(RHO0, sound)?;
    let up = S::DIM - 1;
    let mut counts = [nw, nw, nw];
    counts[up] = n;
    for c in counts.iter_mut().skip(S::DIM) {
        *c = 1;
    }
    let lo = S::Vector::ZERO;
    let fluid_pos = lattice::cell_centred_lattice::<S>(lo, counts, S::Real::from_f64(d));
    let volume = d.powi(S::DIM as i32);
    let mut fluid = Vec::with_capacity(fluid_pos.len());
    for &x in &fluid_pos {
        let p = RHO0 * G * (DEPTH - x[up].to_f64());
        let rho = eos.density(p)?;
        fluid.push(ParticleInit {
            pos: x,
            vel: S::Vector::ZERO,
            mass: S::Real::from_f64(rho * volume),
            density: S::Real::from_f64(rho),
        });
    }
    let mut hi = S::Vector::splat(S::Real::from_f64(width));
    hi[up] = S::Real::from_f64(1.5 * DEPTH);
    let layers = layers_for_support(2.0 * 1.15 * d, d)?;
    let walls = box_walls::<S>(lo, hi, S::Real::from_f64(d), layers, Faces::open_top::<S>())?;
    let mut gravity = S::Vector::ZERO;
    gravity[up] = S::Real::from_f64(-G);
    let builder = SimulationBuilder::<S>::new(d)
        .reference_density(RHO0)
        .sound_speed(sound)
        .viscosity(NU * RHO0)
        .gravity(gravity)
        .fluid_particles(&fluid)
        .wall(WallSet::new(walls.clone())?);
    Ok((builder, walls))
}

/// Runs a column of `n` particles over the depth in a tank of width `width`.
fn run_at<S: Space>(n: usize, width: f64, t_end: f64) -> Result<Outcome, Box<dyn std::error::Error>> {
    let d = DEPTH / n as f64;
    let up = S::DIM - 1;
    let (builder, walls) = column::<S>(n, width)?;
    let mut sim = builder.build()?;
    let top0 = sim.fluid().pos().iter().map(|x| x[up].to_f64()).fold(f64::MIN, f64::max);
    sim.run_until(t_end, |_, _| core::ops::ControlFlow::Continue(()))?;
    crate::note_state(sim.state_hash());
    let f = sim.fluid();
    let (mut num, mut den) = (0.0, 0.0);
    for (x, p) in f.pos().iter().zip(f.pressure()) {
        let reference = RHO0 * G * (DEPTH - x[up].to_f64());
        num += (p.to_f64() - reference).powi(2);
        den += reference.powi(2);
    }
    let max_speed = f.vel().iter().map(|v| v.length().to_f64()).fold(0.0, f64::max);
    let top = f.pos().iter().map(|x| x[up].to_f64()).fold(f64::MIN, f64::max);
    // Smallest distance from a fluid particle to a wall particle, against the 0.5 d guard.
    let wall = sim.wall(0).map_or(&walls[..], sph_sim::core::Particles::pos);
    let mut closest = f64::INFINITY;
    for x in f.pos() {
        for y in wall {
            closest = closest.min((*x - *y).length().to_f64());
        }
    }
    Ok(Outcome {
        pressure_e2: (num / den).sqrt(),
        max_speed,
        level_drift: (top - top0).abs() / d,
        penetration: (0.5 - closest / d).max(0.0),
        particles: f.len() + wall.len(),
        steps: sim.steps(),
    })
}

fn results(case: &str, suffix: &str, o: &Outcome) -> Vec<CaseResult> {
    let v_scale = (G * DEPTH).sqrt();
    let mut speed =
        CaseResult::new(case, &format!("max_speed_over_sqrt_gH_{suffix}"), o.max_speed / v_scale, 1e-3);
    speed.measured = Some(o.max_speed);
    let out = vec![
        CaseResult::new(case, &format!("pressure_e2_{suffix}"), o.pressure_e2, 0.02),
        speed,
        CaseResult::new(case, &format!("level_drift_over_d_{suffix}"), o.level_drift, 0.5),
        CaseResult::new(case, &format!("penetration_below_half_d_{suffix}"), o.penetration, 0.0),
    ];
    stamp(out, o.particles, o.steps)
}

/// 2D column, `resolution` particles over the depth (default 50, d = H/50).
pub(crate) fn run_2d(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(50).clamp(8, 200);
    match run_at::<D2<f64>>(n, WIDTH_2D, T_END_2D) {
        Ok(o) => results("hydrostatic", &format!("2d_n{n}"), &o),
        Err(e) => failure("hydrostatic", "simulation", &*e),
    }
}

/// 3D column in a square tank, `resolution` particles over the depth (default 16).
pub(crate) fn run_3d(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(16).clamp(6, 60);
    match run_at::<D3<f64>>(n, WIDTH_3D, T_END_3D) {
        Ok(o) => results("hydrostatic-3d", &format!("3d_n{n}"), &o),
        Err(e) => failure("hydrostatic-3d", "simulation", &*e),
    }
}
