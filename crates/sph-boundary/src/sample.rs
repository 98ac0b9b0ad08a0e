//! Sampling wall geometry into particle positions.

use sph_core::{Real, Space, Vector};

use crate::GeometryError;

/// Most particles one sampling call creates (guards against a mistyped spacing).
pub const MAX_PARTICLES: usize = 200_000_000;

/// Wall layers needed so that wall particles fill the kernel support behind a wall:
/// `ceil(support_radius / spacing)` (physics.md §A.3: >= 2h of wall; 3 layers for
/// 2h = 2.3 d at the paper's h/d = 1.15).
///
/// `support_radius` (2h, m) and `spacing` (d, m) must be finite and positive.
pub fn layers_for_support(support_radius: f64, spacing: f64) -> Result<usize, GeometryError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(GeometryError::SpacingNotPositive { spacing });
    }
    if !(support_radius.is_finite() && support_radius > 0.0) {
        return Err(GeometryError::SupportNotPositive { radius: support_radius });
    }
    // A relative slack keeps 2h = 3 d (to round-off) at 3 layers, not 4.
    Ok(((support_radius / spacing) * (1.0 - 1e-9)).ceil().max(1.0) as usize)
}

/// Which faces of a box carry a wall: `closed[axis][0]` is the low face, `[axis][1]` the high
/// face. Axes beyond the dimension are ignored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Faces {
    /// `closed[axis][side]`.
    pub closed: [[bool; 2]; 3],
}

impl Faces {
    /// Every face closed.
    pub fn all() -> Self {
        Self { closed: [[true; 2]; 3] }
    }

    /// Every face closed except the top: the high face of the last axis (y in 2D, z in 3D),
    /// the axis gravity acts along.
    pub fn open_top<S: Space>() -> Self {
        let mut f = Self::all();
        f.closed[S::DIM - 1][1] = false;
        f
    }
}

/// Wall particles around the box `[lo, hi]` (m): `layers` layers at spacing `spacing` (m)
/// outside every closed face, edges and corners included.
///
/// The wall lattice continues the cell-centred fluid lattice of the box
/// ([`sph_core::lattice::cell_centred_lattice`] with origin `lo`): wall particles sit at
/// `lo + (i + 1/2) d` with `i < 0` or `i >= n` on some axis, so a fluid particle next to a wall
/// sees the same spacing across it. A wall particle is kept when every axis on which it lies
/// outside the box belongs to a closed face (an open top leaves no wall above the box).
/// `hi - lo` must be a positive whole number of spacings on every axis (within 1e-6 of one).
pub fn box_walls<S: Space>(
    lo: S::Vector,
    hi: S::Vector,
    spacing: S::Real,
    layers: usize,
    faces: Faces,
) -> Result<Vec<S::Vector>, GeometryError> {
    let d = spacing.to_f64();
    if !(d.is_finite() && d > 0.0) {
        return Err(GeometryError::SpacingNotPositive { spacing: d });
    }
    if layers == 0 {
        return Err(GeometryError::NoLayers);
    }
    let mut n = [1i64; 3];
    for axis in 0..S::DIM {
        let extent = (hi[axis] - lo[axis]).to_f64();
        if !(extent.is_finite() && extent > 0.0) {
            return Err(GeometryError::ExtentNotPositive { axis, extent });
        }
        let cells = extent / d;
        if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) || cells.round() < 1.0 {
            return Err(GeometryError::ExtentNotMultipleOfSpacing { axis, extent, spacing: d });
        }
        n[axis] = cells.round() as i64;
    }
    let l = layers as i64;
    let total: f64 = (0..S::DIM).map(|k| (n[k] + 2 * l) as f64).product();
    if total > MAX_PARTICLES as f64 {
        return Err(GeometryError::TooManyParticles { count: total, limit: MAX_PARTICLES });
    }
    let range = |k: usize| if k < S::DIM { -l..n[k] + l } else { 0..1 };
    let mut out = Vec::new();
    for c in range(2) {
        for b in range(1) {
            for a in range(0) {
                let idx = [a, b, c];
                let mut outside = false;
                let mut allowed = true;
                for k in 0..S::DIM {
                    let side = if idx[k] < 0 {
                        0
                    } else if idx[k] >= n[k] {
                        1
                    } else {
                        continue;
                    };
                    outside = true;
                    allowed &= faces.closed[k][side];
                }
                if outside && allowed {
                    let offs = idx.map(|i| S::Real::from_f64((i as f64 + 0.5) * d));
                    out.push(lo + S::Vector::from_components(offs));
                }
            }
        }
    }
    Ok(out)
}
