//! Neighbor-list build for 1e4, 1e5 and 1e6 particles on a 3D cubic lattice at h/d = 1.15
//! (search radius 2.3 d, 57 neighbors per interior particle), sequential and on rayon.
//! Throughput is in particles; pairs per second = particles per second x pairs per particle
//! (printed once per size).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_sim::core::{Csr, D3, NeighborList, Par, Periodicity, Space, lattice};
use sph_sim::neighbors::CellGrid;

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

criterion_group!(benches, build);
criterion_main!(benches);
