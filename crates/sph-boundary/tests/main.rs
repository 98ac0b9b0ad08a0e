//! Tests of wall sampling: particle counts, no wall particle inside the fluid, spacing, the
//! kernel support covered (a fluid particle at a wall sees the bulk lattice sum), errors;
//! the curved shapes; wall sets and the Adami extrapolation.

mod bed;
mod mesh;
mod shapes;
mod walls;

use sph_boundary::GeometryError;
use sph_boundary::sample::{Faces, box_walls, layers_for_support};
use sph_core::{
    Csr, D2, D3, NeighborList, Par, Periodicity, Real, Space, Vector, for_each_space, lattice, real,
};
use sph_kernels::{Kernel, WendlandC2, lattice_sums};
use sph_neighbors::CellGrid;

#[test]
fn layers_cover_the_support() {
    assert_eq!(layers_for_support(2.3e-3, 1e-3).unwrap(), 3);
    assert_eq!(layers_for_support(3.0e-3, 1e-3).unwrap(), 3);
    assert_eq!(layers_for_support(3.0001e-3, 1e-3).unwrap(), 4);
    assert_eq!(layers_for_support(1e-9, 1.0).unwrap(), 1);
    assert_eq!(layers_for_support(1.0, 0.0).unwrap_err(), GeometryError::SpacingNotPositive { spacing: 0.0 });
    assert!(matches!(layers_for_support(f64::NAN, 1.0), Err(GeometryError::SupportNotPositive { .. })));
}

/// Counts: (n + 2L)^D - n^D for a closed box; an open top removes the columns above it.
fn counts<S: Space>() {
    let d = 0.01;
    let n = 7usize;
    let l = 3usize;
    let lo = S::Vector::ZERO;
    let hi = S::Vector::splat(real::<S>(n as f64 * d));
    let closed = box_walls::<S>(lo, hi, real::<S>(d), l, Faces::all()).unwrap();
    let full = (n + 2 * l).pow(S::DIM as u32);
    assert_eq!(closed.len(), full - n.pow(S::DIM as u32), "{}", S::NAME);
    let open = box_walls::<S>(lo, hi, real::<S>(d), l, Faces::open_top::<S>()).unwrap();
    // Everything at or above the top face is gone: l layers of the (n + 2l)^(D-1) cross-section.
    assert_eq!(open.len(), closed.len() - l * (n + 2 * l).pow(S::DIM as u32 - 1), "{}", S::NAME);
    let top = real::<S>(n as f64 * d);
    assert!(open.iter().all(|x| x[S::DIM - 1] < top));
    // No wall particle inside the box, and all on the fluid lattice's continuation.
    for x in &closed {
        let inside = (0..S::DIM).all(|k| x[k] > S::Real::ZERO && x[k] < top);
        assert!(!inside);
        for k in 0..S::DIM {
            let cells = x[k].to_f64() / d - 0.5;
            assert!((cells - cells.round()).abs() < 1e-4, "off lattice: {x:?}");
        }
    }
}
for_each_space!(counts);

/// A fluid particle in the corner of a walled box sees the bulk lattice sum: the wall fills
/// its kernel support completely.
fn support_is_covered<S: Space>() {
    let d = 0.01;
    let n = 6;
    let kernel = WendlandC2::<S>::new(real::<S>(1.15 * d)).unwrap();
    let l = layers_for_support(kernel.support_radius().to_f64(), d).unwrap();
    let lo = S::Vector::ZERO;
    let hi = S::Vector::splat(real::<S>(n as f64 * d));
    let wall = box_walls::<S>(lo, hi, real::<S>(d), l, Faces::all()).unwrap();
    let fluid = lattice::cell_centred_lattice::<S>(lo, [n; 3], real::<S>(d));
    let mut all = fluid.clone();
    all.extend_from_slice(&wall);
    let mut grid = CellGrid::<S>::new(kernel.support_radius(), Periodicity::none()).unwrap();
    grid.rebuild(&all).unwrap();
    let mut list = Csr::new();
    grid.query_into(&fluid, Par::Seq, &mut list).unwrap();
    let volume = real::<S>(d).powi(S::DIM as i32);
    let bulk = lattice_sums::<S, _>(&kernel, real::<S>(d)).density_sum.to_f64();
    for i in 0..fluid.len() {
        let sum: f64 = list
            .neighbors(i)
            .iter()
            .map(|&j| (volume * kernel.w((fluid[i] - all[j as usize]).length())).to_f64())
            .sum();
        assert!(
            (sum - bulk).abs() < sph_core::testing::tol::<S>(1e-12, 1e-5),
            "{} particle {i}: {sum} vs {bulk}",
            S::NAME
        );
    }
}
for_each_space!(support_is_covered);

#[test]
fn bad_boxes_are_named() {
    type S = D2<f64>;
    let lo = sph_core::glam::DVec2::ZERO;
    let hi = sph_core::glam::DVec2::new(0.1, 0.1);
    assert!(matches!(
        box_walls::<S>(lo, hi, 0.0, 3, Faces::all()),
        Err(GeometryError::SpacingNotPositive { .. })
    ));
    assert_eq!(box_walls::<S>(lo, hi, 0.01, 0, Faces::all()), Err(GeometryError::NoLayers));
    let flat = sph_core::glam::DVec2::new(0.1, 0.0);
    assert!(matches!(
        box_walls::<S>(lo, flat, 0.01, 3, Faces::all()),
        Err(GeometryError::ExtentNotPositive { axis: 1, .. })
    ));
    let odd = sph_core::glam::DVec2::new(0.105, 0.1);
    assert!(matches!(
        box_walls::<S>(lo, odd, 0.01, 3, Faces::all()),
        Err(GeometryError::ExtentNotMultipleOfSpacing { axis: 0, .. })
    ));
    let huge = sph_core::glam::DVec3::splat(1.0);
    assert!(matches!(
        box_walls::<D3<f64>>(sph_core::glam::DVec3::ZERO, huge, 1e-4, 3, Faces::all()),
        Err(GeometryError::TooManyParticles { .. })
    ));
}
