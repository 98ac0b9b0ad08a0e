//! Wendland C2 and C4 kernels [Wendland 1995; normalisation as in Dehnen & Aly 2012].

use core::marker::PhantomData;

use sph_core::{Real, Space};

use crate::kernel::{Kernel, KernelError, Scales};

/// Wendland C2 kernel, the workspace default.
///
/// `W = alpha_D (1 - q/2)^4 (2q + 1)` for `q = r/h < 2`, zero beyond, with
/// `alpha_2D = 7/(4 pi h^2)`, `alpha_3D = 21/(16 pi h^3)`;
/// `dW/dr = -(5 alpha_D / h) q (1 - q/2)^3`.
///
/// Reference: H. Wendland (1995), Adv. Comput. Math. 4:389-396; normalisation as in
/// W. Dehnen and H. Aly (2012), MNRAS 425:1068-1082. Free of the pairing instability at any
/// neighbor number, which is why Natsui et al. (2020) use it.
///
/// Parameter: smoothing length h, m, finite and > 0 (support radius 2h). The paper uses
/// h = 1.15 d for particle spacing d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2<S: Space> {
    s: Scales<S>,
    _space: PhantomData<S>,
}

/// Wendland C4 kernel.
///
/// `W = alpha_D (1 - q/2)^6 (35/12 q^2 + 3q + 1)` for `q < 2`, with
/// `alpha_2D = 9/(4 pi h^2)`, `alpha_3D = 495/(256 pi h^3)`;
/// `dW/dr = -(14/3)(alpha_D/h) q (1 + 5q/2)(1 - q/2)^5`.
///
/// Reference: as [`WendlandC2`]. Parameter: smoothing length h, m, finite and > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC4<S: Space> {
    s: Scales<S>,
    _space: PhantomData<S>,
}

const PI: f64 = core::f64::consts::PI;

impl<S: Space> WendlandC2<S> {
    /// A C2 kernel with smoothing length `smoothing_length` (h, m, finite and > 0).
    pub fn new(smoothing_length: S::Real) -> Result<Self, KernelError> {
        let s = Scales::new(smoothing_length, 7.0 / (4.0 * PI), 21.0 / (16.0 * PI))?;
        Ok(Self { s, _space: PhantomData })
    }
}

impl<S: Space> WendlandC4<S> {
    /// A C4 kernel with smoothing length `smoothing_length` (h, m, finite and > 0).
    pub fn new(smoothing_length: S::Real) -> Result<Self, KernelError> {
        let s = Scales::new(smoothing_length, 9.0 / (4.0 * PI), 495.0 / (256.0 * PI))?;
        Ok(Self { s, _space: PhantomData })
    }
}

/// `1 - q/2` clamped at zero, from `r`: zero outside the support.
#[inline]
fn one_minus_half_q<S: Space>(s: &Scales<S>, r: S::Real) -> (S::Real, S::Real) {
    let q = r * s.inv_h;
    let t = (S::Real::ONE - S::Real::HALF * q).max(S::Real::ZERO);
    (q, t)
}

impl<S: Space> Kernel<S> for WendlandC2<S> {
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
        let (q, t) = one_minus_half_q(&self.s, r);
        let t2 = t * t;
        self.s.alpha * t2 * t2 * (S::Real::TWO * q + S::Real::ONE)
    }
    #[inline]
    fn grad_factor(&self, r: S::Real) -> S::Real {
        let (_, t) = one_minus_half_q(&self.s, r);
        -S::Real::from_f64(5.0) * self.s.alpha_over_h2 * t * t * t
    }
}

impl<S: Space> Kernel<S> for WendlandC4<S> {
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
        let (q, t) = one_minus_half_q(&self.s, r);
        let t2 = t * t;
        let poly = S::Real::from_f64(35.0 / 12.0) * q * q + S::Real::from_f64(3.0) * q + S::Real::ONE;
        self.s.alpha * t2 * t2 * t2 * poly
    }
    #[inline]
    fn grad_factor(&self, r: S::Real) -> S::Real {
        let (q, t) = one_minus_half_q(&self.s, r);
        let t2 = t * t;
        let lin = S::Real::ONE + S::Real::from_f64(2.5) * q;
        -S::Real::from_f64(14.0 / 3.0) * self.s.alpha_over_h2 * lin * t2 * t2 * t
    }
}

impl<S: Space> crate::FromSmoothingLength<S> for WendlandC2<S> {
    fn from_smoothing_length(smoothing_length: S::Real) -> Result<Self, crate::KernelError> {
        Self::new(smoothing_length)
    }
}

impl<S: Space> crate::FromSmoothingLength<S> for WendlandC4<S> {
    fn from_smoothing_length(smoothing_length: S::Real) -> Result<Self, crate::KernelError> {
        Self::new(smoothing_length)
    }
}
