//! [`SourceSet`]: the particles that contribute to a target's sums, and input checks.

use sph_core::{Csr, NeighborList, Periodicity, Space};

/// Errors from the correction sweeps: inconsistent input lengths (a bug in the caller).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CorrectionError {
    /// An array does not have the length the targets or its source set require.
    #[error("{what}: length {found}, expected {expected}")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
}

/// One set of contributing particles (fluid, a wall, a solid body) and the neighbor list
/// from the targets to it.
///
/// `neighbors.neighbors(i)` are the indices into this set of the particles within the support
/// of target `i`. When the targets are this same set, each target lists itself.
#[derive(Clone, Copy, Debug)]
pub struct SourceSet<'a, S: Space, N: NeighborList = Csr> {
    /// Positions, m.
    pub pos: &'a [S::Vector],
    /// Masses, kg (per unit depth in 2D).
    pub mass: &'a [S::Real],
    /// Densities, kg/m^D, used for the volumes V_j = m_j / rho_j.
    pub density: &'a [S::Real],
    /// Neighbor list from the targets into this set.
    pub neighbors: &'a N,
}

impl<S: Space, N: NeighborList> SourceSet<'_, S, N> {
    /// Checks that this set's arrays agree with each other and its list has `targets` rows.
    pub fn check(&self, targets: usize) -> Result<(), CorrectionError> {
        check_len("source mass", self.pos.len(), self.mass.len())?;
        check_len("source density", self.pos.len(), self.density.len())?;
        check_len("neighbor list targets", targets, self.neighbors.num_targets())
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), CorrectionError> {
    if expected == found { Ok(()) } else { Err(CorrectionError::LengthMismatch { what, expected, found }) }
}

pub(crate) fn check_fields<S: Space, N: NeighborList>(
    sources: &[SourceSet<'_, S, N>],
    fields: &[&[S::Real]],
) -> Result<(), CorrectionError> {
    check_len("field sets", sources.len(), fields.len())?;
    sources.iter().zip(fields).try_for_each(|(s, f)| check_len("source field", s.pos.len(), f.len()))
}

/// The inputs shared by every sweep: target positions, the contributing sets, and periodicity.
#[derive(Clone, Copy, Debug)]
pub struct Neighborhood<'a, S: Space, N: NeighborList = Csr> {
    /// Target positions, m; target `i` is row `i` of every source set's neighbor list.
    pub targets: &'a [S::Vector],
    /// The contributing particle sets.
    pub sources: &'a [SourceSet<'a, S, N>],
    /// Periodic axes, for minimum-image displacements.
    pub periodic: &'a Periodicity<S>,
}

impl<S: Space, N: NeighborList> Neighborhood<'_, S, N> {
    /// Checks every source set against the number of targets.
    pub fn check(&self) -> Result<(), CorrectionError> {
        self.sources.iter().try_for_each(|s| s.check(self.targets.len()))
    }
}
