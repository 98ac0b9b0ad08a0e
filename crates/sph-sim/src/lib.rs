//! # sph-sim
//!
//! The thin facade of the sph workspace: every crate re-exported as a module, and a
//! [`prelude`] with the names most programs need. The weakly compressible SPH scheme, its
//! builder, integrators, time-step control and `StepReport` will live here.
//!
//! | module | crate | what it holds |
//! |---|---|---|
//! | [`core`] | `sph-core` | spaces, particles, passes, neighbor lists, `Par` |
//! | [`kernels`] | `sph-kernels` | Wendland C2/C4, cubic spline, MLS/Shepard/gradient corrections |
//! | [`neighbors`] | `sph-neighbors` | cell-list neighbor search |
//! | [`eos`] | `sph-eos` | equations of state |
//! | [`rheology`] | `sph-rheology` | viscosity models |
//! | [`surface_tension`] | `sph-surface-tension` | inter-particle potential |
//! | [`boundary`] | `sph-boundary` | walls and solids |
//! | [`post`] | `sph-post` | post-processing |
//!
//! ## Feature flags
//!
//! - `parallel` (default): rayon-backed [`core::Par::Rayon`].
//!
//! ## Example
//!
//! ```
//! use sph_sim::prelude::*;
//! let kernel = WendlandC2::<D3<f64>>::new(1.15e-3)?;
//! assert!((kernel.support_radius() - 2.3e-3).abs() < 1e-15);
//! # Ok::<(), sph_sim::kernels::KernelError>(())
//! ```

pub use sph_boundary as boundary;
pub use sph_core as core;
pub use sph_eos as eos;
pub use sph_kernels as kernels;
pub use sph_neighbors as neighbors;
pub use sph_post as post;
pub use sph_rheology as rheology;
pub use sph_surface_tension as surface_tension;

/// The names most programs need.
pub mod prelude {
    pub use sph_core::{
        Csr, D2, D3, Matrix, Needs, NeighborList, Par, Particles, Pass, PassContext, Periodicity, Real,
        Space, Vector,
    };
    pub use sph_kernels::{CubicSpline, Kernel, MlsConfig, Neighborhood, SourceSet, WendlandC2, WendlandC4};
    pub use sph_neighbors::CellGrid;
}
