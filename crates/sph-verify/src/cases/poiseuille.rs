//! Plane Poiseuille and Couette start-up between plates (physics.md §B.3; Morris, Fox & Zhu
//! 1997, J. Comput. Phys. 136:214).

use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{Periodicity, Real, Space, lattice};
use sph_sim::kernels::FromSmoothingLength;
use sph_sim::{Simulation, SimulationBuilder};

use super::flow::{failure, stamp};
use crate::scheme::{Scheme, comp, dispatch_2d, vec2};
use crate::{CaseResult, RunOptions};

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

type Error = Box<dyn std::error::Error>;

fn build<S: Space, K: FromSmoothingLength<S>>(
    flow: Flow,
    n: usize,
    scheme: &Scheme,
) -> Result<Simulation<S, K>, Error> {
    let d = GAP / n as f64;
    let dr = S::Real::from_f64(d);
    let nx = 10;
    let lx = nx as f64 * d;
    let zero = vec2::<S>(0.0, 0.0);
    let fluid = lattice::cell_centred_lattice::<S>(zero, [nx, n, 1], dr);
    let layers = scheme.wall_layers(d)?;
    let hi = vec2::<S>(lx, GAP);
    let bottom = box_walls::<S>(
        zero,
        hi,
        dr,
        layers,
        Faces { closed: [[false, false], [true, false], [false, false]] },
    )?;
    let top = box_walls::<S>(
        zero,
        hi,
        dr,
        layers,
        Faces { closed: [[false, false], [false, true], [false, false]] },
    )?;
    let periodic = Periodicity::new(zero, vec2::<S>(lx, 1.0), [true, false, false])?;
    let (gravity, plate) = match flow {
        Flow::Poiseuille => (vec2::<S>(FORCE, 0.0), zero),
        Flow::Couette => (zero, vec2::<S>(PLATE, 0.0)),
    };
    Ok(SimulationBuilder::<S>::new(d)
        .kernel::<K>()
        .smoothing_ratio(scheme.h_ratio)
        .density_mode(scheme.density_mode(100))
        .reference_density(RHO0)
        .sound_speed(SOUND)
        .viscosity(NU * RHO0)
        .viscous_integration(scheme.viscous_integration())
        .gravity(gravity)
        .periodic(periodic)
        .fluid_positions(&fluid)
        .wall(WallSet::new(bottom)?)
        .wall(WallSet::new(top)?.with_velocity(plate)?)
        .build()?)
}

/// Runs one flow at `n` particles across; returns (e_inf relative to the centreline value at
/// each time, particles, steps).
fn profile_errors<S: Space, K: FromSmoothingLength<S>>(
    flow: Flow,
    n: usize,
    scheme: &Scheme,
) -> Result<(Vec<f64>, usize, u64), Error> {
    let mut sim = build::<S, K>(flow, n, scheme)?;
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
        let e = f
            .pos()
            .iter()
            .zip(f.vel())
            .map(|(x, v)| (comp::<S>(*v, 0) - exact(comp::<S>(*x, 1), time)).abs())
            .fold(0.0, f64::max);
        errors.push(e / centre.abs());
    }
    let particles = sim.fluid().len()
        + (0..sim.num_walls()).filter_map(|k| sim.wall(k)).map(sph_sim::core::Particles::len).sum::<usize>();
    Ok((errors, particles, sim.steps()))
}

fn run(case: &str, flow: Flow, opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(DEFAULT_N).clamp(10, 160);
    let scheme = Scheme { implicit_viscosity: opts.implicit_viscosity, ..Scheme::default() };
    let tag = if opts.implicit_viscosity { "_implicit" } else { "" };
    let fine = match dispatch_2d!(scheme, profile_errors(flow, n, &scheme)) {
        Ok(r) => r,
        Err(e) => return failure(case, "simulation", &*e),
    };
    let mut out: Vec<CaseResult> = TIMES
        .iter()
        .zip(&fine.0)
        .map(|(t, e)| CaseResult::new(case, &format!("e_inf_over_centre_t{t}_n{n}{tag}"), *e, TOL))
        .collect();
    let coarse = match dispatch_2d!(scheme, profile_errors(flow, n / 2, &scheme)) {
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

/// The `poiseuille` error of `scheme` at `n` particles across the gap for the run-time
/// against error runner: the largest e_inf over the centreline value at the three comparison
/// times; also (particles, steps).
pub(crate) fn pareto_error(n: usize, scheme: &Scheme) -> Result<(f64, usize, u64), Error> {
    let (errors, particles, steps) = dispatch_2d!(scheme, profile_errors(Flow::Poiseuille, n, scheme))?;
    Ok((errors.into_iter().fold(0.0, f64::max), particles, steps))
}
