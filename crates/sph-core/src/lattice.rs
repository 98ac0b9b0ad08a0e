//! Regular lattices: initial particle positions and reference configurations for tests.

use crate::{Real, Space, Vector};

/// Points of a square (2D) or cubic (3D) lattice with spacing `spacing` (m).
///
/// Point `(a, b, c)` sits at `origin + spacing * (a + 1/2, b + 1/2, c + 1/2)`, i.e. the lattice
/// fills the box `[origin, origin + counts * spacing]` with cell-centred particles, for
/// `a < counts[0]`, `b < counts[1]`, `c < counts[2]` (`counts[2]` is ignored in 2D). The x index
/// varies fastest.
pub fn cell_centred_lattice<S: Space>(
    origin: S::Vector,
    counts: [usize; 3],
    spacing: S::Real,
) -> Vec<S::Vector> {
    let nz = if S::DIM == 3 { counts[2] } else { 1 };
    let mut out = Vec::with_capacity(counts[0] * counts[1] * nz);
    let half = S::Real::HALF;
    for c in 0..nz {
        for b in 0..counts[1] {
            for a in 0..counts[0] {
                let idx = [
                    S::Real::from_usize(a) + half,
                    S::Real::from_usize(b) + half,
                    S::Real::from_usize(c) + half,
                ];
                out.push(origin + S::Vector::from_components(idx) * spacing);
            }
        }
    }
    out
}

/// Points of the lattice `spacing * (a, b, c)` for integer `a, b, c` in `-n..=n` on each axis,
/// i.e. a block of `(2n + 1)^D` points centred on the origin.
pub fn centred_block<S: Space>(n: usize, spacing: S::Real) -> Vec<S::Vector> {
    let n = n as i64;
    let range_z = if S::DIM == 3 { -n..=n } else { 0..=0 };
    let mut out = Vec::new();
    for c in range_z {
        for b in -n..=n {
            for a in -n..=n {
                let idx = [a as f64, b as f64, c as f64].map(S::Real::from_f64);
                out.push(S::Vector::from_components(idx) * spacing);
            }
        }
    }
    out
}
