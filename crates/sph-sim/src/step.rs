//! Kick-drift-kick time integration and the step report (physics.md §A.6).

use sph_core::{Particles, Pass, Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::{DensityMethod, Kernel};
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::sim::{Simulation, StepReport, Summary};
use crate::{BlowUp, Limit, StepError, TimeStep};

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    /// Advances the scene by one kick-drift-kick (velocity Verlet) step:
    /// `v^{n+1/2} = v^n + dt/2 a^n`, `x^{n+1} = x^n + dt v^{n+1/2}`, state and `a^{n+1}` at
    /// `x^{n+1}` (velocity-dependent terms with `v^{n+1/2}`), `v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}`.
    /// After each kick, velocity components smaller in magnitude than `eps^2 c0` (eps the
    /// precision's machine epsilon, c0 the reference sound speed: 6e-13 m/s in f32 and 2e-30 m/s
    /// in f64 at c0 = 44 m/s) are set to zero, so that round-off never decays into subnormal
    /// numbers (slow, microcoded arithmetic); the floor lies about 1e7 times below the scheme's
    /// own velocity noise (about eps c0).
    ///
    /// dt is the smallest stability limit of the current state (adaptive) or the fixed value,
    /// which must not exceed those limits. Errors: [`StepError::TimeStepAboveLimit`] (nothing
    /// moved), [`StepError::NonFinite`] naming the first particle and quantity that blew up,
    /// [`StepError::ParticleLeftDomain`], and neighbor-search or pass failures.
    pub fn step(&mut self) -> Result<StepReport, StepError> {
        let quarantine = match self.params.blow_up {
            BlowUp::Quarantine { max_particles } => Some(max_particles),
            BlowUp::Stop => None,
        };
        let mut removed = 0;
        if let (Some(max), false) = (quarantine, self.fresh) {
            // State set by the user: a non-finite position or velocity must not reach the
            // neighbor search or the neighbours' forces.
            removed += self.quarantine(self.steps + 1, max, true)?;
        }
        if !self.fresh {
            self.refresh(None)?;
            self.limits = self.evaluate_limits();
        }
        let step = self.steps + 1;
        let (limit_dt, which) = self.limits.min();
        if limit_dt < 1e-6 * self.initial_dt {
            return Err(StepError::TimeStepCollapsed { step, dt: limit_dt, initial: self.initial_dt });
        }
        let (dt, limit) = match self.params.time_step {
            TimeStep::FixedUnchecked(dt) => (dt, Limit::Fixed),
            TimeStep::Fixed(dt) => {
                if dt > limit_dt {
                    return Err(StepError::TimeStepAboveLimit { step, dt, limit: limit_dt, which });
                }
                (dt, Limit::Fixed)
            }
            TimeStep::Adaptive { safety, max } => {
                let dt = safety * limit_dt;
                if max < dt { (max, Limit::Cap) } else { (dt, which) }
            }
        };
        let dtr = S::Real::from_f64(dt);
        let half = dtr * S::Real::HALF;
        // eps^2 c0 (see `flush_tiny`).
        let floor =
            S::Real::from_f64(S::Real::EPSILON.to_f64().powi(2) * self.eos.reference_sound_speed().to_f64());
        self.kick_and_drift(half, dtr, floor);
        match self.params.shifting {
            crate::Shifting::Off => {}
            crate::Shifting::Fickian { coefficient } => self.shift_particles(coefficient, dt, false),
            crate::Shifting::FreeSurface { coefficient } => self.shift_particles(coefficient, dt, true),
        }
        for w in &mut self.walls {
            w.advance(dtr, &self.params);
        }
        let guarded = match self.params.wall_guard {
            Some(fraction) => self.guard_walls(fraction * self.params.spacing),
            None => 0,
        };
        self.time += dt;
        self.steps = step;
        if let Some(max) = quarantine {
            removed += self.quarantine(step, max, true)?;
        }
        self.check_domain(step)?;
        if self.params.sort_every > 0 && step % u64::from(self.params.sort_every) == 0 {
            self.reorder_fluid()?;
        }
        let second_order = self.params.time_scheme == crate::TimeScheme::SecondOrder;
        if second_order {
            self.predict_velocity(half);
        }
        self.refresh(Some(dt))?;
        self.second_kick(half, floor, second_order);
        let (viscous_iterations, viscous_residual) = self.implicit_viscous_step(step, dt)?;
        let mut summary = self.summarise();
        match self.params.blow_up {
            BlowUp::Stop => {
                self.check_finite(step)?;
                if let Some((particle, ratio)) = summary.out_of_band {
                    return Err(StepError::DensityBlowUp { step, particle, ratio });
                }
                if summary.max_speed > self.params.max_speed {
                    let (particle, speed, bound) =
                        (summary.fastest, summary.max_speed, self.params.max_speed);
                    return Err(StepError::RunawaySpeed { step, particle, speed, bound });
                }
            }
            BlowUp::Quarantine { max_particles } => {
                removed += self.quarantine(step, max_particles, false)?;
                if removed > 0 {
                    summary = self.summarise();
                }
            }
        }
        self.limits = summary.limits;
        let mut report = self.report(step, dt, limit, &summary);
        report.quarantined = removed;
        report.guarded = guarded;
        report.viscous_iterations = viscous_iterations;
        report.viscous_residual = viscous_residual;
        Ok(report)
    }

    /// The first kick `v^{n+1/2} = v^n + dt/2 a^n` (with the velocity floor) and the drift
    /// `x^{n+1} = x^n + dt v^{n+1/2}`; with
    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative), the continuity
    /// rate at the drift's start between the two.
    fn kick_and_drift(&mut self, half: S::Real, dtr: S::Real, floor: S::Real) {
        if self.params.continuity_form == crate::ContinuityForm::Conservative {
            // Kick, the continuity rate at the drift's start, then drift.
            {
                let cols = self.fluid.split_mut();
                let acc = &*cols.acc;
                self.params.par.for_each_mut(cols.vel, |i, v| {
                    *v += acc[i] * half;
                    flush_tiny::<S>(v, floor);
                });
            }
            self.continuity_at_drift_start();
            let periodic = self.params.periodic;
            let cols = self.fluid.split_mut();
            let vel = &*cols.vel;
            self.params.par.for_each_mut(cols.pos, |i, x| *x = periodic.wrap(*x + vel[i] * dtr));
        } else {
            let periodic = self.params.periodic;
            let cols = self.fluid.split_mut();
            let acc = &*cols.acc;
            self.params.par.for_each_mut2(cols.pos, cols.vel, |i, x, v| {
                *v += acc[i] * half;
                flush_tiny::<S>(v, floor);
                *x = periodic.wrap(*x + *v * dtr);
            });
        }
    }

    /// [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder): keeps `v^{n+1/2}` and sets
    /// the velocities to the predicted `v* = v^{n+1/2} + dt/2 a^n` for the state at `x^{n+1}`.
    fn predict_velocity(&mut self, half: S::Real) {
        self.vel_half.clear();
        self.vel_half.extend_from_slice(self.fluid.vel());
        let cols = self.fluid.split_mut();
        let acc = &*cols.acc;
        self.params.par.for_each_mut(cols.vel, |i, v| *v += acc[i] * half);
    }

    /// `v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}` (from the kept `v^{n+1/2}` when `predicted`),
    /// with the velocity floor.
    fn second_kick(&mut self, half: S::Real, floor: S::Real, predicted: bool) {
        let cols = self.fluid.split_mut();
        if predicted {
            cols.vel.copy_from_slice(&self.vel_half);
        }
        let acc = &*cols.acc;
        self.params.par.for_each_mut(cols.vel, |i, v| {
            *v += acc[i] * half;
            flush_tiny::<S>(v, floor);
        });
    }

    /// [`StepError::ParticleLeftDomain`] for the first fluid particle outside the domain box.
    fn check_domain(&self, step: u64) -> Result<(), StepError> {
        if let Some((lo, hi)) = self.params.domain {
            for (particle, x) in self.fluid.pos().iter().enumerate() {
                if (0..S::DIM).any(|k| !(x[k] >= lo[k] && x[k] <= hi[k])) {
                    let position = x.to_components().map(Real::to_f64);
                    return Err(StepError::ParticleLeftDomain { step, particle, position });
                }
            }
        }
        Ok(())
    }

    /// The wall guard ([`SimulationBuilder::wall_guard`](crate::SimulationBuilder::wall_guard)):
    /// every fluid particle closer than `min_distance` (m) to a wall particle is moved out along
    /// the line from that wall particle to `min_distance`, and its velocity towards it
    /// (relative to the wall particle's) is removed. Uses the wall lists of the last
    /// evaluation (particles moved less than a spacing since). Returns how many moved.
    fn guard_walls(&mut self, min_distance: f64) -> usize {
        let n = self.fluid.len();
        let r_min = S::Real::from_f64(min_distance);
        let tiny = r_min * S::Real::from_f64(1e-6);
        self.shift.resize(n, S::Vector::ZERO);
        self.guard_dv.resize(n, S::Vector::ZERO);
        let periodic = &self.params.periodic;
        let (fl, walls) = (&self.fluid, &self.walls);
        self.params.par.for_each_mut2(&mut self.shift, &mut self.guard_dv, |i, dx, dv| {
            let (mut x, mut v) = (fl.pos()[i], fl.vel()[i]);
            for w in walls {
                let (wp, wv) = (w.particles.pos(), w.particles.vel());
                for &j in sph_core::NeighborList::neighbors(&w.from_fluid, i) {
                    let j = j as usize;
                    let x_ij = periodic.displacement(x, wp[j]);
                    let r = x_ij.length();
                    if r < r_min && r > tiny {
                        let e = x_ij * (S::Real::ONE / r);
                        x += e * (r_min - r);
                        let approach = (v - wv[j]).dot(e);
                        if approach < S::Real::ZERO {
                            v -= e * approach;
                        }
                    }
                }
            }
            *dx = x - fl.pos()[i];
            *dv = v - fl.vel()[i];
        });
        let mut moved = 0;
        let cols = self.fluid.split_mut();
        for (i, (x, v)) in cols.pos.iter_mut().zip(cols.vel.iter_mut()).enumerate() {
            if self.shift[i] != S::Vector::ZERO {
                *x = periodic.wrap(*x + self.shift[i]);
                *v += self.guard_dv[i];
                moved += 1;
            }
        }
        moved
    }

    /// The first blown-up quantity of fluid particle `i`, with its value, if any.
    /// With `kinematic_only`, only non-finite positions and velocities count (before a
    /// neighbor search, which they would fail).
    fn blown_up(&self, i: usize, kinematic_only: bool) -> Option<(&'static str, f64)> {
        if let Some(bad) = non_finite(&self.fluid, i, kinematic_only) {
            return Some(bad);
        }
        if kinematic_only {
            return None;
        }
        let f = &self.fluid;
        let rho0 = self.eos.reference_density().to_f64();
        let ratio = f.density()[i].to_f64() / rho0;
        if (ratio - 1.0).abs() > self.params.max_density_error {
            return Some(("density band", ratio));
        }
        let speed = f.vel()[i].length().to_f64();
        if speed > self.params.max_speed {
            return Some(("speed", speed));
        }
        None
    }

    /// Removes every blown-up fluid particle, records it, and (unless `kinematic_only`, see
    /// [`Self::blown_up`]) re-evaluates the state without them; returns how many went. Fails
    /// once more than `max_particles` went in all.
    fn quarantine(
        &mut self,
        step: u64,
        max_particles: usize,
        kinematic_only: bool,
    ) -> Result<usize, StepError> {
        let mut bad = Vec::new();
        for i in 0..self.fluid.len() {
            if let Some((quantity, value)) = self.blown_up(i, kinematic_only) {
                let position = self.fluid.pos()[i].to_components().map(Real::to_f64);
                bad.push(crate::Quarantined { step, particle: i, quantity, value, position });
            }
        }
        if bad.is_empty() {
            return Ok(0);
        }
        let mut flagged = vec![false; self.fluid.len()];
        for q in &bad {
            flagged[q.particle] = true;
        }
        let removed = bad.len();
        self.quarantined.extend(bad);
        self.remove_fluid(|i, _| flagged[i]);
        let count = self.quarantined.len();
        if count > max_particles {
            return Err(StepError::QuarantineFull { step, count, allowed: max_particles });
        }
        if kinematic_only || self.fluid.is_empty() {
            return Ok(removed);
        }
        // Densities, pressures and accelerations of the rest, without the removed particles.
        self.refresh(None)?;
        Ok(removed)
    }

    fn check_finite(&self, step: u64) -> Result<(), StepError> {
        let f = &self.fluid;
        let leaf = |range: core::ops::Range<usize>| {
            range.into_iter().find_map(|i| non_finite(f, i, false).map(|(q, _)| (i, q)))
        };
        match self.params.par.reduce(self.fluid.len(), 4096, &leaf, &|a, b| a.or(b)) {
            Some((particle, quantity)) => Err(StepError::NonFinite { step, particle, quantity }),
            None => Ok(()),
        }
    }

    fn report(&self, step: u64, dt: f64, limit: Limit, summary: &Summary) -> StepReport {
        let density_fallbacks = self.method.iter().filter(|m| !matches!(m, DensityMethod::Mls)).count();
        StepReport {
            step,
            time: self.time,
            dt,
            limit,
            limits: self.limits,
            max_speed: summary.max_speed,
            max_density_error: summary.max_density_error,
            density_fallbacks,
            density_reinitialised: self.reinitialised,
            quarantined: 0,
            guarded: 0,
            viscous_iterations: 0,
            viscous_residual: 0.0,
        }
    }

    /// Fickian shifting (see [`Shifting::Fickian`](crate::Shifting::Fickian)) with the
    /// neighbor lists of the previous evaluation (particles moved less than a spacing since);
    /// with `surface_band`, the free-surface band of
    /// [`Shifting::FreeSurface`](crate::Shifting::FreeSurface).
    fn shift_particles(&mut self, coefficient: f64, dt: f64, surface_band: bool) {
        let n = self.fluid.len();
        self.shift.resize(n, S::Vector::ZERO);
        // With the band: each particle's place in it (`Band`), empty otherwise. The
        // scratch columns are taken out while the sweep borrows the rest of `self`.
        let mut band = core::mem::take(&mut self.band);
        band.clear();
        if surface_band {
            self.surface_band_into(&mut band);
        }
        let kernel = &self.kernel;
        let periodic = &self.params.periodic;
        let d = S::Real::from_f64(self.params.spacing);
        let w_d = kernel.w(d);
        let h = S::Real::from_f64(self.params.h);
        let a = S::Real::from_f64(coefficient * dt);
        let cap = d * S::Real::from_f64(0.1);
        let full = S::Real::from_f64(0.95);
        let fl = &self.fluid;
        let walls = &self.walls;
        let neighbors = &self.neighbors;
        self.params.par.for_each_mut(&mut self.shift, |i, out| {
            let place = band.get(i).copied().unwrap_or(Band::Outside);
            if place == Band::Held {
                *out = S::Vector::ZERO;
                return;
            }
            let x_i = fl.pos()[i];
            let mut grad_c = S::Vector::ZERO;
            let mut shepard = S::Real::ZERO;
            let mut add = |x_j: S::Vector, vol: S::Real| {
                let x_ij = periodic.displacement(x_i, x_j);
                let r = x_ij.length();
                let w = kernel.w(r);
                shepard += vol * w;
                let ratio = (w / w_d).powi(4);
                grad_c +=
                    x_ij * (kernel.grad_factor(r) * vol * (S::Real::ONE + S::Real::from_f64(0.2) * ratio));
            };
            for &j in sph_core::NeighborList::neighbors(neighbors, i) {
                let j = j as usize;
                add(fl.pos()[j], fl.mass()[j] / fl.density()[j]);
            }
            for w in walls {
                let p = &w.particles;
                for &j in sph_core::NeighborList::neighbors(&w.from_fluid, i) {
                    let j = j as usize;
                    add(p.pos()[j], p.mass()[j] / p.density()[j]);
                }
            }
            // Held particles returned above; under the surface, whatever the Shepard sum.
            let shifted = !matches!(place, Band::Outside) || shepard >= full;
            *out = if shifted {
                let mut dr = grad_c * (-(a * h * fl.vel()[i].length()));
                if let Band::Under(n, weight) = place {
                    let outward = dr.dot(n);
                    if outward > S::Real::ZERO {
                        dr -= n * (outward * weight);
                    }
                }
                let len = dr.length();
                if len > cap { dr * (cap / len) } else { dr }
            } else {
                S::Vector::ZERO
            };
        });
        self.band = band;
        let periodic = self.params.periodic;
        let cols = self.fluid.split_mut();
        for (x, dr) in cols.pos.iter_mut().zip(&self.shift) {
            *x = periodic.wrap(*x + *dr);
        }
    }

    /// Each fluid particle's place in the free-surface band of
    /// [`Shifting::FreeSurface`](crate::Shifting::FreeSurface). A surface particle is one the
    /// default [`FreeSurfaceTest`](sph_surface_tension::FreeSurfaceTest) finds on the free
    /// surface whose gas-side cone holds no wall particle either (the liquid's row along a
    /// wall faces the wall, not a gas); they, and every particle with a wall particle within
    /// its support, are held in place. A particle under the surface has a surface particle
    /// within its support and carries the unit normal `n_i = s_i / |s_i|` of
    /// `s_i = sum_s W_is n_s` over those surface particles `s`, and the weight
    /// `min(1, |s_i| / W(d))` of its outward shift's removal (1 on the first row under a flat
    /// lattice surface, 4e-4 on the second). Written into `band`; the surface normals go
    /// through the scratch column `surface_normals`.
    fn surface_band_into(&mut self, band: &mut Vec<Band<S::Vector, S::Real>>) {
        let test = sph_surface_tension::FreeSurfaceTest::default();
        let mut normals = core::mem::take(&mut self.surface_normals);
        self.free_surface_into(&test, &mut normals);
        let (_, cone, cover) = test.parameters();
        let near = S::Real::from_f64(cover * self.params.spacing);
        let cos_cone = S::Real::from_f64(cone.cos());
        let fl = &self.fluid;
        let walls = &self.walls;
        let periodic = &self.params.periodic;
        self.params.par.for_each_mut(&mut normals, |i, n| {
            if let Some(normal) = *n {
                let x_i = fl.pos()[i];
                let walled = walls.iter().any(|w| {
                    sph_core::NeighborList::neighbors(&w.from_fluid, i).iter().any(|&j| {
                        let x = periodic.displacement(x_i, w.particles.pos()[j as usize]);
                        x.length() > near && -x.dot(normal) > x.length() * cos_cone
                    })
                });
                if walled {
                    *n = None;
                }
            }
        });
        let kernel = &self.kernel;
        let neighbors = &self.neighbors;
        let w_d = kernel.w(S::Real::from_f64(self.params.spacing));
        band.clear();
        band.resize(fl.len(), Band::Outside);
        self.params.par.for_each_mut(band, |i, out| {
            // On the surface, or next to a wall (a contact line, or the liquid's rows along a
            // wall, which the Fickian shift would slide along it past the line).
            if normals[i].is_some()
                || walls.iter().any(|w| !sph_core::NeighborList::neighbors(&w.from_fluid, i).is_empty())
            {
                *out = Band::Held;
                return;
            }
            let x_i = fl.pos()[i];
            let mut sum = S::Vector::ZERO;
            for &j in sph_core::NeighborList::neighbors(neighbors, i) {
                if let Some(n_j) = normals[j as usize] {
                    let r = periodic.displacement(x_i, fl.pos()[j as usize]).length();
                    sum += n_j * kernel.w(r);
                }
            }
            let len = sum.length();
            if len > S::Real::ZERO {
                let weight = len / w_d;
                let weight = if weight > S::Real::ONE { S::Real::ONE } else { weight };
                *out = Band::Under(sum / len, weight);
            }
        });
        self.surface_normals = normals;
    }
}

/// A fluid particle's place in the free-surface band of
/// [`Shifting::FreeSurface`](crate::Shifting::FreeSurface).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Band<V, R> {
    /// On the free surface, or with a wall particle within the support: not shifted.
    Held,
    /// Within the kernel support of a surface particle, with the band's outward unit normal
    /// there and the weight in (0, 1] of the removal: shifted with the shift's outward part
    /// scaled by `1 - weight`.
    Under(V, R),
    /// Neither: the Fickian shift where the Shepard sum is full.
    Outside,
}

/// Sets the components of `v` below `floor` (m/s) in magnitude to zero.
///
/// The floor is `eps^2 c0` (eps the precision's machine epsilon: 6e-13 m/s in f32 and
/// 2e-30 m/s in f64 at c0 = 44 m/s), far below the scheme's velocity noise (about eps c0: a
/// pressure round-off of eps rho0 c0^2 over one acoustic step). Without it, velocity components
/// that are zero by symmetry in a resting region pick up round-off and decay into subnormal
/// numbers, whose arithmetic is microcoded: in the f32 dam break of docs/performance.md about
/// 7,000 of the 192,000 fluid velocity components were subnormal, and the pair sweeps ran
/// 1.3-1.6 times slower than with them flushed.
#[inline]
fn flush_tiny<S: Space>(v: &mut S::Vector, floor: S::Real) {
    for k in 0..S::DIM {
        if v[k].abs() < floor {
            v[k] = S::Real::ZERO;
        }
    }
}

/// The first non-finite quantity of fluid particle `i` (position, velocity, then, unless
/// `kinematic_only`, acceleration, density, pressure) and its first non-finite value.
fn non_finite<S: Space>(f: &Particles<S>, i: usize, kinematic_only: bool) -> Option<(&'static str, f64)> {
    let first_bad = |v: S::Vector| {
        v.to_components().into_iter().map(Real::to_f64).find(|c| !c.is_finite()).unwrap_or(f64::NAN)
    };
    let vectors = [("position", f.pos()[i]), ("velocity", f.vel()[i]), ("acceleration", f.acc()[i])];
    let checked = if kinematic_only { &vectors[..2] } else { &vectors[..] };
    if let Some(&(name, v)) = checked.iter().find(|(_, v)| !v.is_finite()) {
        return Some((name, first_bad(v)));
    }
    if kinematic_only {
        return None;
    }
    [("density", f.density()[i].to_f64()), ("pressure", f.pressure()[i].to_f64())]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
}
