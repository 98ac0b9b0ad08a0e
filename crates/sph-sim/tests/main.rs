//! Integration tests of the WCSPH solver: input validation, the embedding API, determinism
//! and conservation.

mod checkpoint;
mod embedding;
mod energy;
mod implicit;
mod scheme;
mod surface;
mod validation;
mod verlet;

use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{D2, lattice};
use sph_sim::glam::DVec2;
use sph_sim::{Simulation, SimulationBuilder};

/// The space of the test scenes.
pub type S = D2<f64>;

/// Spacing of the test scenes, m.
pub const D: f64 = 0.01;

/// A 10 x 10 block of water at rest in an open 0.1 m x 0.2 m tank (3 wall layers).
pub fn tank_builder() -> SimulationBuilder<S> {
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], D);
    let walls =
        box_walls::<S>(DVec2::ZERO, DVec2::new(0.1, 0.2), D, 3, Faces::open_top::<S>()).expect("valid box");
    SimulationBuilder::<S>::new(D)
        .reference_density(1000.0)
        .sound_speed(15.0)
        .viscosity(1e-3)
        .gravity(DVec2::new(0.0, -9.81))
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).expect("non-empty"))
}

/// The tank scene, built.
pub fn tank() -> Simulation<S> {
    tank_builder().build().expect("valid scene")
}
