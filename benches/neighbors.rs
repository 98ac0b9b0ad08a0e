//! Neighbor-list build for 1e4, 1e5 and 1e6 particles on a 3D cubic lattice at h/d = 1.15
//! (search radius 2.3 d, 57 neighbors per interior particle), sequential and on rayon; and
//! the Verlet-list restriction of a list built at 2.3 d + 0.2 h (the simulation's default
//! skin) back to 2.3 d, which replaces the query on the steps between rebuilds.
//! Throughput is in particles; pairs per second = particles per second x pairs per particle
//! (printed once per size).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_sim::core::{Csr, D3, NeighborList, Par, Periodicity, Space, lattice};
use sph_sim::neighbors::{CellGrid, ChunkedList, restrict_into};

fn build(c: &mut Criterion) {
    type S = D3<f64>;
    let d = 1e-3;
    let mut g = c.benchmark_group("neighbor_build_3d");
    g.sample_size(10);
    for n in [22usize, 46, 100] {
        let pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [n; 3], d);
        let mut grid = CellGrid::<S>::new(2.3 * d, Periodicity::none()).unwrap();
        let mut list = Csr::new();
        grid.rebuild(&pos).unwrap();
        grid.query_into(&pos, Par::Rayon, &mut list).unwrap();
        println!(
            "neighbor_build_3d/{}: {} pairs, {:.2} pairs per particle",
            pos.len(),
            list.num_pairs(),
            list.num_pairs() as f64 / pos.len() as f64
        );
        g.throughput(Throughput::Elements(pos.len() as u64));
        for par in [Par::Seq, Par::Rayon] {
            g.bench_with_input(BenchmarkId::new(format!("{par:?}"), pos.len()), &par, |b, &par| {
                b.iter(|| {
                    grid.rebuild(&pos).unwrap();
                    grid.query_into(&pos, par, &mut list).unwrap();
                });
            });
        }
    }
    g.finish();
}

fn restrict(c: &mut Criterion) {
    type S = D3<f64>;
    let d = 1e-3;
    let (radius, skin) = (2.3 * d, 0.2 * 1.15 * d);
    let mut g = c.benchmark_group("verlet_restrict_3d");
    g.sample_size(10);
    for n in [22usize, 46, 100] {
        let pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [n; 3], d);
        let mut grid = CellGrid::<S>::new(radius + skin, Periodicity::none()).unwrap();
        grid.rebuild(&pos).unwrap();
        let mut wide = ChunkedList::new();
        grid.query_chunked_into(&pos, Par::Rayon, &mut wide).unwrap();
        let mut list = Csr::new();
        println!(
            "verlet_restrict_3d/{}: {} wide pairs per particle",
            pos.len(),
            wide.num_pairs() as f64 / pos.len() as f64
        );
        g.throughput(Throughput::Elements(pos.len() as u64));
        for par in [Par::Seq, Par::Rayon] {
            g.bench_with_input(BenchmarkId::new(format!("{par:?}"), pos.len()), &par, |b, &par| {
                b.iter(|| {
                    restrict_into::<S>(&wide, &pos, &pos, radius, &Periodicity::none(), par, &mut list)
                        .unwrap();
                });
            });
        }
    }
    g.finish();
}

criterion_group!(benches, build, restrict);
criterion_main!(benches);
