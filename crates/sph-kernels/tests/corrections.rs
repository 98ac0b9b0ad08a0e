//! Density and gradient corrections (physics.md §A.2, §B.1): MLS density equal to rho0 on a
//! uniform lattice in the bulk, at a flat free surface, at a corner and next to a wall; exact
//! linear fields and gradients there; fallbacks without NaN for isolated particles and pairs.

use sph_core::testing::tol;
use sph_core::{Csr, D2, D3, Periodicity, Real, Space, Vector, for_each_space, lattice, real};
use sph_kernels::{
    DEFAULT_MAX_GRADIENT_CONDITION, DensityMethod, Fallback, Kernel, MlsConfig, Neighborhood, SourceSet,
    WendlandC2, gradient_at, gradient_correction_at, mls_density_at, mls_density_into, mls_interpolate_at,
    shepard_density_at, summation_density_at,
};
use sph_neighbors::brute_force_into;

const RHO0: f64 = 1000.0;
const D: f64 = 0.01;
const N: usize = 10;

/// A uniform block of N^D particles, spacing D, split into a wall (the lowest three layers,
/// when `wall`) and a fluid set.
struct Block<S: Space> {
    fluid: Vec<S::Vector>,
    wall: Vec<S::Vector>,
}

impl<S: Space> Block<S> {
    fn new(wall: bool) -> Self {
        let all = lattice::cell_centred_lattice::<S>(S::Vector::ZERO, [N; 3], real::<S>(D));
        let cut = real::<S>(3.0 * D);
        let (w, f): (Vec<_>, Vec<_>) = all.into_iter().partition(|x| wall && x[1] < cut);
        Self { fluid: f, wall: w }
    }

    /// Index of the fluid particle nearest `c` (in units of D from the block's low corner).
    fn nearest(&self, c: [f64; 3]) -> usize {
        let target = S::Vector::from_components(c.map(|v| real::<S>(v * D)));
        let mut best = (0, f64::INFINITY);
        for (i, &x) in self.fluid.iter().enumerate() {
            let d = (x - target).length().to_f64();
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }
}

fn mass<S: Space>() -> f64 {
    RHO0 * D.powi(S::DIM as i32)
}

/// Runs `f` with a neighborhood of the fluid targets over fluid and wall sources.
fn with_hood<S: Space, R>(block: &Block<S>, f: impl FnOnce(&Neighborhood<'_, S>, &WendlandC2<S>) -> R) -> R {
    let kernel = WendlandC2::<S>::new(real::<S>(1.15 * D)).unwrap();
    let periodic = Periodicity::none();
    let mut ff = Csr::new();
    let mut fw = Csr::new();
    brute_force_into(&block.fluid, &block.fluid, kernel.support_radius(), &periodic, &mut ff).unwrap();
    brute_force_into(&block.wall, &block.fluid, kernel.support_radius(), &periodic, &mut fw).unwrap();
    let m = real::<S>(mass::<S>());
    let mf = vec![m; block.fluid.len()];
    let rf = vec![real::<S>(RHO0); block.fluid.len()];
    let mw = vec![m; block.wall.len()];
    let rw = vec![real::<S>(RHO0); block.wall.len()];
    let sources = [
        SourceSet { pos: &block.fluid, mass: &mf, density: &rf, neighbors: &ff },
        SourceSet { pos: &block.wall, mass: &mw, density: &rw, neighbors: &fw },
    ];
    let hood = Neighborhood { targets: &block.fluid, sources: &sources, periodic: &periodic };
    f(&hood, &kernel)
}

/// Bulk, flat free surface (top face centre), corner (top corner), in the block's units.
fn places<S: Space>() -> [(&'static str, [f64; 3]); 3] {
    let c = N as f64 / 2.0;
    let top = N as f64;
    let z = if S::DIM == 3 { c } else { 0.0 };
    let zc = if S::DIM == 3 { top } else { 0.0 };
    [("bulk", [c, c, z]), ("free surface", [c, top, z]), ("corner", [0.0, top, zc])]
}

fn linear_field<S: Space>(x: S::Vector) -> S::Real {
    let c = x.to_components();
    real::<S>(2.0) + real::<S>(3.0) * c[0] - real::<S>(5.0) * c[1] + real::<S>(7.0) * c[2]
}

fn linear_gradient<S: Space>() -> S::Vector {
    S::Vector::from_components([3.0, -5.0, if S::DIM == 3 { 7.0 } else { 0.0 }].map(real::<S>))
}

fn check_place<S: Space>(block: &Block<S>, name: &str, i: usize) {
    let t_rho = tol::<S>(1e-12, 2e-5);
    let t_lin = tol::<S>(1e-10, 1e-4);
    with_hood(block, |hood, kernel| {
        let cfg = MlsConfig::default();
        let (rho, method) = mls_density_at(kernel, hood, i, &cfg);
        assert_eq!(method, DensityMethod::Mls, "{name} {}", S::NAME);
        let err = (rho.unwrap().to_f64() - RHO0).abs() / RHO0;
        assert!(err < t_rho, "{name} {}: MLS density error {err:e}", S::NAME);

        let f_fluid: Vec<_> = block.fluid.iter().map(|&x| linear_field::<S>(x)).collect();
        let f_wall: Vec<_> = block.wall.iter().map(|&x| linear_field::<S>(x)).collect();
        let fields: [&[S::Real]; 2] = [&f_fluid, &f_wall];
        let exact = linear_field::<S>(block.fluid[i]);
        let interp = mls_interpolate_at(kernel, hood, i, &fields, &cfg).unwrap().unwrap();
        let e = (interp - exact).abs().to_f64() / exact.abs().to_f64();
        assert!(e < t_lin, "{name} {}: MLS interpolant error {e:e}", S::NAME);

        let l = gradient_correction_at(kernel, hood, i, DEFAULT_MAX_GRADIENT_CONDITION).unwrap();
        let g = gradient_at(kernel, hood, i, exact, &fields, Some(&l)).unwrap();
        let ge = (g - linear_gradient::<S>()).length().to_f64() / linear_gradient::<S>().length().to_f64();
        assert!(ge < t_lin, "{name} {}: corrected gradient error {ge:e}", S::NAME);
    });
}

fn mls_exact_on_uniform_lattice<S: Space>() {
    let block = Block::<S>::new(false);
    for (name, c) in places::<S>() {
        check_place(&block, name, block.nearest(c));
    }
    // Next to a wall: the first fluid layer above a three-layer wall, mid-block.
    let walled = Block::<S>::new(true);
    let c = N as f64 / 2.0;
    let i = walled.nearest([c, 3.5, if S::DIM == 3 { c } else { 0.0 }]);
    check_place(&walled, "next to wall", i);
}
for_each_space!(mls_exact_on_uniform_lattice);

/// The plain sum is biased: 0.822 of the bulk value at a flat 2D free surface, 0.675 at a 2D
/// corner, 0.827 at a flat 3D surface (physics.md §A.1); and the uncorrected gradient of a
/// linear field is off by the lattice gradient consistency.
fn plain_sum_bias<S: Space>(expected: &[(usize, f64)]) {
    let block = Block::<S>::new(false);
    let p = places::<S>();
    with_hood(&block, |hood, kernel| {
        let bulk = summation_density_at(kernel, hood, block.nearest(p[0].1)).to_f64();
        for &(place, ratio) in expected {
            let v = summation_density_at(kernel, hood, block.nearest(p[place].1)).to_f64();
            assert!((v / bulk - ratio).abs() < 1e-3, "{} {}: ratio {}", S::NAME, p[place].0, v / bulk);
        }
    });
}

#[test]
fn plain_summation_is_biased_at_free_surfaces() {
    plain_sum_bias::<D2<f64>>(&[(1, 0.822), (2, 0.675)]);
    plain_sum_bias::<D3<f64>>(&[(1, 0.827)]);
}

/// Isolated particles, pairs and collinear chains fall back to Shepard and keep finite values.
fn fallbacks<S: Space>() {
    let kernel = WendlandC2::<S>::new(real::<S>(1.15 * D)).unwrap();
    let periodic = Periodicity::none();
    let rho_prev = real::<S>(987.0);
    let m = real::<S>(mass::<S>());
    let chain = |n: usize| -> Vec<S::Vector> {
        (0..n)
            .map(|k| S::Vector::from_components([real::<S>(k as f64 * D), S::Real::ZERO, S::Real::ZERO]))
            .collect()
    };
    for (n, reason) in
        [(1, Fallback::TooFewNeighbors), (2, Fallback::TooFewNeighbors), (7, Fallback::Singular)]
    {
        let pos = chain(n);
        let mut nbrs = Csr::new();
        brute_force_into(&pos, &pos, kernel.support_radius(), &periodic, &mut nbrs).unwrap();
        let mass = vec![m; n];
        let rho = vec![rho_prev; n];
        let sources = [SourceSet { pos: &pos, mass: &mass, density: &rho, neighbors: &nbrs }];
        let hood = Neighborhood { targets: &pos, sources: &sources, periodic: &periodic };
        let mut out = rho.clone();
        let mut method = vec![DensityMethod::Mls; n];
        mls_density_into(&kernel, &hood, &MlsConfig::default(), sph_core::Par::Seq, &mut out, &mut method)
            .unwrap();
        for i in 0..n {
            let got = method[i];
            // A chain's moment matrix is exactly or numerically singular; near its ends a
            // particle sees fewer than D + 2 particles (itself included) at 2h = 2.3 d.
            let seen = i.min(2) + (n - 1 - i).min(2) + 1;
            let ok = match reason {
                Fallback::Singular if seen < S::DIM + 2 => {
                    got == DensityMethod::Shepard(Fallback::TooFewNeighbors)
                }
                Fallback::Singular => {
                    matches!(got, DensityMethod::Shepard(Fallback::Singular | Fallback::IllConditioned))
                }
                r => got == DensityMethod::Shepard(r),
            };
            assert!(ok, "{} chain of {n}, particle {i}: {got:?}", S::NAME);
            // Uniform previous density: Shepard returns it.
            let e = (out[i] - rho_prev).abs().to_f64() / rho_prev.to_f64();
            assert!(e < tol::<S>(1e-12, 1e-5), "chain of {n}: {}", out[i]);
            let shep = shepard_density_at(&kernel, &hood, i).unwrap();
            assert_eq!(shep, out[i]);
        }
        // No gradient correction for an isolated particle; the plain gradient stays finite.
        if n == 1 {
            assert!(gradient_correction_at(&kernel, &hood, 0, DEFAULT_MAX_GRADIENT_CONDITION).is_none());
            let f = [S::Real::ONE];
            let g = gradient_at(&kernel, &hood, 0, S::Real::ONE, &[&f], None).unwrap();
            assert_eq!(g, S::Vector::ZERO);
        }
    }
}
for_each_space!(fallbacks);

/// A target with no neighbor at all keeps its previous density.
#[test]
fn no_neighbor_keeps_previous_density() {
    type S = D2<f64>;
    let kernel = WendlandC2::<S>::new(0.01).unwrap();
    let periodic = Periodicity::none();
    let targets = [sph_core::glam::DVec2::ZERO];
    let src = [sph_core::glam::DVec2::new(1.0, 0.0)];
    let nbrs = Csr::from_lists(&[vec![]]);
    let sources = [SourceSet { pos: &src, mass: &[1.0], density: &[1000.0], neighbors: &nbrs }];
    let hood = Neighborhood { targets: &targets, sources: &sources, periodic: &periodic };
    let mut rho = [555.0];
    let mut method = [DensityMethod::Mls];
    mls_density_into(&kernel, &hood, &MlsConfig::default(), sph_core::Par::Seq, &mut rho, &mut method)
        .unwrap();
    assert_eq!(rho[0], 555.0);
    assert_eq!(method[0], DensityMethod::Unchanged);
}

/// Mismatched lengths are typed errors, not panics.
#[test]
fn length_mismatch_is_an_error() {
    type S = D3<f64>;
    let kernel = WendlandC2::<S>::new(0.01).unwrap();
    let periodic = Periodicity::none();
    let targets = [sph_core::glam::DVec3::ZERO, sph_core::glam::DVec3::X];
    let nbrs = Csr::from_lists(&[vec![0]]);
    let sources = [SourceSet { pos: &targets, mass: &[1.0, 1.0], density: &[1.0, 1.0], neighbors: &nbrs }];
    let hood = Neighborhood { targets: &targets, sources: &sources, periodic: &periodic };
    let mut rho = [0.0; 2];
    let err = sph_kernels::summation_density_into(&kernel, &hood, sph_core::Par::Seq, &mut rho).unwrap_err();
    assert!(err.to_string().contains("neighbor list targets"), "{err}");
}
