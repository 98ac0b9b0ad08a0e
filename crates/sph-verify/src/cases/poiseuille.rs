//! Plane Poiseuille and Couette start-up between plates (physics.md §B.3; Morris, Fox & Zhu
//! 1997, J. Comput. Phys. 136:214).

use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::{D2, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::{BuildError, Simulation, SimulationBuilder, ViscousIntegration};

use super::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;

/// Plate gap L, m.
const GAP: f64 = 1e-3;
/// Kinematic viscosity, m^2/s.
const NU: f64 = 1e-6;
const RHO0: f64 = 1000.0;
/// Body force per unit mass, m/s^2 (Poiseuille).
const FORCE: f64 = 2e-4;
/// Plate speed, m/s (Couette).
const PLATE: f64 = 2.5e-5;
/// Sound speed, m/s (Morris criteria give >= 4.5e-3).
const SOUND: f64 = 1e-2;
/// Comparison times, s.
const TIMES: [f64; 3] = [0.0225, 0.225, 1.0];
/// Particles across the gap by default, and the clamp on `--resolution`.
const DEFAULT_N: usize = 40;
/// Tolerance on e_inf relative to the centreline value (the 2 %).
const TOL: f64 = 0.02;

/// Poiseuille velocity (physically signed): `F/(2 nu) y (L - y) - sum ... exp(...)`.
pub(crate) fn poiseuille_exact(y: f64, t: f64) -> f64 {
    let mut v = FORCE / (2.0 * NU) * y * (GAP - y);
    for n in 0..200 {
        let k = f64::from(2 * n + 1);
        let pi = std::f64::consts::PI;
        v -= 4.0 * FORCE * GAP * GAP / (NU * pi.powi(3) * k.powi(3))
            * (k * pi * y / GAP).sin()
            * (-k * k * pi * pi * NU * t / (GAP * GAP)).exp();
    }
    v
}

/// Couette start-up: `v0 y/L + sum 2 v0 (-1)^n/(n pi) sin(n pi y/L) exp(-n^2 pi^2 nu t/L^2)`.
pub(crate) fn couette_exact(y: f64, t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut v = PLATE * y / GAP;
    for n in 1..400 {
        let k = f64::from(n);
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        v += 2.0 * PLATE * sign / (k * pi)
            * (k * pi * y / GAP).sin()
            * (-k * k * pi * pi * NU * t / (GAP * GAP)).exp();
    }
    v
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Flow {
    Poiseuille,
    Couette,
}

fn build(flow: Flow, n: usize, integration: ViscousIntegration) -> Result<Simulation<S>, BuildError> {
    let d = GAP / n as f64;
    let nx = 10;
    let lx = nx as f64 * d;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, n, 1], d);
    let layers = layers_for_support(2.0 * 1.15 * d, d)?;
    let hi = DVec2::new(lx, GAP);
    let bottom = box_walls::<S>(
        DVec2::ZERO,
        hi,
        d,
        layers,
        Faces { closed: [[false, false], [true, false], [false, false]] },
    )?;
    let top = box_walls::<S>(
        DVec2::ZERO,
        hi,
        d,
        layers,
        Faces { closed: [[false, false], [false, true], [false, false]] },
    )?;
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::new(lx, 1.0), [true, false, false])?;
    let (gravity, plate) = match flow {
        Flow::Poiseuille => (DVec2::new(FORCE, 0.0), DVec2::ZERO),
        Flow::Couette => (DVec2::ZERO, DVec2::new(PLATE, 0.0)),
    };
    SimulationBuilder::<S>::new(d)
        .reference_density(RHO0)
        .sound_speed(SOUND)
        .viscosity(NU * RHO0)
        .viscous_integration(integration)
        .gravity(gravity)
        .periodic(periodic)
        .fluid_positions(&fluid)
        .wall(WallSet::new(bottom)?)
        .wall(WallSet::new(top)?.with_velocity(plate)?)
        .build()
}

/// Runs one flow at `n` particles across; returns (e_inf relative to the centreline value at
/// each time, particles, steps).
fn profile_errors(
    flow: Flow,
    n: usize,
    integration: ViscousIntegration,
) -> Result<(Vec<f64>, usize, u64), Box<dyn std::error::Error>> {
    let mut sim = build(flow, n, integration)?;
    let exact = match flow {
        Flow::Poiseuille => poiseuille_exact,
        Flow::Couette => couette_exact,
    };
    let mut errors = Vec::new();
    for &t in &TIMES {
        sim.run_until(t, |_, _| core::ops::ControlFlow::Continue(()))?;
        crate::note_state(sim.state_hash());
        let time = sim.time();
        let centre = match flow {
            Flow::Poiseuille => exact(0.5 * GAP, time),
            Flow::Couette => PLATE,
        };
        let f = sim.fluid();
        let e = f.pos().iter().zip(f.vel()).map(|(x, v)| (v.x - exact(x.y, time)).abs()).fold(0.0, f64::max);
        errors.push(e / centre.abs());
    }
    let particles = sim.fluid().len()
        + (0..sim.num_walls()).filter_map(|k| sim.wall(k)).map(sph_sim::core::Particles::len).sum::<usize>();
    Ok((errors, particles, sim.steps()))
}

fn run(case: &str, flow: Flow, opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(DEFAULT_N).clamp(10, 160);
    let (integration, tag) = if opts.implicit_viscosity {
        (ViscousIntegration::implicit(), "_implicit")
    } else {
        (ViscousIntegration::Explicit, "")
    };
    let fine = match profile_errors(flow, n, integration) {
        Ok(r) => r,
        Err(e) => return failure(case, "simulation", &*e),
    };
    let mut out: Vec<CaseResult> = TIMES
        .iter()
        .zip(&fine.0)
        .map(|(t, e)| CaseResult::new(case, &format!("e_inf_over_centre_t{t}_n{n}{tag}"), *e, TOL))
        .collect();
    let coarse = match profile_errors(flow, n / 2, integration) {
        Ok(r) => r,
        Err(e) => return failure(case, "coarse simulation", &*e),
    };
    // Convergence: the error at the last time falls from n/2 to n particles across.
    let ratio = fine.0[2] / coarse.0[2];
    let mut r = CaseResult::new(case, &format!("error_ratio_n{n}_over_n{}{tag}", n / 2), ratio, 1.0);
    r.measured = Some(fine.0[2]);
    r.reference = Some(coarse.0[2]);
    out.push(r);
    stamp(out, fine.1, fine.2 + coarse.2)
}

/// The Poiseuille case.
pub(crate) fn poiseuille(opts: &RunOptions) -> Vec<CaseResult> {
    run("poiseuille", Flow::Poiseuille, opts)
}

/// The Couette case.
pub(crate) fn couette(opts: &RunOptions) -> Vec<CaseResult> {
    run("couette", Flow::Couette, opts)
}
