//! Verlet (skin) lists: a neighbor list built once with a widened radius and restricted to the
//! true radius at every step while no particle has moved far enough to leave it.

use sph_core::{Csr, Par, Periodicity, Real, Space, Vector};

use crate::NeighborError;
use crate::grid::{CHUNK, ChunkScratch, ChunkedList};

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
/// same slice twice for a set against itself). Only targets with pairs in `wide` are checked
/// for finite positions (the others get no neighbors whatever their position; a static source
/// set is checked once, when its grid is built): a source with a non-finite position is never
/// within the radius, so it is left out.
///
/// Cost: one pass over `wide` with no branch on the distance test (every source is written
/// and the cursor advances when it is kept, into an output sized for the wide list and then
/// cut). On `n` threads the targets are split into `n` parts of equal wide pairs, each
/// compacted into its own part of the output, and each part's kept pairs are then moved down
/// next to the previous part's (a copy of `(n - 1) / n` of the list, about a tenth of the
/// restriction's time). No allocation once the output has grown to the wide list's size.
///
/// Errors: [`NeighborError::NonFinitePosition`] (the lowest such target);
/// [`NeighborError::ListMismatch`] when `wide` has another number of targets than `targets`
/// or names a source index beyond `sources`.
///
/// ```
/// use sph_core::{Csr, D2, NeighborList, Par, Periodicity};
/// use sph_core::glam::DVec2;
/// use sph_neighbors::{CellGrid, ChunkedList, max_displacement, restrict_into};
/// let (radius, skin) = (1.0, 0.2);
/// let built = [DVec2::new(0.0, 0.0), DVec2::new(1.1, 0.0)];
/// let mut grid = CellGrid::<D2<f64>>::new(radius + skin, Periodicity::none())?;
/// grid.rebuild(&built)?;
/// let mut wide = ChunkedList::new();
/// grid.query_chunked_into(&built, Par::Seq, &mut wide)?;
/// // Both particles move 0.06 (< skin / 2) towards each other: the wide list still covers.
/// let now = [DVec2::new(0.06, 0.0), DVec2::new(1.04, 0.0)];
/// assert!(max_displacement::<D2<f64>>(&now, &built, &Periodicity::none()) < 0.5 * skin);
/// let mut exact = Csr::new();
/// restrict_into::<D2<f64>>(&wide, &now, &now, radius, &Periodicity::none(), Par::Seq, &mut exact)?;
/// assert_eq!(exact.neighbors(0), &[0, 1]);
/// # Ok::<(), sph_neighbors::NeighborError>(())
/// ```
pub fn restrict_into<S: Space>(
    wide: &ChunkedList,
    targets: &[S::Vector],
    sources: &[S::Vector],
    radius: S::Real,
    periodic: &Periodicity<S>,
    par: Par,
    out: &mut Csr,
) -> Result<(), NeighborError> {
    if wide.targets != targets.len() {
        return Err(NeighborError::ListMismatch { targets: targets.len(), listed: wide.targets });
    }
    let sets: Sets<'_, S> = Sets { targets, sources, r2: radius * radius };
    // The same difference as `Periodicity::displacement` (which is `x_i - x_j` without
    // periodic axes), with the test hoisted out of the pair loop.
    let status = if periodic.any() {
        sets.restrict(wide, |a, b| periodic.displacement(a, b), par, out)
    } else {
        sets.restrict(wide, |a, b| a - b, par, out)
    };
    if status.bad != usize::MAX {
        Err(NeighborError::NonFinitePosition { set: "target", index: status.bad })
    } else if !status.fits {
        Err(NeighborError::ListMismatch { targets: sources.len(), listed: wide.targets })
    } else {
        Ok(())
    }
}

/// The fewest wide pairs a thread is given: below that, waking a second thread costs more than
/// it saves (a wall's lists with the fluid are mostly empty targets).
const MIN_PAIRS_PER_PART: usize = 1 << 18;

/// The positions and radius of one restriction.
struct Sets<'a, S: Space> {
    targets: &'a [S::Vector],
    sources: &'a [S::Vector],
    r2: S::Real,
}

impl<S: Space> Sets<'_, S> {
    /// Whether source `j` is closer than the radius to `x` under `disp`; an index beyond the
    /// sources is not, and clears `fits`.
    #[inline]
    fn inside<D>(&self, x: S::Vector, j: u32, disp: &D, fits: &mut bool) -> bool
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector,
    {
        if let Some(&y) = self.sources.get(j as usize) {
            disp(x, y).length_squared() < self.r2
        } else {
            *fits = false;
            false
        }
    }

    /// Writes the kept sources of chunk `c` of `wide` into `out` from its start, without a
    /// branch on the test (each source is written, and the cursor advances when it is kept;
    /// a write past the end of `out` is dropped), and calls `count(at)` with the cursor after
    /// each target. Returns the number written. An index out of range clears `status.fits`; a
    /// target with wide pairs and a non-finite position lowers `status.bad` to its index.
    #[inline]
    fn compact<D>(
        &self,
        chunk: &ChunkScratch,
        c: usize,
        disp: &D,
        out: &mut [u32],
        status: &mut Status,
        mut count: impl FnMut(usize),
    ) -> usize
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector,
    {
        let mut at = 0;
        let mut rest = chunk.indices.as_slice();
        for (i, &n) in (c * CHUNK..).zip(&chunk.counts) {
            if n != 0 {
                let (mine, tail) = rest.split_at(n as usize);
                rest = tail;
                let x = self.targets[i];
                if !x.is_finite() {
                    status.bad = status.bad.min(i);
                }
                for &j in mine {
                    let keep = self.inside(x, j, disp, &mut status.fits);
                    if let Some(slot) = out.get_mut(at) {
                        *slot = j;
                    }
                    at += usize::from(keep);
                }
            }
            count(at);
        }
        at
    }

    /// Compacts chunks `chunks` of `wide` into the front of `out` (which holds at least their
    /// wide pairs) and writes each of their targets' end, relative to the front, into `ends`;
    /// returns the number kept and what was wrong. With `splits` > 0 (and at least twice
    /// [`MIN_PAIRS_PER_PART`] pairs in the range) the range is halved at its wide-pair
    /// midpoint, each half compacted on its own thread into its own part of `out`, and the
    /// right half's kept pairs moved down next to the left's (one copy of half the list,
    /// against a second pass over all of it).
    #[allow(clippy::too_many_arguments)]
    fn compact_range<D>(
        &self,
        wide: &ChunkedList,
        chunks: core::ops::Range<usize>,
        disp: &D,
        out: &mut [u32],
        ends: &mut [usize],
        par: Par,
        splits: u32,
    ) -> (usize, Status)
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
    {
        let pairs: usize = wide.chunks[chunks.clone()].iter().map(|c| c.indices.len()).sum();
        if splits == 0 || chunks.len() < 2 || pairs < 2 * MIN_PAIRS_PER_PART {
            let (mut at, mut t, mut status) = (0, 0, Status::default());
            for c in chunks {
                at += self.compact(&wide.chunks[c], c, disp, &mut out[at..], &mut status, |k| {
                    ends[t] = at + k;
                    t += 1;
                });
            }
            return (at, status);
        }
        let (mut mid, mut below) = (chunks.start, 0);
        while mid + 1 < chunks.end && 2 * (below + wide.chunks[mid].indices.len()) <= pairs {
            below += wide.chunks[mid].indices.len();
            mid += 1;
        }
        // At least one chunk to each side.
        let mid = mid.max(chunks.start + 1);
        let left: usize = wide.chunks[chunks.start..mid].iter().map(|c| c.indices.len()).sum();
        // Every chunk but the last is full, and `mid` is before the last.
        let (out_l, out_r) = out.split_at_mut(left);
        let (ends_l, ends_r) = ends.split_at_mut((mid - chunks.start) * CHUNK);
        let ((kl, a), (kr, b)) = par.join(
            || self.compact_range(wide, chunks.start..mid, disp, out_l, ends_l, par, splits - 1),
            || self.compact_range(wide, mid..chunks.end, disp, out_r, ends_r, par, splits - 1),
        );
        out.copy_within(left..left + kr, kl);
        for e in ends_r {
            *e += kl;
        }
        (kl + kr, Status { fits: a.fits && b.fits, bad: a.bad.min(b.bad) })
    }

    /// The restriction (see [`restrict_into`]) with the displacement `disp` (`out` is unusable
    /// when the status is not clean).
    fn restrict<D>(&self, wide: &ChunkedList, disp: D, par: Par, out: &mut Csr) -> Status
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
    {
        let (offsets, indices) = out.parts_mut();
        // Every entry but the first is written by the compaction.
        offsets.resize(wide.targets + 1, 0);
        offsets[0] = 0;
        // Sized for every wide pair (grown, not cleared, so the steady state rewrites only
        // what it keeps), then cut to the kept pairs. A growth reserves an eighth more, so that
        // the slightly longer wide list of a later build does not allocate again.
        let wide_pairs = wide.num_pairs();
        if indices.len() < wide_pairs {
            if indices.capacity() < wide_pairs {
                indices.reserve_exact(wide_pairs + wide_pairs / 8 - indices.len());
            }
            indices.resize(wide_pairs, 0);
        }
        let splits = par.num_threads().next_power_of_two().trailing_zeros();
        let (kept, status) =
            self.compact_range(wide, 0..wide.chunks.len(), &disp, indices, &mut offsets[1..], par, splits);
        indices.truncate(kept);
        status
    }
}

/// What a restriction found wrong: a source index out of range (`fits` false), the lowest
/// target with wide pairs and a non-finite position (`bad`, `usize::MAX` when none).
#[derive(Clone, Copy, Debug)]
struct Status {
    fits: bool,
    bad: usize,
}

impl Default for Status {
    fn default() -> Self {
        Self { fits: true, bad: usize::MAX }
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
