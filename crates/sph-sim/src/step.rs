//! Kick-drift-kick time integration and the step report (physics.md §A.6).

use sph_core::{Pass, Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::{DensityMethod, Kernel};
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::sim::{Simulation, StepReport, Summary};
use crate::{Limit, StepError, TimeStep};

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
    ///
    /// dt is the smallest stability limit of the current state (adaptive) or the fixed value,
    /// which must not exceed those limits. Errors: [`StepError::TimeStepAboveLimit`] (nothing
    /// moved), [`StepError::NonFinite`] naming the first particle and quantity that blew up,
    /// [`StepError::ParticleLeftDomain`], and neighbor-search or pass failures.
    pub fn step(&mut self) -> Result<StepReport, StepError> {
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
        {
            let periodic = self.params.periodic;
            let cols = self.fluid.split_mut();
            let acc = &*cols.acc;
            self.params.par.for_each_mut2(cols.pos, cols.vel, |i, x, v| {
                *v += acc[i] * half;
                *x = periodic.wrap(*x + *v * dtr);
            });
        }
        if let crate::Shifting::Fickian { coefficient } = self.params.shifting {
            self.shift_particles(coefficient, dt);
        }
        for w in &mut self.walls {
            w.advance(dtr, &self.params);
        }
        self.time += dt;
        self.steps = step;
        if let Some((lo, hi)) = self.params.domain {
            for (particle, x) in self.fluid.pos().iter().enumerate() {
                if (0..S::DIM).any(|k| !(x[k] >= lo[k] && x[k] <= hi[k])) {
                    let position = x.to_components().map(Real::to_f64);
                    return Err(StepError::ParticleLeftDomain { step, particle, position });
                }
            }
        }
        self.refresh(Some(dt))?;
        {
            let cols = self.fluid.split_mut();
            let acc = &*cols.acc;
            self.params.par.for_each_mut(cols.vel, |i, v| *v += acc[i] * half);
        }
        self.check_finite(step)?;
        let summary = self.summarise();
        if let Some((particle, ratio)) = summary.out_of_band {
            return Err(StepError::DensityBlowUp { step, particle, ratio });
        }
        self.limits = summary.limits;
        Ok(self.report(step, dt, limit, &summary))
    }

    fn check_finite(&self, step: u64) -> Result<(), StepError> {
        let f = &self.fluid;
        for i in 0..f.len() {
            let quantity = if !f.pos()[i].is_finite() {
                "position"
            } else if !f.vel()[i].is_finite() {
                "velocity"
            } else if !f.acc()[i].is_finite() {
                "acceleration"
            } else if !f.density()[i].is_finite() {
                "density"
            } else if !f.pressure()[i].is_finite() {
                "pressure"
            } else {
                continue;
            };
            return Err(StepError::NonFinite { step, particle: i, quantity });
        }
        Ok(())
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
        }
    }

    /// Fickian shifting (see [`Shifting::Fickian`](crate::Shifting::Fickian)) with the
    /// neighbor lists of the previous evaluation (particles moved less than a spacing since).
    fn shift_particles(&mut self, coefficient: f64, dt: f64) {
        let n = self.fluid.len();
        self.shift.resize(n, S::Vector::ZERO);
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
            *out = if shepard >= full {
                let dr = grad_c * (-(a * h * fl.vel()[i].length()));
                let len = dr.length();
                if len > cap { dr * (cap / len) } else { dr }
            } else {
                S::Vector::ZERO
            };
        });
        let periodic = self.params.periodic;
        let cols = self.fluid.split_mut();
        for (x, dr) in cols.pos.iter_mut().zip(&self.shift) {
            *x = periodic.wrap(*x + *dr);
        }
    }
}
