//! Compressed-sparse-row (CSR) neighbor lists and the [`NeighborList`] trait.

/// Read access to a neighbor list: for each target particle `i`, the indices `j` of the source
/// particles within the kernel support.
///
/// Conventions used throughout the workspace: `i` receives, `j` contributes; when targets and
/// sources are the same set, `i` is its own neighbor (`r = 0` contributes `W(0)` to sums and
/// nothing to gradient terms). Indices appear in ascending order, so the list is deterministic.
pub trait NeighborList: Sync {
    /// Number of target particles.
    fn num_targets(&self) -> usize;
    /// Source indices of target `i`, ascending.
    fn neighbors(&self, i: usize) -> &[u32];
    /// Total number of (target, source) pairs.
    fn num_pairs(&self) -> usize;
}

/// A CSR neighbor list: `indices[offsets[i]..offsets[i + 1]]` are the neighbors of target `i`.
///
/// Builders (see `sph-neighbors`) fill it in place with [`Csr::parts_mut`], reusing its
/// allocations from step to step.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Csr {
    offsets: Vec<usize>,
    indices: Vec<u32>,
}

impl Csr {
    /// An empty list with zero targets.
    pub fn new() -> Self {
        Self { offsets: vec![0], indices: Vec::new() }
    }

    /// Builds a list from one `Vec` of neighbors per target (tests, small inputs).
    ///
    /// Each inner list is sorted ascending and deduplicated.
    pub fn from_lists(lists: &[Vec<u32>]) -> Self {
        let mut csr = Self::new();
        for list in lists {
            let mut l = list.clone();
            l.sort_unstable();
            l.dedup();
            csr.indices.extend_from_slice(&l);
            csr.offsets.push(csr.indices.len());
        }
        csr
    }

    /// The offsets array, `num_targets + 1` entries, starting at 0, non-decreasing.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The concatenated neighbor indices.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Mutable access to both arrays, for builders that fill the list in place.
    ///
    /// The caller must leave `offsets` with `num_targets + 1` non-decreasing entries starting
    /// at 0 and ending at `indices.len()`; [`Csr::check`] verifies that.
    pub fn parts_mut(&mut self) -> (&mut Vec<usize>, &mut Vec<u32>) {
        (&mut self.offsets, &mut self.indices)
    }

    /// Verifies the CSR invariants and that every index is below `num_sources`.
    pub fn check(&self, num_sources: usize) -> bool {
        self.offsets.first() == Some(&0)
            && self.offsets.last() == Some(&self.indices.len())
            && self.offsets.windows(2).all(|w| w[0] <= w[1])
            && self.indices.iter().all(|&j| (j as usize) < num_sources)
    }

    /// Writes the transpose of this list into `out`: for each of `num_sources` sources `j`, the
    /// targets `i` that list `j`, ascending (a counting sort, O(pairs), reusing `out`'s
    /// allocations). For a symmetric neighbor criterion (the same radius both ways, no
    /// periodic axes) this is exactly the list a query with the roles swapped returns, at a
    /// fraction of its cost. Indices at or above `num_sources` are a caller bug and are
    /// skipped.
    pub fn transpose_into(&self, num_sources: usize, out: &mut Csr) {
        let (offsets, indices) = out.parts_mut();
        offsets.clear();
        offsets.resize(num_sources + 1, 0);
        for &j in &self.indices {
            if let Some(c) = offsets.get_mut(j as usize + 1) {
                *c += 1;
            }
        }
        for k in 0..num_sources {
            offsets[k + 1] += offsets[k];
        }
        indices.clear();
        indices.resize(offsets[num_sources], 0);
        // Fill cursors: reuse the offsets, shifted back at the end.
        for i in 0..self.num_targets() {
            for &j in self.neighbors(i) {
                let j = j as usize;
                if j < num_sources {
                    indices[offsets[j]] = i as u32;
                    offsets[j] += 1;
                }
            }
        }
        for k in (1..=num_sources).rev() {
            offsets[k] = offsets[k - 1];
        }
        offsets[0] = 0;
    }

    /// Bytes held by the two arrays' allocations.
    pub fn allocated_bytes(&self) -> usize {
        self.offsets.capacity() * size_of::<usize>() + self.indices.capacity() * size_of::<u32>()
    }
}

impl NeighborList for Csr {
    #[inline]
    fn num_targets(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    #[inline]
    fn neighbors(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    #[inline]
    fn num_pairs(&self) -> usize {
        self.indices.len()
    }
}
