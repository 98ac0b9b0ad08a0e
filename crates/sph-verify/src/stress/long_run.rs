//! Long runs (physics.md §C.4): a hydrostatic tank and a resting drop on a wall.

use sph_sim::DensityMode;
use sph_sim::core::D2;
use sph_sim::glam::DVec2;
use sph_sim::surface_tension::{Kondo, SurfaceTension};

use crate::cases::flow::{failure, stamp};
use crate::cases::{hydrostatic, surface};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;
type Error = Box<dyn std::error::Error>;

/// Case name.
const CASE: &str = "long-run";
/// Largest accepted kinetic energy over rho g H^3 (J/m over J/m in 2D; physics.md §C.4).
const KE_BOUND: f64 = 1e-6;
/// Largest accepted centroid drift over the window, in spacings.
const DRIFT_BOUND: f64 = 0.1;
/// Fraction of the steps left out at the start (the settling of the initial state).
const SETTLE: f64 = 0.2;
/// Steps between samples.
const EVERY: u64 = 100;
/// Time the resting drop settles before its steps are counted, s: four viscous times R^2/nu
/// of the contact-angle scene (R = 5 mm, nu = 1e-4 m^2/s), so that the window sees the drop
/// at rest rather than the released block rounding into a cap.
const DROP_SETTLE: f64 = 1.0;
/// Time the tank settles before its steps are counted, s. The tank starts as a square lattice
/// in register with the wall lattice, which is not the discrete equilibrium: the layers next
/// to the walls slide along them (round-off grows at 0.6-1.7 /s, more slowly with more
/// viscosity: an overdamped rearrangement; with the wall particles shifted d/2 out of register
/// the energy only decays). Measured at 20 particles over the depth: with the
/// default scheme the kinetic energy peaks at 2.3e-8 rho g H^3 near 8.5 s, with two smaller
/// bursts near 30 s and 42 s, and decays steadily after 45 s; with the continuity equation
/// alone it peaks at 3.2e-10 near 17 s and then decays to round-off. The settling's largest
/// kinetic energy is reported (`..._settling_reported`).
const TANK_SETTLE: f64 = 50.0;
/// Kinetic energy over rho g H^3 below which the heating ratio counts a quarter's mean as
/// zero: 1e14 below [`KE_BOUND`] and 1e5 above the f64 round-off level the settled tank
/// reaches (1e-28 at 10 particles over the depth, 3e-25 at 20), where the ratio of two
/// round-off means is noise, not heating.
const HEATING_FLOOR: f64 = 1e-20;

/// The density schemes each scene runs with, and the suffix of their metrics: the default
/// (continuity with MLS re-initialisation every 100 steps, skipped while the liquid rests,
/// [`sph_sim::SimulationBuilder::reinit_after_motion`]) and the continuity equation alone.
fn schemes() -> [(&'static str, DensityMode); 2] {
    [("", DensityMode::default()), ("_no_reinit", DensityMode::CONTINUITY_ALONE)]
}

/// What one long run measured over its window (the steps after the settling fraction).
struct Window {
    /// Largest kinetic energy over rho g H^3.
    ke_max: f64,
    /// Largest distance of the fluid centroid from where it was at the window's start, in d.
    drift: f64,
    /// Mean kinetic energy of the window's last quarter over that of its first quarter
    /// ([`heating`]).
    heating: f64,
    /// Largest kinetic energy over rho g H^3 while the scene settled, before the window.
    settling_ke_max: f64,
    particles: usize,
}

/// Runs `sim` until time `t_end`, s, and returns the largest kinetic energy over `scale`
/// (rho g H^3, J/m) sampled every [`EVERY`] steps.
fn settle<T: SurfaceTension<S>>(sim: &mut surface::Sim<T>, t_end: f64, scale: f64) -> Result<f64, Error> {
    let mut ke_max = 0.0f64;
    sim.run_until(t_end, |sim, _| {
        if sim.steps() % EVERY == 0 {
            ke_max = ke_max.max(kinetic_energy(sim) / scale);
        }
        core::ops::ControlFlow::Continue(())
    })?;
    Ok(ke_max)
}

/// The fluid's kinetic energy, J/m.
fn kinetic_energy<T: SurfaceTension<S>>(sim: &surface::Sim<T>) -> f64 {
    let f = sim.fluid();
    f.vel().iter().zip(f.mass()).map(|(v, m)| 0.5 * m * v.length_squared()).sum()
}

/// The heating ratio: the mean of the last quarter of `kes` over that of the first, each
/// raised to [`HEATING_FLOOR`] (two means at round-off give exactly 1).
fn heating(kes: &[f64]) -> f64 {
    let q = (kes.len() / 4).max(1);
    let mean = |s: &[f64]| (s.iter().sum::<f64>() / s.len() as f64).max(HEATING_FLOOR);
    mean(&kes[kes.len() - q..]) / mean(&kes[..q])
}

/// Steps `sim` for `steps` steps and measures the window after [`SETTLE`] of them; `scale` is
/// rho g H^3 (J/m).
fn watch<T: SurfaceTension<S>>(
    sim: &mut surface::Sim<T>,
    steps: u64,
    scale: f64,
    settling_ke_max: f64,
) -> Result<Window, Error> {
    let d = sim.spacing();
    let start = (SETTLE * steps as f64) as u64;
    let mut kes = Vec::new();
    let mut origin = None;
    let mut drift = 0.0f64;
    for k in 1..=steps {
        sim.step()?;
        if k >= start && k % EVERY == 0 {
            kes.push(kinetic_energy(sim) / scale);
            let f = sim.fluid();
            let c = f.pos().iter().copied().sum::<DVec2>() / f.len() as f64;
            let o = *origin.get_or_insert(c);
            drift = drift.max((c - o).length() / d);
        }
    }
    crate::note_state(sim.state_hash());
    Ok(Window {
        ke_max: kes.iter().copied().fold(0.0, f64::max),
        drift,
        heating: heating(&kes),
        settling_ke_max,
        particles: sim.fluid().len() + sim.wall(0).map_or(0, sph_sim::core::Particles::len),
    })
}

/// Settles `sim` until `t_settle` (s), then watches it for `steps` steps, with the kinetic
/// energy scaled by rho g H^3 for the scene's size `size` (m: the depth or the drop radius);
/// returns the window and the steps run.
fn settle_and_watch<T: SurfaceTension<S>>(
    sim: &mut surface::Sim<T>,
    t_settle: f64,
    size: f64,
    steps: u64,
) -> Result<(Window, u64), Error> {
    let scale = hydrostatic::RHO0 * hydrostatic::G * size * size * size;
    let settled = settle(sim, t_settle, scale)?;
    let w = watch(sim, steps, scale, settled)?;
    Ok((w, sim.steps()))
}

/// The resting drop (the `contact-angle` scene at 90 degrees, R/d = `m`, Kondo, gravity) with
/// `mode` and the motion fraction `motion` of `reinit_after_motion` (`None`: the default),
/// settled and watched.
fn resting_drop(
    m: usize,
    steps: u64,
    mode: DensityMode,
    motion: Option<f64>,
) -> Result<(Window, u64), Error> {
    let mut builder = surface::cap_scene(m, 90.0)?
        .gravity(DVec2::new(0.0, -hydrostatic::G))
        .surface_tension(Kondo::new(surface::SIGMA)?)
        .density_mode(mode);
    if let Some(motion) = motion {
        builder = builder.reinit_after_motion(motion);
    }
    let mut sim = builder.build()?;
    settle_and_watch(&mut sim, DROP_SETTLE, surface::CAP_R, steps)
}

/// The three results of one window, and the settling's largest kinetic energy (reported).
/// With `bounded` false every row is reported (`..._reported`, no bound).
fn results(scene: &str, w: &Window, steps: u64, bounded: bool) -> Vec<CaseResult> {
    let (tail, bound) = if bounded { ("", 1.0) } else { ("_reported", f64::INFINITY) };
    // Reported: the value is the figure, with no bound.
    let settling = CaseResult::new(
        CASE,
        &format!("ke_max_over_rho_g_H3_{scene}_settling_reported"),
        w.settling_ke_max,
        f64::INFINITY,
    );
    vec![
        CaseResult::new(
            CASE,
            &format!("ke_max_over_rho_g_H3_{scene}_{steps}_steps{tail}"),
            w.ke_max,
            KE_BOUND * bound,
        ),
        CaseResult::new(
            CASE,
            &format!("centroid_drift_over_d_{scene}_{steps}_steps{tail}"),
            w.drift,
            DRIFT_BOUND * bound,
        ),
        // The kinetic energy of the last quarter may not exceed that of the first: no heating.
        CaseResult::new(
            CASE,
            &format!("ke_last_over_first_quarter_{scene}_{steps}_steps{tail}"),
            w.heating,
            bound,
        ),
        settling,
    ]
}

/// The `long-run` stress case (physics.md §C.4): the 2D hydrostatic tank of the `hydrostatic`
/// case (`resolution` particles over the 0.1 m depth, default 20, first settled for
/// [`TANK_SETTLE`]) and a resting drop (the `contact-angle` scene at 90 degrees, R = 5 mm,
/// R/d = resolution / 2, Kondo sigma = 1 N/m, with gravity, first settled for
/// [`DROP_SETTLE`]) each run for `steps` steps (default 1e5,
/// 2e4 below 20 particles over the depth; 1e6 with `--steps 1000000`), once with the default
/// density scheme and once with the continuity equation alone (metrics `..._no_reinit_...`).
/// Over the steps after the first 20 %: the kinetic energy stays below 1e-6 rho g H^3 per unit
/// depth (H the depth or the drop radius), the fluid centroid moves less than 0.1 d, and the
/// kinetic energy of the last quarter is not above that of the first (no slow heating; means
/// below [`HEATING_FLOOR`] count as the floor). The largest kinetic energy while settling is
/// reported beside them. The drop runs a third time with the re-initialisation every 100
/// steps whatever moved (`reinit_after_motion(0.0)`, the default until the rest test became
/// one; metrics `..._reinit_always_..._reported`, reported: that schedule stirs the drop).
pub(crate) fn long_run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(20).clamp(6, 100);
    // The quick tier (resolution below the default) runs 2e4 steps unless told otherwise.
    let default_steps = if n < 20 { 20_000 } else { 100_000 };
    let steps = opts.steps.unwrap_or(default_steps).max(4 * EVERY);
    let mut out = Vec::new();
    let (mut particles, mut total_steps) = (0, 0);
    let m = (n / 2).max(4);
    // One scene's rows (or its failure), and its particles and steps into the totals.
    let mut record =
        |scene: String, label: String, bounded: bool, run: Result<(Window, u64), Error>| match run {
            Ok((w, s)) => {
                out.extend(results(&scene, &w, steps, bounded));
                particles = usize::max(particles, w.particles);
                total_steps += s;
            }
            Err(e) => out.extend(failure(CASE, &label, &*e)),
        };
    for (suffix, mode) in schemes() {
        let tank = (|| -> Result<(Window, u64), Error> {
            let (builder, _) = hydrostatic::column::<S>(n, hydrostatic::WIDTH_2D)?;
            let mut sim = builder.density_mode(mode).build()?;
            settle_and_watch(&mut sim, TANK_SETTLE, hydrostatic::DEPTH, steps)
        })();
        record(format!("tank_n{n}{suffix}"), format!("tank{suffix}"), true, tank);
        record(
            format!("resting_drop_R{m}d{suffix}"),
            format!("resting drop{suffix}"),
            true,
            resting_drop(m, steps, mode, None),
        );
    }
    // The drop again with the re-initialisation every 100 steps whatever moved (the rest test
    // off), reported.
    let always = resting_drop(m, steps, DensityMode::default(), Some(0.0));
    record(format!("resting_drop_R{m}d_reinit_always"), "resting drop reinit always".into(), false, always);
    stamp(out, particles, total_steps)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_window_statistics_are_those_of_the_samples() {
        // A fluid at rest in free space: zero kinetic energy, no drift; the heating ratio of
        // zero over zero is NaN, which fails (a metric that cannot be computed never passes).
        let r = super::results(
            "x",
            &super::Window { ke_max: 0.0, drift: 0.0, heating: f64::NAN, settling_ke_max: 0.0, particles: 1 },
            10,
            true,
        );
        assert!(r[0].passed && r[1].passed && !r[2].passed && r[3].passed);
        // Reported rows: no bound, whatever the figure; the names say so.
        let w = super::Window { ke_max: 1.0, drift: 5.0, heating: 2.0, settling_ke_max: 1.0, particles: 1 };
        let r = super::results("x", &w, 10, false);
        assert!(r.iter().all(|r| r.passed && r.metric.ends_with("_reported")), "{r:?}");
        let bounded = super::results("x", &w, 10, true);
        assert!(bounded[..3].iter().all(|r| !r.passed), "the same figures miss every bound");
    }

    #[test]
    fn the_heating_ratio_sees_growth_above_the_round_off_floor_only() {
        // Eight samples: quarters of two. Growth by 10 above the floor is heating.
        let grow = [1e-12, 1e-12, 0.0, 0.0, 0.0, 0.0, 1e-11, 1e-11];
        assert!((super::heating(&grow) - 10.0).abs() < 1e-12);
        // Decay gives the ratio below 1.
        let decay = [4e-10, 4e-10, 0.0, 0.0, 0.0, 0.0, 1e-10, 1e-10];
        assert!((super::heating(&decay) - 0.25).abs() < 1e-12);
        // Round-off means on both ends: exactly 1, whatever their ratio.
        let noise = [1e-28, 1e-28, 0.0, 0.0, 0.0, 0.0, 5e-28, 5e-28];
        assert_eq!(super::heating(&noise), 1.0);
        // Growth from round-off to above the floor counts, against the floor.
        let from_noise = [1e-28, 1e-28, 0.0, 0.0, 0.0, 0.0, 3e-20, 3e-20];
        assert!((super::heating(&from_noise) - 3.0).abs() < 1e-12);
    }
}
