//! Errors of the post-processing functions.

/// Bad input to a post-processing function, naming the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PostError {
    /// Two arrays that must have one entry per particle differ in length.
    #[error("{what}: {got} entries, expected {expected} (one per particle)")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The particle count.
        expected: usize,
    },
    /// A length, speed, time or volume parameter is not finite and positive.
    #[error("{what} = {value} must be finite and positive")]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A position or volume is not finite.
    #[error("{what} of particle {index} is not finite")]
    NotFinite {
        /// Which quantity.
        what: &'static str,
        /// The particle.
        index: usize,
    },
    /// A solid particle names a piece beyond the piece count.
    #[error("piece index {piece} of solid particle {index} is not below the piece count {pieces}")]
    PieceOutOfRange {
        /// The solid particle.
        index: usize,
        /// Its piece index.
        piece: u32,
        /// The piece count.
        pieces: usize,
    },
    /// A vertical axis outside 0..3, or a projection asked of a 2D particle set.
    #[error("vertical axis {axis} of a {dim}D particle set: projections need 3D and an axis 0, 1 or 2")]
    BadAxis {
        /// The requested axis.
        axis: usize,
        /// The particle set's dimension.
        dim: usize,
    },
    /// A histogram or profile with no bins.
    #[error("at least one bin is needed")]
    NoBins,
    /// Neighbor search refused the particle set.
    #[error(transparent)]
    Neighbors(#[from] sph_neighbors::NeighborError),
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, PostError> {
    if value.is_finite() && value > 0.0 { Ok(value) } else { Err(PostError::NotPositive { what, value }) }
}

pub(crate) fn same_len(what: &'static str, got: usize, expected: usize) -> Result<(), PostError> {
    if got == expected { Ok(()) } else { Err(PostError::LengthMismatch { what, got, expected }) }
}
