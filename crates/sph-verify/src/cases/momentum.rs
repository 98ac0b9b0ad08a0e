//! Linear momentum of a free droplet (physics.md §B.10), with and without surface tension, and
//! the drift of its angular momentum (reported).

use sph_sim::core::{D2, ParticleInit, lattice};
use sph_sim::eos::Tait;
use sph_sim::glam::DVec2;
use sph_sim::kernels::WendlandC4;
use sph_sim::rheology::{Cross, Rheology};
use sph_sim::surface_tension::{Akinci, Kondo, LineTension, SurfaceTension};
use sph_sim::{Simulation, SimulationBuilder, ViscosityMean};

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

/// The viscosity of a droplet run.
#[derive(Clone, Copy)]
enum Viscous {
    /// Newtonian, 1e-3 Pa s.
    Newtonian,
    /// Cross/Bingham slag (eta_B 0.1 Pa s, tau_B 20 Pa) with the given pair mean.
    Bingham(ViscosityMean),
    /// Newtonian with surface tension sigma = 0.07 N/m by the Kondo potential.
    Kondo,
    /// Newtonian with the Akinci-type surface tension, sigma = 0.07 N/m.
    Akinci,
    /// Newtonian with the line tension (and its surface viscosity), sigma = 0.07 N/m.
    Line,
}

/// Largest per-step change of total momentum, relative to `M U_ref`, over `STEPS` steps of a
/// rotating, translating droplet with pressure, viscous and artificial-viscosity forces; the
/// largest change of its angular momentum from the start ([`worst_change`]); particles.
fn drift(n: usize, viscous: Viscous) -> Result<(f64, f64, usize), Box<dyn std::error::Error>> {
    let d = 2.0 * RADIUS / n as f64;
    let block = lattice::cell_centred_lattice::<S>(DVec2::splat(-RADIUS), [n, n, 1], d);
    let fluid: Vec<ParticleInit<S>> = block
        .into_iter()
        .filter(|x| x.length() < RADIUS)
        .map(|x| {
            // Translation + rigid rotation + a shear varying across the drop (gdot = 4000 |y|,
            // up to 40 1/s), so every pair force is exercised and the Bingham viscosity varies.
            let vel = DVec2::new(U_REF, 0.5 * U_REF)
                + OMEGA * DVec2::new(-x.y, x.x)
                + DVec2::new(2000.0 * x.y * x.y, 0.0);
            ParticleInit { pos: x, vel, mass: RHO0 * d * d, density: RHO0 }
        })
        .collect();
    let builder = SimulationBuilder::<S>::new(d)
        .reference_density(RHO0)
        .sound_speed(10.0)
        .artificial_viscosity(0.05)
        .fluid_particles(&fluid);
    match viscous {
        Viscous::Newtonian => worst_change(&mut builder.viscosity(1e-3).build()?),
        Viscous::Bingham(mean) => {
            let slag = Cross::bingham(0.1, 20.0)?;
            worst_change(&mut builder.rheology(slag).viscosity_mean(mean).build()?)
        }
        Viscous::Kondo => {
            worst_change(&mut builder.viscosity(1e-3).surface_tension(Kondo::new(0.07)?).build()?)
        }
        Viscous::Akinci => {
            worst_change(&mut builder.viscosity(1e-3).surface_tension(Akinci::new(0.07)?).build()?)
        }
        Viscous::Line => {
            worst_change(&mut builder.viscosity(1e-3).surface_tension(LineTension::new(0.07)?).build()?)
        }
    }
}

/// The largest per-step change of the total momentum over `M U_ref`, and the largest change of
/// the total angular momentum about the origin, `L = sum m (x v_y - y v_x)`, from its start
/// over `M U_ref R` (the pressure and cohesion pair forces are central and keep it; the Morris
/// viscous term and the artificial viscosity act along `v_ij`, not `x_ij`, and do not).
fn worst_change<R: Rheology<f64>, T: SurfaceTension<S>>(
    sim: &mut Simulation<S, WendlandC4<S>, Tait<f64>, (), R, T>,
) -> Result<(f64, f64, usize), Box<dyn std::error::Error>> {
    let momentum = |s: &Simulation<S, WendlandC4<S>, Tait<f64>, (), R, T>| {
        let f = s.fluid();
        f.vel().iter().zip(f.mass()).fold(DVec2::ZERO, |p, (v, m)| p + *v * *m)
    };
    let angular = |s: &Simulation<S, WendlandC4<S>, Tait<f64>, (), R, T>| {
        let f = s.fluid();
        f.pos().iter().zip(f.vel()).zip(f.mass()).map(|((x, v), m)| m * x.perp_dot(*v)).sum::<f64>()
    };
    let total_mass: f64 = sim.fluid().mass().iter().sum();
    let scale = total_mass * U_REF;
    let mut previous = momentum(sim);
    let l0 = angular(sim);
    let mut worst = 0.0f64;
    let mut l_drift = 0.0f64;
    for _ in 0..STEPS {
        sim.step()?;
        let p = momentum(sim);
        worst = worst.max((p - previous).length() / scale);
        previous = p;
        l_drift = l_drift.max((angular(sim) - l0).abs() / (scale * RADIUS));
    }
    crate::note_state(sim.state_hash());
    Ok((worst, l_drift, sim.fluid().len()))
}

/// The case: per-step momentum change below 1e-12 of `M U_ref`, Newtonian and with the
/// variable Bingham viscosity under the symmetric pair viscosities (geometric, the default,
/// harmonic, and the pair-rate viscosity, symmetric because `gdot_ij` is); with the paper's
/// own-particle viscosity the drift is reported and must be visible (physics.md §B.10).
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(40).clamp(8, 200);
    let runs = [
        ("newtonian", Viscous::Newtonian),
        ("bingham_geometric", Viscous::Bingham(ViscosityMean::Geometric)),
        ("bingham_harmonic", Viscous::Bingham(ViscosityMean::Harmonic)),
        ("bingham_pair_rate", Viscous::Bingham(ViscosityMean::PairRate)),
        ("bingham_own", Viscous::Bingham(ViscosityMean::Own)),
        ("kondo_cohesion", Viscous::Kondo),
        ("akinci_cohesion", Viscous::Akinci),
        ("line_tension", Viscous::Line),
    ];
    let mut out = Vec::new();
    let mut particles = 0;
    for (name, viscous) in runs {
        match drift(n, viscous) {
            Ok((worst, l_drift, p)) => {
                particles = p;
                // Reported: the angular momentum drift (physics.md §B.10: "report drift").
                let angular = CaseResult::reported(
                    CASE,
                    &format!("angular_momentum_drift_over_MUR_{name}_n{n}_reported"),
                    l_drift,
                );
                let metric = format!("max_step_momentum_change_over_MU_{name}_n{n}");
                out.push(match viscous {
                    // Not antisymmetric: the drift must be far above round-off.
                    Viscous::Bingham(ViscosityMean::Own) => {
                        let mut r = CaseResult::new(
                            CASE,
                            &format!("{metric}_is_round_off"),
                            f64::from(u8::from(worst < 1e-10)),
                            0.0,
                        );
                        r.measured = Some(worst);
                        r
                    }
                    _ => CaseResult::new(CASE, &metric, worst, 1e-12),
                });
                out.push(angular);
            }
            Err(e) => return failure(CASE, name, &*e),
        }
    }
    stamp(out, particles, (runs.len() * STEPS) as u64)
}
