//! MLS density on a uniform block, and the plain-sum bias it removes (physics.md §A.2, §B.1).

use sph_sim::core::{Csr, D2, D3, Par, Periodicity, Real, Space, Vector, lattice, real};
use sph_sim::kernels::{
    DensityMethod, Kernel, MlsConfig, Neighborhood, SourceSet, WendlandC2, mls_density_into,
    summation_density_into,
};
use sph_sim::neighbors::CellGrid;

use crate::{CaseResult, RunOptions};

const CASE: &str = "mls-density";
const RHO0: f64 = 1000.0;
const SPACING: f64 = 0.01;

/// Densities of an `n^D` block at rest: (MLS, plain summation, methods).
fn block<S: Space>(n: usize) -> (Vec<S::Vector>, Vec<f64>, Vec<f64>, Vec<DensityMethod>) {
    let d = real::<S>(SPACING);
    let pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [n; 3], d);
    let kernel = WendlandC2::<S>::new(real::<S>(1.15 * SPACING)).expect("valid h");
    let periodic = Periodicity::none();
    let mut grid = CellGrid::<S>::new(kernel.support_radius(), periodic).expect("valid radius");
    grid.rebuild(&pos).expect("finite positions");
    let mut nbrs = Csr::new();
    grid.query_into(&pos, Par::Rayon, &mut nbrs).expect("grid is current");
    let mass = vec![real::<S>(RHO0 * SPACING.powi(S::DIM as i32)); pos.len()];
    let rho_prev = vec![real::<S>(RHO0); pos.len()];
    let sources = [SourceSet { pos: &pos, mass: &mass, density: &rho_prev, neighbors: &nbrs }];
    let hood = Neighborhood { targets: &pos, sources: &sources, periodic: &periodic };
    let mut mls = rho_prev.clone();
    let mut method = vec![DensityMethod::Mls; pos.len()];
    mls_density_into(&kernel, &hood, &MlsConfig::default(), Par::Rayon, &mut mls, &mut method)
        .expect("consistent lengths");
    let mut plain = vec![S::Real::ZERO; pos.len()];
    summation_density_into(&kernel, &hood, Par::Rayon, &mut plain).expect("consistent lengths");
    let f = |v: Vec<S::Real>| v.into_iter().map(Real::to_f64).collect::<Vec<_>>();
    (pos, f(mls), f(plain), method)
}

fn index(n: usize, dim: usize, c: [usize; 3]) -> usize {
    if dim == 3 { c[0] + n * (c[1] + n * c[2]) } else { c[0] + n * c[1] }
}

fn run<S: Space>(n: usize, ratios: &[(&str, [usize; 3], f64)], out: &mut Vec<CaseResult>) {
    let (pos, mls, plain, method) = block::<S>(n);
    let max_err = mls.iter().map(|r| (r - RHO0).abs() / RHO0).fold(0.0, f64::max);
    let fallbacks = method.iter().filter(|m| **m != DensityMethod::Mls).count();
    let np = pos.len();
    out.push(
        CaseResult::new(CASE, &format!("mls_max_rel_error_{}", S::NAME), max_err, 1e-12).with_particles(np),
    );
    out.push(
        CaseResult::new(CASE, &format!("mls_fallbacks_{}", S::NAME), fallbacks as f64, 0.0)
            .with_particles(np),
    );
    let mid = n / 2;
    let bulk = plain[index(n, S::DIM, [mid, mid, mid])];
    for &(name, c, reference) in ratios {
        let ratio = plain[index(n, S::DIM, c)] / bulk;
        let metric = format!("plain_sum_ratio_{name}_{}", S::NAME);
        out.push(CaseResult::compare(CASE, &metric, ratio, reference, 1e-3).with_particles(np));
    }
}

/// `resolution`: particles along the block's edge in 2D (default 40, clamped to 8..=2000; the
/// 3D block uses at most 16).
pub(crate) fn density(options: &RunOptions) -> Vec<CaseResult> {
    let n = options.resolution.unwrap_or(40).clamp(8, 2000);
    let n3 = n.min(16);
    let mut out = Vec::new();
    let (m2, m3) = (n / 2, n3 / 2);
    run::<D2<f64>>(n, &[("free_surface", [m2, n - 1, 0], 0.822), ("corner", [0, n - 1, 0], 0.675)], &mut out);
    run::<D3<f64>>(n3, &[("free_surface", [m3, n3 - 1, m3], 0.827)], &mut out);
    out
}
