//! # sph-core
//!
//! The bottom crate of the sph workspace: the types every other crate shares.
//!
//! - [`Space`]: one type parameter for dimension and precision ([`D2<f64>`], [`D3<f32>`], ...),
//!   mapping to glam's vector and matrix types through the sealed [`Real`], [`Vector`] and
//!   [`Matrix`] traits.
//! - [`Particles`]: structure-of-arrays storage (positions, velocities, accelerations, masses,
//!   densities, pressures) with disjoint mutable borrows ([`Particles::split_mut`]), byte views
//!   ([`Particles::column_bytes`]) and one permutation for every column ([`Particles::permute`]).
//! - [`Pass`] and [`Needs`]: one sweep of a step and what it reads; tuples, `()` and `Option`
//!   compose passes so that an absent component costs nothing.
//! - [`NeighborList`] and [`Csr`]: neighbor lists in compressed sparse rows.
//! - [`Par`]: sequential or rayon execution as a value.
//! - [`Periodicity`]: periodic axes and minimum-image displacements.
//!
//! Units are SI throughout (m, s, kg, Pa). In 2D, masses and densities are per unit depth
//! (kg/m and kg/m^2).
//!
//! ## Feature flags
//!
//! - `parallel` (default): [`Par::Rayon`] runs on rayon's thread pool. Without it, it runs
//!   sequentially, with identical results.
//!
//! ## Example
//!
//! ```
//! use sph_core::{D3, Particles, Space, Vector, lattice};
//! type S = D3<f64>;
//! let spacing = 1e-3; // m
//! let pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [4, 4, 4], spacing);
//! let mut fluid = Particles::<S>::new();
//! fluid.try_extend_uniform(&pos, 1000.0 * spacing.powi(3), 1000.0)?;
//! assert_eq!(fluid.len(), 64);
//! assert_eq!(fluid.column_bytes(sph_core::Column::Pos).len(), 64 * 3 * 8);
//! # Ok::<(), sph_core::ParticleError>(())
//! ```

mod hash;
pub mod lattice;
mod neighbor_list;
mod par;
mod particles;
mod pass;
mod periodic;
mod real;
mod space;
pub mod testing;
mod vector;

pub use hash::Fnv1a;
pub use neighbor_list::{Csr, NeighborList};
pub use par::Par;
pub use particles::{
    Column, ParticleError, ParticleInit, Particles, ParticlesMut, PermuteScratch, check_permutation,
    permute_column, retain_column,
};
pub use pass::{Needs, Pass, PassContext, PassError};
pub use periodic::{PeriodicError, Periodicity};
pub use real::Real;
pub use space::{D2, D3, MatrixOf, RealOf, Space, VectorOf, real};
pub use vector::{Matrix, Vector};

/// Re-export of glam, whose vector and matrix types the spaces use.
pub use glam;
