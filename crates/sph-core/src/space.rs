//! [`Space`]: one type parameter that fixes both dimension and precision.

use core::fmt::Debug;
use core::marker::PhantomData;

use crate::{Matrix, Real, Vector};

mod sealed {
    pub trait Sealed {}
    impl<T> Sealed for super::D2<T> {}
    impl<T> Sealed for super::D3<T> {}
}

/// Dimension and precision of a simulation, as one marker type.
///
/// Every generic item of the workspace takes one `S: Space`: [`D2<f32>`], [`D2<f64>`],
/// [`D3<f32>`] or [`D3<f64>`]. The associated types are glam's concrete types, so generic code
/// compiles to the same machine code as code written for `DVec3` directly.
pub trait Space: sealed::Sealed + Copy + Default + Debug + Send + Sync + 'static {
    /// Scalar type (`f32` or `f64`).
    type Real: Real;
    /// Vector type (`Vec2`, `Vec3`, `DVec2` or `DVec3`).
    type Vector: Vector<Real = Self::Real>;
    /// Square matrix type (`Mat2`, `Mat3`, `DMat2` or `DMat3`).
    type Matrix: Matrix<Real = Self::Real, Vector = Self::Vector>;
    /// Number of spatial dimensions, 2 or 3.
    const DIM: usize;
    /// Short name for reports, e.g. `"2d-f64"`.
    const NAME: &'static str;
}

/// Two dimensions at precision `T` (`f32` or `f64`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct D2<T>(PhantomData<T>);

/// Three dimensions at precision `T` (`f32` or `f64`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct D3<T>(PhantomData<T>);

macro_rules! impl_space {
    ($s:ident, $t:ident, $v:ty, $m:ty, $dim:literal, $name:literal) => {
        impl Space for $s<$t> {
            type Real = $t;
            type Vector = $v;
            type Matrix = $m;
            const DIM: usize = $dim;
            const NAME: &'static str = $name;
        }
    };
}

impl_space!(D2, f32, glam::Vec2, glam::Mat2, 2, "2d-f32");
impl_space!(D2, f64, glam::DVec2, glam::DMat2, 2, "2d-f64");
impl_space!(D3, f32, glam::Vec3, glam::Mat3, 3, "3d-f32");
impl_space!(D3, f64, glam::DVec3, glam::DMat3, 3, "3d-f64");

/// The scalar type of space `S`.
pub type RealOf<S> = <S as Space>::Real;
/// The vector type of space `S`.
pub type VectorOf<S> = <S as Space>::Vector;
/// The square-matrix type of space `S`.
pub type MatrixOf<S> = <S as Space>::Matrix;

/// Converts an `f64` constant to the scalar type of `S`.
///
/// Shorthand for `<S::Real as Real>::from_f64(x)` in generic code.
#[inline]
pub fn real<S: Space>(x: f64) -> S::Real {
    <S::Real as Real>::from_f64(x)
}
