//! Verlet (skin) lists: a neighbor list built once with a widened radius and restricted to the
//! true radius at every step while no particle has moved far enough to leave it.

use sph_core::{Csr, Par, Periodicity, Real, Space, Vector};

use crate::NeighborError;
use crate::grid::{CHUNK, ChunkScratch, ChunkedList, check_positions, fill_segments};

/// Reused buffers of [`restrict_into`] (on more than one thread: one bit per wide pair and a
/// count per target, about 1/30 of the wide list's memory); keep one so that steady-state calls
/// do not allocate.
#[derive(Clone, Debug, Default)]
pub struct RestrictScratch {
    chunks: Vec<Kept>,
}

/// One chunk of targets on the parallel path: which of its wide pairs are kept (64 to a word,
/// in list order), how many per target and in all.
#[derive(Clone, Debug, Default)]
struct Kept {
    bits: Vec<u64>,
    counts: Vec<u32>,
    total: usize,
    fits: bool,
}

/// Writes into `out` the pairs of `wide` whose current distance is below `radius` (m, strict,
/// minimum image on periodic axes), keeping each target's ascending order.
///
/// The Verlet-list scheme (Verlet 1967; in SPH e.g. Dominguez et al. 2011, Int. J. Numer.
/// Meth. Fluids 67): build `wide` with [`crate::CellGrid::query_chunked_into`] on a grid of
/// radius `radius + skin` (skin >= 0, m) and remember the positions it was built with. While
/// every particle of both sets has moved less than `skin / 2` since (see
/// [`max_displacement`]), each pair now closer than `radius` was closer than `radius + skin`
/// then, so it is in `wide`, and the restriction is exactly the list a fresh query at `radius`
/// returns: the same pairs in the same order, bitwise. It tests about `((radius + skin) /
/// radius)^D` times the final pairs, against several times that for a cell query (whose
/// stencil covers a box, not a ball), and needs no per-list sort.
///
/// `targets` and `sources` are the current positions (m) of the sets `wide` was built for (the
/// same slice twice for a set against itself). Only the targets are checked for finite
/// positions (a static source set is checked once, when its grid is built): a source with a
/// non-finite position is never within the radius, so it is left out.
///
/// Errors: [`NeighborError::NonFinitePosition`] (a target); [`NeighborError::ListMismatch`]
/// when `wide` has another number of targets than `targets` or names a source index beyond
/// `sources`.
///
/// ```
/// use sph_core::{Csr, D2, NeighborList, Par, Periodicity};
/// use sph_core::glam::DVec2;
/// use sph_neighbors::{CellGrid, ChunkedList, RestrictScratch, max_displacement, restrict_into};
/// let (radius, skin) = (1.0, 0.2);
/// let built = [DVec2::new(0.0, 0.0), DVec2::new(1.1, 0.0)];
/// let mut grid = CellGrid::<D2<f64>>::new(radius + skin, Periodicity::none())?;
/// grid.rebuild(&built)?;
/// let mut wide = ChunkedList::new();
/// grid.query_chunked_into(&built, Par::Seq, &mut wide)?;
/// // Both particles move 0.06 (< skin / 2) towards each other: the wide list still covers.
/// let now = [DVec2::new(0.06, 0.0), DVec2::new(1.04, 0.0)];
/// assert!(max_displacement::<D2<f64>>(&now, &built, &Periodicity::none()) < 0.5 * skin);
/// let (mut exact, mut scratch) = (Csr::new(), RestrictScratch::default());
/// restrict_into::<D2<f64>>(&wide, &now, &now, radius, &Periodicity::none(), Par::Seq, &mut scratch, &mut exact)?;
/// assert_eq!(exact.neighbors(0), &[0, 1]);
/// # Ok::<(), sph_neighbors::NeighborError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn restrict_into<S: Space>(
    wide: &ChunkedList,
    targets: &[S::Vector],
    sources: &[S::Vector],
    radius: S::Real,
    periodic: &Periodicity<S>,
    par: Par,
    scratch: &mut RestrictScratch,
    out: &mut Csr,
) -> Result<(), NeighborError> {
    check_positions::<S>(targets, "target")?;
    if wide.targets != targets.len() {
        return Err(NeighborError::ListMismatch { targets: targets.len(), listed: wide.targets });
    }
    let sets: Sets<'_, S> = Sets { targets, sources, r2: radius * radius };
    // The same difference as `Periodicity::displacement` (which is `x_i - x_j` without
    // periodic axes), with the test hoisted out of the pair loop.
    let fits = if periodic.any() {
        sets.restrict(wide, |a, b| periodic.displacement(a, b), par, scratch, out)
    } else {
        sets.restrict(wide, |a, b| a - b, par, scratch, out)
    };
    if fits {
        Ok(())
    } else {
        Err(NeighborError::ListMismatch { targets: sources.len(), listed: wide.targets })
    }
}

/// The positions and radius of one restriction.
struct Sets<'a, S: Space> {
    targets: &'a [S::Vector],
    sources: &'a [S::Vector],
    r2: S::Real,
}

impl<S: Space> Sets<'_, S> {
    /// Calls `keep(j, kept)` for each wide pair (source `j`) of chunk `c` in order and
    /// `count(n)` with each target's number kept; false if a source index is out of range (not
    /// kept).
    #[inline]
    fn test<D>(
        &self,
        wide: &ChunkScratch,
        c: usize,
        disp: &D,
        mut keep: impl FnMut(u32, bool),
        mut count: impl FnMut(usize),
    ) -> bool
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector,
    {
        let mut fits = true;
        let mut at = 0;
        for (i, &n) in (c * CHUNK..).zip(&wide.counts) {
            let x = self.targets[i];
            let mut kept = 0;
            for &j in &wide.indices[at..at + n as usize] {
                let inside = if let Some(&y) = self.sources.get(j as usize) {
                    disp(x, y).length_squared() < self.r2
                } else {
                    fits = false;
                    false
                };
                keep(j, inside);
                kept += usize::from(inside);
            }
            at += n as usize;
            count(kept);
        }
        fits
    }

    /// The restriction (see [`restrict_into`]) with the displacement `disp`; false if the
    /// wide list names a source beyond `sources` (`out` is then unusable).
    fn restrict<D>(
        &self,
        wide: &ChunkedList,
        disp: D,
        par: Par,
        scratch: &mut RestrictScratch,
        out: &mut Csr,
    ) -> bool
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
    {
        let (offsets, indices) = out.parts_mut();
        offsets.clear();
        offsets.push(0);
        if par.num_threads() == 1 {
            // Straight into the output, one chunk after the other.
            indices.clear();
            let mut fits = true;
            for (c, chunk) in wide.chunks.iter().enumerate() {
                let keep = |j, inside| {
                    if inside {
                        indices.push(j);
                    }
                };
                fits &= self.test(chunk, c, &disp, keep, |n| offsets.push(offsets[offsets.len() - 1] + n));
            }
            return fits;
        }
        // Pass 1 (parallel): the distance test of every wide pair, as bits, and the counts.
        let nchunks = wide.chunks.len();
        scratch.chunks.resize_with(nchunks, Kept::default);
        let kept = &mut scratch.chunks[..nchunks];
        par.for_each_mut_grained(kept, 1, |c, out| {
            out.bits.clear();
            out.counts.clear();
            out.total = 0;
            let (mut word, mut k) = (0u64, 0usize);
            let (bits, counts, total) = (&mut out.bits, &mut out.counts, &mut out.total);
            out.fits = self.test(
                &wide.chunks[c],
                c,
                &disp,
                |_, keep| {
                    word |= u64::from(keep) << (k % 64);
                    k += 1;
                    if k % 64 == 0 {
                        bits.push(word);
                        word = 0;
                    }
                },
                |n| {
                    counts.push(n as u32);
                    *total += n;
                },
            );
            if k % 64 != 0 {
                out.bits.push(word);
            }
        });
        let kept = &scratch.chunks[..nchunks];
        if kept.iter().any(|k| !k.fits) {
            return false;
        }
        // Offsets (serial, one add per target), then pass 2 (parallel): the kept indices,
        // written straight into each chunk's part of the output.
        for k in kept {
            for &n in &k.counts {
                offsets.push(offsets[offsets.len() - 1] + n as usize);
            }
        }
        indices.resize(offsets[offsets.len() - 1], 0);
        fill_segments(par, indices, 0..nchunks, &|c| kept[c].total, &|c, out| {
            let listed = &wide.chunks[c].indices;
            let mut at = 0;
            for (w, &bits) in kept[c].bits.iter().enumerate() {
                let mut bits = bits;
                while bits != 0 {
                    out[at] = listed[64 * w + bits.trailing_zeros() as usize];
                    at += 1;
                    bits &= bits - 1;
                }
            }
        });
        true
    }
}

/// The largest distance (m, minimum image on periodic axes) between `now[i]` and `then[i]`:
/// how far the particles have moved since a Verlet list was built (see [`restrict_into`]).
///
/// Infinite when the slices differ in length or a position is not finite, so that a caller
/// comparing it with half the skin rebuilds.
pub fn max_displacement<S: Space>(
    now: &[S::Vector],
    then: &[S::Vector],
    periodic: &Periodicity<S>,
) -> S::Real {
    if now.len() != then.len() {
        return S::Real::INFINITY;
    }
    let mut m2 = S::Real::ZERO;
    for (&a, &b) in now.iter().zip(then) {
        let d2 = periodic.displacement(a, b).length_squared();
        if !d2.is_finite() {
            return S::Real::INFINITY;
        }
        m2 = m2.max(d2);
    }
    m2.sqrt()
}
