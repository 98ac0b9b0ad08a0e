//! Sound-speed and resolution sensitivity (physics.md §C.8, §C.9).

use core::ops::ControlFlow;

use sph_sim::boundary::WallSet;
use sph_sim::boundary::shapes::{FluidSide, sphere};
use sph_sim::core::{D3, lattice};
use sph_sim::glam::DVec3;
use sph_sim::rheology::{Cross, CrossMapping};
use sph_sim::{NegativePressure, SimulationBuilder};

use crate::cases::flow::{failure, stamp};
use crate::cases::viscoplastic::{Ribbed, ribbed_drop};
use crate::{CaseResult, RunOptions};
use sph_sim::TimeScheme;

type Error = Box<dyn std::error::Error>;

/// Largest accepted relative change between c = 40 and 80 m/s (physics.md §C.8).
const SOUND_BOUND: f64 = 0.05;

/// Artificial viscosity of the `sound-speed` runs at c = 40 m/s; at c it is
/// `ALPHA_40 * 40 / c`, so that `alpha c h` (the artificial kinematic viscosity, about
/// `alpha c h / 8` in 2D) stays that of c = 40 m/s.
const ALPHA_40: f64 = 0.02;

/// Shift of one particle (m) in the `sound-speed` noise-floor run at c = 40 m/s: the change it
/// makes is the run-to-run spread of each measure, against which the changes with c are read.
const PERTURB: f64 = 1e-9;

/// The `sound-speed` stress case (physics.md §C.8): the slag block of `yield-stress-sweep`
/// on its inclined ribbed wall (`resolution` particles across, default 12) at c = 20, 40 and
/// 80 m/s, for tau_B = 0 and 20 Pa. The retained fraction (the holdup behind the first rib)
/// and the front's advance over 0.1 s may change by less than 5 % between 40 and 80 m/s (weak
/// compressibility converged).
///
/// Only the compressibility may differ between the runs of the bounded series, so all run
/// the second-order coupling ([`TimeScheme::SecondOrder`]: the default's first-order error in
/// dt would otherwise enter as dt changes) and each holds what the scheme would otherwise
/// scale with c:
/// - one time step for all three, the smallest the c = 80 m/s run takes (acoustic dt ~ h / c
///   would otherwise halve from run to run, and with it the MLS re-initialisation interval,
///   100 steps, in physical time);
/// - the artificial viscosity's `alpha c` at its c = 40 m/s value (alpha = 0.04, 0.02, 0.01),
///   since its kinematic viscosity is about `alpha c h / 8` in 2D.
///
/// Reported beside them without a bound: the same runs at each sound speed's own adaptive
/// step (`_own_dt`, what a user running at that c gets), at a fixed alpha = 0.02
/// (`_fixed_alpha`, shared dt), the change from 20 to 40 m/s, the advance of the fluid's
/// centroid, the change a 1e-9 m shift of one particle makes at c = 40 m/s, and the change
/// from the c = 80 m/s run's own steps to the shared ones (the two noise floors of each
/// measure: the block's state, and its step sequence), and the bounded pair under the default
/// [`TimeScheme::KickDriftKick`] (`_kick_drift_kick`).
pub(crate) fn sound_speed(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "sound-speed";
    let n = opts.resolution.unwrap_or(12).clamp(4, 60);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for tau in [0.0, 20.0] {
        let mut run_with = |scheme: TimeScheme, c: f64, alpha: f64, perturb: f64, max_dt: f64| {
            let spec = Ribbed {
                sound: c,
                artificial: alpha,
                perturb,
                max_dt,
                time_scheme: scheme,
                ..Ribbed::new(n, tau)
            };
            let r =
                ribbed_drop(spec).map_err(|e| failure(CASE, &format!("tau{tau} c{c} alpha{alpha}"), &*e))?;
            particles = r.particles;
            steps += r.steps;
            // The block's front starts at x = n d, its centroid at x = n d / 2.
            let start = n as f64 * r.spacing;
            let centroid = r.positions.iter().map(|x| x.x).sum::<f64>() / r.positions.len() as f64;
            Ok::<_, Vec<CaseResult>>((r.smallest_dt, [r.retained, r.front - start, centroid - 0.5 * start]))
        };
        let inf = f64::INFINITY;
        let series = (|| -> Result<[[f64; 3]; 11], Vec<CaseResult>> {
            let mut run =
                |c, alpha, perturb, max_dt| run_with(TimeScheme::SecondOrder, c, alpha, perturb, max_dt);
            // Own dt first: the c = 80 m/s run fixes the shared step.
            let (dt, own80) = run(80.0, 0.5 * ALPHA_40, 0.0, inf)?;
            let own20 = run(20.0, 2.0 * ALPHA_40, 0.0, inf)?.1;
            let own40 = run(40.0, ALPHA_40, 0.0, inf)?.1;
            let c20 = run(20.0, 2.0 * ALPHA_40, 0.0, dt)?.1;
            let c40 = run(40.0, ALPHA_40, 0.0, dt)?.1;
            let c80 = run(80.0, 0.5 * ALPHA_40, 0.0, dt)?.1;
            let c20_fixed = run(20.0, ALPHA_40, 0.0, dt)?.1;
            let c80_fixed = run(80.0, ALPHA_40, 0.0, dt)?.1;
            let perturbed = run(40.0, ALPHA_40, PERTURB, dt)?.1;
            let kdk40 = run_with(TimeScheme::KickDriftKick, 40.0, ALPHA_40, 0.0, dt)?.1;
            let kdk80 = run_with(TimeScheme::KickDriftKick, 80.0, 0.5 * ALPHA_40, 0.0, dt)?.1;
            Ok([own20, own40, own80, c20, c40, c80, c20_fixed, c80_fixed, perturbed, kdk40, kdk80])
        })();
        let [own20, own40, own80, c20, c40, c80, c20_fixed, c80_fixed, perturbed, kdk40, kdk80] = match series
        {
            Ok(s) => s,
            Err(f) => {
                out.extend(f);
                continue;
            }
        };
        for (what, k) in [("retained_fraction", 0usize), ("front_advance", 1), ("centroid_advance", 2)] {
            let change = |a: [f64; 3], b: [f64; 3]| (b[k] - a[k]).abs() / a[k].abs().max(f64::MIN_POSITIVE);
            // The retained fraction and the front are bounded; the centroid is reported.
            let bound = if k < 2 { SOUND_BOUND } else { inf };
            for (pair, label, from, to, bound) in [
                ("c40_to_c80", "", c40, c80, bound),
                ("c20_to_c40", "", c20, c40, inf),
                ("c40_to_c80", "_own_dt", own40, own80, inf),
                ("c20_to_c40", "_own_dt", own20, own40, inf),
                ("c40_to_c80", "_fixed_alpha", c40, c80_fixed, inf),
                ("c20_to_c40", "_fixed_alpha", c20_fixed, c40, inf),
                ("c40_perturbed_1e-9m", "", c40, perturbed, inf),
                ("c80_own_to_shared_dt", "", own80, c80, inf),
                ("c40_to_c80", "_kick_drift_kick", kdk40, kdk80, inf),
            ] {
                let mut r = CaseResult::new(
                    CASE,
                    &format!("{what}_rel_change_{pair}{label}_tau{tau}"),
                    change(from, to),
                    bound,
                );
                r.reference = Some(from[k]);
                r.measured = Some(to[k]);
                out.push(r);
            }
        }
    }
    stamp(out, particles, steps)
}

/// Radius of the drop, of the two solids, and the gap between the solids' surfaces, m.
const DROP_R: f64 = 6e-3;
const SOLID_R: f64 = 8e-3;
const GAP: f64 = 6e-3;
/// Simulated time, s.
const T_END: f64 = 0.08;

/// A 3D slag drop (rho 2600, eta_B 0.1 Pa s, Cross eta0 = 100 eta_B, c = 20 m/s) released just
/// above the gap between two spheres, R_d / d = `n`, yield stress `tau_b` (Pa): the fraction
/// of the drop above the spheres' centre plane after [`T_END`], particles, steps.
fn bottleneck(n: usize, tau_b: f64) -> Result<(f64, usize, u64), Error> {
    type S = D3<f64>;
    let d = DROP_R / n as f64;
    let x = SOLID_R + 0.5 * GAP;
    let mut walls = sphere::<S>(DVec3::new(-x, 0.0, 0.0), SOLID_R, FluidSide::Outside, d, 3)?;
    walls.extend(sphere::<S>(DVec3::new(x, 0.0, 0.0), SOLID_R, FluidSide::Outside, d, 3)?);
    // The drop one spacing clear of both spheres.
    let z = ((SOLID_R + DROP_R + d).powi(2) - x * x).sqrt();
    let centre = DVec3::new(0.0, 0.0, z);
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(centre - DVec3::splat(m as f64 * d), [2 * m; 3], d);
    let fluid: Vec<DVec3> = block.into_iter().filter(|p| (*p - centre).length() < DROP_R).collect();
    let model = Cross::bingham_with(0.1, tau_b, 100.0, CrossMapping::Matched)?;
    let mut sim = SimulationBuilder::<S>::new(d)
        .reference_density(2600.0)
        .sound_speed(20.0)
        .rheology(model)
        .gravity(DVec3::new(0.0, 0.0, -9.81))
        .negative_pressure(NegativePressure::ClampToZero)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls.clone())?)
        .build()?;
    sim.run_until(T_END, |_, _| ControlFlow::Continue(()))?;
    crate::note_state(sim.state_hash());
    let f = sim.fluid();
    let above = f.pos().iter().filter(|p| p.z > 0.0).count();
    Ok((above as f64 / f.len() as f64, f.len() + walls.len(), sim.steps()))
}

/// Largest accepted change of the retained fraction between the two finest resolutions.
const RESOLUTION_BOUND: f64 = 0.1;

/// The `resolution` stress case (physics.md §C.9): a 3D slag drop (R = 6 mm) through the
/// 6 mm gap between two coke-like spheres (R = 8 mm, 3 wall layers) for 0.08 s, Newtonian
/// (tau_B = 0) and tau_B = 20 Pa, at R/d = 3, 6 and 12 (d = 2, 1, 0.5 mm) up to `resolution`
/// (default 6: d = 2 and 1 mm; `--resolution 12` adds 0.5 mm). The retained fraction (the drop
/// above the spheres' centre plane) must change by at most 0.1 between the two finest
/// resolutions, and the yield stress must retain more at every resolution (its effect is not
/// a resolution artefact).
pub(crate) fn resolution(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "resolution";
    let finest = opts.resolution.unwrap_or(6).clamp(3, 48);
    let levels: Vec<usize> = [3, 6, 12, 24, 48].into_iter().filter(|&n| n <= finest).collect();
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    let mut retained = Vec::new();
    for &n in &levels {
        let mut pair = [f64::NAN; 2];
        for (k, tau) in [0.0, 20.0].into_iter().enumerate() {
            match bottleneck(n, tau) {
                Ok((f, p, s)) => {
                    pair[k] = f;
                    particles = particles.max(p);
                    steps += s;
                }
                Err(e) => out.extend(failure(CASE, &format!("R{n}d tau{tau}"), &*e)),
            }
        }
        let mut r = CaseResult::new(
            CASE,
            &format!("yield_stress_retains_less_R{n}d"),
            f64::from(u8::from(pair[1].partial_cmp(&pair[0]) != Some(core::cmp::Ordering::Greater))),
            0.0,
        );
        r.reference = Some(pair[0]);
        r.measured = Some(pair[1]);
        out.push(r);
        retained.push(pair);
    }
    if let [.., coarse, fine] = retained[..] {
        let n = levels[levels.len() - 1];
        for (k, tau) in [0.0, 20.0].into_iter().enumerate() {
            let mut r = CaseResult::compare(
                CASE,
                &format!("retained_change_R{}d_to_R{n}d_tau{tau}", n / 2),
                fine[k],
                coarse[k],
                RESOLUTION_BOUND,
            );
            r.reference = Some(coarse[k]);
            out.push(r);
        }
    }
    stamp(out, particles, steps)
}
