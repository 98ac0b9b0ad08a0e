//! Linear momentum of a free droplet (physics.md §B.10).

use sph_sim::SimulationBuilder;
use sph_sim::core::{D2, ParticleInit, lattice};
use sph_sim::glam::DVec2;

use super::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;

const CASE: &str = "momentum";
const RADIUS: f64 = 0.01;
const RHO0: f64 = 1000.0;
/// Translation speed, m/s; the reference speed U_ref of the metric.
const U_REF: f64 = 0.1;
/// Rotation rate, 1/s.
const OMEGA: f64 = 5.0;
const STEPS: usize = 200;

/// Largest per-step change of total momentum, relative to `M U_ref`, over `STEPS` steps of a
/// rotating, translating droplet with pressure, viscous and artificial-viscosity forces.
fn drift(n: usize) -> Result<(f64, usize), Box<dyn std::error::Error>> {
    let d = 2.0 * RADIUS / n as f64;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-RADIUS), [n, n, 1], d);
    let fluid: Vec<ParticleInit<S>> = block
        .into_iter()
        .filter(|x| x.length() < RADIUS)
        .map(|x| {
            // Translation + rigid rotation + a shear, so every pair force is exercised.
            let vel =
                DVec2::new(U_REF, 0.5 * U_REF) + OMEGA * DVec2::new(-x.y, x.x) + DVec2::new(20.0 * x.y, 0.0);
            ParticleInit { pos: x, vel, mass: RHO0 * d * d, density: RHO0 }
        })
        .collect();
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .artificial_viscosity(0.05)
        .fluid_particles(&fluid)
        .build()?;
    let momentum = |s: &sph_sim::Simulation<S>| {
        let f = s.fluid();
        f.vel().iter().zip(f.mass()).fold(DVec2::ZERO, |p, (v, m)| p + *v * *m)
    };
    let total_mass: f64 = sim.fluid().mass().iter().sum();
    let scale = total_mass * U_REF;
    let mut previous = momentum(&sim);
    let mut worst = 0.0f64;
    for _ in 0..STEPS {
        sim.step()?;
        let p = momentum(&sim);
        worst = worst.max((p - previous).length() / scale);
        previous = p;
    }
    Ok((worst, sim.fluid().len()))
}

/// The case: per-step momentum change below 1e-12 of `M U_ref`.
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(40).clamp(8, 200);
    match drift(n) {
        Ok((worst, particles)) => stamp(
            vec![CaseResult::new(CASE, &format!("max_step_momentum_change_over_MU_n{n}"), worst, 1e-12)],
            particles,
            STEPS as u64,
        ),
        Err(e) => failure(CASE, "simulation", &*e),
    }
}
