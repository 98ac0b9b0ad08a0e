//! Verlet lists (`SimulationBuilder::neighbor_skin`): the same runs as a cell query every
//! step, bitwise, with lists kept across steps and rebuilt when a particle has moved half the
//! skin.

use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::boundary::{WallSet, WallTreatment};
use sph_sim::core::{Csr, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::neighbors::{NeighborError, brute_force_into};
use sph_sim::{BuildError, Simulation, SimulationBuilder};

use super::{D, S};

/// A 10 x 10 column collapsing into an open 0.3 m x 0.2 m tank (3 wall layers).
fn collapse(skin: Option<f64>, sort_every: u32) -> Simulation<S> {
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], D);
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.3, 0.2), D, 3, Faces::open_top::<S>()).unwrap();
    let mut b = SimulationBuilder::<S>::new(D)
        .sound_speed(15.0)
        .viscosity(1e-3)
        .gravity(DVec2::new(0.0, -9.81))
        .sort_every(sort_every)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).unwrap());
    if let Some(s) = skin {
        b = b.neighbor_skin(s);
    }
    b.build().unwrap()
}

/// A periodic slot: a static Adami floor and a dynamic lid moving at 1 m/s.
fn sheared_slot(skin: Option<f64>) -> Simulation<S> {
    let (nx, ny) = (8, 8);
    let (lx, ly) = (nx as f64 * D, ny as f64 * D);
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], D);
    let face = |bottom: bool| Faces { closed: [[false, false], [bottom, !bottom], [false, false]] };
    let floor = box_walls::<S>(DVec2::ZERO, DVec2::new(lx, ly), D, 3, face(true)).unwrap();
    let lid = box_walls::<S>(DVec2::ZERO, DVec2::new(lx, ly), D, 3, face(false)).unwrap();
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::new(lx, 1.0), [true, false, false]).unwrap();
    let mut b = SimulationBuilder::<S>::new(D)
        .sound_speed(20.0)
        .viscosity(1e-2)
        .periodic(periodic)
        .fluid_positions(&fluid)
        .wall(WallSet::new(floor).unwrap())
        .wall(
            WallSet::new(lid)
                .unwrap()
                .with_treatment(WallTreatment::Dynamic)
                .with_velocity(DVec2::new(1.0, 0.0))
                .unwrap(),
        );
    if let Some(s) = skin {
        b = b.neighbor_skin(s);
    }
    b.build().unwrap()
}

/// The fluid-fluid list a brute-force search gives for the current positions.
fn brute(sim: &Simulation<S>) -> Csr {
    let mut list = Csr::new();
    let support = 2.0 * sim.smoothing_length();
    brute_force_into(sim.fluid().pos(), sim.fluid().pos(), support, sim.periodicity(), &mut list).unwrap();
    list
}

#[test]
fn verlet_lists_reproduce_a_query_every_step_bitwise() {
    // The default skin (0.2 h) against none: every step's list is the brute-force one, the
    // final states are bitwise equal, and the lists were rebuilt more than once but far
    // less often than every step.
    let (mut skin, mut none) = (collapse(None, 0), collapse(Some(0.0), 0));
    let steps = 400;
    for _ in 0..steps {
        skin.step().unwrap();
        none.step().unwrap();
        assert_eq!(skin.neighbors(), &brute(&skin), "step {}", skin.steps());
    }
    assert_eq!(skin.state_hash(), none.state_hash());
    assert_eq!(none.neighbor_rebuilds(), 0);
    let builds = skin.neighbor_rebuilds();
    assert!((2..steps / 4).contains(&builds), "{builds} list builds in {steps} steps");
    // The column has moved several skins (so the rebuilds were needed).
    let moved = skin.fluid().pos().iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
    assert!(moved < 0.5 * D, "lowest particle at {moved} m");
}

#[test]
fn verlet_lists_with_a_moving_dynamic_wall_and_periodic_axes() {
    // The moving lid's own and fluid lists, the periodic wall-to-fluid query and the seam.
    let (mut skin, mut none) = (sheared_slot(None), sheared_slot(Some(0.0)));
    for _ in 0..300 {
        skin.step().unwrap();
        none.step().unwrap();
    }
    assert_eq!(skin.state_hash(), none.state_hash());
    assert_eq!(skin.neighbors(), &brute(&skin));
    // The lid moved about 300 dt x 1 m/s, several half-skins: it triggered rebuilds.
    assert!(skin.neighbor_rebuilds() > 2, "{} builds", skin.neighbor_rebuilds());
}

#[test]
fn verlet_lists_with_a_moving_adami_wall_without_periodic_axes() {
    // A column in an open tank with a plate sliding over it at 0.5 m/s: the plate's
    // wall-to-fluid list is restricted from a transposed wide list that moves with it.
    let run = |skin: Option<f64>| {
        let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], D);
        let tank = box_walls::<S>(DVec2::ZERO, DVec2::new(0.3, 0.2), D, 3, Faces::open_top::<S>()).unwrap();
        let plate: Vec<DVec2> = (0..12)
            .flat_map(|i| (0..3).map(move |k| DVec2::new((i as f64 + 0.5) * D, 0.1 + (k as f64 + 0.5) * D)))
            .collect();
        let mut b = SimulationBuilder::<S>::new(D)
            .sound_speed(15.0)
            .viscosity(1e-3)
            .gravity(DVec2::new(0.0, -9.81))
            .fluid_positions(&fluid)
            .wall(WallSet::new(tank).unwrap())
            .wall(WallSet::new(plate).unwrap().with_velocity(DVec2::new(0.5, 0.0)).unwrap());
        if let Some(s) = skin {
            b = b.neighbor_skin(s);
        }
        let mut sim = b.build().unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        sim
    };
    let (skin, none) = (run(None), run(Some(0.0)));
    assert_eq!(skin.state_hash(), none.state_hash());
    assert!(skin.neighbor_rebuilds() > 2, "{} builds", skin.neighbor_rebuilds());
}

#[test]
fn a_sorted_run_does_not_depend_on_the_skin() {
    // The reordering uses cells of the support whatever the skin.
    let (mut skin, mut none) = (collapse(None, 10), collapse(Some(0.0), 10));
    for _ in 0..60 {
        skin.step().unwrap();
        none.step().unwrap();
    }
    assert_eq!(skin.sort_permutation(), none.sort_permutation());
    assert_eq!(skin.state_hash(), none.state_hash());
}

#[test]
fn a_particle_moved_half_the_skin_triggers_a_rebuild() {
    // A periodic box full of fluid at rest does not move; particle 0 is moved by hand.
    let n = 12;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [n, n, 1], D);
    let l = n as f64 * D;
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::splat(l), [true, true, false]).unwrap();
    let skin = 0.2 * 1.15 * D;
    let mut sim = SimulationBuilder::<S>::new(D)
        .sound_speed(10.0)
        .viscosity(1e-3)
        .periodic(periodic)
        .neighbor_skin(skin)
        .fluid_positions(&fluid)
        .build()
        .unwrap();
    sim.step().unwrap();
    let builds = sim.neighbor_rebuilds();
    let nudge = |sim: &mut Simulation<S>| {
        let cols = sim.fluid_columns_mut();
        cols.pos[0].x += 0.3 * skin;
    };
    nudge(&mut sim);
    sim.step().unwrap();
    assert_eq!(sim.neighbor_rebuilds(), builds, "0.3 skin: the lists still cover");
    assert_eq!(sim.neighbors(), &brute(&sim));
    nudge(&mut sim);
    sim.step().unwrap();
    assert_eq!(sim.neighbor_rebuilds(), builds + 1, "0.6 skin: rebuilt");
    assert_eq!(sim.neighbors(), &brute(&sim));
    // Removing particles changes the set: rebuilt at the next evaluation.
    assert_eq!(sim.remove_fluid(|i, _| i == 5), 1);
    sim.step().unwrap();
    assert_eq!(sim.neighbor_rebuilds(), builds + 2);
    assert_eq!(sim.neighbors(), &brute(&sim));
}

#[test]
fn bad_skins_are_refused_and_the_default_fits_small_periodic_boxes() {
    let h = 1.15 * D;
    for skin in [-1e-6, f64::NAN, f64::INFINITY, 2.0 * h * 1.001] {
        let err = collapse_builder().neighbor_skin(skin).build().unwrap_err();
        assert!(
            matches!(err, BuildError::NeighborSkinOutOfRange { skin: s, .. } if s.to_bits() == skin.to_bits()),
            "{skin}: {err}"
        );
    }
    // A periodic axis of 4.2 h holds the support (2 h) both ways but not the default skin
    // (it needs 4.4 h): the default shrinks to fit; an explicit 0.2 h is refused by the grid.
    let l = 4.2 * h;
    let n = (l / D).floor() as usize;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [n, 10, 1], D);
    let periodic = Periodicity::new(DVec2::ZERO, DVec2::new(l, 1.0), [true, false, false]).unwrap();
    let slot = || SimulationBuilder::<S>::new(D).sound_speed(10.0).periodic(periodic).fluid_positions(&fluid);
    let mut sim = slot().build().unwrap();
    sim.step().unwrap();
    assert_eq!(sim.neighbors(), &brute(&sim));
    let err = slot().neighbor_skin(0.2 * h).build().unwrap_err();
    assert!(
        matches!(err, BuildError::Neighbors(NeighborError::PeriodicBoxTooSmall { axis: 0, .. })),
        "{err}"
    );
}

fn collapse_builder() -> SimulationBuilder<S> {
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [4, 4, 1], D);
    SimulationBuilder::<S>::new(D).sound_speed(10.0).fluid_positions(&fluid)
}
