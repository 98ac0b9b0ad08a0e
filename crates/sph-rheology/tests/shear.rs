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

/// A matrix from rows (row-major), for the pair shear-rate tests.
fn matrix<S: Space>(rows: [[f64; 3]; 3]) -> S::Matrix {
    let mut m = S::Matrix::ZERO;
    for (a, row) in rows.iter().enumerate().take(S::DIM) {
        let mut e = [0.0; 3];
        e[a] = 1.0;
        let r: Vec<S::Real> = row.iter().map(|&x| S::Real::from_f64(x)).collect();
        let col = S::Vector::from_components([r[0], r[1], r[2]]);
        let unit = S::Vector::from_components(e.map(S::Real::from_f64));
        // outer(e_a, row) puts `row` into row a.
        m = m + S::Matrix::outer(unit, col);
    }
    m
}

fn vector<S: Space>(x: [f64; 3]) -> S::Vector {
    S::Vector::from_components(x.map(S::Real::from_f64))
}

fn check_pair_shear_rate<S: Space>() {
    use sph_rheology::{PAIR_RATE_MAX_RATIO, pair_shear_rate};
    let dim = S::DIM;
    // A linear field: v_ij = L x_ij, so the pair reads the field's own shear rate, for every
    // pair orientation (alpha = 1 to round-off).
    let l = matrix::<S>([[0.3, 2.0, -0.4], [0.7, -0.5, 0.2], [0.1, 0.9, 0.2]]);
    let rate = shear_rate(&l, dim).to_f64();
    for x in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.7, -0.7, 0.1], [2.0, 1.0, -1.0], [0.3, 0.2, 0.9]] {
        let x = vector::<S>(x) * S::Real::from_f64(1e-3);
        let got = pair_shear_rate(&l, &l, l * x, x, dim).to_f64();
        assert!((got / rate - 1.0).abs() < 1e-12, "{}: linear field {got} vs {rate}", S::NAME);
    }
    // A rigid rotation reads zero.
    let rot = matrix::<S>([[0.0, -4.0, 0.0], [4.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let x = vector::<S>([1e-3, 2e-3, 0.0]);
    assert_eq!(pair_shear_rate(&rot, &rot, rot * x, x, dim).to_f64(), 0.0);
    // A kink between the two particles: simple shear v = (u(y), 0) with du/dy = 0.1 1/s at
    // i and 4 1/s at j, and the pair's two-point difference of 1 1/s across its height. The
    // pair reads that face rate, |u_i - u_j| / |y_i - y_j|, whatever its orientation (the
    // mean gradient, 2.05 1/s, would not).
    let (s_i, s_j, face) = (0.1, 4.0, 1.0);
    let li = matrix::<S>([[0.0, s_i, 0.0], [0.0; 3], [0.0; 3]]);
    let lj = matrix::<S>([[0.0, s_j, 0.0], [0.0; 3], [0.0; 3]]);
    for x in [[0.0, -1.0, 0.0], [1.0, -1.0, 0.0], [-2.0, -1.0, 0.5], [0.5, 2.0, -1.0]] {
        let x = vector::<S>(x) * S::Real::from_f64(1e-3);
        let v = vector::<S>([face * x[1].to_f64(), 0.0, 0.0]);
        let got = pair_shear_rate(&li, &lj, v, x, dim).to_f64();
        assert!((got - face).abs() < 1e-5 * face, "{}: kink pair {got} vs {face}", S::NAME);
        // Symmetric in the pair.
        let back = pair_shear_rate(&lj, &li, -v, -x, dim).to_f64();
        assert_eq!(back.to_bits(), got.to_bits());
    }
    // Bounded by twice the mean gradient's rate, and finite for a pair along the streamlines
    // (the mean gradient predicts no velocity change there: the regulariser returns ~1).
    let mean = 0.5 * (s_i + s_j);
    let tol = if core::mem::size_of::<S::Real>() == 4 { 1e-6 } else { 1e-9 };
    let x = vector::<S>([0.0, 1e-3, 0.0]);
    let fast = vector::<S>([1.0, 0.0, 0.0]);
    let got = pair_shear_rate(&li, &lj, fast, x, dim).to_f64();
    assert!((got - PAIR_RATE_MAX_RATIO * mean).abs() < tol * mean, "{}: capped {got}", S::NAME);
    let along = vector::<S>([1e-3, 0.0, 0.0]);
    let got = pair_shear_rate(&li, &lj, vector::<S>([0.0; 3]), along, dim).to_f64();
    assert!(got.is_finite() && (got / mean - 1.0).abs() < tol, "{}: along the flow {got}", S::NAME);
    // At rest: zero.
    assert_eq!(pair_shear_rate(&S::Matrix::ZERO, &S::Matrix::ZERO, fast, x, dim).to_f64(), 0.0);
}

#[test]
fn the_pair_shear_rate_is_the_field_rate_for_linear_fields_and_the_face_rate_at_a_kink() {
    check_pair_shear_rate::<D2<f64>>();
    check_pair_shear_rate::<D3<f64>>();
    check_pair_shear_rate::<D2<f32>>();
}
