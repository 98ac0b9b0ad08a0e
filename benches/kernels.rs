//! Kernel evaluation throughput: W and the gradient factor over a sweep of distances, and the
//! MLS density sweep over a 3D block.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_sim::core::{Csr, D3, Par, Periodicity, Space, lattice};
use sph_sim::kernels::{
    CubicSpline, DensityMethod, Kernel, MlsConfig, Neighborhood, SourceSet, WendlandC2, WendlandC4,
    mls_density_into, summation_density_into,
};
use sph_sim::neighbors::CellGrid;
use std::hint::black_box;

const N_EVAL: usize = 4096;

fn sweep<S: Space, K: Kernel<S>>(k: &K, r: &[S::Real]) -> S::Real {
    let mut acc = <S::Real as sph_sim::core::Real>::ZERO;
    for &x in r {
        acc += k.w(x) + k.grad_factor(x);
    }
    acc
}

fn kernel_eval(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernel_eval");
    g.throughput(Throughput::Elements(N_EVAL as u64));
    let h = 1.15e-3;
    let r64: Vec<f64> = (0..N_EVAL).map(|k| 2.4 * h * k as f64 / N_EVAL as f64).collect();
    let r32: Vec<f32> = r64.iter().map(|&x| x as f32).collect();
    let c2 = WendlandC2::<D3<f64>>::new(h).unwrap();
    let c4 = WendlandC4::<D3<f64>>::new(h).unwrap();
    let cs = CubicSpline::<D3<f64>>::new(h).unwrap();
    let c2f = WendlandC2::<D3<f32>>::new(h as f32).unwrap();
    g.bench_function("wendland_c2_f64", |b| b.iter(|| sweep::<D3<f64>, _>(&c2, black_box(&r64))));
    g.bench_function("wendland_c4_f64", |b| b.iter(|| sweep::<D3<f64>, _>(&c4, black_box(&r64))));
    g.bench_function("cubic_spline_f64", |b| b.iter(|| sweep::<D3<f64>, _>(&cs, black_box(&r64))));
    g.bench_function("wendland_c2_f32", |b| b.iter(|| sweep::<D3<f32>, _>(&c2f, black_box(&r32))));
    g.finish();
}

fn density_sweeps(c: &mut Criterion) {
    type S = D3<f64>;
    let d = 1e-3;
    let n = 40; // 64,000 particles
    let pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [n; 3], d);
    let kernel = WendlandC2::<S>::new(1.15 * d).unwrap();
    let periodic = Periodicity::none();
    let mut grid = CellGrid::<S>::new(kernel.support_radius(), periodic).unwrap();
    grid.rebuild(&pos).unwrap();
    let mut nbrs = Csr::new();
    grid.query_into(&pos, Par::Rayon, &mut nbrs).unwrap();
    let mass = vec![1000.0 * d * d * d; pos.len()];
    let rho = vec![1000.0; pos.len()];
    let sources = [SourceSet { pos: &pos, mass: &mass, density: &rho, neighbors: &nbrs }];
    let hood = Neighborhood { targets: &pos, sources: &sources, periodic: &periodic };
    let mut out = rho.clone();
    let mut method = vec![DensityMethod::Mls; pos.len()];
    let mut g = c.benchmark_group("density_sweep_64k_3d");
    g.sample_size(20);
    g.throughput(Throughput::Elements(pos.len() as u64));
    for par in [Par::Seq, Par::Rayon] {
        let name = format!("{par:?}");
        g.bench_with_input(BenchmarkId::new("summation", &name), &par, |b, &par| {
            b.iter(|| summation_density_into(&kernel, &hood, par, &mut out).unwrap());
        });
        g.bench_with_input(BenchmarkId::new("mls", &name), &par, |b, &par| {
            b.iter(|| {
                mls_density_into(&kernel, &hood, &MlsConfig::default(), par, &mut out, &mut method).unwrap();
            });
        });
    }
    g.finish();
}

criterion_group!(benches, kernel_eval, density_sweeps);
criterion_main!(benches);
