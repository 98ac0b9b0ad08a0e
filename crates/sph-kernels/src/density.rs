//! Density estimates: plain summation, Shepard normalisation, and the first-order MLS (CLS)
//! density with its Shepard fallback (physics.md §A.2).

use sph_core::{NeighborList, Par, Real, Space, Vector};

use crate::Kernel;
use crate::small::{MAX_N, SmallMat};
use crate::source::{CorrectionError, Neighborhood, SourceSet, check_len};

/// Calls `f(set_index, source_set, j, x_ij)` for every neighbor `j` of target `i` in every source set.
#[inline]
pub(crate) fn for_each_neighbor<S: Space, N: NeighborList>(
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    mut f: impl FnMut(usize, &SourceSet<'_, S, N>, usize, S::Vector),
) {
    let x_i = hood.targets[i];
    for (set, src) in hood.sources.iter().enumerate() {
        for &j in src.neighbors.neighbors(i) {
            let j = j as usize;
            f(set, src, j, hood.periodic.displacement(x_i, src.pos[j]));
        }
    }
}

/// Plain summation density `rho_i = sum_j m_j W_ij` (Natsui et al. 2020, Eq. 3), kg/m^D.
///
/// Biased low at free surfaces (0.822 rho0 at a flat 2D surface for Wendland C2 at h/d = 1.15)
/// and by about 2 % in the bulk of a lattice at that ratio; see [`mls_density_at`].
pub fn summation_density_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
) -> S::Real {
    let mut rho = S::Real::ZERO;
    for_each_neighbor(hood, i, |_, src, j, x_ij| {
        rho += src.mass[j] * kernel.w(x_ij.length());
    });
    rho
}

/// Shepard-normalised density `rho_i = sum_j m_j W_ij / sum_j V_j W_ij`, `V_j = m_j / rho_j`.
///
/// Zeroth-order consistent: exact for a uniform density. `None` when no neighbor contributes.
pub fn shepard_density_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
) -> Option<S::Real> {
    let (mut num, mut den) = (S::Real::ZERO, S::Real::ZERO);
    for_each_neighbor(hood, i, |_, src, j, x_ij| {
        let w = kernel.w(x_ij.length());
        num += src.mass[j] * w;
        den += src.mass[j] / src.density[j] * w;
    });
    (den > S::Real::ZERO).then(|| num / den)
}

/// Settings of the MLS density correction.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct MlsConfig {
    /// Largest accepted 1-norm condition number of the moment matrix A_i before falling back
    /// to Shepard; dimensionless, default 1e6, range (1, inf). Moments are built from
    /// `x_ij / h`, so the number does not depend on units; an interior particle of a square
    /// lattice (Wendland C4, h/d = 1.15) has 4.98. Where MLS is the density at every step,
    /// the ill-conditioned matrices of particles near a free surface make the density there
    /// a stiff function of positions: a cohesive 2D drop released at rest rings and blows up
    /// within 0.05 s at 1e6, stays stirred at 1e3 and 100, and rests at 10 (docs/robustness.md);
    /// the Shepard fallback, however, loses the linear part of a density field, so 10 spoils
    /// hydrostatic columns.
    pub max_condition: f64,
    /// Fewest contributing neighbors (self included) for MLS; 0 (default) means D + 2.
    pub min_neighbors: usize,
}

impl Default for MlsConfig {
    fn default() -> Self {
        Self { max_condition: 1e6, min_neighbors: 0 }
    }
}

impl MlsConfig {
    /// Sets [`MlsConfig::max_condition`].
    pub fn with_max_condition(mut self, max_condition: f64) -> Self {
        self.max_condition = max_condition;
        self
    }
    /// Sets [`MlsConfig::min_neighbors`].
    pub fn with_min_neighbors(mut self, min_neighbors: usize) -> Self {
        self.min_neighbors = min_neighbors;
        self
    }
    fn min_for<S: Space>(&self) -> usize {
        if self.min_neighbors == 0 { S::DIM + 2 } else { self.min_neighbors }
    }
}

/// Why the MLS correction was not used for a particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fallback {
    /// Fewer contributing neighbors than [`MlsConfig::min_neighbors`].
    TooFewNeighbors,
    /// The moment matrix is singular (e.g. collinear neighbors).
    Singular,
    /// The moment matrix's condition number exceeds [`MlsConfig::max_condition`].
    IllConditioned,
}

/// Which estimate produced a particle's density.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DensityMethod {
    /// First-order MLS.
    #[default]
    Mls,
    /// Shepard normalisation, for the given reason.
    Shepard(Fallback),
    /// No neighbor contributed; the previous density was kept.
    Unchanged,
}

/// The first-order MLS correction of target `i`: `W~_ij = (beta_0 + beta . x_ij) W_ij`.
///
/// `beta = A_i^-1 e_0` with `A_i = sum_j V_j W_ij p_ij p_ij^T`, `p_ij = [1, x_ij]`
/// (Dilts 1999; Colagrossi & Landrini 2003). The corrected kernel reproduces constant and
/// linear fields exactly: `sum_j V_j W~_ij = 1` and `sum_j V_j W~_ij x_j = x_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MlsCorrection<S: Space> {
    /// beta_0, dimensionless.
    pub beta0: S::Real,
    /// beta_1..D, 1/m.
    pub beta: S::Vector,
}

impl<S: Space> MlsCorrection<S> {
    /// The corrected kernel value `(beta_0 + beta . x_ij) W_ij`.
    #[inline]
    pub fn corrected(&self, w: S::Real, x_ij: S::Vector) -> S::Real {
        (self.beta0 + self.beta.dot(x_ij)) * w
    }
}

/// Computes the MLS correction of target `i`, or the reason it is unavailable.
pub fn mls_correction_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    config: &MlsConfig,
) -> Result<MlsCorrection<S>, Fallback> {
    let n = S::DIM + 1;
    let inv_h = kernel.smoothing_length().recip();
    let mut a = SmallMat::<S::Real>::zeros(n);
    let mut count = 0usize;
    for_each_neighbor(hood, i, |_, src, j, x_ij| {
        let w = kernel.w(x_ij.length());
        if w > S::Real::ZERO {
            count += 1;
            let mut p = [S::Real::ZERO; MAX_N];
            p[0] = S::Real::ONE;
            for k in 0..S::DIM {
                p[k + 1] = x_ij[k] * inv_h;
            }
            a.add_outer(&p, src.mass[j] / src.density[j] * w);
        }
    });
    if count < config.min_for::<S>() {
        return Err(Fallback::TooFewNeighbors);
    }
    let (inv, cond) = a.inverse_with_condition().ok_or(Fallback::Singular)?;
    if cond.to_f64() > config.max_condition {
        return Err(Fallback::IllConditioned);
    }
    let mut beta = S::Vector::ZERO;
    for k in 0..S::DIM {
        beta[k] = inv.a[k + 1][0] * inv_h;
    }
    Ok(MlsCorrection { beta0: inv.a[0][0], beta })
}

/// The first-order MLS (CLS) density `rho_i = sum_j m_j W~_ij` of target `i`, kg/m^D, with the
/// Shepard fallback for sparse or ill-conditioned neighborhoods (physics.md §A.2).
///
/// On a lattice of uniform density this returns rho0 to round-off in the bulk, at free
/// surfaces, corners and walls. `None` (with [`DensityMethod::Unchanged`]) only when no
/// neighbor contributes at all.
pub fn mls_density_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    config: &MlsConfig,
) -> (Option<S::Real>, DensityMethod) {
    match mls_correction_at(kernel, hood, i, config) {
        Ok(c) => {
            let mut rho = S::Real::ZERO;
            for_each_neighbor(hood, i, |_, src, j, x_ij| {
                rho += src.mass[j] * c.corrected(kernel.w(x_ij.length()), x_ij);
            });
            (Some(rho), DensityMethod::Mls)
        }
        Err(reason) => match shepard_density_at(kernel, hood, i) {
            Some(rho) => (Some(rho), DensityMethod::Shepard(reason)),
            None => (None, DensityMethod::Unchanged),
        },
    }
}

/// Summation density of every target into `out` (kg/m^D); see [`summation_density_at`].
pub fn summation_density_into<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    par: Par,
    out: &mut [S::Real],
) -> Result<(), CorrectionError> {
    hood.check()?;
    check_len("density output", hood.targets.len(), out.len())?;
    par.for_each_mut(out, |i, rho| {
        *rho = summation_density_at(kernel, hood, i);
    });
    Ok(())
}

/// MLS density of every target into `density` (kg/m^D), recording each particle's method.
///
/// `density` holds the previous densities on entry; a target with no contributing neighbor
/// keeps its value ([`DensityMethod::Unchanged`]). The sweep reads the sources while it writes
/// `density`, so the targets' own density column enters the sources as a copy.
pub fn mls_density_into<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    config: &MlsConfig,
    par: Par,
    density: &mut [S::Real],
    method: &mut [DensityMethod],
) -> Result<(), CorrectionError> {
    hood.check()?;
    check_len("density output", hood.targets.len(), density.len())?;
    check_len("method output", hood.targets.len(), method.len())?;
    par.for_each_mut2(density, method, |i, rho, m| {
        let (value, how) = mls_density_at(kernel, hood, i, config);
        if let Some(v) = value {
            *rho = v;
        }
        *m = how;
    });
    Ok(())
}
