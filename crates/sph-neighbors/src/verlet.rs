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
/// and the cursor advances when it is kept, into storage sized for the wide list). On `n >= 2`
/// threads the targets are split into two halves of equal wide pairs: the first half is
/// compacted backwards, so that its kept pairs end where the second half's begin, and the
/// second forwards, so the two meet without a copy and the list starts where the first half's
/// pairs do ([`Csr::parts_mut_at`]). With more threads each half is split again, and within a
/// half each part's kept pairs are moved next to its neighbour's (a copy of a quarter of the
/// list on four threads). No allocation once the storage has grown to the wide list's size.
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

    /// [`Sets::compact`] backwards: writes the kept sources of chunk `c` of `wide` into `out`
    /// so that they end at `out`'s end, targets and each target's sources in reverse order
    /// (so each target's sources end up ascending), and calls `start(at)` with the cursor
    /// after each target, its start, last target first. Returns the new start of the
    /// written pairs.
    #[inline]
    fn compact_back<D>(
        &self,
        chunk: &ChunkScratch,
        c: usize,
        disp: &D,
        out: &mut [u32],
        status: &mut Status,
        mut start: impl FnMut(usize),
    ) -> usize
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector,
    {
        let mut at = out.len();
        let mut rest = chunk.indices.as_slice();
        for k in (0..chunk.counts.len()).rev() {
            let n = chunk.counts[k] as usize;
            if n != 0 {
                let i = c * CHUNK + k;
                let (head, mine) = rest.split_at(rest.len() - n);
                rest = head;
                let x = self.targets[i];
                if !x.is_finite() {
                    status.bad = status.bad.min(i);
                }
                for &j in mine.iter().rev() {
                    let keep = self.inside(x, j, disp, &mut status.fits);
                    // `at` never falls below 0: `out` holds at least the chunk's wide pairs.
                    if let Some(slot) = out.get_mut(at.wrapping_sub(1)) {
                        *slot = j;
                    }
                    at -= usize::from(keep);
                }
            }
            start(at);
        }
        at
    }

    /// Where to halve `chunks` of `wide` for two threads: the chunk that halves their wide
    /// pairs (at least one chunk each side; every chunk but the last is full, and the split is
    /// before the last) and the wide pairs before it; `None` (one thread) when no `splits` are
    /// left, the range has one chunk, or it holds under twice [`MIN_PAIRS_PER_PART`] pairs.
    fn split(wide: &ChunkedList, chunks: &core::ops::Range<usize>, splits: u32) -> Option<(usize, usize)> {
        let pairs: usize = wide.chunks[chunks.clone()].iter().map(|c| c.indices.len()).sum();
        if splits == 0 || chunks.len() < 2 || pairs < 2 * MIN_PAIRS_PER_PART {
            return None;
        }
        let (mut mid, mut below) = (chunks.start, 0);
        while mid + 1 < chunks.end && 2 * (below + wide.chunks[mid].indices.len()) <= pairs {
            below += wide.chunks[mid].indices.len();
            mid += 1;
        }
        let mid = mid.max(chunks.start + 1);
        Some((mid, wide.chunks[chunks.start..mid].iter().map(|c| c.indices.len()).sum()))
    }

    /// Compacts chunks `chunks` of `wide` into the back of `out` (which holds at least their
    /// wide pairs) and writes each of their targets' start, relative to the front of `out`,
    /// into `starts`; returns the number kept and what was wrong. The mirror of
    /// [`Sets::compact_range`]: with `splits` > 0 the halves run on their own threads and the
    /// left half's kept pairs are moved up next to the right half's.
    #[allow(clippy::too_many_arguments)]
    fn compact_range_back<D>(
        &self,
        wide: &ChunkedList,
        chunks: core::ops::Range<usize>,
        disp: &D,
        out: &mut [u32],
        starts: &mut [usize],
        par: Par,
        splits: u32,
    ) -> (usize, Status)
    where
        D: Fn(S::Vector, S::Vector) -> S::Vector + Sync,
    {
        let Some((mid, left)) = Self::split(wide, &chunks, splits) else {
            let (mut at, mut t, mut status) = (out.len(), starts.len(), Status::default());
            for c in chunks.rev() {
                at = self.compact_back(&wide.chunks[c], c, disp, &mut out[..at], &mut status, |s| {
                    t -= 1;
                    starts[t] = s;
                });
            }
            return (out.len() - at, status);
        };
        let (out_l, out_r) = out.split_at_mut(left);
        let (starts_l, starts_r) = starts.split_at_mut((mid - chunks.start) * CHUNK);
        let ((kl, a), (kr, b)) = par.join(
            || self.compact_range_back(wide, chunks.start..mid, disp, out_l, starts_l, par, splits - 1),
            || self.compact_range_back(wide, mid..chunks.end, disp, out_r, starts_r, par, splits - 1),
        );
        // The left half's pairs sit at `left - kl..left`; they move up to end where the right
        // half's begin.
        let to = out.len() - kr - kl;
        out.copy_within(left - kl..left, to);
        for s in starts_l {
            *s += to - (left - kl);
        }
        for s in starts_r {
            *s += left;
        }
        (kl + kr, Status { fits: a.fits && b.fits, bad: a.bad.min(b.bad) })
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
        let Some((mid, left)) = Self::split(wide, &chunks, splits) else {
            let (mut at, mut t, mut status) = (0, 0, Status::default());
            for c in chunks {
                at += self.compact(&wide.chunks[c], c, disp, &mut out[at..], &mut status, |k| {
                    ends[t] = at + k;
                    t += 1;
                });
            }
            return (at, status);
        };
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
        let (offsets, indices) = out.parts_mut_at(0);
        // Every entry is written by the compaction.
        offsets.resize(wide.targets + 1, 0);
        // Storage for every wide pair (grown, never cleared or cut, so the steady state
        // rewrites only what it keeps). A growth reserves an eighth more, so that the slightly
        // longer wide list of a later build does not allocate again.
        let wide_pairs = wide.num_pairs();
        if indices.len() < wide_pairs {
            if indices.capacity() < wide_pairs {
                indices.reserve_exact(wide_pairs + wide_pairs / 8 - indices.len());
            }
            indices.resize(wide_pairs, 0);
        }
        let indices = &mut indices[..wide_pairs];
        let splits = par.num_threads().next_power_of_two().trailing_zeros();
        let all = 0..wide.chunks.len();
        let Some((mid, left)) = Self::split(wide, &all, splits) else {
            offsets[0] = 0;
            return self.compact_range(wide, all, &disp, indices, &mut offsets[1..], par, 0).1;
        };
        // The first half backwards, ending at the second half's start; the second forwards.
        let (out_l, out_r) = indices.split_at_mut(left);
        let (starts_l, rest) = offsets.split_at_mut(mid * CHUNK);
        let (boundary, ends_r) = rest.split_at_mut(1);
        let ((kl, a), (_, b)) = par.join(
            || {
                let (kl, a) = self.compact_range_back(wide, 0..mid, &disp, out_l, starts_l, par, splits - 1);
                // Relative to the list's first pair, at `left - kl`.
                for s in starts_l.iter_mut() {
                    *s -= left - kl;
                }
                (kl, a)
            },
            || self.compact_range(wide, mid..all.end, &disp, out_r, ends_r, par, splits - 1),
        );
        boundary[0] = kl;
        for e in ends_r {
            *e += kl;
        }
        let _ = out.parts_mut_at(left - kl);
        Status { fits: a.fits && b.fits, bad: a.bad.min(b.bad) }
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
