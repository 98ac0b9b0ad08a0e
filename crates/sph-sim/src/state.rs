//! The stages of one state evaluation: density, pressure, wall states, accelerations.

use sph_boundary::{FluidView, WallMotion, WallTreatment, adami_extrapolate_into};
use sph_core::{Matrix, NeighborList, Pass, Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::{
    DEFAULT_MAX_GRADIENT_CONDITION, Kernel, Neighborhood, SourceSet, gradient_correction_at,
    mls_density_into, summation_density_into,
};
use sph_rheology::Rheology;
use sph_rheology::{shear_rate, velocity_gradient_at};
use sph_surface_tension::{SurfaceContext, SurfaceTension, WallView};

use crate::forces::{ContinuityInputs, ForceInputs, PairRates, SetView, accelerations_into, continuity_into};
use crate::sim::{Params, Simulation};
use crate::wall::Wall;
use crate::{DensityMode, NegativePressure, VelocityGradient, ViscosityMean};

/// Calls `f` with `first` followed by `rest` as one slice: on the stack for up to seven more
/// items (the fluid and its wall sets in any usual scene), so that a step does not allocate.
fn with_slice<T: Clone, R>(first: T, rest: impl ExactSizeIterator<Item = T>, f: impl FnOnce(&[T]) -> R) -> R {
    const INLINE: usize = 8;
    if rest.len() < INLINE {
        let mut buf: [T; INLINE] = core::array::from_fn(|_| first.clone());
        let mut n = 1;
        for x in rest {
            buf[n] = x;
            n += 1;
        }
        f(&buf[..n])
    } else {
        let all: Vec<T> = core::iter::once(first).chain(rest).collect();
        f(&all)
    }
}

/// `p = p_EOS(rho) + p_background`, clamped at zero when asked.
pub(crate) fn pressure_of<S: Space, E: EquationOfState<S::Real>>(
    eos: &E,
    params: &Params<S>,
    rho: S::Real,
) -> S::Real {
    let p = eos.pressure(rho) + S::Real::from_f64(params.background);
    match params.negative {
        NegativePressure::ClampToZero => p.max(S::Real::ZERO),
        _ => p,
    }
}

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    pub(crate) fn update_density(&mut self, dt: Option<f64>) {
        self.estimate_density(dt);
        if self.params.negative == NegativePressure::ClampToZero {
            let rho0 = self.eos.reference_density();
            for rho in self.fluid.split_mut().density.iter_mut() {
                *rho = rho.max(rho0);
            }
        }
    }

    fn estimate_density(&mut self, dt: Option<f64>) {
        let par = self.params.par;
        self.reinitialised = false;
        let mls = match self.params.density {
            DensityMode::Summation => false,
            DensityMode::Continuity { reinit_every } => {
                if let Some(dt) = dt {
                    self.integrate_continuity(dt);
                }
                if dt.is_none() || self.steps % u64::from(reinit_every) != 0 {
                    self.update_dynamic_walls(dt, false);
                    return;
                }
                // The kinetic test runs first: it keeps the largest kinetic energy of every
                // check, moving or not.
                let settled = self.kinetic_settled();
                if settled && !self.moved_since_reinit() {
                    // At rest (SimulationBuilder::reinit_after_motion): no re-initialisation,
                    // and the plain divergence until motion is found (integrate_continuity).
                    self.resting = true;
                    self.update_dynamic_walls(dt, false);
                    return;
                }
                self.resting = false;
                self.reinitialised = true;
                true
            }
        };
        self.rho_prev.clear();
        self.rho_prev.extend_from_slice(self.fluid.density());
        let cols = self.fluid.split_mut();
        let fluid = SourceSet {
            pos: &*cols.pos,
            mass: &*cols.mass,
            density: &self.rho_prev,
            neighbors: &self.neighbors,
        };
        let (walls, params, kernel) = (&self.walls, &self.params, &self.kernel);
        let (rho_prev, method) = (&self.rho_prev, &mut self.method);
        with_slice(fluid, walls.iter().map(Wall::source), |sources| {
            let hood = Neighborhood { targets: &*cols.pos, sources, periodic: &params.periodic };
            // Lengths agree by construction, so these sweeps cannot fail.
            if mls {
                let _ = mls_density_into(kernel, &hood, &params.mls, par, cols.density, method);
                // Optionally, particles with a wall in their support keep the continuity
                // density: re-initialising them drives a slow near-wall instability in resting
                // fluid (docs/verification.md), while splashing flows along a wall need the filter.
                if !params.reinit_near_walls && !walls.is_empty() {
                    for (i, rho) in cols.density.iter_mut().enumerate() {
                        if walls
                            .iter()
                            .any(|w| !sph_core::NeighborList::neighbors(&w.from_fluid, i).is_empty())
                        {
                            *rho = rho_prev[i];
                        }
                    }
                }
            } else {
                let _ = summation_density_into(kernel, &hood, par, cols.density);
            }
        });
        if mls && self.params.reinit_motion > 0.0 {
            self.reinit_ref.clear();
            self.reinit_ref.extend_from_slice(self.fluid.pos());
        }
        self.update_dynamic_walls(dt, mls);
    }

    /// The kinetic half of the rest test of [`Params::reinit_motion`]: the fluid's kinetic
    /// energy `sum m v^2 / 2` is at most [`REST_KINETIC_FRACTION`](crate::REST_KINETIC_FRACTION)
    /// of the largest found at any check so far (kept in `rest_ke_peak`, which this updates).
    /// A liquid that is speeding up is at its largest, so a slow start from rest never counts
    /// as rest; one that has settled is far below it. Motion at round-off (an rms speed below
    /// 10 machine epsilons of the reference sound speed) counts as settled. True when the test
    /// is off.
    fn kinetic_settled(&mut self) -> bool {
        if self.params.reinit_motion <= 0.0 {
            return true;
        }
        let fluid = &self.fluid;
        let (mut ke, mut mass) = (0.0f64, 0.0f64);
        for (v, m) in fluid.vel().iter().zip(fluid.mass()) {
            ke += 0.5 * m.to_f64() * v.length_squared().to_f64();
            mass += m.to_f64();
        }
        // A non-finite energy is never settled (and is left out of the peak).
        if !ke.is_finite() {
            return false;
        }
        self.rest_ke_peak = self.rest_ke_peak.max(ke);
        // Round-off: an rms speed below 10 machine epsilons of the sound speed is still
        // (a liquid started in exact equilibrium only ever gains round-off, so its kinetic
        // energy grows from zero and stays at its largest).
        let still = 10.0 * S::Real::EPSILON.to_f64() * self.eos.reference_sound_speed().to_f64();
        ke <= (crate::REST_KINETIC_FRACTION * self.rest_ke_peak).max(0.5 * mass * still * still)
    }

    /// Whether some fluid particle has moved more than [`Params::reinit_motion`] h since the
    /// last MLS re-initialisation (always true when the test is off or no reference is kept).
    fn moved_since_reinit(&self) -> bool {
        let pos = self.fluid.pos();
        if self.params.reinit_motion <= 0.0 || self.reinit_ref.len() != pos.len() {
            return true;
        }
        let limit = S::Real::from_f64(self.params.reinit_motion * self.params.h);
        let limit2 = limit * limit;
        let periodic = &self.params.periodic;
        // A non-finite displacement counts as moved.
        pos.iter().zip(&self.reinit_ref).any(|(&x, &x0)| {
            let d2 = periodic.displacement(x, x0).length_squared();
            d2 > limit2 || !d2.is_finite()
        })
    }

    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative) with the
    /// continuity equation: the rate at the start of the drift, `D(x^n, v^{n+1/2})`, into
    /// `drho_start` (called between the first kick and the drift; the lists are those of
    /// `x^n`). Nothing otherwise.
    pub(crate) fn continuity_at_drift_start(&mut self) {
        if self.params.continuity_form == crate::ContinuityForm::Conservative
            && matches!(self.params.density, DensityMode::Continuity { .. })
        {
            self.continuity_rates();
            self.drho_start.clone_from(&self.drho);
        }
    }

    /// `rho^{n+1}` from the rate at `x^{n+1}`: by the end-point rule, or by the trapezoidal
    /// rule with the rate at the drift's start ([`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative))
    /// or the previous step's ([`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder))
    /// where that rate exists for every particle.
    fn integrate_continuity(&mut self, dt: f64) {
        self.continuity_rates();
        let n = self.fluid.len();
        let conservative = self.params.continuity_form == crate::ContinuityForm::Conservative;
        let second_order = !conservative && self.params.time_scheme == crate::TimeScheme::SecondOrder;
        let other: &[S::Real] = if conservative {
            &self.drho_start
        } else if second_order {
            &self.drho_prev
        } else {
            &[]
        };
        let dt = S::Real::from_f64(dt);
        let cols = self.fluid.split_mut();
        if (conservative || second_order) && other.len() == n {
            // rho^{n+1} = rho^n + dt/2 (D_other + D^{n+1}).
            let half = dt * S::Real::HALF;
            for ((rho, d), d_other) in cols.density.iter_mut().zip(&self.drho).zip(other) {
                *rho += (*d + *d_other) * half;
            }
        } else {
            // The end-point rule (also where particles went between the drift and now).
            for (rho, d) in cols.density.iter_mut().zip(&self.drho) {
                *rho += *d * dt;
            }
        }
        if second_order {
            self.drho_prev.clone_from(&self.drho);
        }
        self.drho_start.clear();
    }

    /// The continuity rate `D_i` of every fluid particle at the current positions and
    /// velocities, into `drho` ([`continuity_into`]; the form of
    /// [`Params::continuity_form`]).
    fn continuity_rates(&mut self) {
        let n = self.fluid.len();
        self.drho.resize(n, S::Real::ZERO);
        let fl = &self.fluid;
        let fluid_view = SetView {
            pos: fl.pos(),
            vel: fl.vel(),
            mass: fl.mass(),
            density: fl.density(),
            pressure: fl.pressure(),
            neighbors: &self.neighbors,
            viscous: true,
        };
        // The gradient-corrected divergence is not the adjoint of the pressure force, so under
        // a background pressure (a cohesive drop's) it can feed an acoustic mode; liquid found
        // at rest takes the plain, energy-consistent divergence (docs/robustness.md).
        let correction = (!self.resting).then_some(crate::CONTINUITY_MAX_CONDITION);
        let diffusion = (self.params.diffusion > 0.0).then(|| {
            let h = self.params.h;
            let dhc = self.params.diffusion * h * self.eos.reference_sound_speed().to_f64();
            (S::Real::from_f64(dhc), S::Real::from_f64(0.01 * h * h))
        });
        let adjoint = (self.params.continuity_form == crate::ContinuityForm::Conservative)
            .then(|| (fl.mass(), S::Real::from_f64(self.params.pressure_factor)));
        let (kernel, params, drho) = (&self.kernel, &self.params, &mut self.drho);
        with_slice((fluid_view, fl.vel()), self.walls.iter().map(Wall::continuity_view), |sets| {
            let inputs = ContinuityInputs {
                kernel,
                periodic: &params.periodic,
                targets: fl.pos(),
                target_vel: fl.vel(),
                target_density: fl.density(),
                sets,
                max_condition: correction,
                diffusion,
                adjoint,
            };
            continuity_into(&inputs, params.par, drho);
        });
    }

    /// Dynamic walls: continuity equation over the fluid, `d rho_w/dt = sum_f m_f (v_w - v_f)
    /// . grad_w W_wf` (Crespo et al. 2007), floored at rho0 so a wall never pulls fluid; MLS
    /// over the fluid and the wall set itself on the re-initialisation steps.
    fn update_dynamic_walls(&mut self, dt: Option<f64>, filter: bool) {
        let par = self.params.par;
        let rho0 = self.eos.reference_density();
        for w in &mut self.walls {
            if w.treatment != WallTreatment::Dynamic {
                continue;
            }
            let fl = &self.fluid;
            let periodic = &self.params.periodic;
            let kernel = &self.kernel;
            let cols = w.particles.split_mut();
            if let Some(dt) = dt {
                let dt = S::Real::from_f64(dt);
                let (pos, vel, to_fluid) = (&*cols.pos, &*cols.vel, &w.to_fluid);
                par.for_each_mut(cols.density, |k, rho| {
                    let mut sum = S::Real::ZERO;
                    for &f in sph_core::NeighborList::neighbors(to_fluid, k) {
                        let f = f as usize;
                        let x_wf = periodic.displacement(pos[k], fl.pos()[f]);
                        let grad = x_wf * kernel.grad_factor(x_wf.length());
                        sum += fl.mass()[f] * (vel[k] - fl.vel()[f]).dot(grad);
                    }
                    *rho = (*rho + sum * dt).max(rho0);
                });
            }
            if filter {
                w.rho_prev.clear();
                w.rho_prev.extend_from_slice(cols.density);
                let sources = [
                    SourceSet {
                        pos: fl.pos(),
                        mass: fl.mass(),
                        density: fl.density(),
                        neighbors: &w.to_fluid,
                    },
                    SourceSet { pos: &*cols.pos, mass: &*cols.mass, density: &w.rho_prev, neighbors: &w.own },
                ];
                let hood = Neighborhood { targets: &*cols.pos, sources: &sources, periodic };
                let _ = mls_density_into(kernel, &hood, &self.params.mls, par, cols.density, &mut w.method);
            }
        }
    }

    pub(crate) fn update_pressure(&mut self) {
        let cols = self.fluid.split_mut();
        let (eos, params) = (&self.eos, &self.params);
        self.params.par.for_each_mut(cols.pressure, |i, p| *p = pressure_of(eos, params, cols.density[i]));
    }

    pub(crate) fn update_walls(&mut self) {
        let par = self.params.par;
        let rho0 = self.eos.reference_density();
        let background = S::Real::from_f64(self.params.background);
        let volume = S::Real::from_f64(self.params.volume);
        for w in &mut self.walls {
            let cols = w.particles.split_mut();
            if w.treatment == WallTreatment::Dynamic {
                let (eos, params) = (&self.eos, &self.params);
                par.for_each_mut(cols.pressure, |i, p| *p = pressure_of(eos, params, cols.density[i]));
                w.visc_vel.fill(w.velocity);
            } else {
                let fl = &self.fluid;
                let view = FluidView {
                    pos: fl.pos(),
                    vel: fl.vel(),
                    density: fl.density(),
                    pressure: fl.pressure(),
                    neighbors: &w.to_fluid,
                    periodic: &self.params.periodic,
                };
                let motion = WallMotion {
                    gravity: self.params.gravity,
                    acceleration: S::Vector::ZERO,
                    velocity: w.velocity,
                };
                adami_extrapolate_into(
                    &self.kernel,
                    cols.pos,
                    &view,
                    &motion,
                    par,
                    cols.pressure,
                    &mut w.visc_vel,
                );
                if self.params.negative == NegativePressure::ClampToZero {
                    par.for_each_mut(cols.pressure, |_, p| *p = p.max(S::Real::ZERO));
                }
                let (eos, pressure) = (&self.eos, &*cols.pressure);
                par.for_each_mut2(cols.density, cols.mass, |k, rho, mass| {
                    *rho = eos.density(pressure[k] - background).unwrap_or(rho0);
                    *mass = *rho * volume;
                });
            }
        }
    }

    /// Shear rate (plain or corrected velocity gradient over fluid and walls, walls with their
    /// viscous velocities) and viscosity of every fluid particle.
    pub(crate) fn update_viscosity(&mut self) {
        let n = self.fluid.len();
        self.shear.resize(n, S::Real::ZERO);
        self.eta.resize(n, S::Real::ZERO);
        let fl = &self.fluid;
        let fluid =
            SourceSet { pos: fl.pos(), mass: fl.mass(), density: fl.density(), neighbors: &self.neighbors };
        let corrected = self.params.gradient == VelocityGradient::Corrected;
        let (kernel, rheology, params, walls) = (&self.kernel, &self.rheology, &self.params, &self.walls);
        let keep = params.viscosity_mean == ViscosityMean::PairRate;
        let (shear, eta, kept) = (&mut self.shear, &mut self.eta, &mut self.pair_state);
        with_slice(fluid, walls.iter().map(Wall::source), |sources| {
            with_slice(fl.vel(), walls.iter().map(Wall::viscous_velocities), |velocities| {
                let hood = Neighborhood { targets: fl.pos(), sources, periodic: &params.periodic };
                let gradient = |i: usize| {
                    let l = if corrected {
                        gradient_correction_at(kernel, &hood, i, DEFAULT_MAX_GRADIENT_CONDITION)
                    } else {
                        None
                    };
                    velocity_gradient_at(kernel, &hood, i, fl.vel()[i], velocities, l)
                };
                if keep {
                    // The pair viscosities need every particle's gradient and the velocities
                    // behind it.
                    kept.grads.resize(n, S::Matrix::ZERO);
                    params.par.for_each_mut(&mut kept.grads, |i, l| *l = gradient(i));
                    kept.vel.clear();
                    kept.vel.extend_from_slice(fl.vel());
                    kept.walls.resize_with(walls.len(), Vec::new);
                    for (v, w) in kept.walls.iter_mut().zip(walls) {
                        v.clear();
                        v.extend_from_slice(w.viscous_velocities());
                    }
                    let grads = &kept.grads;
                    params.par.for_each_mut2(shear, eta, |i, g, e| {
                        *g = shear_rate(&grads[i], S::DIM);
                        *e = rheology.viscosity(*g);
                    });
                } else {
                    kept.clear();
                    params.par.for_each_mut2(shear, eta, |i, g, e| {
                        *g = shear_rate(&gradient(i), S::DIM);
                        *e = rheology.viscosity(*g);
                    });
                }
            });
        });
    }

    /// The pair-viscosity inputs of [`ViscosityMean::PairRate`] (the kept velocity gradients
    /// and `viscosity`), or `None` for another mean, a constant rheology or gradients not
    /// (yet) computed for the current particles.
    pub(crate) fn pair_rates<'a>(
        &'a self,
        viscosity: &'a (dyn Fn(S::Real) -> S::Real + Sync),
    ) -> Option<PairRates<'a, S>> {
        pair_rates::<S, R>(
            self.params.viscosity_mean,
            &self.pair_state,
            self.fluid.len(),
            &self.walls,
            viscosity,
        )
    }

    /// The surface-tension model's virial pressure of every fluid particle (Pa), or `None` when
    /// the model does not provide one.
    pub(crate) fn surface_virial(&mut self) -> Option<Vec<S::Real>> {
        let mut out = vec![S::Real::ZERO; self.fluid.len()];
        self.with_surface(|model, kernel, ctx| model.virial_pressure_into(kernel, ctx, &mut out))
            .then_some(out)
    }

    /// Calls `f` with the surface-tension model, the kernel and the model's view of the
    /// current fluid and walls (outside the step's own sweep).
    pub(crate) fn with_surface<Out>(
        &mut self,
        f: impl FnOnce(&mut T, &K, &SurfaceContext<'_, S>) -> Out,
    ) -> Out {
        let walls = wall_views(&self.walls);
        let fl = &self.fluid;
        let ctx = SurfaceContext::new(
            fl.pos(),
            fl.mass(),
            fl.density(),
            &self.neighbors,
            &walls,
            &self.params.periodic,
            self.params.par,
        )
        .with_velocities(fl.vel());
        f(&mut self.surface, &self.kernel, &ctx)
    }

    /// The virial of the pressure pair forces on every fluid particle, Pa:
    /// `P_i = (1/(2 D V_i)) sum_j x_ij . F_ij` with `F_ij` the lattice-normalised pressure force
    /// of [`accelerations_into`], `-kappa_p (p_i V_i^2 + p_j V_j^2) grad_i W_ij`, over fluid and
    /// wall neighbours (each pair's virial shared equally by its two particles).
    pub(crate) fn pressure_virial(&self) -> Vec<S::Real> {
        let f = &self.fluid;
        let (pos, mass, density, pressure) = (f.pos(), f.mass(), f.density(), f.pressure());
        let pf = S::Real::from_f64(self.params.pressure_factor);
        let half_over_dim = S::Real::from_f64(0.5 / S::DIM as f64);
        let (kernel, periodic, walls, own) =
            (&self.kernel, &self.params.periodic, &self.walls, &self.neighbors);
        let mut out = vec![S::Real::ZERO; f.len()];
        self.params.par.for_each_mut(&mut out, |i, o| {
            let vol_i = mass[i] / density[i];
            let pv_i = pressure[i] * vol_i * vol_i;
            // sum_j (p_i V_i^2 + p_j V_j^2) (1/r dW/dr) r^2 over one set's neighbours of i.
            let set_sum =
                |nb: &sph_core::Csr, sp: &[S::Vector], sm: &[S::Real], sd: &[S::Real], spr: &[S::Real]| {
                    let mut sum = S::Real::ZERO;
                    for &j in nb.neighbors(i) {
                        let j = j as usize;
                        let r2 = periodic.displacement(pos[i], sp[j]).length_squared();
                        if r2 > S::Real::ZERO {
                            let vol_j = sm[j] / sd[j];
                            sum += (pv_i + spr[j] * vol_j * vol_j) * kernel.grad_factor(r2.sqrt()) * r2;
                        }
                    }
                    sum
                };
            let mut sum = set_sum(own, pos, mass, density, pressure);
            for w in walls {
                let p = &w.particles;
                sum += set_sum(&w.from_fluid, p.pos(), p.mass(), p.density(), p.pressure());
            }
            *o = -pf * sum * half_over_dim / vol_i;
        });
        out
    }

    /// The viscosity factor of the force sweep: the constant viscosity times the lattice
    /// factor, or the lattice factor alone with a viscosity field (Pa s or dimensionless).
    pub(crate) fn sweep_viscosity(&self) -> S::Real {
        if R::CONSTANT {
            self.rheology.max_viscosity() * S::Real::from_f64(self.params.viscous_factor)
        } else {
            S::Real::from_f64(self.params.viscous_factor)
        }
    }

    /// `alpha c0 h` of the artificial viscosity, m^2/s.
    pub(crate) fn sweep_alpha(&self) -> S::Real {
        S::Real::from_f64(self.params.artificial * self.eos.reference_sound_speed().to_f64() * self.params.h)
    }

    pub(crate) fn update_accelerations(&mut self) {
        // The viscous term is solved implicitly after the step (crate::implicit).
        let eta = if self.params.implicit.is_some() { S::Real::ZERO } else { self.sweep_viscosity() };
        let terms = SweepTerms {
            eta,
            alpha_ch: self.sweep_alpha(),
            pressure_factor: S::Real::from_f64(self.params.pressure_factor),
            gravity: self.params.gravity,
            external: &self.external,
        };
        let cols = self.fluid.split_mut();
        let fluid = FluidColumns {
            pos: &*cols.pos,
            vel: &*cols.vel,
            mass: &*cols.mass,
            density: &*cols.density,
            pressure: &*cols.pressure,
        };
        let rheology = self.rheology;
        let viscosity = move |g: S::Real| rheology.viscosity(g);
        let n = cols.pos.len();
        let pair =
            pair_rates::<S, R>(self.params.viscosity_mean, &self.pair_state, n, &self.walls, &viscosity);
        force_sweep(
            &self.kernel,
            &self.params,
            &fluid,
            &self.neighbors,
            &self.walls,
            &self.eta,
            pair,
            &terms,
            cols.acc,
        );
        if T::ACTIVE {
            let walls = wall_views(&self.walls);
            let ctx = SurfaceContext::new(
                &*cols.pos,
                &*cols.mass,
                &*cols.density,
                &self.neighbors,
                &walls,
                &self.params.periodic,
                self.params.par,
            )
            .with_velocities(&*cols.vel);
            self.surface.accelerate(&self.kernel, &ctx, cols.acc);
        }
    }
}

/// The fluid's columns as the force sweep reads them.
pub(crate) struct FluidColumns<'a, S: Space> {
    pub pos: &'a [S::Vector],
    pub vel: &'a [S::Vector],
    pub mass: &'a [S::Real],
    pub density: &'a [S::Real],
    pub pressure: &'a [S::Real],
}

/// Which terms a force sweep adds, and their coefficients.
pub(crate) struct SweepTerms<'a, S: Space> {
    /// See [`ForceInputs::eta`] (zero: no viscous sum).
    pub eta: S::Real,
    /// `alpha c0 h`, m^2/s (zero: no artificial viscosity).
    pub alpha_ch: S::Real,
    /// The pressure sum's lattice factor (zero: no pressure force).
    pub pressure_factor: S::Real,
    pub gravity: S::Vector,
    /// External force per fluid particle, N (empty: none).
    pub external: &'a [S::Vector],
}

/// The pressure, viscous and artificial-viscosity pair sums plus the body forces over the
/// fluid and every wall set, into `acc` (m/s^2; [`accelerations_into`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_sweep<S: Space, K: Kernel<S>>(
    kernel: &K,
    params: &Params<S>,
    fluid: &FluidColumns<'_, S>,
    neighbors: &sph_core::Csr,
    walls: &[Wall<S>],
    eta_field: &[S::Real],
    pair: Option<PairRates<'_, S>>,
    terms: &SweepTerms<'_, S>,
    acc: &mut [S::Vector],
) {
    let own = SetView {
        pos: fluid.pos,
        vel: fluid.vel,
        mass: fluid.mass,
        density: fluid.density,
        pressure: fluid.pressure,
        neighbors,
        viscous: true,
    };
    let h = params.h;
    with_slice(own, walls.iter().map(Wall::force_view), |sets| {
        let inputs = ForceInputs {
            kernel,
            periodic: &params.periodic,
            targets: fluid.pos,
            sets,
            eta: terms.eta,
            eta_field,
            mean: params.viscosity_mean,
            pair,
            eps: S::Real::from_f64(0.01 * h * h),
            pressure_factor: terms.pressure_factor,
            alpha_ch: terms.alpha_ch,
            gravity: terms.gravity,
            external: terms.external,
        };
        accelerations_into(&inputs, params.par, acc);
    });
}

/// [`Simulation::pair_rates`] from the simulation's fields: `n` fluid particles and the
/// current walls (`None` where what was kept no longer matches them).
pub(crate) fn pair_rates<'a, S: Space, R: Rheology<S::Real>>(
    mean: ViscosityMean,
    kept: &'a PairState<S>,
    n: usize,
    walls: &[Wall<S>],
    viscosity: &'a (dyn Fn(S::Real) -> S::Real + Sync),
) -> Option<PairRates<'a, S>> {
    let walls_match = kept.walls.len() == walls.len()
        && kept.walls.iter().zip(walls).all(|(v, w)| v.len() == w.particles.len());
    (!R::CONSTANT
        && mean == ViscosityMean::PairRate
        && kept.grads.len() == n
        && kept.vel.len() == n
        && walls_match)
        .then_some(PairRates { grads: &kept.grads, vel: &kept.vel, walls: &kept.walls, viscosity })
}

/// What [`ViscosityMean::PairRate`] keeps from the viscosity update: every fluid particle's
/// velocity gradient (1/s) and the fluid and wall (viscous) velocities it was computed from
/// (m/s), so that the pair rates of an implicit solve, which runs after the step's explicit
/// kick, see the same velocities as the gradients. Empty for another mean.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairState<S: Space> {
    pub grads: Vec<S::Matrix>,
    pub vel: Vec<S::Vector>,
    pub walls: Vec<Vec<S::Vector>>,
}

impl<S: Space> PairState<S> {
    /// Forgets everything (the next viscosity update refills it).
    pub fn clear(&mut self) {
        self.grads.clear();
        self.vel.clear();
        self.walls.clear();
    }
}

/// The wall sets as a surface-tension model sees them.
pub(crate) fn wall_views<S: Space>(walls: &[Wall<S>]) -> Vec<WallView<'_, S>> {
    walls
        .iter()
        .map(|w| WallView { pos: w.particles.pos(), neighbors: &w.from_fluid, wetting: w.wetting })
        .collect()
}
