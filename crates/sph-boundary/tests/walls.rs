//! Wall sets and the Adami, Hu & Adams (2012) extrapolation.

use sph_boundary::sample::{Faces, box_walls};
use sph_boundary::{
    FluidView, GeometryError, Slip, WallMotion, WallSet, WallTreatment, adami_extrapolate_into,
};
use sph_core::glam::DVec2;
use sph_core::{Csr, D2, Par, Periodicity, lattice};
use sph_kernels::WendlandC4;
use sph_neighbors::CellGrid;

type S = D2<f64>;

#[test]
fn wall_set_settings() {
    let w = WallSet::<S>::new(vec![DVec2::ZERO]).unwrap();
    assert!(!w.is_moving());
    assert_eq!((w.treatment(), w.slip()), (WallTreatment::Adami2012, Slip::NoSlip));
    let w = w.with_velocity(DVec2::new(0.1, 0.0)).unwrap().with_slip(Slip::FreeSlip);
    assert!(w.is_moving());
    assert_eq!(w.velocity(), DVec2::new(0.1, 0.0));
    assert_eq!(WallSet::<S>::new(vec![]).unwrap_err(), GeometryError::Empty);
    assert_eq!(
        WallSet::<S>::new(vec![DVec2::ZERO]).unwrap().with_velocity(DVec2::new(f64::NAN, 0.0)).unwrap_err(),
        GeometryError::NonFiniteVelocity
    );
}

/// A fluid at hydrostatic pressure p = rho g (H - y) above a floor: Adami's extrapolation
/// continues the linear profile into the wall, p_w = rho g (H - y_w), to round-off in the
/// bulk of the floor (fluid density uniform, so the extrapolation is exact for linear p).
#[test]
fn adami_extrapolates_a_hydrostatic_profile_exactly() {
    let d = 0.01;
    let (rho, g, depth) = (1000.0, 9.81, 0.2);
    let fluid = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [20, 20, 1], d);
    let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.2, 0.2), d, 3, Faces::open_top::<S>()).unwrap();
    let kernel = WendlandC4::<S>::new(1.15 * d).unwrap();
    let mut grid = CellGrid::<S>::new(2.3 * d, Periodicity::none()).unwrap();
    grid.rebuild(&fluid).unwrap();
    let mut to_fluid = Csr::new();
    grid.query_into(&walls, Par::Seq, &mut to_fluid).unwrap();
    let pressure: Vec<f64> = fluid.iter().map(|x| rho * g * (depth - x.y)).collect();
    let density = vec![rho; fluid.len()];
    let vel: Vec<DVec2> = fluid.iter().map(|x| DVec2::new(x.y, 0.0)).collect();
    let periodic = Periodicity::none();
    let view = FluidView {
        pos: &fluid,
        vel: &vel,
        density: &density,
        pressure: &pressure,
        neighbors: &to_fluid,
        periodic: &periodic,
    };
    let motion =
        WallMotion { gravity: DVec2::new(0.0, -g), acceleration: DVec2::ZERO, velocity: DVec2::ZERO };
    let mut p_w = vec![0.0; walls.len()];
    let mut v_w = vec![DVec2::ZERO; walls.len()];
    adami_extrapolate_into(&kernel, &walls, &view, &motion, Par::Seq, &mut p_w, &mut v_w);
    let mut checked = 0;
    for (k, x) in walls.iter().enumerate() {
        // Floor particles away from the corners see a laterally symmetric fluid.
        if x.y < 0.0 && x.y > -0.02 && x.x > 0.03 && x.x < 0.17 {
            let exact = rho * g * (depth - x.y);
            assert!((p_w[k] - exact).abs() < 1e-9 * exact, "p_w {} vs {exact} at {x}", p_w[k]);
            // Shepard average of v = (y, 0) at the wall, mirrored: v_w = -v~ (no-slip).
            assert!(v_w[k].x < 0.0 && v_w[k].y.abs() < 1e-12);
            checked += 1;
        }
    }
    assert_eq!(checked, 28);
    // Above the fluid nothing contributes: zero pressure, wall velocity.
    let lone = [DVec2::new(0.1, 1.0)];
    let mut empty = Csr::new();
    grid.query_into(&lone, Par::Seq, &mut empty).unwrap();
    let view = FluidView { neighbors: &empty, ..view };
    let (mut p1, mut v1) = ([1.0], [DVec2::ONE]);
    adami_extrapolate_into(&kernel, &lone, &view, &motion, Par::Seq, &mut p1, &mut v1);
    assert_eq!((p1[0], v1[0]), (0.0, DVec2::ZERO));
}
