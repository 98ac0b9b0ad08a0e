//! Embedding the solver in your own code: you drive `step()`, read and write the particle
//! columns, add particles and walls while it runs, couple your own forces in, and watch the
//! steps through a callback.
//!
//! ```sh
//! cargo run --release --example embedding
//! ```
//!
//! The scene: a 2D water column (0.1 m x 0.1 m, d = 5 mm) released at the left of a 0.2 m
//! wide tank. A host solver (here a stand-in function) pushes on the fluid with a horizontal
//! force per particle that it recomputes every step from the SPH state, a drop is released
//! into the tank half way through, and a lid is added at the end. It prints the reports as it
//! goes and ends with the centre of mass, which the collapse and the host force have moved to
//! the right. Runs in a few seconds.

use core::ops::ControlFlow;

use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
use sph_sim::core::{D2, ParticleInit, lattice};
use sph_sim::glam::DVec2;
use sph_sim::prelude::*;

type S = D2<f64>;

/// The host's force on each particle, N per unit depth: a push to the right that fades with
/// height, as a coupled solver might hand back each step.
fn host_forces(sim: &Simulation<S>) -> Vec<DVec2> {
    let f = sim.fluid();
    f.pos().iter().zip(f.mass()).map(|(x, m)| DVec2::new(2.0 * m * (1.0 - x.y / 0.2).max(0.0), 0.0)).collect()
}

fn centre_of_mass(sim: &Simulation<S>) -> DVec2 {
    let f = sim.fluid();
    let m: f64 = f.mass().iter().sum();
    f.pos().iter().zip(f.mass()).fold(DVec2::ZERO, |c, (x, mi)| c + *x * *mi) / m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let d = 0.005; // particle spacing, m
    let rho0 = 1000.0; // kg/m^3
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [20, 20, 1], d);
    let layers = layers_for_support(2.0 * 1.15 * d, d)?;
    let tank = box_walls::<S>(DVec2::ZERO, DVec2::new(0.2, 0.2), d, layers, Faces::open_top::<S>())?;
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(rho0)
        .sound_speed(15.0)
        .viscosity(1e-3)
        .gravity(DVec2::new(0.0, -9.81))
        .fluid_positions(&fluid)
        .wall(WallSet::new(tank)?)
        .build()?;
    println!(
        "{} fluid particles, h = {} m, first dt limit {:.2e} s",
        sim.fluid().len(),
        sim.smoothing_length(),
        sim.limits().min().0
    );
    println!("start: centre of mass {:.4}", centre_of_mass(&sim));

    // 1. Drive step() yourself, exchanging forces with the host every step.
    for _ in 0..400 {
        let forces = host_forces(&sim);
        sim.set_external_forces(&forces)?;
        let report = sim.step()?;
        if report.step % 100 == 0 {
            println!(
                "step {:>5}  t = {:.4} s  dt = {:.2e} s ({})  max speed {:.3} m/s  max |rho/rho0 - 1| = {:.2e}",
                report.step, report.time, report.dt, report.limit, report.max_speed, report.max_density_error
            );
        }
    }

    // 2. Add particles while it runs: a 4 x 4 drop above the column, falling at 0.5 m/s.
    let drop: Vec<ParticleInit<S>> = lattice::cell_centred_lattice::<S>(DVec2::new(0.12, 0.15), [4, 4, 1], d)
        .into_iter()
        .map(|pos| ParticleInit { pos, vel: DVec2::new(0.0, -0.5), mass: rho0 * d * d, density: rho0 })
        .collect();
    sim.add_fluid(&drop)?;
    sim.clear_external_forces();
    println!("added a drop: {} fluid particles", sim.fluid().len());

    // 3. Read and write columns directly: damp every velocity by 10 %.
    for v in sim.fluid_columns_mut().vel.iter_mut() {
        *v *= 0.9;
    }

    // 4. Observe steps through a callback; stop early if anything moves too fast.
    let last = sim.run_until(sim.time() + 0.05, |s, r| {
        if r.max_speed > 5.0 {
            eprintln!("stopping: {} m/s at t = {:.4} s", r.max_speed, s.time());
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    })?;
    if let Some(r) = last {
        println!("after the drop: step {}, t = {:.4} s, max speed {:.3} m/s", r.step, r.time, r.max_speed);
    }

    // 5. Add a wall set: a lid above the water.
    let lid: Vec<DVec2> = (0..40).map(|i| DVec2::new((f64::from(i) + 0.5) * d, 0.19)).collect();
    let k = sim.add_wall(WallSet::new(lid)?)?;
    sim.step()?;
    println!("lid is wall set {k}; {} wall sets in all", sim.num_walls());
    println!("end: centre of mass {:.4} (moved right by the host force)", centre_of_mass(&sim));
    Ok(())
}
