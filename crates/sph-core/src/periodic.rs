//! Periodic axes and minimum-image displacements.

use crate::{Real, Space, Vector};

/// Errors in a periodic box description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PeriodicError {
    /// A periodic axis has a non-positive or non-finite length.
    #[error("periodic axis {axis}: length {length} m must be finite and positive")]
    LengthNotPositive {
        /// The axis (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// The offending length, m.
        length: f64,
    },
    /// The lower corner is not finite.
    #[error("periodic axis {axis}: origin {origin} m is not finite")]
    OriginNotFinite {
        /// The axis.
        axis: usize,
        /// The offending coordinate, m.
        origin: f64,
    },
}

/// Which axes wrap around, and the box they wrap in.
///
/// A periodic axis `k` identifies `x_k` with `x_k + length_k`; displacements between particles
/// use the minimum image. Non-periodic axes ignore `origin` and `length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodicity<S: Space> {
    origin: S::Vector,
    length: S::Vector,
    periodic: [bool; 3],
}

impl<S: Space> Default for Periodicity<S> {
    fn default() -> Self {
        Self::none()
    }
}

impl<S: Space> Periodicity<S> {
    /// No periodic axis.
    pub fn none() -> Self {
        Self { origin: S::Vector::ZERO, length: S::Vector::ZERO, periodic: [false; 3] }
    }

    /// Periodic along the axes where `periodic[k]` is true, over `[origin_k, origin_k + length_k)`.
    ///
    /// `origin` in m (finite); `length` in m, finite and > 0 on every periodic axis. Entries of
    /// `periodic` beyond the dimension are ignored.
    pub fn new(origin: S::Vector, length: S::Vector, periodic: [bool; 3]) -> Result<Self, PeriodicError> {
        let mut flags = [false; 3];
        for axis in 0..S::DIM {
            if !periodic[axis] {
                continue;
            }
            let l = length[axis];
            if !(l.is_finite() && l > S::Real::ZERO) {
                return Err(PeriodicError::LengthNotPositive { axis, length: l.to_f64() });
            }
            if !origin[axis].is_finite() {
                return Err(PeriodicError::OriginNotFinite { axis, origin: origin[axis].to_f64() });
            }
            flags[axis] = true;
        }
        Ok(Self { origin, length, periodic: flags })
    }

    /// True if axis `k` is periodic.
    #[inline]
    pub fn is_periodic(&self, k: usize) -> bool {
        self.periodic[k]
    }

    /// True if any axis is periodic.
    #[inline]
    pub fn any(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// Lower corner of the periodic box, m.
    pub fn origin(&self) -> S::Vector {
        self.origin
    }

    /// Box lengths, m (meaningful on periodic axes only).
    pub fn length(&self) -> S::Vector {
        self.length
    }

    /// Minimum-image displacement `x_i - x_j`, m.
    #[inline]
    pub fn displacement(&self, x_i: S::Vector, x_j: S::Vector) -> S::Vector {
        let mut d = x_i - x_j;
        if self.any() {
            for k in 0..S::DIM {
                if self.periodic[k] {
                    let l = self.length[k];
                    let dk = d[k];
                    d[k] = dk - l * (dk / l + S::Real::HALF).floor();
                }
            }
        }
        d
    }

    /// `x` wrapped into the box on periodic axes, m.
    #[inline]
    pub fn wrap(&self, x: S::Vector) -> S::Vector {
        let mut y = x;
        for k in 0..S::DIM {
            if self.periodic[k] {
                let l = self.length[k];
                let t = y[k] - self.origin[k];
                let mut w = t - l * (t / l).floor();
                if w >= l {
                    w -= l;
                }
                y[k] = self.origin[k] + w;
            }
        }
        y
    }
}
