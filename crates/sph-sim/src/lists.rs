//! The neighbor lists of a simulation: cell queries every step, or Verlet lists with a skin
//! restricted every step and rebuilt when a particle has moved half the skin.

use sph_boundary::WallTreatment;
use sph_core::{Par, Real, Space};
use sph_eos::EquationOfState;
use sph_kernels::Kernel;
use sph_neighbors::{ChunkedList, max_displacement, restrict_into};
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::{Simulation, StepError};

/// The fewest wide pairs (both directions together) for which a wall set's two fluid lists are
/// cut on two threads side by side: below it, handing one to another thread costs more than
/// it saves (and, called from outside a rayon pool, each hand-over is a queue push that
/// allocates now and then).
const WALL_JOIN_PAIRS: usize = 1 << 17;

/// Verlet-list state ([`SimulationBuilder::neighbor_skin`](crate::SimulationBuilder::neighbor_skin)).
#[derive(Debug, Default)]
pub(crate) struct Skin<S: Space> {
    /// The fluid positions the wide lists were built with (m).
    fluid_ref: Vec<S::Vector>,
    /// Fluid-fluid pairs closer than support + skin at the last build.
    wide: ChunkedList,
    /// Number of wall sets at the last build.
    walls: usize,
    /// The wide lists are those of `fluid_ref` and the walls' reference positions.
    valid: bool,
    /// Wide builds so far.
    rebuilds: u64,
}

/// A wall's wide lists and reference positions (empty when the skin is 0).
#[derive(Debug, Default)]
pub(crate) struct WallSkin<S: Space> {
    /// Positions at the last build (moving walls only), m.
    pub reference: Vec<S::Vector>,
    /// Fluid targets -> wall particles.
    pub from_fluid: ChunkedList,
    /// Wall targets -> fluid (a query on periodic axes, else the transpose of `from_fluid`).
    pub to_fluid: ChunkedList,
    /// Wall particles -> themselves (dynamic walls).
    pub own: ChunkedList,
}

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: sph_core::Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    /// The fluid grid and neighbor lists, and each wall's lists with the fluid (and, for moving
    /// walls or when `all_walls`, the wall grid and a dynamic wall's own lists). With a skin,
    /// the wide lists are rebuilt only when `all_walls`, when a set changed, or when a particle
    /// has moved half the skin since the last build; the lists the sweeps read are then
    /// restricted from them, the same pairs in the same order as a fresh query.
    pub(crate) fn rebuild_neighbors(&mut self, all_walls: bool) -> Result<(), StepError> {
        if self.params.skin <= 0.0 {
            return self.query_lists(all_walls, false);
        }
        if all_walls || !self.skin_covers() {
            let clock = std::time::Instant::now();
            self.query_lists(all_walls, true)?;
            self.stage_times.list_builds += clock.elapsed().as_secs_f64();
            let skin = &mut self.skin;
            skin.fluid_ref.clear();
            skin.fluid_ref.extend_from_slice(self.fluid.pos());
            for w in self.walls.iter_mut().filter(|w| w.moving) {
                w.skin.reference.clear();
                w.skin.reference.extend_from_slice(w.particles.pos());
            }
            skin.walls = self.walls.len();
            skin.valid = true;
            skin.rebuilds += 1;
        }
        self.restrict_lists(all_walls)
    }

    /// Cell queries of every list: into the lists the sweeps read (`wide` false, the grids at
    /// the support radius) or into the wide lists (the grids at support + skin).
    fn query_lists(&mut self, all_walls: bool, wide: bool) -> Result<(), StepError> {
        let par = self.params.par;
        let periodic = self.params.periodic.any();
        let fluid = self.fluid.pos();
        self.grid.rebuild(fluid)?;
        if wide {
            self.grid.query_chunked_into(fluid, par, &mut self.skin.wide)?;
        } else {
            self.grid.query_into(fluid, par, &mut self.neighbors)?;
        }
        for w in &mut self.walls {
            let pos = w.particles.pos();
            if w.moving || all_walls {
                w.grid.rebuild(pos)?;
                if w.treatment == WallTreatment::Dynamic {
                    if wide {
                        w.grid.query_chunked_into(pos, par, &mut w.skin.own)?;
                    } else {
                        w.grid.query_into(pos, par, &mut w.own)?;
                    }
                }
            }
            if wide {
                w.grid.query_chunked_into(fluid, par, &mut w.skin.from_fluid)?;
                if periodic {
                    self.grid.query_chunked_into(pos, par, &mut w.skin.to_fluid)?;
                } else {
                    // Restricted each evaluation with the displacement wall - fluid, the exact
                    // negative of the fluid-to-wall one, so the same pairs as the transpose of
                    // the restricted fluid-to-wall list, restricted in parallel.
                    w.skin.from_fluid.transpose_into(pos.len(), &mut w.skin.to_fluid);
                }
            } else {
                w.grid.query_into(fluid, par, &mut w.from_fluid)?;
                if periodic {
                    self.grid.query_into(pos, par, &mut w.to_fluid)?;
                } else {
                    // The same pairs (symmetric criterion, same radius), without a query of
                    // every wall particle against the fluid grid: exactly the query's list.
                    w.from_fluid.transpose_into(pos.len(), &mut w.to_fluid);
                }
            }
        }
        Ok(())
    }

    /// Whether the wide lists still hold every pair within the support: built for the current
    /// sets, and no fluid or moving wall particle has moved half the skin since (with 0.1 %
    /// of the skin kept against round-off).
    fn skin_covers(&self) -> bool {
        let s = &self.skin;
        if !s.valid || s.walls != self.walls.len() {
            return false;
        }
        let periodic = &self.params.periodic;
        let mut moved = max_displacement(self.fluid.pos(), &s.fluid_ref, periodic).to_f64();
        for w in self.walls.iter().filter(|w| w.moving) {
            moved = moved.max(max_displacement(w.particles.pos(), &w.skin.reference, periodic).to_f64());
        }
        2.0 * moved < self.params.skin * (1.0 - 1e-3)
    }

    /// The lists the sweeps read, restricted from the wide lists to the support radius.
    fn restrict_lists(&mut self, all_walls: bool) -> Result<(), StepError> {
        let par = self.params.par;
        let periodic = &self.params.periodic;
        let support = self.kernel.support_radius();
        let fluid = self.fluid.pos();
        let skin = &mut self.skin;
        restrict_into(&skin.wide, fluid, fluid, support, periodic, par, &mut self.neighbors)?;
        for w in &mut self.walls {
            let pos = w.particles.pos();
            if w.treatment == WallTreatment::Dynamic && (w.moving || all_walls) {
                restrict_into(&w.skin.own, pos, pos, support, periodic, par, &mut w.own)?;
            }
            // Each list stays on one thread (they are short: mostly empty targets), so the two
            // directions run side by side when they are long enough to pay for it.
            let (skin, from, to) = (&w.skin, &mut w.from_fluid, &mut w.to_fluid);
            let side_by_side = skin.from_fluid.num_pairs() + skin.to_fluid.num_pairs() >= WALL_JOIN_PAIRS;
            let (a, b) = (if side_by_side { par } else { Par::Seq }).join(
                || restrict_into(&skin.from_fluid, fluid, pos, support, periodic, par, from),
                || restrict_into(&skin.to_fluid, pos, fluid, support, periodic, par, to),
            );
            a?;
            b?;
        }
        Ok(())
    }

    /// Marks the wide lists stale (the fluid was reordered).
    pub(crate) fn invalidate_skin(&mut self) {
        self.skin.valid = false;
    }

    /// How many times the neighbor lists have been built by cell queries at the widened radius
    /// since the build ([`SimulationBuilder::neighbor_skin`](crate::SimulationBuilder::neighbor_skin);
    /// 0 when the skin is 0, where every evaluation queries the cells). Steps divided by this
    /// count is the mean life of a Verlet list.
    pub fn neighbor_rebuilds(&self) -> u64 {
        self.skin.rebuilds
    }
}
