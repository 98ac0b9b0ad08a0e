//! Helpers for tests that run over every [`Space`] variant.
//!
//! ```
//! fn length_is_positive<S: sph_core::Space>() {
//!     use sph_core::Vector;
//!     assert!(S::Vector::splat(sph_core::real::<S>(1.0)).length() > sph_core::real::<S>(0.0));
//! }
//! sph_core::for_each_space!(length_is_positive);
//! # fn main() {}
//! ```

use crate::Space;

/// Picks a tolerance by precision: `f64_tol` for `f64` spaces, `f32_tol` for `f32` spaces.
pub fn tol<S: Space>(f64_tol: f64, f32_tol: f64) -> f64 {
    if size_of::<S::Real>() == size_of::<f64>() { f64_tol } else { f32_tol }
}

/// Expands a generic test function `fn name<S: Space>()` into a module `name` with one
/// `#[test]` per space: `d2_f32`, `d2_f64`, `d3_f32`, `d3_f64`.
#[macro_export]
macro_rules! for_each_space {
    ($name:ident) => {
        mod $name {
            #[test]
            fn d2_f32() {
                super::$name::<$crate::D2<f32>>();
            }
            #[test]
            fn d2_f64() {
                super::$name::<$crate::D2<f64>>();
            }
            #[test]
            fn d3_f32() {
                super::$name::<$crate::D3<f32>>();
            }
            #[test]
            fn d3_f64() {
                super::$name::<$crate::D3<f64>>();
            }
        }
    };
}
