//! Kernel normalisation and lattice sums (physics.md §A.1, §B.1).

use sph_sim::core::{D2, D3, Space};
use sph_sim::kernels::{CubicSpline, Kernel, WendlandC2, WendlandC4, lattice_sums, radial_integral};

use crate::{CaseResult, RunOptions};

const CASE_N: &str = "kernel-normalisation";
const CASE_L: &str = "lattice-sums";

fn norm<S: Space, K: Kernel<S>>(out: &mut Vec<CaseResult>, name: &str, k: &K) {
    let metric = format!("integral_error_{name}_{}", S::NAME);
    out.push(CaseResult::compare(CASE_N, &metric, radial_integral::<S, K>(k), 1.0, 1e-10));
}

pub(crate) fn normalisation(_: &RunOptions) -> Vec<CaseResult> {
    let mut out = Vec::new();
    let h = 1.15e-3;
    norm::<D2<f64>, _>(&mut out, "c2", &WendlandC2::new(h).expect("valid h"));
    norm::<D3<f64>, _>(&mut out, "c2", &WendlandC2::new(h).expect("valid h"));
    norm::<D2<f64>, _>(&mut out, "c4", &WendlandC4::new(h).expect("valid h"));
    norm::<D3<f64>, _>(&mut out, "c4", &WendlandC4::new(h).expect("valid h"));
    norm::<D2<f64>, _>(&mut out, "cubic", &CubicSpline::new(h).expect("valid h"));
    norm::<D3<f64>, _>(&mut out, "cubic", &CubicSpline::new(h).expect("valid h"));
    out
}

/// Reference values (physics.md §A.1, computed there in double precision, 4 decimals).
const REFERENCE: [(&str, f64, f64, f64); 4] = [
    ("c2_2d", 1.0226, 0.9679, 1.9358),
    ("c2_3d", 1.0213, 0.9941, 1.9882),
    ("c4_2d", 1.0167, 0.9667, 1.9334),
    ("c4_3d", 1.0183, 0.9696, 1.9391),
];

fn push_sums<S: Space, K: Kernel<S>>(out: &mut Vec<CaseResult>, k: &K, d: f64, row: usize) {
    let s = lattice_sums::<S, K>(k, sph_sim::core::real::<S>(d));
    let (name, rho, grad, lap) = REFERENCE[row];
    let n = s.neighbors;
    let m = |q: &str| format!("{q}_{name}");
    out.push(
        CaseResult::compare(CASE_L, &m("density_sum"), to_f64::<S>(s.density_sum), rho, 1e-4)
            .with_particles(n),
    );
    out.push(
        CaseResult::compare(
            CASE_L,
            &m("gradient_consistency"),
            to_f64::<S>(s.gradient_consistency),
            grad,
            1e-4,
        )
        .with_particles(n),
    );
    out.push(
        CaseResult::compare(CASE_L, &m("morris_laplacian_y2"), to_f64::<S>(s.morris_laplacian_y2), lap, 1e-4)
            .with_particles(n),
    );
}

fn to_f64<S: Space>(x: S::Real) -> f64 {
    sph_sim::core::Real::to_f64(x)
}

pub(crate) fn lattice(_: &RunOptions) -> Vec<CaseResult> {
    let mut out = Vec::new();
    let d = 1.0e-3;
    let h = 1.15 * d;
    push_sums::<D2<f64>, _>(&mut out, &WendlandC2::new(h).expect("valid h"), d, 0);
    push_sums::<D3<f64>, _>(&mut out, &WendlandC2::new(h).expect("valid h"), d, 1);
    push_sums::<D2<f64>, _>(&mut out, &WendlandC4::new(h).expect("valid h"), d, 2);
    push_sums::<D3<f64>, _>(&mut out, &WendlandC4::new(h).expect("valid h"), d, 3);
    out
}
