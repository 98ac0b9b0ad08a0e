//! The shear rate of linear velocity fields, 2D and 3D, plain and corrected gradients.

use sph_core::{Csr, D2, D3, Matrix, Par, Periodicity, Real, Space, Vector, lattice, real};
use sph_kernels::{Kernel, Neighborhood, SourceSet, WendlandC4, gradient_correction_at};
use sph_neighbors::CellGrid;
use sph_rheology::{shear_rate, velocity_gradient_at};

/// Shear rates of `field` at every particle of an 8^D block: (bulk particle, corner particle),
/// plain and corrected.
fn rates<S: Space>(field: impl Fn(S::Vector) -> S::Vector) -> [(f64, f64); 2] {
    let d = 0.01;
    let n = 8;
    let pos = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [n; 3], real::<S>(d));
    let kernel = WendlandC4::<S>::new(real::<S>(1.15 * d)).unwrap();
    let periodic = Periodicity::none();
    let mut grid = CellGrid::<S>::new(kernel.support_radius(), periodic).unwrap();
    grid.rebuild(&pos).unwrap();
    let mut nbrs = Csr::new();
    grid.query_into(&pos, Par::Seq, &mut nbrs).unwrap();
    let mass = vec![real::<S>(1000.0 * d.powi(S::DIM as i32)); pos.len()];
    let rho = vec![real::<S>(1000.0); pos.len()];
    let vel: Vec<S::Vector> = pos.iter().map(|&x| field(x)).collect();
    let sources = [SourceSet { pos: &pos, mass: &mass, density: &rho, neighbors: &nbrs }];
    let hood = Neighborhood { targets: &pos, sources: &sources, periodic: &periodic };
    let mid = if S::DIM == 3 { 4 + n * (4 + n * 4) } else { 4 + n * 4 };
    let mut out = [(0.0, 0.0); 2];
    for (k, i) in [mid, 0].into_iter().enumerate() {
        let plain = velocity_gradient_at(&kernel, &hood, i, vel[i], &[&vel], None);
        let l = gradient_correction_at(&kernel, &hood, i, 1e6);
        let corrected = velocity_gradient_at(&kernel, &hood, i, vel[i], &[&vel], l);
        out[k] = (shear_rate(&plain, S::DIM).to_f64(), shear_rate(&corrected, S::DIM).to_f64());
        let _ = corrected.entry(0, 0);
    }
    out
}

fn check_linear_fields<S: Space>() {
    let s = 3.0;
    let a = 2.0;
    let w = 5.0;
    let shear = |x: S::Vector| {
        let mut v = S::Vector::ZERO;
        v[0] = x[1] * real::<S>(s);
        v
    };
    let strain = |x: S::Vector| {
        let mut v = S::Vector::ZERO;
        v[0] = x[0] * real::<S>(a);
        v[1] = -x[1] * real::<S>(a);
        v
    };
    let rotation = |x: S::Vector| {
        let mut v = S::Vector::ZERO;
        v[0] = -x[1] * real::<S>(w);
        v[1] = x[0] * real::<S>(w);
        v
    };
    let tol = if S::Real::EPSILON.to_f64() > 1e-10 { 1e-4 } else { 1e-10 };
    for (name, r, exact) in [("shear", rates::<S>(shear), s), ("strain", rates::<S>(strain), 2.0 * a)] {
        // Corrected: exact everywhere (bulk and corner).
        assert!((r[0].1 - exact).abs() < tol * exact, "{name} bulk corrected {} vs {exact}", r[0].1);
        assert!((r[1].1 - exact).abs() < tol * exact, "{name} corner corrected {} vs {exact}", r[1].1);
        // Plain: within the lattice gradient consistency in the bulk, far off at a corner.
        assert!((r[0].0 - exact).abs() < 0.05 * exact, "{name} bulk plain {}", r[0].0);
        assert!((r[1].0 - exact).abs() > 0.1 * exact, "{name} corner plain {}", r[1].0);
    }
    let rot = rates::<S>(rotation);
    assert!(rot[0].0.abs() < 1e-9 && rot[0].1.abs() < 1e-9, "rigid rotation bulk {rot:?}");
    assert!(rot[1].1.abs() < 1e-8, "rigid rotation corner (corrected) {rot:?}");
}

#[test]
fn linear_fields_2d() {
    check_linear_fields::<D2<f64>>();
}

#[test]
fn linear_fields_3d() {
    check_linear_fields::<D3<f64>>();
}
