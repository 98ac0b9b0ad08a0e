//! Sparse and isolated particles (physics.md §C.6): single particles, pairs and three-particle
//! filaments, free and next to a wall, with the Cross model and both velocity gradients.

use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{D2, ParticleInit};
use sph_sim::glam::DVec2;
use sph_sim::kernels::DensityMethod;
use sph_sim::rheology::{Cross, CrossMapping};
use sph_sim::{SimulationBuilder, VelocityGradient};

use crate::cases::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;
type Error = Box<dyn std::error::Error>;

/// Case name.
const CASE: &str = "isolated-particles";
/// Spacing, m.
const D: f64 = 1e-3;
/// Slag: density kg/m^3, plastic viscosity Pa s, yield stress Pa, eta0 / eta_B.
const RHO: f64 = 2600.0;
const ETA_B: f64 = 0.1;
const TAU_B: f64 = 20.0;
const RATIO: f64 = 1000.0;

/// The sparse configurations: name, positions (in d) and velocities (m/s).
fn configurations() -> Vec<(&'static str, Vec<(DVec2, DVec2)>)> {
    let at = |x: f64, y: f64, u: f64, v: f64| (DVec2::new(x, y), DVec2::new(u, v));
    vec![
        ("single", vec![at(0.0, 0.0, 0.0, 0.0)]),
        ("pair", vec![at(0.0, 0.0, -0.01, 0.0), at(1.5, 0.0, 0.01, 0.0)]),
        ("filament", vec![at(0.0, 0.0, 0.0, -0.02), at(1.0, 0.0, 0.0, 0.0), at(2.0, 0.0, 0.0, 0.02)]),
    ]
}

/// What one sparse run measured over its steps.
#[derive(Default)]
struct Sparse {
    /// Non-finite values met (positions, velocities, densities, pressures, shear rates,
    /// viscosities).
    non_finite: usize,
    /// Particle-steps whose viscosity left [eta_B, eta0].
    outside: usize,
    /// Particles on the full MLS density at a re-initialisation step (each should fall back).
    mls: usize,
    /// Largest `|eta / eta0 - 1|` of a particle whose shear rate is exactly 0.
    rest_error: f64,
    steps: u64,
}

/// Runs one configuration for `steps` steps, with a floor 1.2 d below it when `wall`.
fn sparse(
    particles: &[(DVec2, DVec2)],
    wall: bool,
    gradient: VelocityGradient,
    steps: u64,
) -> Result<Sparse, Error> {
    let fluid: Vec<ParticleInit<S>> = particles
        .iter()
        .map(|&(x, v)| ParticleInit { pos: x * D, vel: v, mass: RHO * D * D, density: RHO })
        .collect();
    let model = Cross::bingham_with(ETA_B, TAU_B, RATIO, CrossMapping::Matched)?;
    let mut b = SimulationBuilder::<S>::new(D)
        .reference_density(RHO)
        .sound_speed(20.0)
        .rheology(model)
        .velocity_gradient(gradient)
        .gravity(DVec2::new(0.0, -9.81))
        .fluid_particles(&fluid);
    if wall {
        // The floor's surface 1.2 d below the particles: its first layer 1.7 d below.
        let lo = DVec2::new(-10.0 * D, -1.2 * D);
        let hi = DVec2::new(10.0 * D, 8.8 * D);
        let faces = Faces { closed: [[false; 2], [true, false], [false; 2]] };
        b = b.wall(WallSet::new(box_walls::<S>(lo, hi, D, 3, faces)?)?);
    }
    let mut sim = b.build()?;
    let eta0 = ETA_B * RATIO;
    let mut out = Sparse::default();
    for _ in 0..steps {
        let r = sim.step()?;
        out.steps = r.step;
        let f = sim.fluid();
        out.non_finite += f.pos().iter().chain(f.vel()).filter(|v| !v.is_finite()).count();
        out.non_finite += f
            .density()
            .iter()
            .chain(f.pressure())
            .chain(sim.shear_rates())
            .chain(sim.viscosities())
            .filter(|x| !x.is_finite())
            .count();
        for (&eta, &gdot) in sim.viscosities().iter().zip(sim.shear_rates()) {
            out.outside += usize::from(!(eta >= ETA_B * (1.0 - 1e-12) && eta <= eta0 * (1.0 + 1e-12)));
            if gdot == 0.0 {
                out.rest_error = out.rest_error.max((eta / eta0 - 1.0).abs());
            }
        }
        // The MLS density runs on the re-initialisation steps (every 100).
        if r.step % 100 == 0 {
            out.mls += sim.density_methods().iter().filter(|m| matches!(m, DensityMethod::Mls)).count();
        }
    }
    crate::note_state(sim.state_hash());
    Ok(out)
}

/// The `isolated-particles` stress case (physics.md §C.6): a single particle, a pair 1.5 d
/// apart moving apart and a three-particle filament in shear (d = 1 mm, slag, Cross with
/// eta0 = 1000 eta_B, tau_B = 20 Pa, MLS density), in free fall and falling onto a floor
/// 1.2 d below, with the plain and the corrected velocity gradient, for `resolution` steps
/// (default 400; the MLS density re-initialises every 100). Every value stays finite, eta stays in [eta_B, eta0] (eta0 where the shear
/// rate is zero, to 1e-12), and no free particle keeps the full MLS density (each falls back;
/// on the floor the wall particles fill the support and MLS may run).
pub(crate) fn isolated(opts: &RunOptions) -> Vec<CaseResult> {
    let steps = opts.resolution.unwrap_or(400).clamp(10, 100_000) as u64;
    let mut out = Vec::new();
    let mut total = 0;
    for (name, particles) in configurations() {
        for wall in [false, true] {
            for gradient in [VelocityGradient::Plain, VelocityGradient::Corrected] {
                let tag = format!(
                    "{name}_{}_{}",
                    if wall { "on_floor" } else { "free" },
                    if matches!(gradient, VelocityGradient::Plain) { "plain" } else { "corrected" }
                );
                match sparse(&particles, wall, gradient, steps) {
                    Ok(s) => {
                        out.push(CaseResult::new(
                            CASE,
                            &format!("non_finite_values_{tag}"),
                            s.non_finite as f64,
                            0.0,
                        ));
                        out.push(CaseResult::new(
                            CASE,
                            &format!("eta_outside_bounds_{tag}"),
                            s.outside as f64,
                            0.0,
                        ));
                        out.push(CaseResult::new(
                            CASE,
                            &format!("eta_at_rest_rel_error_{tag}"),
                            s.rest_error,
                            1e-12,
                        ));
                        // On the floor the wall particles fill the support: MLS may run there.
                        if !wall {
                            out.push(CaseResult::new(
                                CASE,
                                &format!("mls_without_fallback_{tag}"),
                                s.mls as f64,
                                0.0,
                            ));
                        }
                        total += s.steps;
                    }
                    Err(e) => out.extend(failure(CASE, &tag, &*e)),
                }
            }
        }
    }
    stamp(out, 3, total)
}
