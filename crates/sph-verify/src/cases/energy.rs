//! The energy audit of physics.md §B.10: `|E(t) - E(0) + int_0^t Phi dt| / E_scale < 1 %`
//! over the oscillating-drop and dam-break runs, and an inviscid drop's drift.

use sph_sim::core::Pass;
use sph_sim::eos::EquationOfState;
use sph_sim::kernels::{Kernel, WendlandC4};
use sph_sim::rheology::Rheology;
use sph_sim::surface_tension::{Akinci, Kondo, SurfaceTension};
use sph_sim::{ContinuityForm, DensityMode, Simulation, SimulationBuilder};

use super::dam_break;
use super::flow::{failure, stamp};
use super::surface::{self, S};
use crate::scheme::Scheme;
use crate::{CaseResult, RunOptions};

const CASE: &str = "energy";
/// physics.md §B.10's bound on the residual over the energy scale.
const TOL: f64 = 0.01;

type Error = Box<dyn std::error::Error>;

/// What one audited run gives, J (J/m in 2D).
#[derive(Clone, Copy, Debug)]
struct Audit {
    /// Largest `|E(t) - E(0) + int_0^t Phi dt|` over the steps.
    residual_max: f64,
    /// `E(t) - E(0) + int_0^t Phi dt` at the end.
    residual_end: f64,
    /// `int_0^t Phi dt` at the end.
    dissipated: f64,
    /// Largest kinetic energy.
    kinetic_max: f64,
    /// Largest `|U(t) - U(0)|` of the internal energy.
    internal_max: f64,
    particles: usize,
    steps: u64,
}

/// Runs `sim` to `t_end` (s), auditing after every step: the dissipation `Phi`
/// ([`Simulation::dissipation`]) integrated by the trapezoidal rule, and `E`
/// ([`Simulation::energy`]) compared with its start.
fn audit<K, E, P, R, T>(sim: &mut Simulation<S, K, E, P, R, T>, t_end: f64) -> Result<Audit, Error>
where
    K: Kernel<S>,
    E: EquationOfState<f64>,
    P: Pass<S>,
    R: Rheology<f64>,
    T: SurfaceTension<S>,
{
    let e0 = sim.energy();
    if e0.surface.is_none() {
        return Err("the surface-tension model provides no potential energy".into());
    }
    let mut phi = sim.dissipation().total();
    let mut a = Audit {
        residual_max: 0.0,
        residual_end: 0.0,
        dissipated: 0.0,
        kinetic_max: e0.kinetic,
        internal_max: 0.0,
        particles: 0,
        steps: 0,
    };
    while sim.time() < t_end {
        let dt = sim.step()?.dt;
        let next = sim.dissipation().total();
        a.dissipated += 0.5 * dt * (phi + next);
        phi = next;
        let e = sim.energy();
        a.residual_end = e.total() - e0.total() + a.dissipated;
        a.residual_max = a.residual_max.max(a.residual_end.abs());
        a.kinetic_max = a.kinetic_max.max(e.kinetic);
        a.internal_max = a.internal_max.max((e.internal - e0.internal).abs());
    }
    crate::note_state(sim.state_hash());
    a.particles = sim.fluid().len()
        + (0..sim.num_walls()).filter_map(|k| sim.wall(k)).map(sph_sim::core::Particles::len).sum::<usize>();
    a.steps = sim.steps();
    Ok(a)
}

/// The rows of one audit: the bounded residual (or a reported one), and reported figures
/// over the same scale.
fn rows(out: &mut Vec<CaseResult>, tag: &str, a: &Audit, scale: f64, bounded: bool) {
    let closure = a.residual_max / scale;
    out.push(if bounded {
        let mut r = CaseResult::new(CASE, &format!("closure_{tag}"), closure, TOL);
        r.measured = Some(a.residual_max);
        r.reference = Some(scale);
        r
    } else {
        CaseResult::reported(CASE, &format!("closure_{tag}_reported"), closure)
    });
    for (name, value) in [
        ("residual_end", a.residual_end),
        ("dissipated", a.dissipated),
        ("kinetic_max", a.kinetic_max),
        ("internal_change_max", a.internal_max),
    ] {
        out.push(CaseResult::reported(CASE, &format!("{name}_{tag}_reported"), value / scale));
    }
}

/// The energy-conserving continuity equation ([`ContinuityForm::Conservative`]) without
/// re-initialisation, applied to a scene.
fn conservative<S2: sph_sim::core::Space, K2>(b: SimulationBuilder<S2, K2>) -> SimulationBuilder<S2, K2> {
    b.continuity_form(ContinuityForm::Conservative).density_mode(DensityMode::CONTINUITY_ALONE)
}

/// The `energy` case. The oscillating drop of `oscillating-drop` (R/d = n, default 20) over
/// 2.3 Rayleigh periods with each surface model, audited against the surface energy the
/// ellipse holds above the circle, `sigma (P_ellipse - 2 pi R)`; the same Kondo drop without
/// viscosity (its drift); and the dam break of `dam-break` (n = 2n across the column, default
/// 40) to T = 3, audited against the column's potential energy above the floor, `M g a`. The
/// Kondo drops and the dam break run twice: with the default scheme, and (the `_conservative`
/// rows) with the energy-conserving continuity equation and no re-initialisation.
pub(crate) fn run(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(20).clamp(5, 80);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    let scale = surface::drop_excess_surface_energy();
    let t_end = 2.3 * surface::drop_period();
    // (tag, viscosity, bounded, conservative). Akinci's curvature term has no pair potential,
    // so its audit cannot close: reported only.
    let drops: [(&str, f64, bool, bool); 5] = [
        ("kondo", surface::DROP_ETA, true, false),
        ("akinci", surface::DROP_ETA, false, false),
        ("kondo_inviscid", 0.0, true, false),
        ("kondo_conservative", surface::DROP_ETA, true, true),
        ("kondo_inviscid_conservative", 0.0, true, true),
    ];
    for (tag, eta, bounded, energy_form) in drops {
        let sigma = surface::SIGMA;
        let run = || -> Result<Audit, Error> {
            let mut builder = surface::ellipse_scene(n, eta);
            if energy_form {
                builder = conservative(builder);
            }
            if tag == "akinci" {
                audit(&mut builder.surface_tension(Akinci::new(sigma)?).build()?, t_end)
            } else {
                audit(&mut builder.surface_tension(Kondo::new(sigma)?).build()?, t_end)
            }
        };
        match run() {
            Ok(a) => {
                rows(&mut out, &format!("over_excess_surface_energy_drop_{tag}_R{n}d"), &a, scale, bounded);
                particles = particles.max(a.particles);
                steps += a.steps;
            }
            Err(e) => out.extend(failure(CASE, tag, &*e)),
        }
    }
    let columns = 2 * n;
    for energy_form in [false, true] {
        let dam = || -> Result<(Audit, f64), Error> {
            let mut builder = dam_break::scene::<S, WendlandC4<S>>(columns, &Scheme::default())?;
            if energy_form {
                builder = conservative(builder);
            }
            let mut sim = builder.build()?;
            // M g a: the column's potential energy above the floor (its centroid at height a).
            let g = sim.gravity().length();
            let mass: f64 = sim.fluid().mass().iter().sum();
            let scale = mass * g * dam_break::A;
            Ok((audit(&mut sim, 3.0 / dam_break::time_scale())?, scale))
        };
        let suffix = if energy_form { "_conservative" } else { "" };
        match dam() {
            Ok((a, scale)) => {
                rows(&mut out, &format!("over_Mga_dam_break{suffix}_n{columns}"), &a, scale, true);
                particles = particles.max(a.particles);
                steps += a.steps;
            }
            Err(e) => out.extend(failure(CASE, "dam_break", &*e)),
        }
    }
    stamp(out, particles, steps)
}

#[cfg(test)]
mod tests {
    /// The ellipse's excess perimeter (Ramanujan) against a direct quadrature of
    /// `int sqrt(a^2 sin^2 t + b^2 cos^2 t) dt`.
    #[test]
    fn excess_surface_energy_matches_the_perimeter_quadrature() {
        let (r, e) = (0.01f64, 0.1f64);
        let (a, b) = (r * (1.0 + e), r / (1.0 + e));
        let n = 100_000;
        let dt = 2.0 * core::f64::consts::PI / n as f64;
        let p: f64 = (0..n)
            .map(|k| (k as f64 + 0.5) * dt)
            .map(|t| (a * a * t.sin().powi(2) + b * b * t.cos().powi(2)).sqrt())
            .sum::<f64>()
            * dt;
        let want = super::surface::SIGMA * (p - 2.0 * core::f64::consts::PI * r);
        let got = super::surface::drop_excess_surface_energy();
        assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    }
}
