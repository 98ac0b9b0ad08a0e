//! Structure-of-arrays particle storage with disjoint mutable borrows and byte views.

use crate::{Real, Space, Vector};

/// Errors from adding particles or permuting a particle store.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParticleError {
    /// A position or velocity component is NaN or infinite.
    #[error("particle {index}: {quantity} is not finite")]
    NonFiniteVector {
        /// Index the particle would have had.
        index: usize,
        /// `"position"` or `"velocity"`.
        quantity: &'static str,
    },
    /// The mass is zero, negative or not finite.
    #[error("particle {index}: mass {mass} kg must be finite and positive")]
    MassNotPositive {
        /// Index the particle would have had.
        index: usize,
        /// The offending mass, kg.
        mass: f64,
    },
    /// The density is zero, negative or not finite.
    #[error("particle {index}: density {density} kg/m^D must be finite and positive")]
    DensityNotPositive {
        /// Index the particle would have had.
        index: usize,
        /// The offending density, kg/m^3 (kg/m^2 in 2D).
        density: f64,
    },
    /// A permutation has the wrong length or is not a bijection.
    #[error("permutation of length {len} is invalid for {particles} particles")]
    InvalidPermutation {
        /// Length of the permutation given.
        len: usize,
        /// Number of particles in the store.
        particles: usize,
    },
}

/// The initial state of one particle, for [`Particles::try_push`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit<S: Space> {
    /// Position, m.
    pub pos: S::Vector,
    /// Velocity, m/s.
    pub vel: S::Vector,
    /// Mass, kg (kg/m in 2D, i.e. per unit depth); finite and > 0.
    pub mass: S::Real,
    /// Density, kg/m^3 (kg/m^2 in 2D); finite and > 0.
    pub density: S::Real,
}

/// Names of the built-in columns, for byte views and reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Column {
    /// Positions, m.
    Pos,
    /// Velocities, m/s.
    Vel,
    /// Accelerations, m/s^2.
    Acc,
    /// Masses, kg.
    Mass,
    /// Densities, kg/m^D.
    Density,
    /// Pressures, Pa.
    Pressure,
}

/// One set of particles (a fluid phase, a wall, a solid body) stored as columns.
///
/// Every column has [`Particles::len`] entries. Columns are plain `Pod` arrays: they can be
/// viewed as bytes with [`Particles::column_bytes`] for output and checkpoints without copying.
/// Passes get disjoint mutable borrows of all columns at once from [`Particles::split_mut`].
#[derive(Clone, Debug, Default)]
pub struct Particles<S: Space> {
    pos: Vec<S::Vector>,
    vel: Vec<S::Vector>,
    acc: Vec<S::Vector>,
    mass: Vec<S::Real>,
    density: Vec<S::Real>,
    pressure: Vec<S::Real>,
}

/// Disjoint mutable borrows of every column of a [`Particles`] store.
///
/// Obtained from [`Particles::split_mut`]; lengths cannot change through it.
#[derive(Debug)]
pub struct ParticlesMut<'a, S: Space> {
    /// Positions, m.
    pub pos: &'a mut [S::Vector],
    /// Velocities, m/s.
    pub vel: &'a mut [S::Vector],
    /// Accelerations, m/s^2.
    pub acc: &'a mut [S::Vector],
    /// Masses, kg.
    pub mass: &'a mut [S::Real],
    /// Densities, kg/m^D.
    pub density: &'a mut [S::Real],
    /// Pressures, Pa.
    pub pressure: &'a mut [S::Real],
}

impl<S: Space> Particles<S> {
    /// An empty store.
    pub fn new() -> Self {
        Self {
            pos: Vec::new(),
            vel: Vec::new(),
            acc: Vec::new(),
            mass: Vec::new(),
            density: Vec::new(),
            pressure: Vec::new(),
        }
    }

    /// An empty store with room for `n` particles in every column.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            pos: Vec::with_capacity(n),
            vel: Vec::with_capacity(n),
            acc: Vec::with_capacity(n),
            mass: Vec::with_capacity(n),
            density: Vec::with_capacity(n),
            pressure: Vec::with_capacity(n),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when the store holds no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds one particle (zero acceleration and pressure) and returns its index.
    ///
    /// Rejects non-finite positions or velocities and non-positive or non-finite mass or
    /// density; the store is unchanged on error.
    pub fn try_push(&mut self, p: ParticleInit<S>) -> Result<usize, ParticleError> {
        let index = self.len();
        validate_init(index, &p)?;
        self.pos.push(p.pos);
        self.vel.push(p.vel);
        self.acc.push(S::Vector::ZERO);
        self.mass.push(p.mass);
        self.density.push(p.density);
        self.pressure.push(S::Real::ZERO);
        Ok(index)
    }

    /// Adds particles at `positions`, all at rest with the same `mass` and `density`.
    ///
    /// Validates everything before adding anything: on error the store is unchanged.
    pub fn try_extend_uniform(
        &mut self,
        positions: &[S::Vector],
        mass: S::Real,
        density: S::Real,
    ) -> Result<(), ParticleError> {
        let base = self.len();
        for (k, &pos) in positions.iter().enumerate() {
            let init: ParticleInit<S> = ParticleInit { pos, vel: S::Vector::ZERO, mass, density };
            validate_init(base + k, &init)?;
        }
        self.pos.extend_from_slice(positions);
        let n = self.len();
        self.vel.resize(n, S::Vector::ZERO);
        self.acc.resize(n, S::Vector::ZERO);
        self.mass.resize(n, mass);
        self.density.resize(n, density);
        self.pressure.resize(n, S::Real::ZERO);
        Ok(())
    }

    /// Removes every particle, keeping the allocations.
    pub fn clear(&mut self) {
        self.pos.clear();
        self.vel.clear();
        self.acc.clear();
        self.mass.clear();
        self.density.clear();
        self.pressure.clear();
    }

    /// Positions, m.
    pub fn pos(&self) -> &[S::Vector] {
        &self.pos
    }
    /// Velocities, m/s.
    pub fn vel(&self) -> &[S::Vector] {
        &self.vel
    }
    /// Accelerations, m/s^2.
    pub fn acc(&self) -> &[S::Vector] {
        &self.acc
    }
    /// Masses, kg (per unit depth in 2D).
    pub fn mass(&self) -> &[S::Real] {
        &self.mass
    }
    /// Densities, kg/m^D.
    pub fn density(&self) -> &[S::Real] {
        &self.density
    }
    /// Pressures, Pa.
    pub fn pressure(&self) -> &[S::Real] {
        &self.pressure
    }

    /// Mutable borrows of every column at once, so a pass can read some and write others.
    ///
    /// ```
    /// use sph_core::{D2, Particles, ParticleInit};
    /// use glam::DVec2;
    /// let mut p = Particles::<D2<f64>>::new();
    /// p.try_push(ParticleInit { pos: DVec2::ZERO, vel: DVec2::X, mass: 1.0, density: 1000.0 })?;
    /// let cols = p.split_mut();
    /// for (x, v) in cols.pos.iter_mut().zip(cols.vel.iter()) {
    ///     *x += *v * 0.1;
    /// }
    /// assert_eq!(p.pos()[0], DVec2::new(0.1, 0.0));
    /// # Ok::<(), sph_core::ParticleError>(())
    /// ```
    pub fn split_mut(&mut self) -> ParticlesMut<'_, S> {
        ParticlesMut {
            pos: &mut self.pos,
            vel: &mut self.vel,
            acc: &mut self.acc,
            mass: &mut self.mass,
            density: &mut self.density,
            pressure: &mut self.pressure,
        }
    }

    /// The raw bytes of one column (native endianness), without copying.
    pub fn column_bytes(&self, column: Column) -> &[u8] {
        match column {
            Column::Pos => bytemuck::cast_slice(&self.pos),
            Column::Vel => bytemuck::cast_slice(&self.vel),
            Column::Acc => bytemuck::cast_slice(&self.acc),
            Column::Mass => bytemuck::cast_slice(&self.mass),
            Column::Density => bytemuck::cast_slice(&self.density),
            Column::Pressure => bytemuck::cast_slice(&self.pressure),
        }
    }

    /// Keeps the particles whose `keep` entry is true, in their order, and drops the others;
    /// returns the number dropped. Fails without changing anything if `keep` does not have one
    /// entry per particle.
    pub fn retain(&mut self, keep: &[bool]) -> Result<usize, ParticleError> {
        if keep.len() != self.len() {
            return Err(ParticleError::InvalidPermutation { len: keep.len(), particles: self.len() });
        }
        let before = self.len();
        retain_column(&mut self.pos, keep);
        retain_column(&mut self.vel, keep);
        retain_column(&mut self.acc, keep);
        retain_column(&mut self.mass, keep);
        retain_column(&mut self.density, keep);
        retain_column(&mut self.pressure, keep);
        Ok(before - self.len())
    }

    /// Reorders every column so that new index `k` holds old particle `perm[k]`.
    ///
    /// `scratch` is a reusable buffer (no allocation once it has grown). Fails without
    /// changing anything if `perm` is not a permutation of `0..len`.
    pub fn permute(&mut self, perm: &[u32], scratch: &mut PermuteScratch<S>) -> Result<(), ParticleError> {
        check_permutation(perm, self.len(), &mut scratch.seen)?;
        permute_column(&mut self.pos, perm, &mut scratch.vectors);
        permute_column(&mut self.vel, perm, &mut scratch.vectors);
        permute_column(&mut self.acc, perm, &mut scratch.vectors);
        permute_column(&mut self.mass, perm, &mut scratch.reals);
        permute_column(&mut self.density, perm, &mut scratch.reals);
        permute_column(&mut self.pressure, perm, &mut scratch.reals);
        Ok(())
    }
}

fn validate_init<S: Space>(index: usize, p: &ParticleInit<S>) -> Result<(), ParticleError> {
    if !p.pos.is_finite() {
        return Err(ParticleError::NonFiniteVector { index, quantity: "position" });
    }
    if !p.vel.is_finite() {
        return Err(ParticleError::NonFiniteVector { index, quantity: "velocity" });
    }
    if !(p.mass.is_finite() && p.mass > S::Real::ZERO) {
        return Err(ParticleError::MassNotPositive { index, mass: p.mass.to_f64() });
    }
    if !(p.density.is_finite() && p.density > S::Real::ZERO) {
        return Err(ParticleError::DensityNotPositive { index, density: p.density.to_f64() });
    }
    Ok(())
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Clone, Debug, Default)]
pub struct PermuteScratch<S: Space> {
    vectors: Vec<S::Vector>,
    reals: Vec<S::Real>,
    seen: Vec<bool>,
}

/// Checks that `perm` is a permutation of `0..n`, using `seen` as scratch.
pub fn check_permutation(perm: &[u32], n: usize, seen: &mut Vec<bool>) -> Result<(), ParticleError> {
    let bad = ParticleError::InvalidPermutation { len: perm.len(), particles: n };
    if perm.len() != n {
        return Err(bad);
    }
    seen.clear();
    seen.resize(n, false);
    for &p in perm {
        let p = p as usize;
        if p >= n || seen[p] {
            return Err(bad);
        }
        seen[p] = true;
    }
    Ok(())
}

/// Keeps the entries of `data` whose `keep` flag is true, in order (`keep.len() == data.len()`).
pub fn retain_column<T>(data: &mut Vec<T>, keep: &[bool]) {
    debug_assert_eq!(keep.len(), data.len());
    let mut k = keep.iter();
    data.retain(|_| *k.next().unwrap_or(&false));
}

/// Reorders `data` so that `data[k]` becomes old `data[perm[k]]`.
///
/// `perm` must be a valid permutation of `0..data.len()` (see [`check_permutation`]); passes
/// use this for their own per-particle fields so they follow the particles.
pub fn permute_column<T: Copy>(data: &mut Vec<T>, perm: &[u32], scratch: &mut Vec<T>) {
    debug_assert_eq!(perm.len(), data.len());
    scratch.clear();
    scratch.extend(perm.iter().map(|&p| data[p as usize]));
    core::mem::swap(data, scratch);
}
