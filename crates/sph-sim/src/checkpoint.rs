//! Checkpoint and restart: the evolving state of a scene in a versioned binary file.
//!
//! A checkpoint holds what changes while a scene runs: time, steps, the stability limits and
//! the initial dt, the fluid's columns (position, velocity, acceleration, mass, density,
//! pressure), the external forces, the previous step's continuity rate (kept by
//! [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder), empty otherwise; format
//! version 2), the fluid positions at the last MLS re-initialisation (kept for
//! [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion);
//! format version 3), whether the liquid was found at rest by that test
//! ([`Simulation::resting`]; format version 4) and the largest kinetic energy that test has
//! found (format version 5), and every wall's columns. Version 1 to 4 files, without those
//! columns, are still read (without positions, the next re-initialisation runs whatever
//! moved; without the flag, the liquid is not at rest until the next check finds it so;
//! without the largest kinetic energy, the largest is counted from the restart on). To
//! restart, build the same scene again with the same
//! [`SimulationBuilder`](crate::SimulationBuilder) settings (the settings, the kernel, the
//! rheology and the surface-tension model are code, not data), then call
//! [`Simulation::restore_checkpoint`]: the run continues bit for bit as if it had not stopped
//! (test: a split run and an unsplit one end with the same
//! [`Simulation::state_hash`]). Extra passes' own state, if they keep any, is not saved.
//! With implicit viscosity ([`ViscousIntegration::Implicit`](crate::ViscousIntegration::Implicit))
//! the solver's warm start (the last step's velocity change) is not saved either: the first
//! solve after a restart starts from the inviscid velocities instead, so the restarted run
//! matches the uninterrupted one to the solver tolerance, not bit for bit (test: positions
//! within 1e-9 of the spacing after 50 more steps).
//!
//! Layout (little-endian): the magic `b"SPHCKPT\0"`, the format version (u32), the dimension
//! (u32) and the byte width of a real (u32), then u64 counts and f64 scalars, the raw column
//! bytes, and last a 64-bit FNV-1a checksum of everything before it. Files are written
//! atomically (a temporary file in the same folder, synced, then renamed), so an interrupted
//! write leaves an earlier checkpoint at the same path intact.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use sph_core::{Column, Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::{Limits, Simulation};

/// The checkpoint format version this build writes (5: after the external forces, the
/// continuity rate column (since version 2), the positions at the last MLS
/// re-initialisation (since version 3), the at-rest flag (since version 4, a u64 0 or 1) and
/// the largest kinetic energy of the rest test (since version 5, the bits of an f64)).
/// It also reads versions 1 to 4.
pub const CHECKPOINT_VERSION: u32 = 5;

const MAGIC: &[u8; 8] = b"SPHCKPT\0";

/// Why a checkpoint could not be written or restored. A failed restore leaves the simulation
/// unchanged; a failed write leaves any earlier file at the path unchanged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file system refused (path named).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not a checkpoint: the first bytes are not the magic.
    #[error("not an sph checkpoint (bad magic bytes)")]
    BadMagic,
    /// Written by another format version.
    #[error("checkpoint format version {found}, this build reads version {expected}")]
    Version {
        /// The file's version.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// The data ends early.
    #[error("checkpoint truncated: {needed} bytes needed, {got} present")]
    Truncated {
        /// Bytes the header says are needed.
        needed: usize,
        /// Bytes present.
        got: usize,
    },
    /// The checksum does not match: the file is corrupted.
    #[error("checkpoint checksum {stored:016x} does not match its contents ({computed:016x}): corrupted")]
    Checksum {
        /// The stored checksum.
        stored: u64,
        /// The checksum of the contents.
        computed: u64,
    },
    /// The checkpoint belongs to a different scene (dimension, precision, wall sets, particle
    /// counts).
    #[error("checkpoint does not fit this scene: {what} is {file} in the file, {scene} here")]
    Mismatch {
        /// What differs.
        what: &'static str,
        /// The file's value.
        file: u64,
        /// The scene's value.
        scene: u64,
    },
    /// A stored value is outside its range (e.g. a negative or non-finite energy).
    #[error("checkpoint holds an invalid {what}: {value:e}")]
    Invalid {
        /// What is out of range, and its range.
        what: &'static str,
        /// The stored value.
        value: f64,
    },
    /// Restoring the state failed in the neighbour search (e.g. a position outside the grid).
    #[error("restored state: {0}")]
    State(#[from] crate::StepError),
}

/// A cursor over checkpoint bytes that reports truncation instead of panicking.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(CheckpointError::Truncated {
                needed: self.at.saturating_add(n),
                got: self.bytes.len(),
            });
        };
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }
    fn u32(&mut self) -> Result<u32, CheckpointError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap_or([0; 4])))
    }
    fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap_or([0; 8])))
    }
    fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A column of `count` entries of `width` bytes each.
    fn column(&mut self, count: usize, width: usize) -> Result<&'a [u8], CheckpointError> {
        let n = count
            .checked_mul(width)
            .ok_or(CheckpointError::Truncated { needed: usize::MAX, got: self.bytes.len() })?;
        self.take(n)
    }
}

fn check(what: &'static str, file: u64, scene: u64) -> Result<(), CheckpointError> {
    if file == scene { Ok(()) } else { Err(CheckpointError::Mismatch { what, file, scene }) }
}

/// Copies little-endian column bytes over a column (the host's byte order is little-endian on
/// every supported target; a big-endian host is refused at compile time below).
/// Replaces `dst` by the `src.len() / size_of::<T>()` values of `src` (checked bytes).
fn load<T: bytemuck::Pod>(dst: &mut Vec<T>, src: &[u8]) {
    dst.clear();
    dst.resize(src.len() / size_of::<T>(), T::zeroed());
    fill(dst, src);
}

fn fill<T: bytemuck::Pod>(dst: &mut [T], src: &[u8]) {
    bytemuck::cast_slice_mut::<T, u8>(dst).copy_from_slice(src);
}

#[cfg(target_endian = "big")]
compile_error!("checkpoints store native column bytes and are defined little-endian");

const FLUID_COLUMNS: [Column; 6] =
    [Column::Pos, Column::Vel, Column::Acc, Column::Mass, Column::Density, Column::Pressure];
const WALL_COLUMNS: [Column; 5] = [Column::Pos, Column::Vel, Column::Mass, Column::Density, Column::Pressure];

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: sph_core::Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    /// The checkpoint of the current state, as bytes (see the module documentation).
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
        out.extend_from_slice(&(S::DIM as u32).to_le_bytes());
        out.extend_from_slice(&(size_of::<S::Real>() as u32).to_le_bytes());
        let put64 = |out: &mut Vec<u8>, v: u64| out.extend_from_slice(&v.to_le_bytes());
        put64(&mut out, self.time.to_bits());
        put64(&mut out, self.steps);
        put64(&mut out, self.initial_dt.to_bits());
        put64(&mut out, u64::from(self.fresh));
        let l = self.limits;
        for v in [l.acoustic, l.viscous, l.body_force, l.capillary, l.pair_spring] {
            put64(&mut out, v.to_bits());
        }
        put64(&mut out, self.fluid.len() as u64);
        for c in FLUID_COLUMNS {
            out.extend_from_slice(self.fluid.column_bytes(c));
        }
        put64(&mut out, self.external.len() as u64);
        out.extend_from_slice(bytemuck::cast_slice(&self.external));
        put64(&mut out, self.drho_prev.len() as u64);
        out.extend_from_slice(bytemuck::cast_slice(&self.drho_prev));
        put64(&mut out, self.reinit_ref.len() as u64);
        out.extend_from_slice(bytemuck::cast_slice(&self.reinit_ref));
        put64(&mut out, u64::from(self.resting));
        put64(&mut out, self.rest_ke_peak.to_bits());
        put64(&mut out, self.walls.len() as u64);
        for w in &self.walls {
            put64(&mut out, w.particles.len() as u64);
            for c in WALL_COLUMNS {
                out.extend_from_slice(w.particles.column_bytes(c));
            }
        }
        let sum = sph_core::Fnv1a::hash(&out);
        put64(&mut out, sum);
        out
    }

    /// Writes [`Simulation::checkpoint_bytes`] to `path`, atomically: a temporary file next to
    /// it is written, synced and renamed over it, so a failure at any point leaves an earlier
    /// checkpoint at `path` as it was.
    ///
    /// Errors: [`CheckpointError::Io`].
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), CheckpointError> {
        write_atomic(path, &self.checkpoint_bytes(), |_| Ok(()))
    }

    /// For tests of the atomic write: writes like [`Simulation::save_checkpoint`] but fails
    /// after the temporary file is written and before the rename, as a crash there would.
    #[doc(hidden)]
    pub fn save_checkpoint_interrupted(&self, path: &Path) -> Result<(), CheckpointError> {
        write_atomic(path, &self.checkpoint_bytes(), |_| {
            Err(std::io::Error::other("simulated crash before rename"))
        })
    }

    /// Restores a checkpoint file written by [`Simulation::save_checkpoint`] of the same scene.
    ///
    /// Errors: [`CheckpointError::Io`] and those of [`Simulation::restore_checkpoint_bytes`].
    pub fn restore_checkpoint(&mut self, path: &Path) -> Result<(), CheckpointError> {
        let bytes =
            std::fs::read(path).map_err(|source| CheckpointError::Io { path: path.to_path_buf(), source })?;
        self.restore_checkpoint_bytes(&bytes)
    }

    /// Restores checkpoint bytes into this scene, which must have been built like the one that
    /// wrote them. Everything is checked before anything changes: on error the simulation is
    /// as it was.
    ///
    /// Errors: [`CheckpointError::BadMagic`], [`CheckpointError::Version`],
    /// [`CheckpointError::Truncated`], [`CheckpointError::Checksum`],
    /// [`CheckpointError::Mismatch`] (dimension, precision, wall sets or wall-particle counts
    /// differ), [`CheckpointError::State`].
    pub fn restore_checkpoint_bytes(&mut self, bytes: &[u8]) -> Result<(), CheckpointError> {
        let counts: Vec<usize> = self.walls.iter().map(|w| w.particles.len()).collect();
        let p = parse::<S>(bytes, &counts)?;
        let n = p.n;
        // Everything is read and checked: apply.
        let zero = sph_core::ParticleInit {
            pos: S::Vector::ZERO,
            vel: S::Vector::ZERO,
            mass: S::Real::ONE,
            density: S::Real::ONE,
        };
        if n != self.fluid.len() {
            // The fluid grew or shrank in the saved run (particles added or removed): passes
            // follow the count; their per-particle state is not part of the checkpoint.
            self.extra.resize(n);
        }
        self.fluid.clear();
        for _ in 0..n {
            // A unit mass and density are valid; every column is overwritten below.
            let _ = self.fluid.try_push(zero);
        }
        {
            let c = self.fluid.split_mut();
            fill(c.pos, p.fluid[0]);
            fill(c.vel, p.fluid[1]);
            fill(c.acc, p.fluid[2]);
            fill(c.mass, p.fluid[3]);
            fill(c.density, p.fluid[4]);
            fill(c.pressure, p.fluid[5]);
        }
        load(&mut self.external, p.external);
        load(&mut self.drho_prev, p.rate);
        load(&mut self.reinit_ref, p.reference);
        self.resting = p.resting;
        self.rest_ke_peak = p.rest_ke_peak;
        // A surface model's per-particle state is not part of the checkpoint: every particle
        // is new to it.
        self.surface.permute(&[], 0);
        for (w, cols) in self.walls.iter_mut().zip(&p.walls) {
            let c = w.particles.split_mut();
            fill(c.pos, cols[0]);
            fill(c.vel, cols[1]);
            fill(c.mass, cols[2]);
            fill(c.density, cols[3]);
            fill(c.pressure, cols[4]);
        }
        self.time = p.time;
        self.steps = p.steps;
        self.initial_dt = p.initial_dt;
        self.limits = p.limits;
        self.fresh = p.fresh;
        for column in [&mut self.rho_prev, &mut self.drho] {
            column.clear();
            column.resize(n, S::Real::ZERO);
        }
        if !R::CONSTANT {
            self.shear.resize(n, S::Real::ZERO);
            self.eta.resize(n, S::Real::ZERO);
        }
        self.method.resize(n, sph_kernels::DensityMethod::Mls);
        self.shift.clear();
        self.rebuild_neighbors(true)?;
        self.implicit.forget();
        if self.params.implicit.is_some() && !R::CONSTANT {
            // The next implicit solve uses the viscosities of the saved (solved) velocities,
            // which a step computes at its end: recompute them (and the wall velocities they
            // see) from the restored state.
            self.update_walls();
            self.update_viscosity();
        }
        Ok(())
    }
}

/// A checked checkpoint: scalars and borrowed column bytes.
struct Parsed<'a> {
    time: f64,
    steps: u64,
    initial_dt: f64,
    fresh: bool,
    limits: Limits,
    n: usize,
    fluid: Vec<&'a [u8]>,
    /// The column bytes of the external forces, the continuity rate and the
    /// re-initialisation positions (each empty or one entry per fluid particle).
    external: &'a [u8],
    rate: &'a [u8],
    reference: &'a [u8],
    /// The at-rest flag (false before version 4).
    resting: bool,
    /// The largest kinetic energy of the rest test, J (J/m in 2D; 0 before version 5).
    rest_ke_peak: f64,
    walls: Vec<Vec<&'a [u8]>>,
}

/// Checks and splits checkpoint bytes for a scene of space `S` whose wall sets hold
/// `wall_counts` particles.
fn parse<'a, S: Space>(bytes: &'a [u8], wall_counts: &[usize]) -> Result<Parsed<'a>, CheckpointError> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::BadMagic);
    }
    if bytes.len() < MAGIC.len() + 4 + 8 {
        return Err(CheckpointError::Truncated { needed: MAGIC.len() + 12, got: bytes.len() });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or([0; 4]));
    if !(1..=CHECKPOINT_VERSION).contains(&version) {
        return Err(CheckpointError::Version { found: version, expected: CHECKPOINT_VERSION });
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    let stored = u64::from_le_bytes(tail.try_into().unwrap_or([0; 8]));
    let computed = sph_core::Fnv1a::hash(body);
    if stored != computed {
        return Err(CheckpointError::Checksum { stored, computed });
    }
    let mut r = Reader { bytes: body, at: 12 };
    check("dimension", u64::from(r.u32()?), S::DIM as u64)?;
    let real = size_of::<S::Real>();
    check("bytes per real", u64::from(r.u32()?), real as u64)?;
    let vector = size_of::<S::Vector>();
    let time = r.f64()?;
    let steps = r.u64()?;
    let initial_dt = r.f64()?;
    let fresh = r.u64()? != 0;
    let limits = Limits {
        acoustic: r.f64()?,
        viscous: r.f64()?,
        body_force: r.f64()?,
        capillary: r.f64()?,
        pair_spring: r.f64()?,
    };
    let n = usize::try_from(r.u64()?).unwrap_or(usize::MAX);
    let widths = [vector, vector, vector, real, real, real];
    let mut fluid = Vec::new();
    for w in widths {
        fluid.push(r.column(n, w)?);
    }
    let n_ext = usize::try_from(r.u64()?).unwrap_or(usize::MAX);
    let external = r.column(n_ext, vector)?;
    let rate = if version >= 2 {
        let n_rate = usize::try_from(r.u64()?).unwrap_or(usize::MAX);
        r.column(n_rate, real)?
    } else {
        &[][..]
    };
    let reference = if version >= 3 {
        let n_ref = usize::try_from(r.u64()?).unwrap_or(usize::MAX);
        if n_ref != 0 && n_ref != n {
            return Err(CheckpointError::Mismatch {
                what: "re-initialisation positions",
                file: n_ref as u64,
                scene: n as u64,
            });
        }
        r.column(n_ref, vector)?
    } else {
        &[][..]
    };
    let (resting, rest_ke_peak) = rest_test(&mut r, version)?;
    check("wall sets", r.u64()?, wall_counts.len() as u64)?;
    let mut walls = Vec::new();
    for &count in wall_counts {
        let m = r.u64()?;
        check("wall particles", m, count as u64)?;
        let m = m as usize;
        let mut cols = Vec::new();
        for width in [vector, vector, real, real, real] {
            cols.push(r.column(m, width)?);
        }
        walls.push(cols);
    }
    if r.at != body.len() {
        return Err(CheckpointError::Mismatch {
            what: "trailing bytes",
            file: (body.len() - r.at) as u64,
            scene: 0,
        });
    }
    Ok(Parsed {
        time,
        steps,
        initial_dt,
        fresh,
        limits,
        n,
        fluid,
        external,
        rate,
        reference,
        resting,
        rest_ke_peak,
        walls,
    })
}

/// The rest test's state: the at-rest flag (format version 4 on; false before) and the
/// largest kinetic energy it has found (version 5 on; 0 before).
fn rest_test(r: &mut Reader<'_>, version: u32) -> Result<(bool, f64), CheckpointError> {
    let resting = if version >= 4 {
        match r.u64()? {
            0 => false,
            1 => true,
            other => {
                return Err(CheckpointError::Mismatch {
                    what: "at-rest flag (at most 1)",
                    file: other,
                    scene: 1,
                });
            }
        }
    } else {
        false
    };
    let rest_ke_peak = if version >= 5 {
        let peak = f64::from_bits(r.u64()?);
        if !(peak.is_finite() && peak >= 0.0) {
            return Err(CheckpointError::Invalid {
                what: "largest kinetic energy of the rest test (finite, >= 0 J)",
                value: peak,
            });
        }
        peak
    } else {
        0.0
    };
    Ok((resting, rest_ke_peak))
}

/// Writes `bytes` to a temporary file next to `path`, runs `before_rename` (a failure there
/// stands for a crash between write and rename), syncs and renames it over `path`; on any
/// error the temporary file is removed and `path` is untouched.
pub(crate) fn write_atomic(
    path: &Path,
    bytes: &[u8],
    before_rename: impl FnOnce(&Path) -> std::io::Result<()>,
) -> Result<(), CheckpointError> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        before_rename(&tmp)?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|source| CheckpointError::Io { path: path.to_path_buf(), source })
}
