//! 2D dam break against Martin & Moyce (1952) (physics.md §B.7).

use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::boundary::{Slip, WallSet};
use sph_sim::core::{ParticleInit, Real, Space, lattice};
use sph_sim::eos::{EquationOfState, Tait};
use sph_sim::kernels::FromSmoothingLength;
use sph_sim::{NegativePressure, SimulationBuilder};

use super::flow::{failure, stamp};
use crate::scheme::{Scheme, comp, dispatch_2d, vec2};
use crate::{CaseResult, RunOptions};

const CASE: &str = "dam-break";
/// Column width a, m (2.25 in); height 2a.
pub(crate) const A: f64 = 0.05715;
const G: f64 = 9.81;
const RHO0: f64 = 1000.0;
/// Water, m^2/s.
const NU: f64 = 1e-6;
/// Monaghan artificial viscosity. Without it (and without the no-tension clamp) the run blows
/// up at T ~ 2 at a/20: separating front particles drift to low continuity densities whose
/// tension pulls them back violently.
const ALPHA: f64 = 0.02;
/// MLS re-initialisation interval, steps. The splashing front needs frequent filtering: at
/// a/40 every 100 steps (the scheme default) the front error at T = 2.55 is 16 %, every 20
/// steps 9.6 %.
const REINIT: u32 = 20;
/// Tank length in units of a.
const TANK: f64 = 5.0;
/// The tolerance on |Z_sim - Z_exp| / Z_exp for 1 <= T <= 3.
const TOL: f64 = 0.10;

/// Martin & Moyce (1952) Fig. 3, n^2 = 2: (T, Z), from `shared/data/martin_moyce_1952.csv`.
pub(crate) const MARTIN_MOYCE: [(f64, f64); 15] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
    (4.418, 5.881),
    (5.091, 6.980),
    (5.685, 7.945),
    (6.306, 8.966),
    (6.822, 9.986),
    (7.439, 10.963),
    (8.031, 11.977),
    (8.633, 13.005),
    (9.237, 13.970),
];

/// Front positions Z at the experimental times with 1 <= T <= 3, for `n` particles across
/// the column; also (particles, steps).
/// (T, Z_exp, Z_sim) per comparison time.
type Fronts = Vec<(f64, f64, f64)>;

/// The dam-break scene of `scheme` at `n` particles across the column: a water column
/// (width a, height 2a, hydrostatic densities) at the left of a 5a tank with free-slip walls,
/// open at the top.
pub(crate) fn scene<S: Space, K: FromSmoothingLength<S>>(
    n: usize,
    scheme: &Scheme,
) -> Result<SimulationBuilder<S, K>, Box<dyn std::error::Error>> {
    let d = A / n as f64;
    let dr = S::Real::from_f64(d);
    let zero = vec2::<S>(0.0, 0.0);
    let sound = 10.0 * (2.0 * G * 2.0 * A).sqrt();
    let eos = Tait::new(RHO0, sound)?;
    let pos = lattice::cell_centred_lattice::<S>(zero, [n, 2 * n, 1], dr);
    let mut fluid = Vec::with_capacity(pos.len());
    for &x in &pos {
        let rho = eos.density(RHO0 * G * (2.0 * A - comp::<S>(x, 1)))?;
        let (mass, density) = (S::Real::from_f64(rho * d * d), S::Real::from_f64(rho));
        fluid.push(ParticleInit::<S> { pos: x, vel: zero, mass, density });
    }
    let tank = vec2::<S>(TANK * A, 3.0 * A);
    let layers = scheme.wall_layers(d)?;
    let walls = box_walls::<S>(zero, tank, dr, layers, Faces::open_top::<S>())?;
    Ok(SimulationBuilder::<S>::new(d)
        .kernel::<K>()
        .smoothing_ratio(scheme.h_ratio)
        .viscous_integration(scheme.viscous_integration())
        .reference_density(RHO0)
        .sound_speed(sound)
        .viscosity(NU * RHO0)
        .gravity(vec2::<S>(0.0, -G))
        .artificial_viscosity(ALPHA)
        .density_mode(scheme.density_mode(REINIT))
        .negative_pressure(NegativePressure::ClampToZero)
        .fluid_particles(&fluid)
        .wall(WallSet::new(walls)?.with_slip(Slip::FreeSlip)))
}

/// `T = t sqrt(2 g / a)`: the dimensionless time of Martin & Moyce, per second.
pub(crate) fn time_scale() -> f64 {
    (2.0 * G / A).sqrt()
}

fn fronts<S: Space, K: FromSmoothingLength<S>>(
    n: usize,
    scheme: &Scheme,
) -> Result<(Fronts, usize, u64), Box<dyn std::error::Error>> {
    let d = A / n as f64;
    let mut sim = scene::<S, K>(n, scheme)?.build()?;
    let scale = time_scale();
    let mut out = Vec::new();
    for &(t_exp, z_exp) in MARTIN_MOYCE.iter().filter(|(t, _)| (1.0..=3.0).contains(t)) {
        sim.run_until(t_exp / scale, |_, _| core::ops::ControlFlow::Continue(()))?;
        // Leading particle centre plus half a spacing, so that Z(0) = 1.
        let front = sim.fluid().pos().iter().map(|x| comp::<S>(*x, 0)).fold(f64::MIN, f64::max) + 0.5 * d;
        out.push((t_exp, z_exp, front / A));
    }
    crate::note_state(sim.state_hash());
    let particles = sim.fluid().len() + sim.wall(0).map_or(0, sph_sim::core::Particles::len);
    Ok((out, particles, sim.steps()))
}

/// The case: front position within 10 % of the experiment for 1 <= T <= 3, and the change of
/// Z between `n/2` and `n` particles across the column.
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(40).clamp(8, 160);
    let scheme = Scheme::default();
    let (fine, particles, steps) = match dispatch_2d!(scheme, fronts(n, &scheme)) {
        Ok(r) => r,
        Err(e) => return failure(CASE, "simulation", &*e),
    };
    let (coarse, _, coarse_steps) = match dispatch_2d!(scheme, fronts(n / 2, &scheme)) {
        Ok(r) => r,
        Err(e) => return failure(CASE, "coarse simulation", &*e),
    };
    let mut out = Vec::new();
    for &(t, z_exp, z) in &fine {
        let mut r =
            CaseResult::new(CASE, &format!("front_rel_error_T{t}_n{n}"), (z - z_exp).abs() / z_exp, TOL);
        r.reference = Some(z_exp);
        r.measured = Some(z);
        out.push(r);
    }
    let change = fine.iter().zip(&coarse).map(|(f, c)| (f.2 - c.2).abs() / f.2).fold(0.0, f64::max);
    out.push(CaseResult::new(CASE, &format!("front_change_n{}_to_n{n}", n / 2), change, 0.05));
    stamp(out, particles, steps + coarse_steps)
}

/// The `dam-break` error of `scheme` at `n` particles across the column for the run-time
/// against error runner: the largest |Z - Z_exp| / Z_exp for 1 <= T <= 3; also (particles,
/// steps).
pub(crate) fn pareto_error(
    n: usize,
    scheme: &Scheme,
) -> Result<(f64, usize, u64), Box<dyn std::error::Error>> {
    let (fronts, particles, steps) = dispatch_2d!(scheme, fronts(n, scheme))?;
    let e = fronts.iter().map(|(_, z_exp, z)| (z - z_exp).abs() / z_exp).fold(0.0, f64::max);
    Ok((e, particles, steps))
}
