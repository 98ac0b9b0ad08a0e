//! Wall particles for planes, spheres, cylinders and cones, in layers deep enough to cover
//! the kernel support (use [`layers_for_support`](crate::sample::layers_for_support)).
//!
//! Every sampler places particles at depths `(l + 1/2) d`, `l = 0..layers`, behind the
//! surface (on the side away from the fluid), so the surface itself sits half a spacing in
//! front of the first layer, as for [`box_walls`](crate::sample::box_walls) and a fluid lattice
//! touching it. Within a layer particles are about `d` apart. In 2D the curved shapes are
//! their cross-sections through the axis: a sphere becomes a circle, a cylinder and a cone two
//! straight walls.

use sph_core::{Real, Space, Vector};

use crate::GeometryError;
use crate::sample::MAX_PARTICLES;

/// Which side of a closed or tubular surface the fluid is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FluidSide {
    /// Fluid inside (a pipe, a funnel, a container): layers go outwards.
    Inside,
    /// Fluid outside (a coke particle, a rod): layers go inwards.
    Outside,
}

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add_scaled(a: V3, b: V3, s: f64) -> V3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn normalized(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

fn to3<S: Space>(v: S::Vector) -> V3 {
    let c = v.to_components();
    [c[0].to_f64(), c[1].to_f64(), c[2].to_f64()]
}
fn from3<S: Space>(v: V3) -> S::Vector {
    S::Vector::from_components([S::Real::from_f64(v[0]), S::Real::from_f64(v[1]), S::Real::from_f64(v[2])])
}

fn check_spacing(spacing: f64, layers: usize) -> Result<(), GeometryError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(GeometryError::SpacingNotPositive { spacing });
    }
    if layers == 0 {
        return Err(GeometryError::NoLayers);
    }
    Ok(())
}

fn check_length(what: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeometryError::LengthNotPositive { what, value })
    }
}

fn unit<S: Space>(what: &'static str, v: S::Vector) -> Result<V3, GeometryError> {
    let a = to3::<S>(v);
    let l = dot(a, a).sqrt();
    if l.is_finite() && l > 0.0 { Ok(normalized(a)) } else { Err(GeometryError::BadDirection { what }) }
}

fn check_count(count: f64) -> Result<(), GeometryError> {
    if count > MAX_PARTICLES as f64 {
        Err(GeometryError::TooManyParticles { count, limit: MAX_PARTICLES })
    } else {
        Ok(())
    }
}

/// Two unit vectors completing `n` (unit) to an orthonormal basis (3D).
fn orthonormal_pair(n: V3) -> (V3, V3) {
    let helper = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let t1 = normalized(cross(n, helper));
    (t1, cross(n, t1))
}

/// Number of samples of a length `extent` at spacing `d` (at least one).
fn count(extent: f64, d: f64) -> usize {
    ((extent / d).round() as usize).max(1)
}

/// A flat wall through `centre` with unit-free `normal` pointing into the fluid.
///
/// In 2D a segment of length `2 half_extent[0]`; in 3D a square patch `2 half_extent[0]` by
/// `2 half_extent[1]` (m) along two directions perpendicular to the normal. Layers go along
/// `-normal`. Errors name the bad spacing, extent or normal.
pub fn plane<S: Space>(
    centre: S::Vector,
    normal: S::Vector,
    half_extent: [f64; 2],
    spacing: f64,
    layers: usize,
) -> Result<Vec<S::Vector>, GeometryError> {
    check_spacing(spacing, layers)?;
    let n = unit::<S>("normal", normal)?;
    let (t1, t2) = if S::DIM == 2 { ([-n[1], n[0], 0.0], [0.0; 3]) } else { orthonormal_pair(n) };
    let c = to3::<S>(centre);
    check_length("half extent", half_extent[0])?;
    let n1 = count(2.0 * half_extent[0], spacing);
    let n2 = if S::DIM == 2 {
        1
    } else {
        check_length("half extent", half_extent[1])?;
        count(2.0 * half_extent[1], spacing)
    };
    check_count((n1 * n2 * layers) as f64)?;
    let mut out = Vec::with_capacity(n1 * n2 * layers);
    for l in 0..layers {
        let depth = -(l as f64 + 0.5) * spacing;
        for a in 0..n1 {
            let u = (a as f64 + 0.5) * spacing - 0.5 * n1 as f64 * spacing;
            for b in 0..n2 {
                let v =
                    if S::DIM == 2 { 0.0 } else { (b as f64 + 0.5) * spacing - 0.5 * n2 as f64 * spacing };
                out.push(from3::<S>(add_scaled(add_scaled(add_scaled(c, n, depth), t1, u), t2, v)));
            }
        }
    }
    Ok(out)
}

/// Points about `d` apart on a circle (2D) or sphere (3D) of radius `r` about `c`
/// (Fibonacci lattice on the sphere, area d^2 per point).
fn shell<S: Space>(c: V3, r: f64, d: f64, out: &mut Vec<S::Vector>) {
    if S::DIM == 2 {
        let n = count(2.0 * core::f64::consts::PI * r, d);
        for k in 0..n {
            let phi = 2.0 * core::f64::consts::PI * (k as f64 + 0.5) / n as f64;
            out.push(from3::<S>([c[0] + r * phi.cos(), c[1] + r * phi.sin(), 0.0]));
        }
    } else {
        let n = count(4.0 * core::f64::consts::PI * r * r, d * d);
        let golden = core::f64::consts::PI * (3.0 - 5f64.sqrt());
        for k in 0..n {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            out.push(from3::<S>([c[0] + r * rho * phi.cos(), c[1] + r * rho * phi.sin(), c[2] + r * z]));
        }
    }
}

/// A sphere (3D) or circle (2D) of radius `radius` (m) about `centre`, fluid on `side`.
///
/// Layer `l` is a shell of radius `radius -/+ (l + 1/2) d`; with the fluid outside, shells that
/// would have a non-positive radius are dropped (a small solid is filled to its centre).
pub fn sphere<S: Space>(
    centre: S::Vector,
    radius: f64,
    side: FluidSide,
    spacing: f64,
    layers: usize,
) -> Result<Vec<S::Vector>, GeometryError> {
    check_spacing(spacing, layers)?;
    check_length("radius", radius)?;
    let c = to3::<S>(centre);
    let outer = radius + layers as f64 * spacing;
    let estimate = if S::DIM == 2 { 2.0 * outer / spacing } else { 4.0 * (outer / spacing).powi(2) };
    check_count(estimate * layers as f64 * core::f64::consts::PI)?;
    let mut out = Vec::new();
    for l in 0..layers {
        let offset = (l as f64 + 0.5) * spacing;
        let r = match side {
            FluidSide::Inside => radius + offset,
            FluidSide::Outside => radius - offset,
        };
        if r > 0.25 * spacing {
            shell::<S>(c, r, spacing, &mut out);
        } else if r > -0.5 * spacing {
            out.push(centre);
        }
    }
    Ok(out)
}

/// A cone frustum (3D) about the axis from `base` along `axis` (any length; unit-free) over a
/// length `length` (m), with radius `radius_base` at `base` and `radius_top` at the far end
/// (m, >= 0, not both zero), fluid on `side`. A funnel is a cone with the fluid inside; equal
/// radii give a cylinder. In 2D the cross-section: two straight walls.
///
/// Layers are offset along the surface normal, so the wall thickness is `layers d` whatever the
/// cone angle.
pub fn cone<S: Space>(
    base: S::Vector,
    axis: S::Vector,
    length: f64,
    radii: [f64; 2],
    side: FluidSide,
    spacing: f64,
    layers: usize,
) -> Result<Vec<S::Vector>, GeometryError> {
    check_spacing(spacing, layers)?;
    check_length("length", length)?;
    let [r0, r1] = radii;
    for r in radii {
        if !(r.is_finite() && r >= 0.0) {
            return Err(GeometryError::LengthNotPositive { what: "radius", value: r });
        }
    }
    check_length("largest radius", r0.max(r1))?;
    let a = unit::<S>("axis", axis)?;
    let (e1, e2) = if S::DIM == 2 { ([-a[1], a[0], 0.0], [0.0; 3]) } else { orthonormal_pair(a) };
    let b = to3::<S>(base);
    // Meridional plane: radial coordinate rho, axial s. Slant direction and outward normal.
    let slope = (r1 - r0) / length;
    let slant = length * (1.0 + slope * slope).sqrt();
    let tangent = [slope / (1.0 + slope * slope).sqrt(), 1.0 / (1.0 + slope * slope).sqrt()];
    let outward = [tangent[1], -tangent[0]];
    let sign = match side {
        FluidSide::Inside => 1.0,
        FluidSide::Outside => -1.0,
    };
    let n_slant = count(slant, spacing);
    let rmax = r0.max(r1) + layers as f64 * spacing;
    let per_ring = if S::DIM == 2 { 2.0 } else { 2.0 * core::f64::consts::PI * rmax / spacing };
    check_count(per_ring * (n_slant * layers) as f64)?;
    let mut out = Vec::new();
    for l in 0..layers {
        let offset = sign * (l as f64 + 0.5) * spacing;
        for k in 0..n_slant {
            let t = (k as f64 + 0.5) * slant / n_slant as f64;
            let rho = r0 + tangent[0] * t + outward[0] * offset;
            let s = tangent[1] * t + outward[1] * offset;
            if rho < 0.25 * spacing {
                continue;
            }
            let centre = add_scaled(b, a, s);
            if S::DIM == 2 {
                out.push(from3::<S>(add_scaled(centre, e1, rho)));
                out.push(from3::<S>(add_scaled(centre, e1, -rho)));
            } else {
                let n = count(2.0 * core::f64::consts::PI * rho, spacing);
                for m in 0..n {
                    let phi = 2.0 * core::f64::consts::PI * (m as f64 + 0.5 * (k % 2) as f64) / n as f64;
                    let dir = add_scaled(add_scaled([0.0; 3], e1, phi.cos()), e2, phi.sin());
                    out.push(from3::<S>(add_scaled(centre, dir, rho)));
                }
            }
        }
    }
    Ok(out)
}

/// A cylinder of radius `radius` and length `length` (m) about the axis from `base` along
/// `axis`, fluid on `side`: a [`cone`] with equal radii.
pub fn cylinder<S: Space>(
    base: S::Vector,
    axis: S::Vector,
    length: f64,
    radius: f64,
    side: FluidSide,
    spacing: f64,
    layers: usize,
) -> Result<Vec<S::Vector>, GeometryError> {
    check_length("radius", radius)?;
    cone::<S>(base, axis, length, [radius, radius], side, spacing, layers)
}

/// Signed distance (m) from `x` to the surface of the sphere, positive on the fluid side;
/// for tests and for checking that fluid stays out of a solid.
pub fn sphere_signed_distance<S: Space>(
    x: S::Vector,
    centre: S::Vector,
    radius: f64,
    side: FluidSide,
) -> f64 {
    let r = dot(sub(to3::<S>(x), to3::<S>(centre)), sub(to3::<S>(x), to3::<S>(centre))).sqrt();
    match side {
        FluidSide::Inside => radius - r,
        FluidSide::Outside => r - radius,
    }
}
