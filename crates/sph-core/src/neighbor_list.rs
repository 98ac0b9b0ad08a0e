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

/// A CSR neighbor list: `indices()[offsets()[i]..offsets()[i + 1]]` are the neighbors of
/// target `i`.
///
/// Builders (see `sph-neighbors`) fill it in place with [`Csr::parts_mut`] or
/// [`Csr::parts_mut_at`], reusing its allocations from step to step. Two lists are equal when
/// their offsets and indices are (whatever their storage holds outside the pairs).
#[derive(Clone, Debug, Default)]
pub struct Csr {
    offsets: Vec<usize>,
    /// Storage; the pairs are `storage[base..base + offsets.last()]`.
    indices: Vec<u32>,
    /// Where the pairs start in the storage (0 unless set by [`Csr::parts_mut_at`]).
    base: usize,
}

impl PartialEq for Csr {
    fn eq(&self, other: &Self) -> bool {
        self.offsets == other.offsets && self.indices() == other.indices()
    }
}

impl Eq for Csr {}

impl Csr {
    /// An empty list with zero targets.
    pub fn new() -> Self {
        Self { offsets: vec![0], indices: Vec::new(), base: 0 }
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

    /// The concatenated neighbor indices (`offsets().last()` of them).
    pub fn indices(&self) -> &[u32] {
        let len = self.offsets.last().copied().unwrap_or(0);
        self.indices.get(self.base..self.base + len).unwrap_or(&[])
    }

    /// Mutable access to both arrays, for builders that fill the list in place.
    ///
    /// The caller must leave `offsets` with `num_targets + 1` non-decreasing entries starting
    /// at 0 and ending at `indices.len()`; [`Csr::check`] verifies that.
    pub fn parts_mut(&mut self) -> (&mut Vec<usize>, &mut Vec<u32>) {
        self.base = 0;
        (&mut self.offsets, &mut self.indices)
    }

    /// Mutable access to both arrays for builders that place the pairs at `base` in the index
    /// storage: the pairs are then `storage[base..base + offsets.last()]`, and what the storage
    /// holds before and after them is ignored (a parallel builder can leave each thread's part
    /// where it wrote it instead of moving it next to the previous part).
    ///
    /// The caller must leave `offsets` with `num_targets + 1` non-decreasing entries starting
    /// at 0, and the storage at least `base + offsets.last()` long; [`Csr::check`] verifies that.
    pub fn parts_mut_at(&mut self, base: usize) -> (&mut Vec<usize>, &mut Vec<u32>) {
        self.base = base;
        (&mut self.offsets, &mut self.indices)
    }

    /// Verifies the CSR invariants and that every index is below `num_sources`.
    pub fn check(&self, num_sources: usize) -> bool {
        self.offsets.first() == Some(&0)
            && self.offsets.last().is_some_and(|&n| self.base + n <= self.indices.len())
            && self.offsets.windows(2).all(|w| w[0] <= w[1])
            && self.indices().iter().all(|&j| (j as usize) < num_sources)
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
        for &j in self.indices() {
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
        &self.indices[self.base + self.offsets[i]..self.base + self.offsets[i + 1]]
    }

    #[inline]
    fn num_pairs(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A list placed at an offset in its storage reads, compares, checks and transposes as the
    /// same list stored from the front; what lies around the pairs is ignored.
    #[test]
    fn a_list_placed_inside_its_storage_is_the_same_list() {
        let plain = Csr::from_lists(&[vec![0, 1], vec![], vec![2]]);
        let mut placed = Csr::new();
        let (offsets, indices) = placed.parts_mut_at(3);
        offsets.clear();
        offsets.extend_from_slice(&[0, 2, 2, 3]);
        indices.clear();
        // Three entries of garbage, the pairs, two more of garbage.
        indices.extend_from_slice(&[7, 7, 7, 0, 1, 2, 9, 9]);
        assert_eq!(placed, plain);
        assert_eq!(placed.indices(), &[0, 1, 2]);
        assert_eq!(placed.num_pairs(), 3);
        assert_eq!(placed.neighbors(0), &[0, 1]);
        assert!(placed.neighbors(1).is_empty());
        assert_eq!(placed.neighbors(2), &[2]);
        assert!(placed.check(3));
        // The garbage names a source out of range, yet the list is valid for 3 sources; a
        // base that leaves too little storage is not.
        let (mut a, mut b) = (Csr::new(), Csr::new());
        placed.transpose_into(3, &mut a);
        plain.transpose_into(3, &mut b);
        assert_eq!(a, b);
        let _ = placed.parts_mut_at(6);
        assert!(!placed.check(3));
        // `parts_mut` puts the pairs back at the front.
        let _ = placed.parts_mut();
        assert_eq!(placed.indices(), &[7, 7, 7]);
    }
}
