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

type Error = Box<dyn std::error::Error>;

/// Largest accepted relative change between c = 40 and 80 m/s (physics.md §C.8).
const SOUND_BOUND: f64 = 0.05;

/// Artificial viscosity of the `sound-speed` runs at c = 40 m/s; at c it is
/// `ALPHA_40 * 40 / c`, so that `alpha c h` (the artificial kinematic viscosity, about
/// `alpha c h / 8` in 2D) stays that of c = 40 m/s.
const ALPHA_40: f64 = 0.02;

/// The `sound-speed` stress case (physics.md §C.8): the slag block of `yield-stress-sweep`
/// on its inclined ribbed wall (`resolution` particles across, default 12) at c = 20, 40 and
/// 80 m/s, for tau_B = 0 and 20 Pa. The retained fraction (the holdup behind the first rib)
/// and the front's advance over 0.1 s may change by less than 5 % between 40 and 80 m/s (weak
/// compressibility converged), with the artificial viscosity's `alpha c` held at its
/// c = 40 m/s value (alpha = 0.04, 0.02, 0.01); the change from 20 to 40 m/s is reported
/// beside it. A fixed alpha = 0.02 (the sweep's) would let the artificial kinematic viscosity
/// grow with c (at 80 m/s about 2.5 times the slag's 3.8e-5 m^2/s at 12 across): those
/// changes are reported too (`_fixed_alpha`), without a bound.
pub(crate) fn sound_speed(opts: &RunOptions) -> Vec<CaseResult> {
    const CASE: &str = "sound-speed";
    let n = opts.resolution.unwrap_or(12).clamp(4, 60);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for tau in [0.0, 20.0] {
        // (c, alpha): the scaled series, then the fixed-alpha ends (c = 40 is shared).
        let specs = [
            (20.0, 2.0 * ALPHA_40),
            (40.0, ALPHA_40),
            (80.0, 0.5 * ALPHA_40),
            (20.0, ALPHA_40),
            (80.0, ALPHA_40),
        ];
        let mut runs = Vec::new();
        for (c, alpha) in specs {
            match ribbed_drop(Ribbed { sound: c, artificial: alpha, ..Ribbed::new(n, tau) }) {
                Ok(r) => {
                    particles = r.particles;
                    steps += r.steps;
                    // The block's front starts at x = n d.
                    runs.push((r.retained, r.front - n as f64 * r.spacing));
                }
                Err(e) => out.extend(failure(CASE, &format!("tau{tau} c{c} alpha{alpha}"), &*e)),
            }
        }
        let [c20, c40, c80, c20_fixed, c80_fixed] = runs[..] else { continue };
        for (what, k) in [("retained_fraction", 0usize), ("front_advance", 1)] {
            let get = |r: (f64, f64)| if k == 0 { r.0 } else { r.1 };
            let change = |a: f64, b: f64| (b - a).abs() / a.abs().max(f64::MIN_POSITIVE);
            for (pair, series, from, to, bound) in [
                ("c40_to_c80", "", c40, c80, SOUND_BOUND),
                ("c20_to_c40", "", c20, c40, f64::INFINITY),
                ("c40_to_c80", "_fixed_alpha", c40, c80_fixed, f64::INFINITY),
                ("c20_to_c40", "_fixed_alpha", c20_fixed, c40, f64::INFINITY),
            ] {
                let mut r = CaseResult::new(
                    CASE,
                    &format!("{what}_rel_change_{pair}{series}_tau{tau}"),
                    change(get(from), get(to)),
                    bound,
                );
                r.reference = Some(get(from));
                r.measured = Some(get(to));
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
