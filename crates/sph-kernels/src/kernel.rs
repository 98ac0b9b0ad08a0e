//! The [`Kernel`] trait and the shared constants of radially symmetric kernels.

use core::fmt::Debug;

use sph_core::{Real, Space, Vector};

/// Errors constructing a kernel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KernelError {
    /// The smoothing length is zero, negative or not finite.
    #[error("smoothing length {smoothing_length} m must be finite and positive")]
    SmoothingLengthNotPositive {
        /// The offending smoothing length h, m.
        smoothing_length: f64,
    },
}

/// A radially symmetric smoothing kernel `W(r, h) = alpha_D w(q)`, `q = r/h`, with compact
/// support `r < support_radius()`.
///
/// All kernels here have support radius 2h. `i` receives, `j` contributes:
/// `grad_w(x_ij)` is the gradient of `W(|x_i - x_j|)` with respect to `x_i`.
pub trait Kernel<S: Space>: Copy + Debug + Send + Sync {
    /// Smoothing length h, m.
    fn smoothing_length(&self) -> S::Real;
    /// Support radius (2h), m: `W = 0` for `r >= support_radius`.
    fn support_radius(&self) -> S::Real;
    /// Kernel value W(r), 1/m^D. `r` in m, `r >= 0`.
    fn w(&self, r: S::Real) -> S::Real;
    /// Radial derivative dW/dr, 1/m^(D+1); `r * grad_factor(r)` unless a kernel overrides it.
    #[inline]
    fn dw_dr(&self, r: S::Real) -> S::Real {
        r * self.grad_factor(r)
    }
    /// `(1/r) dW/dr`, 1/m^(D+2), finite at `r = 0`; `grad_w(x) = x * grad_factor(|x|)`.
    fn grad_factor(&self, r: S::Real) -> S::Real;
    /// Gradient with respect to `x_i` of `W(|x_ij|)`, 1/m^(D+1); zero at `x_ij = 0`.
    #[inline]
    fn grad_w(&self, x_ij: S::Vector) -> S::Vector {
        x_ij * self.grad_factor(x_ij.length())
    }
}

/// A kernel family that can be built from a smoothing length alone, so that a solver's builder
/// can construct the kernel once it knows h.
///
/// Implemented by [`WendlandC2`](crate::WendlandC2), [`WendlandC4`](crate::WendlandC4) and
/// [`CubicSpline`](crate::CubicSpline); a user kernel implements it in one line.
pub trait FromSmoothingLength<S: Space>: Kernel<S> + Sized {
    /// The kernel with smoothing length `smoothing_length` (h, m, finite and > 0).
    fn from_smoothing_length(smoothing_length: S::Real) -> Result<Self, KernelError>;
}

/// Precomputed scale factors shared by the kernels: `h`, `1/h`, `alpha_D`, `alpha_D / h^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Scales<S: Space> {
    pub h: S::Real,
    pub inv_h: S::Real,
    pub support: S::Real,
    /// alpha_D (includes 1/h^D), 1/m^D.
    pub alpha: S::Real,
    /// alpha_D / h^2, for `grad_factor`.
    pub alpha_over_h2: S::Real,
}

impl<S: Space> Scales<S> {
    /// `sigma` is the dimensionless normalisation, alpha_D = sigma / h^D.
    pub fn new(smoothing_length: S::Real, sigma_2d: f64, sigma_3d: f64) -> Result<Self, KernelError> {
        let h = smoothing_length;
        if !(h.is_finite() && h > S::Real::ZERO) {
            return Err(KernelError::SmoothingLengthNotPositive { smoothing_length: h.to_f64() });
        }
        let hf = h.to_f64();
        let alpha = if S::DIM == 2 { sigma_2d / (hf * hf) } else { sigma_3d / (hf * hf * hf) };
        let alpha_s = S::Real::from_f64(alpha);
        Ok(Self {
            h,
            inv_h: S::Real::from_f64(1.0 / hf),
            support: S::Real::from_f64(2.0 * hf),
            alpha: alpha_s,
            alpha_over_h2: S::Real::from_f64(alpha / (hf * hf)),
        })
    }
}
