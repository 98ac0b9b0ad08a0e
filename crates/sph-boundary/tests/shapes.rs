//! Planes, spheres, cylinders and cones: every particle lies in the layer band behind the
//! surface, the band is `layers d` deep, and neighbours within a layer are about `d` apart.

use sph_boundary::GeometryError;
use sph_boundary::shapes::{FluidSide, cone, cylinder, plane, sphere, sphere_signed_distance};
use sph_core::glam::{DVec2, DVec3};
use sph_core::{D2, D3};

const D: f64 = 0.001;
const LAYERS: usize = 3;

/// Every depth (distance behind the surface, m) lies in the layer band (l + 1/2) d.
fn assert_band(depths: impl Iterator<Item = f64>) {
    let mut n = 0;
    for depth in depths {
        n += 1;
        let l = depth / D - 0.5;
        assert!(l > -1e-9 && l < (LAYERS - 1) as f64 + 1e-9, "depth {depth}");
        assert!((l - l.round()).abs() < 1e-6, "depth {depth} not on a layer");
    }
    assert!(n > 0);
}

/// Nearest-neighbour distances (within the point set) lie in [0.5 d, 1.5 d].
fn assert_spacing(points: &[DVec3]) {
    for (i, p) in points.iter().enumerate() {
        let nearest = points
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, q)| (*p - *q).length())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest > 0.5 * D && nearest < 1.5 * D, "nearest {nearest} at {p}");
    }
}

#[test]
fn plane_layers_lie_behind_the_surface() {
    let n = DVec3::new(0.0, 0.0, 1.0);
    let pts = plane::<D3<f64>>(DVec3::ZERO, n, [0.005, 0.004], D, LAYERS).unwrap();
    assert_eq!(pts.len(), 10 * 8 * LAYERS);
    assert_band(pts.iter().map(|p| -p.dot(n)));
    assert_spacing(&pts);
    let tilted = DVec2::new(1.0, 1.0);
    let pts2 = plane::<D2<f64>>(DVec2::ZERO, tilted, [0.005, 0.0], D, LAYERS).unwrap();
    assert_eq!(pts2.len(), 10 * LAYERS);
    assert_band(pts2.iter().map(|p| -p.dot(tilted.normalize())));
}

#[test]
fn sphere_shells_cover_the_support() {
    let c = DVec3::new(0.01, 0.0, 0.0);
    let r = 0.005;
    let pts = sphere::<D3<f64>>(c, r, FluidSide::Outside, D, LAYERS).unwrap();
    assert_band(pts.iter().map(|p| -sphere_signed_distance::<D3<f64>>(*p, c, r, FluidSide::Outside)));
    assert_spacing(&pts);
    // Shell of radius 4.5 mm holds about 4 pi r^2 / d^2 = 254 particles.
    let outer = pts.iter().filter(|p| ((**p - c).length() - 0.0045).abs() < 1e-9).count();
    assert!((outer as f64 - 254.0).abs() <= 1.0, "{outer}");
    let disc = sphere::<D2<f64>>(DVec2::ZERO, r, FluidSide::Inside, D, LAYERS).unwrap();
    assert_band(disc.iter().map(|p| p.length() - r));
}

#[test]
fn cylinder_and_cone_walls_are_layers_deep() {
    let axis = DVec3::new(0.0, 0.0, 1.0);
    let r = 0.004;
    let pts = cylinder::<D3<f64>>(DVec3::ZERO, axis, 0.006, r, FluidSide::Inside, D, LAYERS).unwrap();
    assert_band(pts.iter().map(|p| DVec2::new(p.x, p.y).length() - r));
    assert!(pts.iter().all(|p| p.z > 0.0 && p.z < 0.006));
    assert_spacing(&pts);
    // A funnel: radius 8 mm at the top (z = 6 mm) narrowing to 2 mm at the base.
    let (r0, r1, len) = (0.002, 0.008, 0.006);
    let funnel = cone::<D3<f64>>(DVec3::ZERO, axis, len, [r0, r1], FluidSide::Inside, D, LAYERS).unwrap();
    let slope = (r1 - r0) / len;
    let depth =
        |p: &DVec3| (DVec2::new(p.x, p.y).length() - (r0 + slope * p.z)) / (1.0 + slope * slope).sqrt();
    assert_band(funnel.iter().map(depth));
    let section =
        cone::<D2<f64>>(DVec2::ZERO, DVec2::Y, len, [r0, r1], FluidSide::Inside, D, LAYERS).unwrap();
    assert!(section.iter().all(|p| p.x.abs() > r0));
}

#[test]
fn bad_shapes_are_named() {
    assert_eq!(
        sphere::<D3<f64>>(DVec3::ZERO, -1.0, FluidSide::Outside, D, 3).unwrap_err(),
        GeometryError::LengthNotPositive { what: "radius", value: -1.0 }
    );
    assert_eq!(
        plane::<D3<f64>>(DVec3::ZERO, DVec3::ZERO, [1e-3, 1e-3], D, 3).unwrap_err(),
        GeometryError::BadDirection { what: "normal" }
    );
    assert_eq!(
        cylinder::<D3<f64>>(DVec3::ZERO, DVec3::Z, 1e-2, 1e-3, FluidSide::Inside, 0.0, 3).unwrap_err(),
        GeometryError::SpacingNotPositive { spacing: 0.0 }
    );
    assert_eq!(
        cone::<D3<f64>>(DVec3::ZERO, DVec3::Z, 1e-2, [1e-3, 1e-3], FluidSide::Inside, D, 0).unwrap_err(),
        GeometryError::NoLayers
    );
}
