//! Taylor-Green vortex in a periodic unit square at Re = 100 (physics.md §B.6; Taylor & Green
//! 1937; WCSPH benchmark of Adami, Hu & Adams 2013).

use std::f64::consts::PI;

use sph_sim::core::{ParticleInit, Periodicity, Real, Space, Vector, lattice};
use sph_sim::eos::{EquationOfState, Tait};
use sph_sim::kernels::FromSmoothingLength;
use sph_sim::{Shifting, SimulationBuilder};

use super::flow::{failure, slope, stamp};
use crate::scheme::{Scheme, comp, dispatch_2d, vec2};
use crate::{CaseResult, RunOptions};

const CASE: &str = "taylor-green";
/// Box side L, m.
const SIDE: f64 = 1.0;
/// Velocity amplitude U, m/s.
const U: f64 = 1.0;
/// Kinematic viscosity, m^2/s (Re = U L / nu = 100).
const NU: f64 = 0.01;
const RHO0: f64 = 1.0;
const SOUND: f64 = 10.0;
/// Shifting coefficient A (Skillen et al. 2013). Without shifting the fitted decay rate is
/// 2.3x the analytic one at n = 30 (Wendland C4; particle disorder along the stagnation
/// lines); see docs/verification.md.
const SHIFTING: f64 = 2.0;
/// End of the fit window, s.
const T_END: f64 = 1.0;
const DEFAULT_N: usize = 50;
/// The tolerance on the fitted decay rate, relative.
const TOL: f64 = 0.05;

/// Decay rate of the velocity amplitude, 1/s: `b = -8 pi^2 nu / L^2`.
pub(crate) fn decay_rate() -> f64 {
    -8.0 * PI * PI * NU / (SIDE * SIDE)
}

/// Runs `scheme` at `n^2` particles; returns (relative error of the fitted rate, L1 velocity
/// error at the end relative to the amplitude, particles, steps).
fn run_at<S: Space, K: FromSmoothingLength<S>>(
    n: usize,
    scheme: &Scheme,
) -> Result<(f64, f64, usize, u64), Box<dyn std::error::Error>> {
    let d = SIDE / n as f64;
    let pos = lattice::cell_centred_lattice::<S>(vec2::<S>(0.0, 0.0), [n, n, 1], S::Real::from_f64(d));
    let velocity = |x: f64, y: f64, t: f64| {
        let a = U * (decay_rate() * t).exp();
        let (k, y) = (2.0 * PI / SIDE * x, 2.0 * PI / SIDE * y);
        (-a * k.cos() * y.sin(), a * k.sin() * y.cos())
    };
    // Density from the analytic pressure p = -(rho U^2/4)(cos 4 pi x + cos 4 pi y) through the
    // inverse Tait equation (the background pressure is added on top).
    let eos = Tait::new(RHO0, SOUND)?;
    let mut fluid = Vec::with_capacity(pos.len());
    for &p in &pos {
        let (x, y) = (comp::<S>(p, 0), comp::<S>(p, 1));
        let k = 4.0 * PI / SIDE;
        let pressure = -0.25 * RHO0 * U * U * ((k * x).cos() + (k * y).cos());
        let density = eos.density(pressure)?;
        let (u, v) = velocity(x, y, 0.0);
        fluid.push(ParticleInit::<S> {
            pos: p,
            vel: vec2::<S>(u, v),
            mass: S::Real::from_f64(density * d * d),
            density: S::Real::from_f64(density),
        });
    }
    let periodic = Periodicity::new(vec2::<S>(0.0, 0.0), vec2::<S>(SIDE, SIDE), [true, true, false])?;
    let mut sim = SimulationBuilder::<S>::new(d)
        .kernel::<K>()
        .smoothing_ratio(scheme.h_ratio)
        .density_mode(scheme.density_mode(100))
        .viscous_integration(scheme.viscous_integration())
        .reference_density(RHO0)
        .sound_speed(SOUND)
        .viscosity(NU * RHO0)
        .periodic(periodic)
        .shifting(Shifting::Fickian { coefficient: SHIFTING })
        .fluid_particles(&fluid)
        .build()?;
    let energy = |s: &sph_sim::Simulation<S, K>| {
        let f = s.fluid();
        f.vel().iter().zip(f.mass()).map(|(v, m)| 0.5 * m.to_f64() * v.length_squared().to_f64()).sum::<f64>()
    };
    let (mut times, mut log_e) = (vec![0.0], vec![energy(&sim).ln()]);
    let mut next = 0.05;
    while next <= T_END + 1e-9 {
        sim.run_until(next, |_, _| core::ops::ControlFlow::Continue(()))?;
        times.push(sim.time());
        log_e.push(energy(&sim).ln());
        next += 0.05;
    }
    crate::note_state(sim.state_hash());
    // Kinetic energy decays at 2b.
    let b_fit = 0.5 * slope(&times, &log_e);
    let rate_error = (b_fit / decay_rate() - 1.0).abs();
    let f = sim.fluid();
    let amplitude = U * (decay_rate() * sim.time()).exp();
    let l1 = f
        .pos()
        .iter()
        .zip(f.vel())
        .map(|(x, v)| {
            let (u, w) = velocity(comp::<S>(*x, 0), comp::<S>(*x, 1), sim.time());
            (comp::<S>(*v, 0) - u).hypot(comp::<S>(*v, 1) - w)
        })
        .sum::<f64>()
        / (f.len() as f64 * amplitude);
    Ok((rate_error, l1, f.len(), sim.steps()))
}

/// The `taylor-green` error of `scheme` at `n^2` particles for the run-time against error
/// runner: the relative error of the fitted decay rate; also (particles, steps).
pub(crate) fn pareto_error(
    n: usize,
    scheme: &Scheme,
) -> Result<(f64, usize, u64), Box<dyn std::error::Error>> {
    let (rate, _, particles, steps) = dispatch_2d!(scheme, run_at(n, scheme))?;
    Ok((rate, particles, steps))
}

/// The case: fitted decay rate within 5 %, L1 velocity error at t = 1 s, and convergence.
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(DEFAULT_N).clamp(10, 400);
    let scheme = Scheme::default();
    let fine = match dispatch_2d!(scheme, run_at(n, &scheme)) {
        Ok(r) => r,
        Err(e) => return failure(CASE, "simulation", &*e),
    };
    let coarse = match dispatch_2d!(scheme, run_at(n / 2, &scheme)) {
        Ok(r) => r,
        Err(e) => return failure(CASE, "coarse simulation", &*e),
    };
    let mut rate = CaseResult::new(CASE, &format!("decay_rate_rel_error_n{n}"), fine.0, TOL);
    rate.reference = Some(decay_rate());
    rate.measured = Some(decay_rate() * (1.0 + fine.0));
    let l1 = CaseResult::new(CASE, &format!("l1_velocity_error_t{T_END}_n{n}"), fine.1, 0.05);
    let mut conv =
        CaseResult::new(CASE, &format!("l1_error_ratio_n{n}_over_n{}", n / 2), fine.1 / coarse.1, 1.0);
    conv.measured = Some(fine.1);
    conv.reference = Some(coarse.1);
    stamp(vec![rate, l1, conv], fine.2, fine.3 + coarse.3)
}
