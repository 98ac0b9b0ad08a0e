//! Gradients of fields: the plain SPH difference gradient, the gradient-correction matrix
//! B_i^-1 that makes it exact for linear fields, and the MLS interpolant of a field.

use sph_core::{Matrix, NeighborList, Par, Real, Space, Vector};

use crate::density::for_each_neighbor;
use crate::source::{CorrectionError, Neighborhood, check_fields, check_len};
use crate::{Kernel, MlsConfig, mls_correction_at};

/// Default largest Frobenius condition number of the moment matrix M_i accepted by
/// [`gradient_correction_at`]; dimensionless.
pub const DEFAULT_MAX_GRADIENT_CONDITION: f64 = 1e6;

/// The moment matrix `M_i = sum_j V_j grad_i W_ij (x_j - x_i)^T` of target `i` (dimensionless).
///
/// The bulk lattice value of its diagonal is the "gradient consistency" of physics.md §A.1
/// (0.9679 in 2D, 0.9941 in 3D for Wendland C2 at h/d = 1.15); the exact continuum value is the
/// identity.
pub fn gradient_moment_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
) -> S::Matrix {
    let mut m = S::Matrix::ZERO;
    for_each_neighbor(hood, i, |_, src, j, x_ij| {
        let v_j = src.mass[j] / src.density[j];
        m = m + S::Matrix::outer(kernel.grad_w(x_ij), -x_ij).scale(v_j);
    });
    m
}

/// The gradient correction `L_i = M_i^-1` (Bonet & Lok 1999; Randles & Libersky 1996), or
/// `None` when `M_i` is singular or its Frobenius condition number `||M|| ||M^-1||` exceeds
/// `max_condition` (dimensionless, > 1; [`DEFAULT_MAX_GRADIENT_CONDITION`] is a good default).
///
/// With it, [`gradient_at`] reproduces the gradient of any linear field exactly.
pub fn gradient_correction_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    max_condition: f64,
) -> Option<S::Matrix> {
    let m = gradient_moment_at(kernel, hood, i);
    let det = m.determinant();
    if det == S::Real::ZERO || !det.is_finite() {
        return None;
    }
    let inv = m.inverse();
    let cond = (m.frobenius_norm() * inv.frobenius_norm()).to_f64();
    (inv.is_finite() && cond <= max_condition).then_some(inv)
}

/// Gradient correction of every target into `out`; the identity where
/// [`gradient_correction_at`] returns `None` (plain, uncorrected gradient there).
pub fn gradient_correction_into<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    max_condition: f64,
    par: Par,
    out: &mut [S::Matrix],
) -> Result<(), CorrectionError> {
    hood.check()?;
    check_len("correction output", hood.targets.len(), out.len())?;
    par.for_each_mut(out, |i, l| {
        *l = gradient_correction_at(kernel, hood, i, max_condition).unwrap_or(S::Matrix::IDENTITY);
    });
    Ok(())
}

/// The SPH gradient of a field at target `i`: `L_i sum_j V_j (f_j - f_i) grad_i W_ij`.
///
/// `f_i` is the field at the target; `fields[s][j]` at source `j` of set `s`. With
/// `correction = Some(L_i)` from [`gradient_correction_at`] the result is exact for linear
/// fields; with `None` it is the plain difference gradient. Units: field unit per m.
pub fn gradient_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    f_i: S::Real,
    fields: &[&[S::Real]],
    correction: Option<&S::Matrix>,
) -> Result<S::Vector, CorrectionError> {
    check_fields(hood.sources, fields)?;
    let mut g = S::Vector::ZERO;
    for_each_neighbor(hood, i, |set, src, j, x_ij| {
        let v_j = src.mass[j] / src.density[j];
        g += kernel.grad_w(x_ij) * (v_j * (fields[set][j] - f_i));
    });
    Ok(correction.map_or(g, |l| *l * g))
}

/// The MLS interpolant of a field at target `i`: `sum_j V_j f_j W~_ij` (first-order
/// consistent), falling back to the Shepard interpolant `sum V f W / sum V W` where the MLS
/// correction is unavailable. `None` when no neighbor contributes.
pub fn mls_interpolate_at<S: Space, K: Kernel<S>, N: NeighborList>(
    kernel: &K,
    hood: &Neighborhood<'_, S, N>,
    i: usize,
    fields: &[&[S::Real]],
    config: &MlsConfig,
) -> Result<Option<S::Real>, CorrectionError> {
    check_fields(hood.sources, fields)?;
    let correction = mls_correction_at(kernel, hood, i, config).ok();
    let (mut num, mut den) = (S::Real::ZERO, S::Real::ZERO);
    for_each_neighbor(hood, i, |set, src, j, x_ij| {
        let w = kernel.w(x_ij.length());
        let v_j = src.mass[j] / src.density[j];
        num += v_j * fields[set][j] * correction.map_or(w, |c| c.corrected(w, x_ij));
        den += v_j * w;
    });
    if correction.is_some() {
        return Ok(Some(num));
    }
    Ok((den > S::Real::ZERO).then(|| num / den))
}
