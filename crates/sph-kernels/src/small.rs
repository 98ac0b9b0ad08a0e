//! Inversion of the small symmetric systems of the MLS correction, with a condition estimate.

use sph_core::Real;

/// Largest system size: D + 1 = 4 in 3D.
pub(crate) const MAX_N: usize = 4;

/// A dense `n x n` matrix, `n <= 4`, stored in a fixed array.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SmallMat<T: Real> {
    pub n: usize,
    pub a: [[T; MAX_N]; MAX_N],
}

impl<T: Real> SmallMat<T> {
    pub fn zeros(n: usize) -> Self {
        Self { n, a: [[T::ZERO; MAX_N]; MAX_N] }
    }

    /// Adds `w p p^T` (only the first `n` entries of `p` are used).
    #[inline]
    pub fn add_outer(&mut self, p: &[T; MAX_N], w: T) {
        for r in 0..self.n {
            let wr = w * p[r];
            for c in 0..self.n {
                self.a[r][c] += wr * p[c];
            }
        }
    }

    /// Maximum absolute column sum.
    fn norm1(&self) -> T {
        let mut best = T::ZERO;
        for c in 0..self.n {
            let mut s = T::ZERO;
            for r in 0..self.n {
                s += self.a[r][c].abs();
            }
            best = best.max(s);
        }
        best
    }

    /// Inverse by Gauss-Jordan elimination with partial pivoting and the 1-norm condition
    /// number `||A|| ||A^-1||`; `None` if a pivot vanishes or a result is not finite.
    pub fn inverse_with_condition(&self) -> Option<(Self, T)> {
        let n = self.n;
        let mut m = self.a;
        let mut inv = Self::zeros(n);
        for k in 0..n {
            inv.a[k][k] = T::ONE;
        }
        for col in 0..n {
            let mut piv = col;
            for r in col + 1..n {
                if m[r][col].abs() > m[piv][col].abs() {
                    piv = r;
                }
            }
            let p = m[piv][col];
            if p == T::ZERO || !p.is_finite() {
                return None;
            }
            m.swap(col, piv);
            inv.a.swap(col, piv);
            let ip = p.recip();
            for c in 0..n {
                m[col][c] *= ip;
                inv.a[col][c] *= ip;
            }
            for r in 0..n {
                if r != col {
                    let f = m[r][col];
                    if f != T::ZERO {
                        for c in 0..n {
                            let mc = m[col][c];
                            let ic = inv.a[col][c];
                            m[r][c] -= f * mc;
                            inv.a[r][c] -= f * ic;
                        }
                    }
                }
            }
        }
        let cond = self.norm1() * inv.norm1();
        if cond.is_finite() { Some((inv, cond)) } else { None }
    }
}
