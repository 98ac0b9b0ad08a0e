//! One whole WCSPH step: the same 2D slot scene with a Newtonian fluid and with the Cross
//! (Bingham) model, sequential and on the rayon pool. The Newtonian scene runs no shear-rate
//! sweep, so the difference is the cost of the rheology; the Cross scene runs with the
//! geometric pair mean (the default) and with the pair-rate viscosity (one viscosity per
//! pair).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_sim::boundary::WallSet;
use sph_sim::boundary::sample::{Faces, box_walls};
use sph_sim::core::{D2, Par, Periodicity, lattice};
use sph_sim::glam::DVec2;
use sph_sim::rheology::{Cross, Rheology};
use sph_sim::{Simulation, SimulationBuilder, TimeStep, ViscosityMean};

type S = D2<f64>;

/// A periodic slot 64 particles wide and 64 high between walls, driven along x.
fn slot<R: Rheology<f64>>(
    par: Par,
    model: R,
    mean: ViscosityMean,
) -> Simulation<S, sph_sim::kernels::WendlandC4<S>, sph_sim::eos::Tait<f64>, (), R> {
    let d = 1e-4;
    let (nx, ny) = (64, 64);
    let size = DVec2::new(nx as f64 * d, ny as f64 * d);
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [nx, ny, 1], d);
    let faces = Faces { closed: [[false, false], [true, true], [false, false]] };
    let walls = box_walls::<S>(DVec2::ZERO, size, d, 3, faces).unwrap();
    SimulationBuilder::<S>::new(d)
        .reference_density(1000.0)
        .sound_speed(10.0)
        .rheology(model)
        .viscosity_mean(mean)
        .gravity(DVec2::new(10.0, 0.0))
        .periodic(Periodicity::new(DVec2::ZERO, DVec2::new(size.x, 1.0), [true, false, false]).unwrap())
        .time_step(TimeStep::FixedUnchecked(1e-7))
        .par(par)
        .fluid_positions(&fluid)
        .wall(WallSet::new(walls).unwrap())
        .build()
        .unwrap()
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_2d_slot_4096");
    g.throughput(Throughput::Elements(4096));
    g.sample_size(20);
    for (name, par) in [("seq", Par::Seq), ("rayon", Par::Rayon)] {
        let newtonian_model = sph_sim::rheology::Newtonian::new(1.0).unwrap();
        let mut newtonian = slot(par, newtonian_model, ViscosityMean::default());
        g.bench_function(BenchmarkId::new("newtonian", name), |b| b.iter(|| newtonian.step().unwrap()));
        let bingham =
            Cross::bingham_with(1.0, 25.0, 100.0, sph_sim::rheology::CrossMapping::Matched).unwrap();
        let mut cross = slot(par, bingham, ViscosityMean::Geometric);
        g.bench_function(BenchmarkId::new("cross", name), |b| b.iter(|| cross.step().unwrap()));
        let mut pair = slot(par, bingham, ViscosityMean::PairRate);
        g.bench_function(BenchmarkId::new("cross_pair_rate", name), |b| b.iter(|| pair.step().unwrap()));
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
