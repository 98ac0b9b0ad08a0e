//! Droplets in contact with solid pieces and the pieces' projected areas (physics.md §A.7, the
//! paper's Fig. 9).

use sph_core::{Csr, NeighborList, Par, Periodicity, Real, Space, Vector};
use sph_neighbors::CellGrid;

use crate::droplets::Droplets;
use crate::error::{PostError, positive, same_len};
use crate::stats::convex_hull_area;

/// The droplets touching one solid piece.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PieceContact {
    /// n_d: how many distinct droplets touch the piece.
    pub droplets: usize,
    /// V_d: their summed volume, m^3 (m^2 in 2D); a droplet touching two pieces counts for both.
    pub volume: f64,
}

/// Per solid piece, the droplets in contact with it: a droplet touches a piece if any of its
/// particles lies within `reach` (m; physics.md: 2h) of any boundary particle of that piece.
///
/// `drops` labels the particles at `fluid` (m) (from [`droplets`](crate::droplets) on the same
/// positions); `solid` (m) are the pieces' boundary particles and `piece[k]` the piece of
/// `solid[k]`, below `pieces`.
///
/// Errors: [`PostError::LengthMismatch`] (labels or piece indices of the wrong length),
/// [`PostError::NotPositive`] (reach), [`PostError::PieceOutOfRange`], [`PostError::NotFinite`],
/// [`PostError::Neighbors`].
pub fn piece_contacts<S: Space>(
    drops: &Droplets,
    fluid: &[S::Vector],
    solid: &[S::Vector],
    piece: &[u32],
    pieces: usize,
    reach: f64,
    periodic: &Periodicity<S>,
) -> Result<Vec<PieceContact>, PostError> {
    same_len("droplet labels", drops.label.len(), fluid.len())?;
    same_len("piece indices", piece.len(), solid.len())?;
    positive("contact reach", reach)?;
    if let Some(index) = piece.iter().position(|&p| p as usize >= pieces) {
        return Err(PostError::PieceOutOfRange { index, piece: piece[index], pieces });
    }
    if let Some(index) = fluid.iter().position(|x| !x.is_finite()) {
        return Err(PostError::NotFinite { what: "position", index });
    }
    let mut out = vec![PieceContact::default(); pieces];
    if fluid.is_empty() || solid.is_empty() {
        return Ok(out);
    }
    let mut grid = CellGrid::new(S::Real::from_f64(reach), *periodic)?;
    grid.rebuild(solid)?;
    let mut csr = Csr::default();
    grid.query_into(fluid, Par::Rayon, &mut csr)?;
    let reach2 = S::Real::from_f64(reach * reach);
    // (piece, droplet) pairs in contact, each once.
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for (i, &x) in fluid.iter().enumerate() {
        for &j in csr.neighbors(i) {
            if periodic.displacement(x, solid[j as usize]).length_squared() < reach2 {
                pairs.push((piece[j as usize], drops.label[i]));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    for (p, d) in pairs {
        let c = &mut out[p as usize];
        c.droplets += 1;
        c.volume += drops.droplets.get(d as usize).map_or(0.0, |x| x.volume);
    }
    Ok(out)
}

/// A_proj per piece, m^2: the area of the convex hull of each piece's boundary particles
/// projected on the horizontal plane (the plane normal to axis `vertical`, 0..3), physics.md
/// §A.7 (exact for convex pieces; an over-estimate for concave ones).
///
/// Errors: [`PostError::LengthMismatch`], [`PostError::PieceOutOfRange`],
/// [`PostError::BadAxis`].
pub fn projected_areas<S: Space>(
    solid: &[S::Vector],
    piece: &[u32],
    pieces: usize,
    vertical: usize,
) -> Result<Vec<f64>, PostError> {
    same_len("piece indices", piece.len(), solid.len())?;
    if vertical >= 3 || S::DIM != 3 {
        return Err(PostError::BadAxis { axis: vertical, dim: S::DIM });
    }
    if let Some(index) = piece.iter().position(|&p| p as usize >= pieces) {
        return Err(PostError::PieceOutOfRange { index, piece: piece[index], pieces });
    }
    let (a, b) = match vertical {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let mut points: Vec<Vec<[f64; 2]>> = vec![Vec::new(); pieces];
    for (x, &p) in solid.iter().zip(piece) {
        let c = x.to_components();
        points[p as usize].push([c[a].to_f64(), c[b].to_f64()]);
    }
    Ok(points.iter().map(|p| convex_hull_area(p)).collect())
}
