//! Nearest-neighbour spacing: the clumping diagnostic of physics.md §C.3.

use sph_core::{Csr, NeighborList, Par, Periodicity, Real, Space, Vector};
use sph_neighbors::CellGrid;

use crate::error::{PostError, positive};

/// The distance from every particle at `pos` (m) to its nearest other particle, m, searched
/// within `reach` (m, > 0; a particle with no other within it gets `f64::INFINITY`), by a
/// cell-grid neighbour search. Periodic axes of `periodic` count pairs across the boundary.
///
/// A tensile (pairing) instability shows as nearest distances well below the spacing d: the
/// stress test of physics.md §C.3 asks that no particle of a drop under ten times its surface
/// tension come within 0.5 d of another, and that the pair distribution have no peak below
/// 0.8 d ([`Crowding`] summarises both).
///
/// Errors: [`PostError::NotPositive`] (reach), [`PostError::NotFinite`] (a position),
/// [`PostError::Neighbors`].
pub fn nearest_distances<S: Space>(
    pos: &[S::Vector],
    reach: f64,
    periodic: &Periodicity<S>,
) -> Result<Vec<f64>, PostError> {
    positive("reach", reach)?;
    if let Some(index) = pos.iter().position(|x| !x.is_finite()) {
        return Err(PostError::NotFinite { what: "position", index });
    }
    let mut nearest = vec![f64::INFINITY; pos.len()];
    if pos.is_empty() {
        return Ok(nearest);
    }
    let mut grid = CellGrid::new(S::Real::from_f64(reach), *periodic)?;
    grid.rebuild(pos)?;
    let mut csr = Csr::default();
    grid.query_into(pos, Par::Rayon, &mut csr)?;
    for (i, nearest) in nearest.iter_mut().enumerate() {
        for &j in csr.neighbors(i) {
            if j as usize != i {
                let r = periodic.displacement(pos[i], pos[j as usize]).length().to_f64();
                if r < reach {
                    *nearest = nearest.min(r);
                }
            }
        }
    }
    Ok(nearest)
}

/// How close a particle set's particles come to each other, from their
/// [`nearest_distances`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crowding {
    /// The smallest pair distance, m (`f64::INFINITY` for fewer than two particles within
    /// the search's reach).
    pub smallest: f64,
    /// The fraction of particles whose nearest neighbour is closer than the `close` distance
    /// given to [`Crowding::new`], in [0, 1] (0 for an empty set).
    pub fraction_closer: f64,
}

impl Crowding {
    /// The smallest of `nearest` (m) and the fraction of them below `close` (m).
    pub fn new(nearest: &[f64], close: f64) -> Self {
        let smallest = nearest.iter().copied().fold(f64::INFINITY, f64::min);
        let closer = nearest.iter().filter(|&&r| r < close).count();
        let fraction_closer = if nearest.is_empty() { 0.0 } else { closer as f64 / nearest.len() as f64 };
        Self { smallest, fraction_closer }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::glam::DVec2;
    use sph_core::{D2, lattice};

    type S = D2<f64>;

    fn brute_force(pos: &[DVec2]) -> Vec<f64> {
        pos.iter()
            .enumerate()
            .map(|(i, a)| {
                pos.iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, b)| (*a - *b).length())
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn a_lattice_reads_its_spacing_and_a_moved_particle_its_new_gap() {
        let d = 1e-3;
        let mut pos = lattice::cell_centred_lattice::<S>(DVec2::ZERO, [6, 5, 1], d);
        let nearest = nearest_distances::<S>(&pos, 1.5 * d, &Periodicity::none()).unwrap();
        assert!(nearest.iter().all(|&r| (r - d).abs() < 1e-15), "{nearest:?}");
        // Particle 7 moves 0.4 d towards particle 8: both now have a neighbour 0.6 d away.
        pos[7].x += 0.4 * d;
        let nearest = nearest_distances::<S>(&pos, 1.5 * d, &Periodicity::none()).unwrap();
        assert!((nearest[7] - 0.6 * d).abs() < 1e-15 && (nearest[8] - 0.6 * d).abs() < 1e-15);
        let crowding = Crowding::new(&nearest, 0.8 * d);
        assert!((crowding.smallest - 0.6 * d).abs() < 1e-15);
        assert!((crowding.fraction_closer - 2.0 / 30.0).abs() < 1e-15);
    }

    #[test]
    fn the_grid_search_agrees_with_all_pairs_on_a_scattered_set() {
        // A deterministic scatter (a Weyl sequence) of 200 points in a 20 mm square.
        let pos: Vec<DVec2> = (0..200)
            .map(|k| {
                let k = k as f64;
                DVec2::new((k * 0.618_033_988_75).fract(), (k * 0.414_213_562_37).fract()) * 0.02
            })
            .collect();
        let exact = brute_force(&pos);
        // Within a reach beyond every nearest distance the two agree exactly.
        let reach = 1.01 * exact.iter().copied().fold(0.0, f64::max);
        let grid = nearest_distances::<S>(&pos, reach, &Periodicity::none()).unwrap();
        assert_eq!(grid, exact);
        // A shorter reach keeps the nearest distances within it and reports the rest as none.
        let short = nearest_distances::<S>(&pos, 1e-3, &Periodicity::none()).unwrap();
        for (s, e) in short.iter().zip(&exact) {
            assert_eq!(*s, if *e < 1e-3 { *e } else { f64::INFINITY });
        }
    }

    #[test]
    fn periodic_neighbours_count_across_the_boundary() {
        let periodic =
            Periodicity::<S>::new(DVec2::ZERO, DVec2::new(0.01, 0.01), [true, false, false]).unwrap();
        let pos = [DVec2::new(0.0002, 0.005), DVec2::new(0.0097, 0.005)];
        let nearest = nearest_distances::<S>(&pos, 0.002, &periodic).unwrap();
        assert!(nearest.iter().all(|&r| (r - 5e-4).abs() < 1e-15), "{nearest:?}");
        let open = nearest_distances::<S>(&pos, 0.002, &Periodicity::none()).unwrap();
        assert!(open.iter().all(|r| r.is_infinite()));
    }

    #[test]
    fn bad_input_is_refused_by_name() {
        let pos = [DVec2::ZERO, DVec2::new(f64::NAN, 0.0)];
        assert_eq!(
            nearest_distances::<S>(&pos, 1e-3, &Periodicity::none()),
            Err(PostError::NotFinite { what: "position", index: 1 })
        );
        assert_eq!(
            nearest_distances::<S>(&pos[..1], -1.0, &Periodicity::none()),
            Err(PostError::NotPositive { what: "reach", value: -1.0 })
        );
        assert_eq!(Crowding::new(&[], 1.0), Crowding { smallest: f64::INFINITY, fraction_closer: 0.0 });
    }
}
