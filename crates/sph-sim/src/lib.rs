//! # sph-sim
//!
//! The weakly compressible SPH scheme of Natsui et al. (2020) assembled from the workspace
//! crates: [`SimulationBuilder`] validates a scene, [`Simulation::step`] advances it by one
//! kick-drift-kick step and returns a [`StepReport`]. Every crate is re-exported as a module,
//! and a [`prelude`] holds the names most programs need.
//!
//! The scheme (physics.md §A): density from the continuity equation (gradient-corrected
//! divergence) re-initialised by the first-order MLS (CLS) estimate ([`DensityMode`]), the Tait equation of state, the pressure and Morris viscous
//! terms of Eq. 6 in the volume form of Hu & Adams (2006), gravity and per-particle external
//! forces, walls of Adami, Hu & Adams (2012) or dynamic boundary particles
//! ([`boundary::WallTreatment`]), non-Newtonian viscosity from any [`rheology::Rheology`]
//! model (Cross/Bingham and others, [`SimulationBuilder::rheology`]), and a time step set by the
//! acoustic, viscous (from the model's largest viscosity) and body-force limits ([`Limits`]);
//! with [`ViscousIntegration::Implicit`] the viscous term is solved by backward Euler and the
//! viscous limit drops out (stiff regularised Bingham fluids at the acoustic dt). Components a scene does not use cost nothing: zero viscosity skips the
//! viscous sum, no walls means no wall lists, and extra passes default to `()`.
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
//! ## Example: a water column settling in a tank
//!
//! ```
//! use sph_sim::prelude::*;
//! use sph_sim::boundary::sample::{Faces, box_walls, layers_for_support};
//! use sph_sim::glam::DVec2;
//! type S = D2<f64>;
//! let d = 0.01; // spacing, m
//! let fluid = sph_sim::core::lattice::cell_centred_lattice::<S>(DVec2::ZERO, [10, 10, 1], d);
//! let layers = layers_for_support(2.3 * d, d)?;
//! let walls = box_walls::<S>(DVec2::ZERO, DVec2::new(0.1, 0.2), d, layers, Faces::open_top::<S>())?;
//! let mut sim = SimulationBuilder::<S>::new(d)
//!     .reference_density(1000.0)
//!     .sound_speed(15.0)
//!     .viscosity(1e-3)
//!     .gravity(DVec2::new(0.0, -9.81))
//!     .fluid_positions(&fluid)
//!     .wall(WallSet::new(walls)?)
//!     .build()?;
//! for _ in 0..10 {
//!     let report = sim.step()?;
//!     assert!(report.max_density_error < 0.01);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod builder;
pub mod checkpoint;
mod config;
mod energy;
mod error;
mod forces;
mod implicit;
mod lists;
mod sim;
mod state;
mod step;
mod wall;

pub use builder::SimulationBuilder;
pub use config::{
    BlowUp, CONTINUITY_MAX_CONDITION, CONTINUITY_MIN_SUPPORT, ContinuityForm, DEFAULT_REINIT_MOTION,
    DEFAULT_SKIN_OVER_H, DensityMode, Limit, Limits, NegativePressure, Quarantined, REST_KINETIC_FRACTION,
    Shifting, TimeScheme, TimeStep, VISCOUS_SAFETY, VelocityGradient, ViscosityMean, ViscousIntegration,
};
pub use energy::{Dissipation, Energy};
pub use error::{BuildError, StepError};
pub use sim::{Simulation, StageTimes, StepReport};
pub use sph_core::glam;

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

    pub use sph_boundary::{Slip, WallSet, WallTreatment, Wetting};
    pub use sph_eos::{EquationOfState, Linear, Tait};
    pub use sph_surface_tension::{
        Akinci, FreeSurfaceTest, Kondo, LineTension, NoSurfaceTension, SurfaceTension,
    };

    pub use crate::{
        BlowUp, BuildError, DensityMode, Limit, NegativePressure, Simulation, SimulationBuilder, StepError,
        StepReport, TimeStep, ViscousIntegration,
    };
}

/// The README's examples, compiled and run as doc tests so they cannot go stale.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;
