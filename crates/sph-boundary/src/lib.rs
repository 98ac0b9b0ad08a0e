//! # sph-boundary
//!
//! Wall and solid particle sets (physics.md §A.3: fixed particles filling >= 2h inside every
//! solid surface, included in the density, pressure and viscous sums):
//!
//! - [`WallSet`]: a wall's particle positions, its prescribed translation velocity (a moving
//!   plate), its pressure treatment ([`WallTreatment::Adami2012`], the default, or
//!   [`WallTreatment::Dynamic`] boundary particles) and its slip condition ([`Slip`]).
//! - [`adami_extrapolate_into`]: the wall pressure and mirrored viscous velocity of Adami, Hu &
//!   Adams (2012), J. Comput. Phys. 231:7057.
//! - Sampling with enough layers to cover the kernel support
//!   ([`sample::layers_for_support`]): box-shaped containers ([`sample::box_walls`], continuing
//!   the fluid lattice) and planes, spheres, cylinders and cones ([`shapes`]).
//!
//! - Closed triangle meshes ([`mesh`]): STL import and export, and wall particles sampled
//!   inside them; packed beds of coke-like pieces ([`bed`]).
//!
//! ## Example
//!
//! ```
//! use sph_core::{D2, glam::DVec2};
//! use sph_boundary::sample::{Faces, box_walls, layers_for_support};
//! let d = 0.002; // spacing, m
//! let layers = layers_for_support(2.3 * d, d)?; // 3 layers for 2h = 2.3 d
//! // A 0.1 m x 0.1 m tank open at the top.
//! let wall = box_walls::<D2<f64>>(DVec2::ZERO, DVec2::splat(0.1), d, layers, Faces::open_top::<D2<f64>>())?;
//! assert_eq!(layers, 3);
//! assert!(wall.iter().all(|x| x.x < 0.0 || x.x > 0.1 || x.y < 0.0));
//! # Ok::<(), sph_boundary::GeometryError>(())
//! ```

mod adami;
pub mod bed;
pub mod mesh;
pub mod sample;
pub mod shapes;
mod wall;

pub use adami::{FluidView, WallMotion, adami_extrapolate_into};
pub use wall::{Slip, WallSet, WallTreatment, Wetting};

/// Errors describing wall geometry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The particle spacing is zero, negative or not finite.
    #[error("particle spacing {spacing} m must be finite and positive")]
    SpacingNotPositive {
        /// The offending spacing, m.
        spacing: f64,
    },
    /// The support radius is zero, negative or not finite.
    #[error("support radius {radius} m must be finite and positive")]
    SupportNotPositive {
        /// The offending radius, m.
        radius: f64,
    },
    /// Zero wall layers were asked for.
    #[error("at least one wall layer is needed")]
    NoLayers,
    /// A box has a non-positive or non-finite extent on an axis.
    #[error("box axis {axis}: extent {extent} m must be finite and positive")]
    ExtentNotPositive {
        /// The axis.
        axis: usize,
        /// The offending extent, m.
        extent: f64,
    },
    /// A box extent is not a whole number of spacings, so the wall lattice would not line up
    /// with a fluid lattice filling the box.
    #[error("box axis {axis}: extent {extent} m is not a multiple of the spacing {spacing} m")]
    ExtentNotMultipleOfSpacing {
        /// The axis.
        axis: usize,
        /// The extent, m.
        extent: f64,
        /// The spacing, m.
        spacing: f64,
    },
    /// A wetting specification out of range.
    #[error("wetting {wetting:?}: a contact angle must lie in [0, 180] deg, a factor be finite and >= 0")]
    InvalidWetting {
        /// The offending value.
        wetting: crate::Wetting,
    },
    /// A wall set with no particles.
    #[error("a wall set needs at least one particle")]
    Empty,
    /// A wall particle position is not finite.
    #[error("wall particle {index} has a non-finite position")]
    NonFinitePosition {
        /// Index of the first offending particle.
        index: usize,
    },
    /// A wall velocity is not finite.
    #[error("the wall velocity must be finite")]
    NonFiniteVelocity,
    /// A length parameter of a shape (radius, length, extent) is non-positive or not finite.
    #[error("{what} {value} m must be finite and positive")]
    LengthNotPositive {
        /// Which parameter.
        what: &'static str,
        /// The offending value, m.
        value: f64,
    },
    /// A direction vector (normal, axis) is zero or not finite.
    #[error("the {what} vector must be finite and non-zero")]
    BadDirection {
        /// Which vector.
        what: &'static str,
    },
    /// A triangle names a vertex past the end of the vertex list.
    #[error("triangle {triangle} names vertex {index}, but the mesh has {vertices} vertices")]
    MeshIndex {
        /// The triangle.
        triangle: usize,
        /// The offending index.
        index: u32,
        /// The vertex count.
        vertices: usize,
    },
    /// A mesh has holes or inconsistently oriented triangles, so its inside is undefined.
    #[error("mesh {mesh} is not closed: {edges} edges lack an oppositely oriented partner")]
    MeshOpen {
        /// Index of the mesh in the call.
        mesh: usize,
        /// Unpaired directed edges.
        edges: usize,
    },
    /// An STL file could not be read, parsed or written.
    #[error("{file}: {message}")]
    Stl {
        /// The file (or "STL data" for bytes in memory).
        file: String,
        /// What went wrong.
        message: String,
    },
    /// More particles than this sampler will create in one call.
    #[error("the geometry needs {count} particles, above the limit of {limit}")]
    TooManyParticles {
        /// Particles the geometry needs.
        count: f64,
        /// The limit.
        limit: usize,
    },
}
