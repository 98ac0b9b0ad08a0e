//! One step of the peers' 3D dam break (shared/peers/README.md): 64,000 fluid particles, our
//! WCSPH with Newtonian viscosity, f32 and f64 at h/d = 1.15 and 1.3 (and f32 at 1.3 with the
//! fluid reordered into cell order every 20 steps), on the rayon pool. The
//! same scene as `sph-verify throughput`, which also reports pair evaluations, memory and the
//! time per stage (docs/performance.md).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sph_sim::core::D3;
use sph_verify::throughput::{ThroughputOptions, dam_break_scene};

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("dam_break_3d_64000");
    g.throughput(Throughput::Elements(64_000));
    g.sample_size(10);
    for h_ratio in [1.15, 1.3] {
        let o = ThroughputOptions { h_ratio, ..ThroughputOptions::default() };
        let mut single = dam_break_scene::<D3<f32>>(&o).expect("scene builds");
        g.bench_function(BenchmarkId::new("f32", h_ratio), |b| b.iter(|| single.step().expect("steps")));
        let mut double = dam_break_scene::<D3<f64>>(&o).expect("scene builds");
        g.bench_function(BenchmarkId::new("f64", h_ratio), |b| b.iter(|| double.step().expect("steps")));
    }
    // The fluid reordered into cell order every 20 steps (SimulationBuilder::sort_every).
    let o = ThroughputOptions { h_ratio: 1.3, sort_every: 20, ..ThroughputOptions::default() };
    let mut sorted = dam_break_scene::<D3<f32>>(&o).expect("scene builds");
    g.bench_function(BenchmarkId::new("f32_sorted_every_20", 1.3), |b| {
        b.iter(|| sorted.step().expect("steps"));
    });
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
