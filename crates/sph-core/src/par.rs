//! [`Par`]: parallelism as a value.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Smallest number of items one rayon task handles; keeps task overhead below the work.
const MIN_ITEMS_PER_TASK: usize = 256;

/// How a sweep over particles runs: sequentially, or on the current rayon thread pool.
///
/// Sweeps write only their own output slot per particle (gather, never scatter), so both
/// modes give bitwise-identical results. Embedders who run inside their own rayon pool get that
/// pool (`pool.install(|| ...)`). Without the `parallel` feature, `Rayon` runs sequentially.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Par {
    /// One thread.
    #[default]
    Seq,
    /// The current rayon thread pool.
    Rayon,
}

impl Par {
    /// Number of threads a sweep can use (1 for `Seq` or without the `parallel` feature).
    pub fn num_threads(self) -> usize {
        match self {
            Par::Seq => 1,
            #[cfg(feature = "parallel")]
            Par::Rayon => rayon::current_num_threads(),
            #[cfg(not(feature = "parallel"))]
            Par::Rayon => 1,
        }
    }

    /// Calls `f(i, &mut out[i])` for every `i` (fine-grained items such as particles).
    #[inline]
    pub fn for_each_mut<T, F>(self, out: &mut [T], f: F)
    where
        T: Send,
        F: Fn(usize, &mut T) + Sync + Send,
    {
        self.for_each_mut_grained(out, MIN_ITEMS_PER_TASK, f);
    }

    /// Like [`Par::for_each_mut`], with at least `min_items` items per rayon task: 1 for coarse
    /// items (blocks of particles), a few hundred for single particles.
    #[inline]
    pub fn for_each_mut_grained<T, F>(self, out: &mut [T], min_items: usize, f: F)
    where
        T: Send,
        F: Fn(usize, &mut T) + Sync + Send,
    {
        match self {
            #[cfg(feature = "parallel")]
            Par::Rayon => {
                out.par_iter_mut().enumerate().with_min_len(min_items.max(1)).for_each(|(i, x)| f(i, x));
            }
            _ => {
                let _ = min_items;
                out.iter_mut().enumerate().for_each(|(i, x)| f(i, x));
            }
        }
    }

    /// Calls `f(i, &mut a[i], &mut b[i])` for every `i`; `a` and `b` must have equal lengths.
    #[inline]
    pub fn for_each_mut2<A, B, F>(self, a: &mut [A], b: &mut [B], f: F)
    where
        A: Send,
        B: Send,
        F: Fn(usize, &mut A, &mut B) + Sync + Send,
    {
        assert_eq!(a.len(), b.len(), "for_each_mut2 needs slices of equal length");
        match self {
            #[cfg(feature = "parallel")]
            Par::Rayon => a
                .par_iter_mut()
                .zip(b.par_iter_mut())
                .enumerate()
                .with_min_len(MIN_ITEMS_PER_TASK)
                .for_each(|(i, (x, y))| f(i, x, y)),
            _ => a.iter_mut().zip(b.iter_mut()).enumerate().for_each(|(i, (x, y))| f(i, x, y)),
        }
    }

    /// `leaf` over consecutive ranges of `0..len` of at most `leaf_len` items, combined pairwise
    /// (`combine(left, right)`, left the lower indices) up a tree that halves the range at its
    /// midpoint: the same tree whatever the mode or thread count, so a combine that is not
    /// associative (a floating-point sum) still gives bitwise-identical results. Halves run in
    /// parallel under `Rayon`; no allocation. `leaf_len` is clamped to at least 1; `len` 0
    /// calls `leaf(0..0)` once.
    pub fn reduce<T, L, C>(self, len: usize, leaf_len: usize, leaf: &L, combine: &C) -> T
    where
        T: Send,
        L: Fn(core::ops::Range<usize>) -> T + Sync,
        C: Fn(T, T) -> T + Sync,
    {
        self.reduce_range(0..len, leaf_len.max(1), leaf, combine)
    }

    fn reduce_range<T, L, C>(
        self,
        range: core::ops::Range<usize>,
        leaf_len: usize,
        leaf: &L,
        combine: &C,
    ) -> T
    where
        T: Send,
        L: Fn(core::ops::Range<usize>) -> T + Sync,
        C: Fn(T, T) -> T + Sync,
    {
        if range.len() <= leaf_len {
            return leaf(range);
        }
        let mid = range.start + range.len() / 2;
        let (a, b) = self.join(
            || self.reduce_range(range.start..mid, leaf_len, leaf, combine),
            || self.reduce_range(mid..range.end, leaf_len, leaf, combine),
        );
        combine(a, b)
    }

    /// Runs `a` and `b`, potentially in parallel, and returns both results.
    #[inline]
    pub fn join<A, B, RA, RB>(self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        match self {
            #[cfg(feature = "parallel")]
            Par::Rayon => rayon::join(a, b),
            _ => (a(), b()),
        }
    }
}
