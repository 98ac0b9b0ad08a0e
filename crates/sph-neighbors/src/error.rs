//! [`NeighborError`].

/// Errors building a cell grid or a neighbor list.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NeighborError {
    /// The search radius is zero, negative or not finite.
    #[error("search radius {radius} m must be finite and positive")]
    RadiusNotPositive {
        /// The offending radius, m.
        radius: f64,
    },
    /// A periodic axis is shorter than twice the search radius, so a particle could meet two
    /// images of the same neighbor.
    #[error("periodic axis {axis}: length {length} m is below twice the search radius {radius} m")]
    PeriodicBoxTooSmall {
        /// The axis.
        axis: usize,
        /// The axis length, m.
        length: f64,
        /// The search radius, m.
        radius: f64,
    },
    /// A position is NaN or infinite.
    #[error("{set} particle {index}: position is not finite")]
    NonFinitePosition {
        /// `"source"` or `"target"`.
        set: &'static str,
        /// Index of the particle.
        index: usize,
    },
    /// A Verlet list does not belong to the particle sets it is restricted for: another number
    /// of targets, or a source index beyond the source set (see [`crate::restrict_into`]).
    #[error("neighbor list of {listed} targets does not fit the {targets} particles given")]
    ListMismatch {
        /// Particles given (targets, or sources when an index is out of range).
        targets: usize,
        /// Targets the list has.
        listed: usize,
    },
    /// More particles than 32-bit neighbor indices can address.
    #[error("{count} particles exceed the limit of {limit}")]
    TooManyParticles {
        /// Particles given.
        count: usize,
        /// The limit.
        limit: usize,
    },
}
