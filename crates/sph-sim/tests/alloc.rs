//! Steady-state steps allocate nothing: `allocation_counter::measure` (a counting global
//! allocator) over 200 steps of a Newtonian and a Cross scene with walls (the Cross one also
//! with implicit viscosity, sequentially; the Newtonian one also with the second-order scheme
//! and with the free-surface shift), once the scratch buffers have grown to the scene. Buffers grow (amortised doubling) only when a neighbour
//! count passes its largest so far. The counter is per thread: the sequential runs see every
//! allocation, the rayon runs those of the calling thread. The Newtonian window includes
//! rebuilds of the Verlet lists (asserted). (The workspace forbids `unsafe`,
//! which a counting `GlobalAlloc` needs, hence the dev-dependency.)

use sph_sim::SimulationBuilder;
use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{D2, Par, lattice};
use sph_sim::glam::DVec2;
use sph_sim::rheology::{Cross, CrossMapping};

type S = D2<f64>;

fn builder(par: Par) -> SimulationBuilder<S> {
    let d = 0.01;
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [12, 12, 1], d);
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.2, 0.2), d, 3, Faces::open_top::<S>()).unwrap();
    SimulationBuilder::<S>::new(d)
        .sound_speed(15.0)
        .gravity(DVec2::new(0.0, -9.81))
        .par(par)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).unwrap())
}

/// Allocations made by steps 151..=350: after the scratch buffers have grown to the scene
/// (the first step, the first MLS re-initialisation at step 100, and the neighbour lists while
/// the column settles: step 135 here); the re-initialisation runs twice among them.
fn allocations(step: &mut dyn FnMut()) -> u64 {
    for _ in 0..150 {
        step();
    }
    allocation_counter::measure(|| {
        for _ in 0..200 {
            step();
        }
    })
    .count_total
}

#[test]
fn steady_state_steps_do_not_allocate() {
    for par in [Par::Seq, Par::Rayon] {
        let mut sim = builder(par).viscosity(1e-3).build().unwrap();
        let (mut steps, mut builds_before) = (0, 0);
        let n = allocations(&mut || {
            sim.step().unwrap();
            steps += 1;
            if steps == 150 {
                builds_before = sim.neighbor_rebuilds();
            }
        });
        assert_eq!(n, 0, "Newtonian, {par:?}: {n} allocations in 200 steps");
        // The window includes steps that rebuild the Verlet lists (the column is settling).
        assert!(sim.neighbor_rebuilds() > builds_before, "{par:?}: no list rebuild in the window");
        let cross = Cross::bingham_with(0.1, 2.0, 100.0, CrossMapping::Matched).unwrap();
        let mut sim = builder(par).rheology(cross).build().unwrap();
        let n = allocations(&mut || {
            sim.step().unwrap();
        });
        assert_eq!(n, 0, "Cross, {par:?}: {n} allocations in 200 steps");
        let mut sim =
            builder(par).viscosity(1e-3).time_scheme(sph_sim::TimeScheme::SecondOrder).build().unwrap();
        let n = allocations(&mut || {
            sim.step().unwrap();
        });
        assert_eq!(n, 0, "second-order scheme, {par:?}: {n} allocations in 200 steps");
        // The free-surface shift's band (the column's top is a free surface, its sides walls).
        let shifting = sph_sim::Shifting::FreeSurface { coefficient: 2.0 };
        let mut sim = builder(par).viscosity(1e-3).shifting(shifting).build().unwrap();
        let n = allocations(&mut || {
            sim.step().unwrap();
        });
        assert_eq!(n, 0, "free-surface shifting, {par:?}: {n} allocations in 200 steps");
    }
}

#[test]
fn steady_state_implicit_viscosity_steps_do_not_allocate() {
    // Sequential only: the implicit solve's sweeps over the pair arrays (thousands of items)
    // are long enough for rayon to split them into pool jobs, and the pool's job queue
    // allocates a block on the calling thread now and then (1-3 per 200 steps measured here);
    // the particle sweeps of this small scene run inline either way.
    let cross = Cross::bingham_with(0.1, 2.0, 100.0, CrossMapping::Matched).unwrap();
    let mut sim = builder(Par::Seq)
        .rheology(cross)
        .viscous_integration(sph_sim::ViscousIntegration::implicit())
        .build()
        .unwrap();
    let n = allocations(&mut || {
        let r = sim.step().unwrap();
        assert!(r.viscous_iterations > 0);
    });
    assert_eq!(n, 0, "Cross with implicit viscosity: {n} allocations in 200 steps");
}
