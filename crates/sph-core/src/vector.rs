//! The vector trait [`Vector`] and the matrix trait [`Matrix`], implemented for glam's
//! `Vec2`, `Vec3`, `DVec2`, `DVec3` and the matching square matrices.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, MulAssign, Neg, Sub, SubAssign};

use glam::{DMat2, DMat3, DVec2, DVec3, Mat2, Mat3, Vec2, Vec3};

use crate::Real;

mod sealed {
    pub trait Sealed {}
    impl Sealed for glam::Vec2 {}
    impl Sealed for glam::Vec3 {}
    impl Sealed for glam::DVec2 {}
    impl Sealed for glam::DVec3 {}
    impl Sealed for glam::Mat2 {}
    impl Sealed for glam::Mat3 {}
    impl Sealed for glam::DMat2 {}
    impl Sealed for glam::DMat3 {}
}

/// A position, velocity or force vector in 2 or 3 dimensions (a glam vector).
///
/// Method names are glam's own; see glam's documentation of `Vec3` for each. Components are
/// reached with `v[k]`, `k < DIM`.
pub trait Vector:
    sealed::Sealed
    + Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + bytemuck::Pod
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<<Self as Vector>::Real, Output = Self>
    + Div<<Self as Vector>::Real, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign<<Self as Vector>::Real>
    + Index<usize, Output = <Self as Vector>::Real>
    + IndexMut<usize>
{
    /// The scalar type.
    type Real: Real;
    /// Number of components (2 or 3).
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;

    /// All components equal to `x`.
    fn splat(x: Self::Real) -> Self;
    /// Dot product.
    fn dot(self, other: Self) -> Self::Real;
    /// Euclidean length.
    fn length(self) -> Self::Real;
    /// Squared Euclidean length.
    fn length_squared(self) -> Self::Real;
    /// Unit vector along `self`, or zero for a zero (or non-finite) vector.
    fn normalize_or_zero(self) -> Self;
    /// Component-wise minimum.
    fn min(self, other: Self) -> Self;
    /// Component-wise maximum.
    fn max(self, other: Self) -> Self;
    /// True when every component is finite.
    fn is_finite(self) -> bool;
    /// Builds a vector from its first `DIM` components; missing ones are zero.
    fn from_components(c: [Self::Real; 3]) -> Self;
    /// The components, padded with zero to three.
    fn to_components(self) -> [Self::Real; 3];
}

/// A square `DIM x DIM` matrix (a glam matrix), column-major as in glam.
pub trait Matrix:
    sealed::Sealed
    + Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + bytemuck::Pod
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<<Self as Matrix>::Vector, Output = <Self as Matrix>::Vector>
{
    /// The scalar type.
    type Real: Real;
    /// The vector type the matrix acts on.
    type Vector: Vector<Real = Self::Real>;
    /// The zero matrix.
    const ZERO: Self;
    /// The identity matrix.
    const IDENTITY: Self;

    /// Outer product `a b^T` (entry `(r, c) = a[r] b[c]`).
    fn outer(a: Self::Vector, b: Self::Vector) -> Self;
    /// Determinant.
    fn determinant(&self) -> Self::Real;
    /// Inverse; non-finite entries if the matrix is singular (check [`Matrix::determinant`]).
    fn inverse(&self) -> Self;
    /// Transpose.
    fn transpose(&self) -> Self;
    /// Every entry multiplied by `s`.
    fn scale(&self, s: Self::Real) -> Self;
    /// Entry in row `r`, column `c`.
    fn entry(&self, r: usize, c: usize) -> Self::Real;
    /// Frobenius norm `sqrt(sum of squared entries)`.
    fn frobenius_norm(&self) -> Self::Real;
    /// True when every entry is finite.
    fn is_finite(&self) -> bool;
}

macro_rules! impl_vector {
    ($v:ident, $t:ident, $dim:literal, [$($k:literal),+]) => {
        impl Vector for $v {
            type Real = $t;
            const DIM: usize = $dim;
            const ZERO: Self = $v::ZERO;

            #[inline]
            fn splat(x: $t) -> Self {
                $v::splat(x)
            }
            #[inline]
            fn dot(self, other: Self) -> $t {
                $v::dot(self, other)
            }
            #[inline]
            fn length(self) -> $t {
                $v::length(self)
            }
            #[inline]
            fn length_squared(self) -> $t {
                $v::length_squared(self)
            }
            #[inline]
            fn normalize_or_zero(self) -> Self {
                $v::normalize_or_zero(self)
            }
            #[inline]
            fn min(self, other: Self) -> Self {
                $v::min(self, other)
            }
            #[inline]
            fn max(self, other: Self) -> Self {
                $v::max(self, other)
            }
            #[inline]
            fn is_finite(self) -> bool {
                $v::is_finite(self)
            }
            #[inline]
            fn from_components(c: [$t; 3]) -> Self {
                $v::new($(c[$k]),+)
            }
            #[inline]
            fn to_components(self) -> [$t; 3] {
                let mut out = [0.0; 3];
                $(out[$k] = self[$k];)+
                out
            }
        }
    };
}

impl_vector!(Vec2, f32, 2, [0, 1]);
impl_vector!(Vec3, f32, 3, [0, 1, 2]);
impl_vector!(DVec2, f64, 2, [0, 1]);
impl_vector!(DVec3, f64, 3, [0, 1, 2]);

macro_rules! impl_matrix {
    ($m:ident, $v:ident, $t:ident, [$($k:literal),+]) => {
        impl Matrix for $m {
            type Real = $t;
            type Vector = $v;
            const ZERO: Self = $m::ZERO;
            const IDENTITY: Self = $m::IDENTITY;

            #[inline]
            fn outer(a: $v, b: $v) -> Self {
                $m::from_cols($(a * b[$k]),+)
            }
            #[inline]
            fn determinant(&self) -> $t {
                $m::determinant(self)
            }
            #[inline]
            fn inverse(&self) -> Self {
                $m::inverse(self)
            }
            #[inline]
            fn transpose(&self) -> Self {
                $m::transpose(self)
            }
            #[inline]
            fn scale(&self, s: $t) -> Self {
                $m::mul_scalar(self, s)
            }
            #[inline]
            fn entry(&self, r: usize, c: usize) -> $t {
                self.col(c)[r]
            }
            #[inline]
            fn frobenius_norm(&self) -> $t {
                let mut s = 0.0;
                $(s += self.col($k).length_squared();)+
                s.sqrt()
            }
            #[inline]
            fn is_finite(&self) -> bool {
                $m::is_finite(self)
            }
        }
    };
}

impl_matrix!(Mat2, Vec2, f32, [0, 1]);
impl_matrix!(Mat3, Vec3, f32, [0, 1, 2]);
impl_matrix!(DMat2, DVec2, f64, [0, 1]);
impl_matrix!(DMat3, DVec3, f64, [0, 1, 2]);
