//! The 3D Laplace radius sweep of physics.md §B.8(a): a cube of liquid relaxes to a sphere
//! under the pairwise cohesion, and its interior pressure is compared with `2 sigma / R`.
//!
//! The 2D case (`laplace`) holds the target; this one asks the question physics.md
//! adds for 3D, whether `dp R / (2 sigma)` stays constant as R/d grows (one resolution a run,
//! `--resolution` for the others), for the Kondo potential (3D lattice sum `S_E`) and the
//! Akinci-type model side by side.

use core::ops::ControlFlow;

use sph_sim::core::{D3, lattice};
use sph_sim::glam::DVec3;
use sph_sim::surface_tension::{Akinci, Kondo, SurfaceTension};
use sph_sim::{DensityMode, Simulation, SimulationBuilder};

use super::flow::{failure, stamp};
use super::surface::{Model, SIGMA, relative};
use crate::CaseResult;
use crate::RunOptions;

type S = D3<f64>;
type Sim<T> = Simulation<
    S,
    sph_sim::kernels::WendlandC4<S>,
    sph_sim::eos::Tait<f64>,
    (),
    sph_sim::rheology::Newtonian<f64>,
    T,
>;
type Error = Box<dyn std::error::Error>;

pub(crate) const CASE_LAPLACE_3D: &str = "laplace-3d";

/// Reference density, kg/m^3 (physics.md §B.8(a)).
const RHO0: f64 = 1000.0;
/// h/d of the scheme.
const RATIO: f64 = 1.15;
/// Side of the starting cube, m: R = L (3 / (4 pi))^(1/3) = 6.20 mm, `2 sigma / R` = 322 Pa.
const SIDE: f64 = 0.01;
/// Kinematic viscosity, m^2/s (physics.md §B.8(a)).
const NU: f64 = 1e-4;
/// Sound speed, m/s: the cohesive compression, of order `sigma / d`, is 6.5 kPa at R/d = 40,
/// a density change of 1.6 % at 20 m/s.
const C: f64 = 20.0;

/// Run time, s: about 20 capillary times `sqrt(rho R^3 / sigma)` (15.5 ms) and four decay
/// times of the slowest (l = 2) shape mode, `R^2 / (5 nu)` = 77 ms, the same 0.3 s as the 2D
/// case; the pressure is averaged over the second half.
const T_END: f64 = 0.3;

/// Radius of the sphere with the cube's volume, m.
fn sphere_radius() -> f64 {
    SIDE * (3.0 / (4.0 * core::f64::consts::PI)).cbrt()
}

/// Cube side in particles for a sphere of `r_over_d` spacings.
fn side_particles(r_over_d: usize) -> usize {
    (r_over_d as f64 * SIDE / sphere_radius()).round() as usize
}

/// What one relaxed drop gives.
struct Relaxed {
    /// Interior virial pressure averaged over the second half of the run, Pa.
    pressure: f64,
    /// The same average over the last quarter minus that over the third quarter, Pa: how far
    /// the pressure still moves.
    rise: f64,
    /// Particles further than 2h inside the sphere of radius R at the end, over the count of
    /// the starting lattice in that sphere's volume: 1 for a drop that keeps its number
    /// density, above 1 for one that compacts.
    number_density: f64,
    /// The sphere radius R, m.
    radius: f64,
    particles: usize,
    steps: u64,
}

/// Relaxes the cube of `n`^3 particles with `model` and `density` for [`T_END`] and measures
/// the interior virial pressure of the particles further than 2h from the sphere's surface
/// (every 10th step over the second half).
fn laplace_3d_one<T: SurfaceTension<S>>(model: T, n: usize, density: DensityMode) -> Result<Relaxed, Error> {
    let d = SIDE / n as f64;
    let h = RATIO * d;
    let cube = lattice::cell_centred_lattice::<S>(DVec3::ZERO, [n, n, n], d);
    let mut sim: Sim<T> = SimulationBuilder::<S>::new(d)
        .smoothing_ratio(RATIO)
        .reference_density(RHO0)
        .sound_speed(C)
        .viscosity(NU * RHO0)
        .density_mode(density)
        .fluid_positions(&cube)
        .surface_tension(model)
        .build()?;
    let radius = sphere_radius();
    let inner = radius - 2.0 * h;
    sim.run_until(0.5 * T_END, |_, _| ControlFlow::Continue(()))?;
    // Sums and sample counts over the third and the last quarter.
    let mut quarters = [(0.0, 0usize); 2];
    let mut inside = 0usize;
    while sim.time() < T_END {
        sim.step()?;
        if sim.steps() % 10 == 0 {
            let p = sim.virial_pressure().ok_or("the model provides no virial pressure")?;
            let f = sim.fluid();
            let c = f.pos().iter().copied().sum::<DVec3>() / f.len() as f64;
            let (mut s, mut k) = (0.0, 0usize);
            for (x, p) in f.pos().iter().zip(&p) {
                if (*x - c).length() < inner {
                    s += p;
                    k += 1;
                }
            }
            if k > 0 {
                let q = &mut quarters[usize::from(sim.time() >= 0.75 * T_END)];
                q.0 += s / k as f64;
                q.1 += 1;
            }
            inside = k;
        }
    }
    crate::note_state(sim.state_hash());
    let [(s3, n3), (s4, n4)] = quarters;
    if n3 == 0 || n4 == 0 {
        return Err("no interior particle to average".into());
    }
    let lattice_count = 4.0 / 3.0 * core::f64::consts::PI * (inner / d).powi(3);
    Ok(Relaxed {
        pressure: (s3 + s4) / (n3 + n4) as f64,
        rise: s4 / n4 as f64 - s3 / n3 as f64,
        number_density: inside as f64 / lattice_count,
        radius,
        particles: sim.fluid().len(),
        steps: sim.steps(),
    })
}

/// The `laplace-3d` case at R/d = n (default 10; the quick tier 6): the interior pressure of
/// the relaxed drop against `2 sigma / R`, held to the 10 % of the 2D case, for the Kondo
/// potential and the Akinci-type model with the default density scheme, and the Kondo drop
/// again with the continuity equation alone (reported), with how far each pressure still
/// rises and how much each drop compacts (docs/verification.md).
pub(crate) fn laplace_3d(opts: &RunOptions) -> Vec<CaseResult> {
    let r_over_d = opts.resolution.unwrap_or(10).clamp(4, 40);
    let side = side_particles(r_over_d);
    let default_density = DensityMode::default();
    let runs = [
        (Model::Kondo, default_density, ""),
        (Model::Akinci, default_density, ""),
        (Model::Kondo, DensityMode::CONTINUITY_ALONE, "_continuity_alone"),
    ];
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for (model, density, variant) in runs {
        let res = match model {
            Model::Kondo => {
                Kondo::new(SIGMA).map_err(Error::from).and_then(|m| laplace_3d_one(m, side, density))
            }
            Model::Akinci => {
                Akinci::new(SIGMA).map_err(Error::from).and_then(|m| laplace_3d_one(m, side, density))
            }
            // The line tension is 2D (its 3D form is the workspace's surface_tension_3d example).
            Model::Line => Err("the line tension is a 2D model".into()),
        };
        let tag = format!("{}{variant}_R{r_over_d}d", model.name());
        match res {
            Ok(r) => {
                let want = 2.0 * SIGMA / r.radius;
                if variant.is_empty() {
                    let metric = format!("pressure_jump_rel_error_{tag}");
                    out.push(relative(CASE_LAPLACE_3D, &metric, r.pressure, want, 0.10));
                }
                out.push(CaseResult::reported(
                    CASE_LAPLACE_3D,
                    &format!("dpR_over_2sigma_{tag}_reported"),
                    r.pressure / want,
                ));
                out.push(CaseResult::reported(
                    CASE_LAPLACE_3D,
                    &format!("pressure_rise_last_quarter_over_2sigma_R_{tag}_reported"),
                    r.rise / want,
                ));
                out.push(CaseResult::reported(
                    CASE_LAPLACE_3D,
                    &format!("interior_number_density_over_lattice_{tag}_reported"),
                    r.number_density,
                ));
                particles = particles.max(r.particles);
                steps += r.steps;
            }
            Err(e) => out.extend(failure(CASE_LAPLACE_3D, &tag, &*e)),
        }
    }
    stamp(out, particles, steps)
}
