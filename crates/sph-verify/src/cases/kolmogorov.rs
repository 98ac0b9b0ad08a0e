//! Kolmogorov flow start-up in a periodic box, and what it says about the particle
//! arrangement: a liquid under a small shear stress flows, a solid holds it.
//!
//! A body force `f(y) = f0 sin(k y)` along x (N/m^3, `k = 2 pi / L`) drives, from rest, the
//! viscous start-up `u(y, t) = A(t) sin(k y)` with `A(t) = u0 (1 - exp(-nu k^2 t))` and
//! `u0 = f0 / (eta k^2)`; the steady shear stress amplitude is `tau0 = f0 / k`. The bounded row
//! checks that start-up (plain WCSPH, no background pressure). The reported rows repeat it
//! with the same small stress on arrangements that carry a large isotropic pressure: a
//! background pressure in the equation of state, and the Kondo cohesion, whose bulk at the
//! lattice spacing carries the cohesive tension `P_c` (balanced by a background pressure
//! `P_c`, as the compressed interior of a drop balances it). Their last-quarter amplitude over
//! `u0` reads 1 for a liquid and 0 for an arrangement that holds the stress as a solid.

use core::ops::ControlFlow;
use std::f64::consts::PI;

use sph_sim::SimulationBuilder;
use sph_sim::core::{D2, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::surface_tension::{Kondo, SurfaceTension};

use super::flow::{failure, stamp};
use super::surface::{SIGMA, Sim};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;
type Error = Box<dyn std::error::Error>;

const CASE: &str = "kolmogorov";
/// Box side L, m.
const SIDE: f64 = 8e-3;
const RHO0: f64 = 1000.0;
const SOUND: f64 = 20.0;
/// Dynamic viscosity, Pa s (nu = 1e-4 m^2/s).
const ETA: f64 = 0.1;
/// Steady shear stress amplitude tau0 = f0 / k, Pa.
const TAU0: f64 = 1.0;
/// Background pressures of the reported plain rows, Pa.
const BACKGROUNDS: [f64; 3] = [100.0, 1000.0, 10_000.0];
/// The bounded row's tolerance on `max_t |A(t) - A_exact(t)| / u0`.
const TOL: f64 = 0.02;

/// Wavenumber k = 2 pi / L, 1/m.
fn wavenumber() -> f64 {
    2.0 * PI / SIDE
}

/// Viscous time `1 / (nu k^2)`, s (16.2 ms).
fn viscous_time() -> f64 {
    RHO0 / (ETA * wavenumber().powi(2))
}

/// Steady amplitude `u0 = tau0 / (eta k)`, m/s (12.7 mm/s).
fn steady_amplitude() -> f64 {
    TAU0 / (ETA * wavenumber())
}

/// The box of `n x n` particles with background pressure `background` (Pa).
fn scene(n: usize, background: f64) -> Result<SimulationBuilder<S>, Error> {
    let d = SIDE / n as f64;
    let pos = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [n, n, 1], d);
    let periodic = Periodicity::<S>::new(DVec2::ZERO, DVec2::splat(SIDE), [true, true, false])?;
    Ok(SimulationBuilder::<S>::new(d)
        .reference_density(RHO0)
        .sound_speed(SOUND)
        .viscosity(ETA)
        .periodic(periodic)
        .background_pressure(background)
        .fluid_positions(&pos))
}

/// The amplitude `A = (2/N) sum_i u_i sin(k y_i)` of the flow, m/s.
fn amplitude<T: SurfaceTension<S>>(sim: &Sim<T>) -> f64 {
    let f = sim.fluid();
    let k = wavenumber();
    f.pos().iter().zip(f.vel()).map(|(x, v)| v.x * (k * x.y).sin()).sum::<f64>() * 2.0 / f.len() as f64
}

/// Drives `sim` to `t_end` (s) with the force `f0 sin(k y)` (re-evaluated at the particles'
/// positions at each of 40 samples) and returns the sampled (time s, amplitude m/s).
fn drive<T: SurfaceTension<S>>(sim: &mut Sim<T>, t_end: f64) -> Result<Vec<(f64, f64)>, Error> {
    let k = wavenumber();
    let f0 = TAU0 * k;
    let mut samples = Vec::new();
    for s in 1..=40 {
        let forces: Vec<DVec2> = {
            let f = sim.fluid();
            f.pos()
                .iter()
                .zip(f.mass())
                .map(|(x, m)| DVec2::new(m / RHO0 * f0 * (k * x.y).sin(), 0.0))
                .collect()
        };
        sim.set_external_forces(&forces)?;
        sim.run_until(t_end * f64::from(s) / 40.0, |_, _| ControlFlow::Continue(()))?;
        samples.push((sim.time(), amplitude(sim)));
    }
    crate::note_state(sim.state_hash());
    Ok(samples)
}

/// Drives the plain box (no cohesion) with background pressure `background` (Pa) to `t_end`
/// (s); adds its steps to `steps`.
fn plain(n: usize, background: f64, t_end: f64, steps: &mut u64) -> Result<Vec<(f64, f64)>, Error> {
    let mut sim = scene(n, background)?.build()?;
    let samples = drive(&mut sim, t_end)?;
    *steps += sim.steps();
    Ok(samples)
}

/// Mean amplitude over the last quarter of the samples, over `u0`.
fn last_quarter(samples: &[(f64, f64)]) -> f64 {
    let q = &samples[samples.len() * 3 / 4..];
    q.iter().map(|s| s.1).sum::<f64>() / q.len() as f64 / steady_amplitude()
}

/// The `kolmogorov` case at `n x n` particles (32 by default, 16 at the quick tier).
///
/// Rows: `start_up_e_inf_over_u0_n{n}` (plain, bounded: within 2 % of `u0` of the analytic
/// start-up over 3 viscous times); reported, over 10 viscous times at the same stress: the
/// last-quarter amplitude over `u0` with the Kondo cohesion over its balancing background
/// `P_c` (reported beside it, Pa), and, at the default resolution only, with background
/// pressures of 100, 1000 and 10,000 Pa. About 5 minutes here at the default n = 32 (one
/// thread), 4 s at the quick tier.
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(32).clamp(8, 128);
    let tv = viscous_time();
    let u0 = steady_amplitude();
    let (mut steps, mut particles) = (0u64, n * n);
    let mut out = Vec::new();
    // The bounded start-up.
    match plain(n, 0.0, 3.0 * tv, &mut steps) {
        Ok(samples) => {
            let e = samples.iter().map(|(t, a)| (a - u0 * (1.0 - (-t / tv).exp())).abs()).fold(0.0, f64::max)
                / u0;
            let mut r = CaseResult::new(CASE, &format!("start_up_e_inf_over_u0_n{n}"), e, TOL);
            r.reference = Some(u0);
            r.measured = samples.last().map(|s| s.1);
            out.push(r);
        }
        Err(e) => return failure(CASE, "plain start-up", &*e),
    }
    // The reported rows: does the arrangement flow under tau0? The background-pressure rows
    // run at the default resolution only (the full tier).
    let backgrounds: &[f64] = if opts.resolution.is_none() { &BACKGROUNDS } else { &[] };
    for &pb in backgrounds {
        match plain(n, pb, 10.0 * tv, &mut steps) {
            Ok(samples) => out.push(CaseResult::reported(
                CASE,
                &format!("amplitude_over_u0_background_{pb}Pa_n{n}_reported"),
                last_quarter(&samples),
            )),
            Err(e) => return failure(CASE, &format!("background {pb} Pa"), &*e),
        }
    }
    let kondo = (|| -> Result<(f64, Vec<(f64, f64)>), Error> {
        let mut probe = scene(n, 0.0)?.surface_tension(Kondo::new(SIGMA)?).build()?;
        let virial = probe.virial_pressure().ok_or("Kondo provides no virial pressure")?;
        let p_c = -virial.iter().sum::<f64>() / virial.len() as f64;
        let mut sim = scene(n, p_c)?.surface_tension(Kondo::new(SIGMA)?).build()?;
        let samples = drive(&mut sim, 10.0 * tv)?;
        steps += sim.steps();
        particles = particles.max(sim.fluid().len());
        Ok((p_c, samples))
    })();
    match kondo {
        Ok((p_c, samples)) => {
            out.push(CaseResult::reported(
                CASE,
                &format!("amplitude_over_u0_kondo_n{n}_reported"),
                last_quarter(&samples),
            ));
            out.push(CaseResult::reported(CASE, &format!("kondo_cohesive_pressure_pa_n{n}_reported"), p_c));
        }
        Err(e) => return failure(CASE, "Kondo", &*e),
    }
    stamp(out, particles, steps)
}
