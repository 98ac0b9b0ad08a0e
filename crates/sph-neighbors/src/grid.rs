//! [`CellGrid`]: a uniform grid of cells over a source particle set.

use sph_core::{Csr, Par, Periodicity, Real, Space, Vector};

use crate::NeighborError;

/// Targets per chunk of the parallel build.
pub(crate) const CHUNK: usize = 1024;

/// One chunk's neighbor indices and per-target counts, reused from build to build.
#[derive(Clone, Debug, Default)]
pub(crate) struct ChunkScratch {
    pub(crate) indices: Vec<u32>,
    pub(crate) counts: Vec<u32>,
}

/// Concatenates the chunks' lists into the CSR arrays: offsets serially (one add per target),
/// the indices in parallel (each half of the chunks copied into its own part of `indices`).
/// `indices` is resized, not cleared, so a list of similar size reuses its memory untouched.
pub(crate) fn copy_chunks(
    par: Par,
    chunks: &[ChunkScratch],
    offsets: &mut Vec<usize>,
    indices: &mut Vec<u32>,
) {
    for chunk in chunks {
        for &n in &chunk.counts {
            offsets.push(offsets[offsets.len() - 1] + n as usize);
        }
    }
    indices.resize(offsets[offsets.len() - 1], 0);
    fill_segments(par, indices, 0..chunks.len(), &|c| chunks[c].indices.len(), &|c, out| {
        out.copy_from_slice(&chunks[c].indices);
    });
}

/// Splits `out` into consecutive segments of `len(c)` entries for `c` in `range` and calls
/// `fill(c, segment)` on each, halving the range between rayon tasks (no allocation).
pub(crate) fn fill_segments<L, F>(
    par: Par,
    out: &mut [u32],
    range: core::ops::Range<usize>,
    len: &L,
    fill: &F,
) where
    L: Fn(usize) -> usize + Sync,
    F: Fn(usize, &mut [u32]) + Sync,
{
    if range.len() <= 4 || par.num_threads() == 1 {
        let mut at = 0;
        for c in range {
            let n = len(c);
            fill(c, &mut out[at..at + n]);
            at += n;
        }
        return;
    }
    let mid = range.start + range.len() / 2;
    let left: usize = (range.start..mid).map(len).sum();
    let (a, b) = out.split_at_mut(left);
    par.join(
        || fill_segments(par, a, range.start..mid, len, fill),
        || fill_segments(par, b, mid..range.end, len, fill),
    );
}

/// A neighbor list kept as the parallel build's chunks: targets `CHUNK k..CHUNK (k + 1)` in
/// chunk `k` (1,024 targets to a chunk), each with its own index array and per-target counts,
/// neighbors ascending. Filled by [`CellGrid::query_chunked_into`] and read by
/// [`crate::restrict_into`]; [`ChunkedList::to_csr`] concatenates it.
#[derive(Clone, Debug, Default)]
pub struct ChunkedList {
    pub(crate) chunks: Vec<ChunkScratch>,
    pub(crate) targets: usize,
    /// Fill cursors of [`ChunkedList::transpose_into`] (one per target of the output, within
    /// its chunk).
    cursor: Vec<u32>,
}

impl ChunkedList {
    /// An empty list with zero targets.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of target particles.
    pub fn num_targets(&self) -> usize {
        self.targets
    }

    /// Total number of (target, source) pairs.
    pub fn num_pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.indices.len()).sum()
    }

    /// The same list as one CSR (reusing `out`'s buffers).
    pub fn to_csr(&self, out: &mut Csr) {
        let (offsets, indices) = out.parts_mut();
        offsets.clear();
        offsets.push(0);
        copy_chunks(Par::Seq, &self.chunks, offsets, indices);
    }

    /// Writes the transpose of this list into `out`: for each of `num_sources` sources `j`,
    /// the targets `i` that list `j`, ascending (as [`Csr::transpose_into`], reusing `out`'s
    /// allocations). Indices at or above `num_sources` are skipped.
    pub fn transpose_into(&self, num_sources: usize, out: &mut ChunkedList) {
        let nchunks = num_sources.div_ceil(CHUNK);
        out.chunks.resize_with(nchunks, ChunkScratch::default);
        out.chunks.truncate(nchunks);
        out.targets = num_sources;
        for (c, chunk) in out.chunks.iter_mut().enumerate() {
            chunk.counts.clear();
            chunk.counts.resize(CHUNK.min(num_sources - c * CHUNK), 0);
        }
        for &j in self.chunks.iter().flat_map(|c| &c.indices) {
            let j = j as usize;
            if j < num_sources {
                out.chunks[j / CHUNK].counts[j % CHUNK] += 1;
            }
        }
        out.cursor.clear();
        out.cursor.resize(num_sources, 0);
        for (c, chunk) in out.chunks.iter_mut().enumerate() {
            let mut at = 0;
            for (k, &n) in chunk.counts.iter().enumerate() {
                out.cursor[c * CHUNK + k] = at as u32;
                at += n as usize;
            }
            chunk.indices.clear();
            chunk.indices.resize(at, 0);
        }
        let mut i = 0u32;
        for chunk in &self.chunks {
            let mut at = 0;
            for &n in &chunk.counts {
                for &j in &chunk.indices[at..at + n as usize] {
                    let j = j as usize;
                    if j < num_sources {
                        out.chunks[j / CHUNK].indices[out.cursor[j] as usize] = i;
                        out.cursor[j] += 1;
                    }
                }
                at += n as usize;
                i += 1;
            }
        }
    }

    /// Bytes held by the chunks' allocations.
    pub fn allocated_bytes(&self) -> usize {
        self.chunks.iter().map(|c| (c.indices.capacity() + c.counts.capacity()) * size_of::<u32>()).sum()
    }
}

/// A uniform-grid cell list over one source particle set.
///
/// Cells are at least as wide as the search radius on every axis, so the neighbors of a point
/// lie in the 3^D cells around it. Build with [`CellGrid::rebuild`] (a counting sort of the
/// sources by cell, into reused buffers), then fill CSR neighbor lists with
/// [`CellGrid::query_into`] for any set of targets: the sources themselves (each target lists
/// itself) or another set (fluid targets against a wall grid; a static wall is binned once).
///
/// Neighbor order is ascending source index, so results do not depend on the cell layout, the
/// thread count or [`Par`]. A neighbor is a source at distance `r < radius` (strict), with the
/// minimum-image distance on periodic axes.
///
/// ```
/// use sph_core::{Csr, D2, NeighborList, Par, Periodicity};
/// use sph_neighbors::CellGrid;
/// use sph_core::glam::DVec2;
/// let pos = [DVec2::new(0.0, 0.0), DVec2::new(0.5, 0.0), DVec2::new(3.0, 0.0)];
/// let mut grid = CellGrid::<D2<f64>>::new(1.0, Periodicity::none())?;
/// grid.rebuild(&pos)?;
/// let mut list = Csr::new();
/// grid.query_into(&pos, Par::Seq, &mut list)?;
/// assert_eq!(list.neighbors(0), &[0, 1]);
/// assert_eq!(list.neighbors(2), &[2]);
/// # Ok::<(), sph_neighbors::NeighborError>(())
/// ```
#[derive(Clone, Debug)]
pub struct CellGrid<S: Space> {
    radius: S::Real,
    radius2: S::Real,
    periodic: Periodicity<S>,
    origin: S::Vector,
    inv_cell: S::Vector,
    dims: [usize; 3],
    /// Cells to visit either side of a point's own, per axis: ceil(radius / cell width), 1 or 2.
    reach: [i64; 3],
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
    sorted_pos: Vec<S::Vector>,
    chunks: ChunkedList,
    num_sources: usize,
}

/// Cell coordinates to visit along one axis: up to five distinct values.
#[derive(Clone, Copy)]
struct AxisCells {
    c: [usize; 5],
    n: usize,
}

impl<S: Space> CellGrid<S> {
    /// A grid for search radius `radius` (m, finite and > 0; the kernel support radius, 2h) with
    /// the given periodic axes, each at least `2 * radius` long.
    pub fn new(radius: S::Real, periodic: Periodicity<S>) -> Result<Self, NeighborError> {
        if !(radius.is_finite() && radius > S::Real::ZERO) {
            return Err(NeighborError::RadiusNotPositive { radius: radius.to_f64() });
        }
        for axis in 0..S::DIM {
            if periodic.is_periodic(axis) && periodic.length()[axis] < radius * S::Real::TWO {
                return Err(NeighborError::PeriodicBoxTooSmall {
                    axis,
                    length: periodic.length()[axis].to_f64(),
                    radius: radius.to_f64(),
                });
            }
        }
        Ok(Self {
            radius,
            radius2: radius * radius,
            periodic,
            origin: S::Vector::ZERO,
            inv_cell: S::Vector::splat(radius.recip()),
            dims: [1; 3],
            reach: [1; 3],
            cell_start: vec![0, 0],
            sorted: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
            sorted_pos: Vec::new(),
            chunks: ChunkedList::default(),
            num_sources: 0,
        })
    }

    /// Search radius, m.
    pub fn radius(&self) -> S::Real {
        self.radius
    }

    /// The periodic axes.
    pub fn periodicity(&self) -> &Periodicity<S> {
        &self.periodic
    }

    /// Number of cells along each axis (1 on unused axes).
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Number of sources at the last rebuild.
    pub fn num_sources(&self) -> usize {
        self.num_sources
    }

    /// Bins `sources` (positions, m) into cells. Reuses the grid's buffers.
    pub fn rebuild(&mut self, sources: &[S::Vector]) -> Result<(), NeighborError> {
        check_positions::<S>(sources, "source")?;
        let n = sources.len();
        self.layout(sources);
        let ncells = self.dims.iter().product::<usize>();
        let mut cell_of = core::mem::take(&mut self.cell_of);
        cell_of.clear();
        cell_of.extend(sources.iter().map(|&x| self.cell_index(x) as u32));
        self.cell_of = cell_of;
        // Counting sort, stable in source index.
        self.cell_start.clear();
        self.cell_start.resize(ncells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_start[..ncells]);
        self.sorted.clear();
        self.sorted.resize(n, 0);
        for (j, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cursor[c as usize];
            self.sorted[*slot as usize] = j as u32;
            *slot += 1;
        }
        self.sorted_pos.clear();
        self.sorted_pos.extend(self.sorted.iter().map(|&j| sources[j as usize]));
        self.num_sources = n;
        Ok(())
    }

    /// The sources in cell order: `cell_order()[k]` is the source placed `k`-th by a sort on
    /// cell index (x fastest), ties in index order. Applying it as a permutation
    /// ([`sph_core::Particles::permute`]) stores neighbors close together in memory.
    pub fn cell_order(&self) -> &[u32] {
        &self.sorted
    }

    /// Fills `out` with the neighbors, among the sources of the last [`CellGrid::rebuild`], of
    /// every target (positions, m).
    ///
    /// The grid keeps its own cell-ordered copy of the source positions, so the answer is for
    /// the positions it was rebuilt with: rebuild after the sources move. Reuses `out`'s
    /// buffers and the grid's scratch, so repeated queries of similar size do not allocate.
    pub fn query_into(
        &mut self,
        targets: &[S::Vector],
        par: Par,
        out: &mut Csr,
    ) -> Result<(), NeighborError> {
        check_positions::<S>(targets, "target")?;
        let (offsets, indices) = out.parts_mut();
        offsets.clear();
        offsets.push(0);
        if par.num_threads() == 1 {
            indices.clear();
            for &x in targets {
                let start = indices.len();
                self.visit(x, |j| indices.push(j));
                indices[start..].sort_unstable();
                offsets.push(indices.len());
            }
            return Ok(());
        }
        let mut chunks = core::mem::take(&mut self.chunks);
        self.query_chunks(targets, par, &mut chunks);
        copy_chunks(par, &chunks.chunks, offsets, indices);
        self.chunks = chunks;
        Ok(())
    }

    /// [`CellGrid::query_into`] into a [`ChunkedList`]: the same neighbors, left in the
    /// build's chunks of targets instead of being concatenated into one array (no copy, and
    /// no second buffer of the list's size). A Verlet list ([`crate::restrict_into`]) is kept
    /// this way.
    pub fn query_chunked_into(
        &self,
        targets: &[S::Vector],
        par: Par,
        out: &mut ChunkedList,
    ) -> Result<(), NeighborError> {
        check_positions::<S>(targets, "target")?;
        self.query_chunks(targets, par, out);
        Ok(())
    }

    /// Fills `out` chunk by chunk, the chunks in parallel.
    fn query_chunks(&self, targets: &[S::Vector], par: Par, out: &mut ChunkedList) {
        let nchunks = targets.len().div_ceil(CHUNK);
        out.chunks.resize_with(nchunks, ChunkScratch::default);
        out.chunks.truncate(nchunks);
        out.targets = targets.len();
        par.for_each_mut_grained(&mut out.chunks, 1, |c, chunk| {
            chunk.indices.clear();
            chunk.counts.clear();
            for &x in &targets[c * CHUNK..((c + 1) * CHUNK).min(targets.len())] {
                let start = chunk.indices.len();
                self.visit(x, |j| chunk.indices.push(j));
                chunk.indices[start..].sort_unstable();
                chunk.counts.push((chunk.indices.len() - start) as u32);
            }
        });
    }

    /// Chooses origin, cell sizes and cell counts for `sources`.
    fn layout(&mut self, sources: &[S::Vector]) {
        let mut lo = S::Vector::splat(S::Real::ZERO);
        let mut hi = lo;
        if let Some(&first) = sources.first() {
            lo = first;
            hi = first;
            for &x in sources {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        // Keep the cell count near the particle count even for sparse sets: widen cells until
        // the grid has at most about 4 cells per source.
        let cap = 4 * sources.len() + 4096;
        // Cells half the radius wide (a 5^D stencil scans about 0.58 of the 3^D stencil's
        // volume at full width), widened for sparse sets.
        let mut scale = S::Real::HALF;
        loop {
            let width = self.radius * scale;
            let mut total = 1usize;
            for k in 0..3 {
                if k >= S::DIM {
                    self.dims[k] = 1;
                    continue;
                }
                let (origin, dims, cell) = if self.periodic.is_periodic(k) {
                    let l = self.periodic.length()[k];
                    let dims = ((l / width).floor().to_f64() as usize).max(1);
                    (self.periodic.origin()[k], dims, l / S::Real::from_usize(dims))
                } else {
                    let span = ((hi[k] - lo[k]) / width).floor().to_f64();
                    let dims = if span < 1e15 { span as usize + 1 } else { usize::MAX / 8 };
                    (lo[k], dims, width)
                };
                self.origin[k] = origin;
                self.inv_cell[k] = cell.recip();
                self.dims[k] = dims;
                // Slack so that a radius of exactly two cells (to round-off) reaches two.
                self.reach[k] = ((self.radius / cell).to_f64() * (1.0 - 1e-9)).ceil().clamp(1.0, 2.0) as i64;
                total = total.saturating_mul(dims);
            }
            if total <= cap {
                break;
            }
            scale *= S::Real::from_f64(1.5);
        }
    }

    /// Integer cell coordinate of `x` along axis `k`, unclamped.
    #[inline]
    fn coord(&self, x: S::Vector, k: usize) -> i64 {
        ((x[k] - self.origin[k]) * self.inv_cell[k]).floor().to_f64() as i64
    }

    #[inline]
    fn cell_index(&self, x: S::Vector) -> usize {
        let x = self.periodic.wrap(x);
        let mut idx = 0usize;
        for k in (0..S::DIM).rev() {
            let c = self.coord(x, k).clamp(0, self.dims[k] as i64 - 1) as usize;
            idx = idx * self.dims[k] + c;
        }
        idx
    }

    #[inline]
    fn axis_cells(&self, x: S::Vector, k: usize) -> AxisCells {
        let mut out = AxisCells { c: [0; 5], n: 0 };
        if k >= S::DIM {
            out.n = 1;
            return out;
        }
        let d = self.dims[k] as i64;
        let periodic = self.periodic.is_periodic(k);
        let c = if periodic { self.coord(x, k).clamp(0, d - 1) } else { self.coord(x, k) };
        let reach = self.reach[k];
        for off in -reach..=reach {
            let mut v = c + off;
            if periodic {
                v = v.rem_euclid(d);
            } else if v < 0 || v >= d {
                continue;
            }
            let v = v as usize;
            if !out.c[..out.n].contains(&v) {
                out.c[out.n] = v;
                out.n += 1;
            }
        }
        out
    }

    /// Calls `f(j)` for every source within the radius of `x`.
    #[inline]
    fn visit(&self, x: S::Vector, mut f: impl FnMut(u32)) {
        let xw = self.periodic.wrap(x);
        let ax = [self.axis_cells(xw, 0), self.axis_cells(xw, 1), self.axis_cells(xw, 2)];
        for &cz in &ax[2].c[..ax[2].n] {
            for &cy in &ax[1].c[..ax[1].n] {
                let row = (cz * self.dims[1] + cy) * self.dims[0];
                let xs = &ax[0].c[..ax[0].n];
                if xs.is_empty() {
                    continue;
                }
                // Consecutive x cells are contiguous in the cell order: one range for the row.
                let consecutive = xs.windows(2).all(|w| w[1] == w[0] + 1);
                let mut scan = |first: usize, last: usize| {
                    let range =
                        self.cell_start[row + first] as usize..self.cell_start[row + last + 1] as usize;
                    for (&j, &y) in self.sorted[range.clone()].iter().zip(&self.sorted_pos[range]) {
                        if self.periodic.displacement(x, y).length_squared() < self.radius2 {
                            f(j);
                        }
                    }
                };
                if consecutive {
                    scan(xs[0], xs[xs.len() - 1]);
                } else {
                    for &cx in xs {
                        scan(cx, cx);
                    }
                }
            }
        }
    }
}

pub(crate) fn check_positions<S: Space>(pos: &[S::Vector], set: &'static str) -> Result<(), NeighborError> {
    let limit = u32::MAX as usize;
    if pos.len() > limit {
        return Err(NeighborError::TooManyParticles { count: pos.len(), limit });
    }
    match pos.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(NeighborError::NonFinitePosition { set, index }),
        None => Ok(()),
    }
}

/// Reference O(N M) neighbor search: the same output as [`CellGrid::query_into`], for tests
/// and very small sets.
pub fn brute_force_into<S: Space>(
    sources: &[S::Vector],
    targets: &[S::Vector],
    radius: S::Real,
    periodic: &Periodicity<S>,
    out: &mut Csr,
) -> Result<(), NeighborError> {
    if !(radius.is_finite() && radius > S::Real::ZERO) {
        return Err(NeighborError::RadiusNotPositive { radius: radius.to_f64() });
    }
    check_positions::<S>(sources, "source")?;
    check_positions::<S>(targets, "target")?;
    let r2 = radius * radius;
    let (offsets, indices) = out.parts_mut();
    offsets.clear();
    indices.clear();
    offsets.push(0);
    for &x in targets {
        for (j, &y) in sources.iter().enumerate() {
            if periodic.displacement(x, y).length_squared() < r2 {
                indices.push(j as u32);
            }
        }
        offsets.push(indices.len());
    }
    Ok(())
}
