//! # sph-kernels
//!
//! Smoothing kernels and the consistency corrections built on them.
//!
//! - [`Kernel`]: a radial kernel with support radius 2h: value, radial derivative, and the
//!   singularity-free gradient factor `(1/r) dW/dr`.
//! - [`WendlandC2`] (the default of Natsui et al. 2020), [`WendlandC4`], and the
//!   [`CubicSpline`] baseline, in 2D and 3D, `f32` and `f64`.
//! - Densities: [`summation_density_at`] (paper Eq. 3), [`shepard_density_at`], and the
//!   first-order MLS density [`mls_density_at`] that stands in for the paper's CLS correction,
//!   with a Shepard fallback for sparse or ill-conditioned neighborhoods (physics.md §A.2).
//! - Diagnostics: [`radial_integral`] (normalisation) and [`lattice_sums`] (the plain-sum,
//!   gradient and Laplacian bias on a regular lattice).
//! - Gradients: [`gradient_at`] with the correction matrix B_i^-1 from
//!   [`gradient_correction_at`], and the MLS interpolant [`mls_interpolate_at`].
//!
//! Sums run over one or more [`SourceSet`]s (fluid, walls, solids), each with a neighbor list
//! from the targets into it, bundled with the targets in a [`Neighborhood`]. Pair notation:
//! `i` receives, `j` contributes, `x_ij = x_i - x_j`. Every `*_at` function has a parallel
//! `*_into` sweep.
//!
//! ## Example
//!
//! ```
//! use sph_core::{Csr, D2, Periodicity, Space, Vector};
//! use sph_kernels::{Kernel, MlsConfig, Neighborhood, SourceSet, WendlandC2, mls_density_at};
//! type S = D2<f64>;
//! let d = 0.01; // particle spacing, m
//! let kernel = WendlandC2::<S>::new(1.15 * d)?;
//! // Two particles 1.5 d apart: each is the other's neighbor (and its own).
//! let pos = [sph_core::glam::DVec2::ZERO, sph_core::glam::DVec2::new(1.5 * d, 0.0)];
//! let mass = [1000.0 * d * d; 2];
//! let rho = [1000.0; 2];
//! let nbrs = Csr::from_lists(&[vec![0, 1], vec![0, 1]]);
//! let sources = [SourceSet { pos: &pos, mass: &mass, density: &rho, neighbors: &nbrs }];
//! let periodic = Periodicity::none();
//! let hood = Neighborhood { targets: &pos, sources: &sources, periodic: &periodic };
//! // Too few neighbors for MLS: the Shepard fallback keeps the density exactly.
//! let (value, _method) = mls_density_at(&kernel, &hood, 0, &MlsConfig::default());
//! assert!((value.unwrap() - 1000.0).abs() < 1e-9);
//! # Ok::<(), sph_kernels::KernelError>(())
//! ```

mod cubic;
mod density;
mod diagnostics;
mod gradient;
mod kernel;
mod small;
mod source;
mod wendland;

pub use cubic::CubicSpline;
pub use density::{
    DensityMethod, Fallback, MlsConfig, MlsCorrection, mls_correction_at, mls_density_at, mls_density_into,
    shepard_density_at, summation_density_at, summation_density_into,
};
pub use diagnostics::{LatticeSums, lattice_sums, radial_integral};
pub use gradient::{
    DEFAULT_MAX_GRADIENT_CONDITION, gradient_at, gradient_correction_at, gradient_correction_into,
    gradient_moment_at, mls_interpolate_at,
};
pub use kernel::{FromSmoothingLength, Kernel, KernelError};
pub use source::{CorrectionError, Neighborhood, SourceSet};
pub use wendland::{WendlandC2, WendlandC4};
