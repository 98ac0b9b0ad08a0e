//! The energy audit of physics.md §B.10: the fluid's mechanical energy and the rate at which
//! the viscous terms take it away.

use sph_core::{Real, Space, Vector};
use sph_eos::EquationOfState;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use sph_surface_tension::SurfaceTension;

use crate::Simulation;
use crate::state::{FluidColumns, SweepTerms, force_sweep};

/// The fluid's energy, J (J/m in 2D), physics.md §B.10:
/// `E = sum_i m_i (|v_i|^2/2 + u(rho_i) - g . x_i) + U`.
///
/// Without viscosity, artificial viscosity, external forces or moving walls, the
/// semi-discrete equations conserve `E` where the continuity equation is the adjoint of the
/// pressure force ([`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative));
/// with them, `dE/dt = -Phi` ([`Dissipation`]). What the scheme does not conserve shows up as
/// the audit's residual `E(t) - E(0) + int_0^t Phi dt`: the time integration (first order in
/// dt with the default end-point continuity update, second order with the conservative
/// form's trapezoid), the density re-initialisation (which replaces the continuity densities
/// and so `u`), the default gradient-corrected divergence (not the adjoint of the pressure
/// force), and the wall pressures (extrapolated, not the EOS of the walls' own densities).
/// docs/verification.md (`energy`) measures each.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Energy {
    /// `sum_i m_i |v_i|^2 / 2`, J.
    pub kinetic: f64,
    /// `sum_i m_i u(rho_i)`, J, with `u` the equation of state's specific internal energy
    /// ([`EquationOfState::internal_energy`]) plus `p_b (1/rho0 - 1/rho)` for a background
    /// pressure `p_b`, so that `du/drho = p/rho^2` for the pressure the forces use. Under
    /// [`NegativePressure::ClampToZero`](crate::NegativePressure::ClampToZero) the densities
    /// are floored at rho0, where `u = 0`.
    pub internal: f64,
    /// `-sum_i m_i g . x_i`, J, relative to the origin. Along a periodic axis with gravity the
    /// potential is not single-valued (the wrap removes `m g L`); there the work of gravity is
    /// `int sum_i m_i g . v_i dt` instead.
    pub gravity: f64,
    /// The surface-tension model's pair potential energy
    /// ([`SurfaceTension::potential_energy`]), J; `None` where the model provides none.
    pub surface: Option<f64>,
}

impl Energy {
    /// `kinetic + internal + gravity + surface` (a missing surface energy counts as 0), J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.internal + self.gravity + self.surface.unwrap_or(0.0)
    }
}

/// The rate at which the viscous terms take mechanical energy from the fluid, W (W/m in 2D):
/// `Phi = -sum_i m_i v_i . a_i` with `a_i` each term's acceleration from the same pair sums as
/// the step's, over fluid and wall neighbours (physics.md §B.10, `dE/dt = -Phi`).
///
/// Between fluid particles the Morris term gives `Phi = -sum_pairs k_ij |v_i - v_j|^2 >= 0`
/// (`k_ij <= 0` its pair factor) and the artificial viscosity `Phi >= 0` likewise; the fluid-wall
/// pairs add the work of the wall friction, which is dissipation for fixed walls and may be an
/// energy input from a moving wall.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Dissipation {
    /// The Morris viscous term's share, W (evaluated with the explicit operator also where
    /// the viscous term is integrated implicitly).
    pub viscous: f64,
    /// The Monaghan artificial viscosity's share, W.
    pub artificial: f64,
}

impl Dissipation {
    /// `viscous + artificial`, W.
    pub fn total(&self) -> f64 {
        self.viscous + self.artificial
    }
}

impl<S, K, E, P, R, T> Simulation<S, K, E, P, R, T>
where
    S: Space,
    K: Kernel<S>,
    E: EquationOfState<S::Real>,
    P: sph_core::Pass<S>,
    R: Rheology<S::Real>,
    T: SurfaceTension<S>,
{
    /// The fluid's energy at the current state ([`Energy`]; physics.md §B.10), J (J/m in 2D).
    /// Costs one pass over the particles and, with surface tension, one pair sweep.
    ///
    /// An audit: integrate [`Simulation::dissipation`] over the steps and compare.
    ///
    /// ```
    /// use sph_sim::prelude::*;
    /// use sph_sim::core::ParticleInit;
    /// use sph_sim::glam::DVec2;
    /// type S = D2<f64>;
    /// let d = 1e-3;
    /// // A water block swirling in zero gravity (no walls).
    /// let fluid: Vec<ParticleInit<S>> = sph_sim::core::lattice::cell_centred_lattice::<S>(
    ///     DVec2::splat(-0.005), [10, 10, 1], d)
    ///     .into_iter()
    ///     .map(|x| ParticleInit { pos: x, vel: DVec2::new(-x.y, x.x) * 10.0, mass: 1000.0 * d * d, density: 1000.0 })
    ///     .collect();
    /// let mut sim = SimulationBuilder::<S>::new(d)
    ///     .reference_density(1000.0)
    ///     .sound_speed(10.0)
    ///     .viscosity(0.01)
    ///     .fluid_particles(&fluid)
    ///     .build()?;
    /// let e0 = sim.energy().total();
    /// let (mut dissipated, mut phi) = (0.0, sim.dissipation().total());
    /// for _ in 0..50 {
    ///     let dt = sim.step()?.dt;
    ///     let next = sim.dissipation().total();
    ///     dissipated += 0.5 * dt * (phi + next); // trapezoidal rule
    ///     phi = next;
    /// }
    /// let residual = sim.energy().total() - e0 + dissipated;
    /// assert!(dissipated > 0.0 && residual.is_finite());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn energy(&mut self) -> Energy {
        let f = &self.fluid;
        let rho0 = self.eos.reference_density().to_f64();
        let background = self.params.background;
        let g = self.params.gravity;
        let (mut kinetic, mut internal, mut gravity) = (0.0, 0.0, 0.0);
        for i in 0..f.len() {
            let m = f.mass()[i].to_f64();
            let rho = f.density()[i];
            let u = self.eos.internal_energy(rho).to_f64() + background * (1.0 / rho0 - 1.0 / rho.to_f64());
            kinetic += 0.5 * m * f.vel()[i].length_squared().to_f64();
            internal += m * u;
            gravity -= m * g.dot(f.pos()[i]).to_f64();
        }
        let surface = if T::ACTIVE { self.with_surface(SurfaceTension::potential_energy) } else { Some(0.0) };
        Energy { kinetic, internal, gravity, surface }
    }

    /// The viscous and artificial-viscosity dissipation at the current state ([`Dissipation`];
    /// physics.md §B.10), W (W/m in 2D), from the velocities, densities, viscosities and wall
    /// velocities of the last evaluation. Costs up to two force sweeps (none for a term that
    /// is off); integrate it over the steps (trapezoidal rule) to close the energy audit.
    pub fn dissipation(&self) -> Dissipation {
        let power = |eta: S::Real, alpha_ch: S::Real| -> f64 {
            if eta == S::Real::ZERO && alpha_ch == S::Real::ZERO {
                return 0.0;
            }
            let f = &self.fluid;
            let terms = SweepTerms {
                eta,
                alpha_ch,
                pressure_factor: S::Real::ZERO,
                gravity: S::Vector::ZERO,
                external: &[],
            };
            let fluid = FluidColumns {
                pos: f.pos(),
                vel: f.vel(),
                mass: f.mass(),
                density: f.density(),
                pressure: f.pressure(),
            };
            let mut acc = vec![S::Vector::ZERO; f.len()];
            let rheology = self.rheology;
            let viscosity = move |g: S::Real| rheology.viscosity(g);
            force_sweep(
                &self.kernel,
                &self.params,
                &fluid,
                &self.neighbors,
                &self.walls,
                &self.eta,
                self.pair_rates(&viscosity),
                &terms,
                &mut acc,
            );
            -(0..f.len()).map(|i| (f.mass()[i] * f.vel()[i].dot(acc[i])).to_f64()).sum::<f64>()
        };
        let eta = if self.rheology.max_viscosity() > S::Real::ZERO {
            self.sweep_viscosity()
        } else {
            S::Real::ZERO
        };
        Dissipation {
            viscous: power(eta, S::Real::ZERO),
            artificial: power(S::Real::ZERO, self.sweep_alpha()),
        }
    }
}
