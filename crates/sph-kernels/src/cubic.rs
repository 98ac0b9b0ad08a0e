//! The cubic B-spline (M4) kernel, a baseline for comparison.

use core::marker::PhantomData;

use sph_core::{Real, Space};

use crate::kernel::{Kernel, KernelError, Scales};

/// Cubic B-spline (M4) kernel with support 2h, the classic SPH baseline.
///
/// `w(q) = 1 - 3/2 q^2 + 3/4 q^3` for `q < 1`, `1/4 (2 - q)^3` for `1 <= q < 2`, zero beyond;
/// `W = alpha_D w(q)` with `alpha_2D = 10/(7 pi h^2)`, `alpha_3D = 1/(pi h^3)`.
///
/// Reference: J.J. Monaghan and J.C. Lattanzio (1985), Astron. Astrophys. 149:135-143.
/// Unlike the Wendland kernels it is prone to the pairing instability at large neighbor numbers
/// (Dehnen & Aly 2012). Parameter: smoothing length h, m, finite and > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline<S: Space> {
    s: Scales<S>,
    _space: PhantomData<S>,
}

impl<S: Space> CubicSpline<S> {
    /// A cubic spline with smoothing length `smoothing_length` (h, m, finite and > 0).
    pub fn new(smoothing_length: S::Real) -> Result<Self, KernelError> {
        let pi = core::f64::consts::PI;
        let s = Scales::new(smoothing_length, 10.0 / (7.0 * pi), 1.0 / pi)?;
        Ok(Self { s, _space: PhantomData })
    }
}

impl<S: Space> Kernel<S> for CubicSpline<S> {
    #[inline]
    fn smoothing_length(&self) -> S::Real {
        self.s.h
    }
    #[inline]
    fn support_radius(&self) -> S::Real {
        self.s.support
    }
    #[inline]
    fn w(&self, r: S::Real) -> S::Real {
        let q = r * self.s.inv_h;
        let two = S::Real::TWO;
        let w = if q < S::Real::ONE {
            S::Real::ONE - S::Real::from_f64(1.5) * q * q + S::Real::from_f64(0.75) * q * q * q
        } else if q < two {
            let t = two - q;
            S::Real::from_f64(0.25) * t * t * t
        } else {
            S::Real::ZERO
        };
        self.s.alpha * w
    }
    #[inline]
    fn grad_factor(&self, r: S::Real) -> S::Real {
        let q = r * self.s.inv_h;
        let two = S::Real::TWO;
        let f = if q < S::Real::ONE {
            S::Real::from_f64(-3.0) + S::Real::from_f64(2.25) * q
        } else if q < two {
            let t = two - q;
            S::Real::from_f64(-0.75) * t * t / q
        } else {
            S::Real::ZERO
        };
        self.s.alpha_over_h2 * f
    }
}

impl<S: Space> crate::FromSmoothingLength<S> for CubicSpline<S> {
    fn from_smoothing_length(smoothing_length: S::Real) -> Result<Self, crate::KernelError> {
        Self::new(smoothing_length)
    }
}
