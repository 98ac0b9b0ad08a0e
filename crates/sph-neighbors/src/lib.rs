//! # sph-neighbors
//!
//! Neighbor search for SPH: a uniform-grid cell list ([`CellGrid`]) that fills CSR neighbor
//! lists ([`sph_core::Csr`]) in place, in parallel, with
//!
//! - queries between different particle sets (fluid targets against a wall grid),
//! - periodic axes (minimum-image distances, see [`sph_core::Periodicity`]),
//! - a cell-order permutation ([`CellGrid::cell_order`]) for cache locality,
//! - deterministic output: neighbors in ascending index order, identical for
//!   [`sph_core::Par::Seq`] and [`sph_core::Par::Rayon`],
//! - Verlet (skin) lists: [`restrict_into`] cuts a list built at a widened radius down to the
//!   true one, bitwise equal to a fresh query while [`max_displacement`] stays under half the
//!   skin.
//!
//! The parallel build splits the targets into chunks, each filling its own reused buffer in
//! one distance pass, then concatenates the chunks into the CSR arrays (the copy split between
//! the threads); no locks, and no allocation once the buffers have grown.
//!
//! ## Example
//!
//! ```
//! use sph_core::{Csr, D3, NeighborList, Par, Periodicity, Space, Vector, lattice};
//! use sph_neighbors::CellGrid;
//! type S = D3<f64>;
//! let d = 1e-3; // spacing, m
//! let pos = lattice::cell_centred_lattice::<S>(<S as Space>::Vector::ZERO, [10, 10, 10], d);
//! let mut grid = CellGrid::<S>::new(2.3 * d, Periodicity::none())?;
//! grid.rebuild(&pos)?;
//! let mut list = Csr::new();
//! grid.query_into(&pos, Par::Rayon, &mut list)?;
//! // An interior particle of a cubic lattice has 57 neighbors (itself included) at 2h = 2.3 d.
//! assert_eq!(list.neighbors(5 + 10 * (5 + 10 * 5)).len(), 57);
//! # Ok::<(), sph_neighbors::NeighborError>(())
//! ```

mod error;
mod grid;
mod verlet;

pub use error::NeighborError;
pub use grid::{CellGrid, ChunkedList, brute_force_into};
pub use verlet::{max_displacement, restrict_into};
