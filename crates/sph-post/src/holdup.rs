//! Static and dynamic holdup, and vertical volume profiles.

use sph_core::{Real, Space, Vector};

use crate::error::{PostError, positive, same_len};

/// Classifies liquid particles as static (held up) or dynamic (physics.md §A.7): a particle is
/// static once its speed has stayed below `speed` for at least `window` of simulated time.
///
/// Defaults of physics.md: `speed = 1e-3` m/s, `window = 0.05` s. Feed it every output (or every
/// step) with [`update`](Self::update); sampling coarser than the window makes it lenient.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticClassifier {
    speed: f64,
    window: f64,
    /// Time each particle last moved at or above `speed`, s.
    last_moving: Vec<f64>,
    time: f64,
}

impl StaticClassifier {
    /// A classifier with threshold `speed` (m/s, > 0) and `window` (s, > 0).
    ///
    /// Errors: [`PostError::NotPositive`].
    pub fn new(speed: f64, window: f64) -> Result<Self, PostError> {
        Ok(Self {
            speed: positive("static speed threshold", speed)?,
            window: positive("static window", window)?,
            last_moving: Vec::new(),
            time: f64::NEG_INFINITY,
        })
    }

    /// The speed threshold (m/s) and window (s).
    pub fn parameters(&self) -> (f64, f64) {
        (self.speed, self.window)
    }

    /// Records the velocities (m/s) at `time` (s). The first call, or a call with a different
    /// particle count, restarts every particle's window at `time` (after removing particles,
    /// call [`retain`](Self::retain) first).
    pub fn update<S: Space>(&mut self, time: f64, vel: &[S::Vector]) {
        if self.last_moving.len() != vel.len() {
            self.last_moving = vec![time; vel.len()];
        }
        let s2 = self.speed * self.speed;
        for (t, v) in self.last_moving.iter_mut().zip(vel) {
            if v.length_squared().to_f64() >= s2 {
                *t = time;
            }
        }
        self.time = time;
    }

    /// Follows a removal of particles (an outflow): keeps the records whose `keep` entry is
    /// true, in order. Does nothing if `keep` does not have one entry per recorded particle.
    pub fn retain(&mut self, keep: &[bool]) {
        if keep.len() == self.last_moving.len() {
            let mut k = keep.iter();
            self.last_moving.retain(|_| *k.next().unwrap_or(&false));
        }
    }

    /// Whether each particle counts as static at the last update.
    pub fn is_static(&self) -> Vec<bool> {
        self.last_moving.iter().map(|&t| self.time - t >= self.window).collect()
    }
}

/// Liquid holdup per unit bed volume (m^3/m^3): `total = static + dynamic`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Holdup {
    /// All liquid inside the bed region, over the bed volume.
    pub total: f64,
    /// Static liquid inside the bed region, over the bed volume.
    pub static_: f64,
    /// `total - static_`.
    pub dynamic: f64,
}

/// Holdup fractions of the particles with volumes `volume` (m^3): those with `in_bed` count
/// towards `total`, those also `is_static` towards `static_`; `bed_volume` (m^3, > 0) is the
/// packed-bed volume (solid and pores).
///
/// Errors: [`PostError::LengthMismatch`], [`PostError::NotPositive`] (bed volume).
pub fn holdup<T: Real>(
    volume: &[T],
    in_bed: &[bool],
    is_static: &[bool],
    bed_volume: f64,
) -> Result<Holdup, PostError> {
    same_len("in_bed", in_bed.len(), volume.len())?;
    same_len("is_static", is_static.len(), volume.len())?;
    positive("bed volume", bed_volume)?;
    let (mut total, mut held) = (0.0, 0.0);
    for ((v, &b), &s) in volume.iter().zip(in_bed).zip(is_static) {
        if b {
            total += v.to_f64();
            if s {
                held += v.to_f64();
            }
        }
    }
    let (total, static_) = (total / bed_volume, held / bed_volume);
    Ok(Holdup { total, static_, dynamic: total - static_ })
}

/// Liquid volume (m^3) per slab `[z0 + k dz, z0 + (k + 1) dz)` along `axis` (0, 1 or 2), for
/// `bins` slabs; particles outside are not counted (physics.md §A.7; the paper's Fig. 3 and 4
/// with z from the bed bottom). Summed over slabs it is the volume of the particles inside.
///
/// Errors: [`PostError::LengthMismatch`], [`PostError::NotPositive`] (dz),
/// [`PostError::NoBins`].
pub fn vertical_profile<S: Space>(
    pos: &[S::Vector],
    volume: &[S::Real],
    axis: usize,
    z0: f64,
    dz: f64,
    bins: usize,
) -> Result<Vec<f64>, PostError> {
    same_len("volume", volume.len(), pos.len())?;
    positive("slab thickness", dz)?;
    if bins == 0 {
        return Err(PostError::NoBins);
    }
    let axis = axis.min(S::DIM - 1);
    let mut out = vec![0.0; bins];
    for (x, v) in pos.iter().zip(volume) {
        let k = ((x.to_components()[axis].to_f64() - z0) / dz).floor();
        if k >= 0.0 && (k as usize) < bins {
            out[k as usize] += v.to_f64();
        }
    }
    Ok(out)
}
