//! Wall penetration by a fast drop (physics.md §C.5): a coke-like solid, a narrow gap between
//! two solids, and flat plates of three and two layers.

use core::ops::ControlFlow;

use sph_sim::boundary::WallSet;
use sph_sim::boundary::shapes::{FluidSide, plane, sphere};
use sph_sim::core::{Csr, D2, NeighborList, Par, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::neighbors::CellGrid;
use sph_sim::{NegativePressure, SimulationBuilder};

use crate::cases::flow::{failure, stamp};
use crate::{CaseResult, RunOptions};

type S = D2<f64>;
type Error = Box<dyn std::error::Error>;

/// Case name.
const CASE: &str = "penetration";
/// Drop radius, m.
const DROP_R: f64 = 2.5e-3;
/// Radius of a coke-like solid, m.
const SOLID_R: f64 = 5e-3;
/// Impact speed, m/s: free fall from about 0.2 m, the coke bed's.
const SPEED: f64 = 2.0;
/// Slag: density, kg/m^3, and viscosity, Pa s.
const RHO: f64 = 2600.0;
const ETA: f64 = 0.1;
/// Sound speed, m/s: ten times the impact speed (Mach 0.1).
const SOUND: f64 = 20.0;
/// Simulated time, s: the impact and the spreading (about 4 R / speed).
const T_END: f64 = 5e-3;

/// The solids of one scene.
#[derive(Clone, Copy, Debug)]
enum Target {
    /// One disc of radius [`SOLID_R`] below the drop, three layers.
    Solid,
    /// Two discs whose surfaces are `gap` spacings apart, the drop above the gap.
    Gap(usize),
    /// A flat plate of `layers` layers (surface y = 0), 6 R long.
    Plate(usize),
}

impl Target {
    fn name(self) -> String {
        match self {
            Target::Solid => "solid".into(),
            Target::Gap(g) => format!("gap_{g}d"),
            Target::Plate(l) => format!("plate_{l}_layers"),
        }
    }
}

/// What one impact measured.
struct Impact {
    /// Smallest distance from a fluid particle to a wall particle over the run, in d.
    closest: f64,
    /// Fluid particles ever closer than d/2 to a wall particle (inside the solid).
    inside: usize,
    /// Fluid particles that ended on the far side of a plate (below it, within its length).
    leaked: usize,
    particles: usize,
    steps: u64,
}

/// Smallest fluid-to-wall distance (m) and the fluid particles closer than `within` (m), by a
/// cell grid over the wall particles.
fn near_wall(
    fluid: &[DVec2],
    wall: &[DVec2],
    within: f64,
    grid: &mut CellGrid<S>,
    csr: &mut Csr,
) -> (f64, Vec<usize>) {
    let mut closest = f64::INFINITY;
    let mut near = Vec::new();
    if grid.query_into(fluid, Par::Seq, csr).is_err() {
        return (f64::NAN, near);
    }
    for (i, x) in fluid.iter().enumerate() {
        let r =
            csr.neighbors(i).iter().map(|&j| (*x - wall[j as usize]).length()).fold(f64::INFINITY, f64::min);
        closest = closest.min(r);
        if r < within {
            near.push(i);
        }
    }
    (closest, near)
}

/// A drop of radius [`DROP_R`] (R/d = n) hitting `target` at [`SPEED`], with the wall guard
/// at d/2 when `guard`.
fn impact(n: usize, target: Target, guard: bool) -> Result<Impact, Error> {
    let d = DROP_R / n as f64;
    let (walls, top) = match target {
        Target::Solid => (sphere::<S>(DVec2::ZERO, SOLID_R, FluidSide::Outside, d, 3)?, SOLID_R),
        Target::Gap(g) => {
            let x = SOLID_R + 0.5 * g as f64 * d;
            let mut w = sphere::<S>(DVec2::new(-x, 0.0), SOLID_R, FluidSide::Outside, d, 3)?;
            w.extend(sphere::<S>(DVec2::new(x, 0.0), SOLID_R, FluidSide::Outside, d, 3)?);
            // The drop's lowest particle one spacing above the two discs.
            let above = ((SOLID_R + DROP_R + d).powi(2) - x * x).sqrt();
            (w, above - DROP_R - d)
        }
        Target::Plate(layers) => (plane::<S>(DVec2::ZERO, DVec2::Y, [3.0 * DROP_R, 0.0], d, layers)?, 0.0),
    };
    let centre = DVec2::new(0.0, top + DROP_R + d);
    let m = n + 1;
    let block = lattice::cell_centred_lattice::<S>(centre - DVec2::splat(m as f64 * d), [2 * m, 2 * m, 1], d);
    let fluid: Vec<_> = block
        .into_iter()
        .filter(|x| (*x - centre).length() < DROP_R)
        .map(|pos| sph_sim::core::ParticleInit {
            pos,
            vel: DVec2::new(0.0, -SPEED),
            mass: RHO * d * d,
            density: RHO,
        })
        .collect();
    let mut builder = SimulationBuilder::<S>::new(d);
    if guard {
        builder = builder.wall_guard(0.5);
    }
    let mut sim = builder
        .reference_density(RHO)
        .sound_speed(SOUND)
        .viscosity(ETA)
        .gravity(DVec2::new(0.0, -9.81))
        .negative_pressure(NegativePressure::ClampToZero)
        // Artificial viscosity as in the dam break and the ribbed-wall sweep, and delta-SPH
        // density diffusion: without both the drop driven into the 1 d gap at R/d = 10 jets
        // into the wedge at 5.7 m/s (Mach 0.28), its pressure swings between 0 and 2.5 MPa,
        // and it blows up (1.51 rho0) at step 330 (docs/robustness.md).
        .artificial_viscosity(0.02)
        .density_diffusion(0.1)
        .fluid_particles(&fluid)
        .wall(WallSet::new(walls.clone())?)
        .build()?;
    let mut grid = CellGrid::<S>::new(d, Periodicity::none())?;
    grid.rebuild(&walls)?;
    let mut csr = Csr::default();
    let mut closest = f64::INFINITY;
    let mut inside = vec![false; fluid.len()];
    let mut check = |sim: &sph_sim::Simulation<S>| {
        // The guard leaves particles at d/2 to round-off.
        let (c, near) = near_wall(sim.fluid().pos(), &walls, 0.5 * d * (1.0 - 1e-9), &mut grid, &mut csr);
        closest = closest.min(c);
        for i in near {
            inside[i] = true;
        }
    };
    let mut k = 0u64;
    sim.run_until(T_END, |s, _| {
        k += 1;
        if k % 5 == 0 {
            check(s);
        }
        ControlFlow::Continue(())
    })?;
    check(&sim);
    crate::note_state(sim.state_hash());
    let leaked = match target {
        Target::Plate(layers) => sim
            .fluid()
            .pos()
            .iter()
            .filter(|x| x.y < -(layers as f64) * d && x.x.abs() < 3.0 * DROP_R)
            .count(),
        _ => 0,
    };
    Ok(Impact {
        closest: closest / d,
        inside: inside.iter().filter(|b| **b).count(),
        leaked,
        particles: sim.fluid().len() + walls.len(),
        steps: sim.steps(),
    })
}

/// The `penetration` stress case (physics.md §C.5): a 2D slag drop (R = 2.5 mm, R/d =
/// `resolution`, default 10; rho 2600 kg/m^3, eta 0.1 Pa s, c = 20 m/s, artificial viscosity
/// alpha = 0.02, density diffusion delta = 0.1, Adami walls) hitting at
/// 2 m/s a coke-like disc (R = 5 mm, 3 layers), the gap between two discs 1, 2 and 3 d apart,
/// and flat plates of 3 and 2 layers, for 5 ms, with the wall guard at d/2
/// ([`sph_sim::SimulationBuilder::wall_guard`]): no fluid particle may come closer than d/2
/// to a wall particle (past the solid's face), and none may end beneath a plate. Each scene
/// also runs without the guard, the negative control: its smallest distance (in d) and the
/// particles that came inside are reported, not bounded (the lamella at the impact's contact
/// line, at zero pressure, slides into the face). The 2-layer plate is thinner than the
/// kernel support (2h = 2.3 d).
pub(crate) fn penetration(opts: &RunOptions) -> Vec<CaseResult> {
    let n = opts.resolution.unwrap_or(10).clamp(4, 60);
    let mut out = Vec::new();
    let (mut particles, mut steps) = (0, 0);
    for target in
        [Target::Solid, Target::Gap(1), Target::Gap(2), Target::Gap(3), Target::Plate(3), Target::Plate(2)]
    {
        let name = target.name();
        for guard in [true, false] {
            let tag = if guard { format!("{name}_R{n}d") } else { format!("{name}_R{n}d_unguarded") };
            match impact(n, target, guard) {
                Ok(i) => {
                    let bound = if guard { 0.0 } else { f64::INFINITY };
                    let mut r =
                        CaseResult::new(CASE, &format!("fluid_inside_solid_{tag}"), i.inside as f64, bound);
                    r.measured = Some(i.closest);
                    out.push(r);
                    if let Target::Plate(_) = target {
                        out.push(CaseResult::new(
                            CASE,
                            &format!("fluid_through_{tag}"),
                            i.leaked as f64,
                            bound,
                        ));
                    }
                    particles = particles.max(i.particles);
                    steps += i.steps;
                }
                Err(e) => {
                    let mut r = failure(CASE, &tag, &*e);
                    if !guard {
                        // The control may blow up; that is its figure, reported.
                        r[0].tolerance = f64::INFINITY;
                    }
                    out.extend(r);
                }
            }
        }
    }
    stamp(out, particles, steps)
}
