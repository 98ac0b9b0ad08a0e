//! [`SimulationBuilder`]: every parameter of a scene, validated once.

use core::marker::PhantomData;

use sph_boundary::WallSet;
use sph_core::{Needs, Par, ParticleInit, Particles, Pass, Periodicity, Real, RealOf, Space, Vector};
use sph_eos::{FromReference, Tait};
use sph_kernels::{FromSmoothingLength, MlsConfig, WendlandC4};
use sph_neighbors::CellGrid;

use crate::sim::{Params, Simulation};
use crate::wall::Wall;
use crate::{
    BlowUp, BuildError, DensityMode, NegativePressure, Shifting, TimeStep, VelocityGradient, ViscosityMean,
    ViscousIntegration,
};
use sph_rheology::{Newtonian, Rheology};
use sph_surface_tension::{Calibration, NoSurfaceTension, SurfaceTension};

/// Builds a [`Simulation`]: a weakly compressible SPH scene with fluid, walls and the scheme's
/// parameters, each validated by [`SimulationBuilder::build`] with a typed [`BuildError`].
///
/// Type parameters pick the kernel `K` (default [`WendlandC4`]), the equation of state `E`
/// (default [`Tait`], gamma = 7), the extra passes `P` (default `()`, none) and the
/// rheology `R` (default [`Newtonian`], set by [`viscosity`](Self::viscosity)); switch them
/// with [`kernel`](Self::kernel), [`eos`](Self::eos), [`pass`](Self::pass) and
/// [`rheology`](Self::rheology).
///
/// Why Wendland C4 rather than the C2 of physics.md: at the paper's h/d = 1.15 a resting 2D
/// water column (the `hydrostatic` verification case, d = H/20, after 2 s) keeps spurious
/// currents of 2.7e-3 sqrt(gH) with C2 and 5.6e-6 sqrt(gH) with C4, and its pressure error is
/// 0.49 % with C2 against 0.18 % with C4; every other reference case is as good or better with
/// C4. `.kernel::<WendlandC2<_>>()` gives the C2 scheme.
///
/// ```
/// use sph_sim::prelude::*;
/// use sph_sim::glam::DVec2;
/// let d = 0.01;
/// let fluid = sph_sim::core::lattice::cell_centred_lattice::<D2<f64>>(DVec2::ZERO, [10, 10, 1], d);
/// let mut sim = SimulationBuilder::<D2<f64>>::new(d)
///     .reference_density(1000.0)
///     .sound_speed(20.0)
///     .viscosity(1e-3)
///     .fluid_positions(&fluid)
///     .build()?;
/// let report = sim.step()?;
/// assert!(report.dt > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct SimulationBuilder<
    S: Space,
    K = WendlandC4<S>,
    E = Tait<RealOf<S>>,
    P = (),
    R = Newtonian<RealOf<S>>,
    T = NoSurfaceTension,
> {
    core: Core<S>,
    rheology: R,
    surface: T,
    eos: Option<E>,
    extra: P,
    kernel: PhantomData<K>,
}

/// The settings of a builder that do not depend on its component types.
#[derive(Debug)]
struct Core<S: Space> {
    spacing: f64,
    ratio: f64,
    rho0: f64,
    c0: f64,
    viscosity_mean: ViscosityMean,
    gradient: VelocityGradient,
    deferred: Option<BuildError>,
    gravity: S::Vector,
    background: f64,
    lattice_correction: bool,
    shifting: Shifting,
    artificial: f64,
    max_density_error: f64,
    max_speed: Option<f64>,
    blow_up: BlowUp,
    wall_guard: Option<f64>,
    viscous_integration: ViscousIntegration,
    sort_every: u32,
    skin: Option<f64>,
    reinit_near_walls: bool,
    reinit_motion: f64,
    diffusion: f64,
    negative: NegativePressure,
    density: DensityMode,
    mls: MlsConfig,
    time_step: TimeStep,
    time_scheme: crate::TimeScheme,
    continuity_form: crate::ContinuityForm,
    periodic: Periodicity<S>,
    domain: Option<(S::Vector, S::Vector)>,
    fluid: Vec<ParticleInit<S>>,
    walls: Vec<WallSet<S>>,
    par: Par,
}

impl<S: Space> SimulationBuilder<S> {
    /// A builder for fluid at initial particle spacing `spacing` (d, m), with the defaults:
    /// h/d = 1.15, rho0 = 1000 kg/m^3, c0 = 10 m/s, no viscosity, no gravity, continuity density with MLS re-initialisation every 100 steps,
    /// adaptive dt, no periodic axes, no domain box, [`Par::Rayon`].
    pub fn new(spacing: f64) -> Self {
        Self {
            core: Core {
                spacing,
                ratio: 1.15,
                rho0: 1000.0,
                c0: 10.0,
                viscosity_mean: ViscosityMean::default(),
                gradient: VelocityGradient::default(),
                deferred: None,
                gravity: S::Vector::ZERO,
                background: 0.0,
                lattice_correction: true,
                shifting: Shifting::Off,
                artificial: 0.0,
                max_density_error: 0.5,
                max_speed: None,
                blow_up: BlowUp::Stop,
                wall_guard: None,
                viscous_integration: ViscousIntegration::Explicit,
                sort_every: 0,
                skin: None,
                reinit_near_walls: true,
                reinit_motion: crate::DEFAULT_REINIT_MOTION,
                diffusion: 0.0,
                negative: NegativePressure::default(),
                density: DensityMode::default(),
                mls: MlsConfig::default(),
                time_step: TimeStep::default(),
                time_scheme: crate::TimeScheme::KickDriftKick,
                continuity_form: crate::ContinuityForm::Corrected,
                periodic: Periodicity::none(),
                domain: None,
                fluid: Vec::new(),
                walls: Vec::new(),
                par: Par::Rayon,
            },
            rheology: Newtonian::inviscid(),
            surface: NoSurfaceTension,
            eos: None,
            extra: (),
            kernel: PhantomData,
        }
    }
}

impl<S: Space, K, E, P, T> SimulationBuilder<S, K, E, P, Newtonian<RealOf<S>>, T> {
    /// A constant dynamic viscosity eta, Pa s (default 0: no viscous term, and no cost;
    /// finite, >= 0). Morris et al. (1997) laminar operator (physics.md §A.3).
    pub fn viscosity(mut self, eta: f64) -> Self {
        if eta == 0.0 {
            self.rheology = Newtonian::inviscid();
        } else {
            match Newtonian::new(S::Real::from_f64(eta)) {
                Ok(n) => self.rheology = n,
                Err(_) => {
                    self.core.deferred.get_or_insert(BuildError::ViscosityNegative { viscosity: eta });
                }
            }
        }
        self
    }
}

impl<S: Space, K, E, P, R, T> SimulationBuilder<S, K, E, P, R, T> {
    /// A viscosity model (physics.md §A.5): the viscosity of each particle follows from its
    /// shear rate every step; the viscous time-step limit uses [`Rheology::max_viscosity`].
    pub fn rheology<R2: Rheology<RealOf<S>>>(self, model: R2) -> SimulationBuilder<S, K, E, P, R2, T> {
        self.map(PhantomData, |b| b.eos.take(), |b| b.extra, |_| model)
    }
    /// A surface-tension model (physics.md §A.3), e.g.
    /// [`Kondo`](sph_surface_tension::Kondo)`::new(sigma)`: calibrated at
    /// [`build`](Self::build) for the spacing d, cut-off 2h and rest density in use; its
    /// capillary and pair-spring limits join the time-step control. How the liquid wets each
    /// wall is the wall's [`Wetting`](sph_boundary::Wetting) (`WallSet::with_wetting`).
    pub fn surface_tension<T2: SurfaceTension<S>>(self, model: T2) -> SimulationBuilder<S, K, E, P, R, T2> {
        SimulationBuilder {
            core: self.core,
            rheology: self.rheology,
            surface: model,
            eos: self.eos,
            extra: self.extra,
            kernel: self.kernel,
        }
    }
    /// How a pair's viscosity is formed (default [`ViscosityMean::Geometric`], the geometric
    /// mean of the two particles' viscosities; [`ViscosityMean::PairRate`] evaluates the model
    /// at the pair's own shear rate, for yield surfaces). Ignored by constant-viscosity models.
    pub fn viscosity_mean(mut self, mean: ViscosityMean) -> Self {
        self.core.viscosity_mean = mean;
        self
    }
    /// Velocity gradient used for the shear rate (default corrected).
    pub fn velocity_gradient(mut self, gradient: VelocityGradient) -> Self {
        self.core.gradient = gradient;
        self
    }
    /// Smoothing length over spacing, h/d (default 1.15, the paper's; range [1, 3]).
    pub fn smoothing_ratio(mut self, ratio: f64) -> Self {
        self.core.ratio = ratio;
        self
    }
    /// Reference density rho0, kg/m^3 (default 1000; > 0). Fluid added by position gets
    /// mass `rho0 d^D` and density rho0; wall particles too.
    pub fn reference_density(mut self, rho0: f64) -> Self {
        self.core.rho0 = rho0;
        self
    }
    /// Reference sound speed c0, m/s (default 10; > 0). Choose c0 >= 10 v_max (physics.md §A.4).
    pub fn sound_speed(mut self, c0: f64) -> Self {
        self.core.c0 = c0;
        self
    }
    /// Body acceleration g, m/s^2 (default zero), e.g. `(0, -9.81)`.
    pub fn gravity(mut self, g: S::Vector) -> Self {
        self.core.gravity = g;
        self
    }
    /// Background pressure added to the equation of state, Pa (default 0; >= 0). Only for
    /// closed or periodic scenes without a free surface (Taylor-Green, Poiseuille).
    pub fn background_pressure(mut self, p: f64) -> Self {
        self.core.background = p;
        self
    }
    /// Lattice normalisation of the pressure-gradient and viscous sums (default on).
    ///
    /// At h/d = 1.15 the discrete operators are biased on the initial lattice (physics.md
    /// §A.1, Wendland C2, 2D): the gradient consistency is 0.9679 instead of 1 and the Morris
    /// Laplacian of a quadratic 1.9358 instead of 2, so a hydrostatic column settles 3.3 % over
    /// its pressure and a steady viscous profile comes out 3.3 % too fast. With the correction
    /// on, the pressure sum is scaled by `kappa_p = D / (-sum_j V_j F(r_j) r_j^2)` and the
    /// viscous sum by `kappa_v = D / (-sum_j V_j F(r_j) r_j^2 r_j^2/(r_j^2 + 0.01 h^2))`, both
    /// evaluated once on the lattice of spacing d (`F = (1/r) dW/dr`), so that the operators
    /// are exact for linear (pressure) and quadratic (velocity) fields there. Constants keep the
    /// pair forces antisymmetric (momentum is conserved). Off reproduces the paper's plain
    /// operators.
    pub fn lattice_correction(mut self, on: bool) -> Self {
        self.core.lattice_correction = on;
        self
    }
    /// Monaghan (1992) artificial viscosity coefficient alpha (dimensionless, default 0 = off,
    /// typical 0.01..0.1): for approaching pairs (`v_ij . x_ij < 0`)
    /// `Pi_ij = -alpha c0 h (v_ij . x_ij) / (rho_mean (r^2 + 0.01 h^2))` adds
    /// `-sum_j m_j Pi_ij grad_i W_ij` to the acceleration. Pairwise antisymmetric. For
    /// near-inviscid free-surface flows (dam breaks) where the physical viscosity cannot damp
    /// the acoustic noise at the resolution used.
    pub fn artificial_viscosity(mut self, alpha: f64) -> Self {
        self.core.artificial = alpha;
        self
    }
    /// Blow-up band: a step that leaves a fluid density outside `rho0 (1 +- band)` stops with
    /// [`StepError::DensityBlowUp`](crate::StepError::DensityBlowUp) (dimensionless, default
    /// 0.5, range (0, 1]; weakly compressible flow stays within about 0.01).
    pub fn max_density_error(mut self, band: f64) -> Self {
        self.core.max_density_error = band;
        self
    }
    /// Density diffusion of Molteni & Colagrossi (2009), Comput. Phys. Commun. 180:861, in the
    /// continuity equation: `d rho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i)
    /// (x_ji . grad_i W_ij) / (r^2 + 0.01 h^2) V_j` over fluid pairs (dimensionless delta,
    /// default 0 = off, typical 0.1; finite, >= 0). It damps the density noise of the
    /// continuity equation without tying density to particle positions, as the MLS
    /// re-initialisation does; combine it with a long `reinit_every`. Applies only to
    /// [`DensityMode::Continuity`]. It has the known hydrostatic bias of the original form
    /// near free surfaces under gravity (Antuono et al. 2012).
    pub fn density_diffusion(mut self, delta: f64) -> Self {
        self.core.diffusion = delta;
        self
    }
    /// Whether the MLS re-initialisation of [`DensityMode::Continuity`] also applies to fluid
    /// particles with a wall particle in their support (default true).
    ///
    /// Off, those particles keep their continuity density. Measured: a resting 2D column at
    /// H/20 after 6 s keeps spurious currents of 6.4e-6 sqrt(gH) with it off against 6.8e-5 on
    /// (the near-wall instability of docs/verification.md); but a dam break's front, which runs
    /// along the floor, then goes unfiltered and leads the experiment by 27 % at T = 2.55
    /// (a/40) instead of 9.5 %. Off suits fluid that rests on or creeps along walls.
    pub fn reinit_near_walls(mut self, on: bool) -> Self {
        self.core.reinit_near_walls = on;
        self
    }
    /// Skips the MLS re-initialisation of [`DensityMode::Continuity`] while the liquid is at
    /// rest (dimensionless `fraction` of h; default [`DEFAULT_REINIT_MOTION`](crate::DEFAULT_REINIT_MOTION)
    /// = 0.02; finite, >= 0; 0 turns the test off: every `reinit_every`-th step then
    /// re-initialises whatever moved). At each re-initialisation step the liquid counts as
    /// resting when no fluid particle has moved more than `fraction` h since the last
    /// re-initialisation and the fluid's kinetic energy is at most
    /// [`REST_KINETIC_FRACTION`](crate::REST_KINETIC_FRACTION) (0.5) of the largest found at
    /// any check so far; a resting step skips the re-initialisation
    /// ([`Simulation::resting`](crate::Simulation::resting)), and until a later
    /// re-initialisation step finds motion (or the particles are edited or added) the
    /// continuity equation takes the plain divergence instead of the gradient-corrected one.
    ///
    /// The continuity densities of a cohesive liquid at rest carry its balance with the pair
    /// forces, which the MLS estimate (a function of positions only) does not reproduce, so each
    /// re-initialisation of a settled drop jolts it and the next undoes the rearrangement
    /// (docs/robustness.md). Measured on the `long-run` sessile Kondo drop (R/d = 10, 1e5
    /// steps after 1 s of settling): kinetic energy 5.5e-12 rho g R^3 and centroid drift
    /// 5.5e-6 d with 0.02, against 8.9e-3 and 0.29 d with 0. Moving liquid re-initialises as
    /// before. The test is global (one particle moving re-initialises all), so that a flow
    /// keeps the filter everywhere. Smaller fractions let the jolts re-trigger (0.005:
    /// 3.2e-4 rho g R^3 at R/d = 5).
    ///
    /// Why the kinetic half: a displacement test alone reads a slow start from rest as rest
    /// (the quick yield-stress sweep's slag block, released on a ribbed wall at a viscous
    /// time step of about 4e-6 s, then ran without the filter while it accelerated and lost
    /// one particle of 24), while a liquid that speeds up is always at its largest kinetic
    /// energy. With both halves the flows that start from rest (the Bingham and power-law
    /// slots, the yield-stress sweep, the dam break, Taylor-Green, Couette start-up) end bit
    /// for bit as with the test off, at the quick tier of the verification cases and the
    /// stress suite.
    ///
    /// Why the plain divergence at rest: the gradient-corrected divergence is not the adjoint
    /// of the pressure force, so under a background pressure (a cohesive drop's compression,
    /// about 3 kPa here) it can feed an acoustic mode. Skipping the re-initialisation alone
    /// let the free resting drop of `cohesion-stability` (Kondo, R/d = 10, from its lattice
    /// start) decay to 4.3e-9 of its surface energy by step 25,000 and then grow by a factor
    /// of about 16 per 5,000 steps to 2.0e-2; with the plain divergence at rest it keeps
    /// 1.4e-10 (Akinci-type: 3.3e-5), against 3.1e-5 (9.85e-5) with the test off. The
    /// corrected divergence is what moving disordered liquid needs (Taylor-Green,
    /// docs/verification.md), and moving liquid keeps it.
    ///
    /// What the default changes (measured at the quick tier against the test off): liquid
    /// that comes to rest runs on the continuity equation alone. The hydrostatic columns'
    /// spurious speeds fall (2D 2.4e-6 -> 1.3e-6 sqrt(gH), 3D 3.2e-6 -> 3.3e-7), the Laplace
    /// jump at R/d = 10 comes closer (+20.7 % -> +4.4 %) but at R/d = 20 moves further off
    /// (-10.9 % -> -23.0 %, full tier), and the Kondo contact angles, pinned
    /// either way, move (60 deg: error 44 -> 57 deg; 150 deg: 12.5 -> 16.3 deg). Creeping
    /// liquid is re-initialised once per `fraction` h of travel.
    pub fn reinit_after_motion(mut self, fraction: f64) -> Self {
        self.core.reinit_motion = fraction;
        self
    }
    /// Particle shifting (default [`Shifting::Off`]).
    pub fn shifting(mut self, shifting: Shifting) -> Self {
        self.core.shifting = shifting;
        self
    }
    /// Negative-pressure handling (default [`NegativePressure::Allow`]).
    pub fn negative_pressure(mut self, mode: NegativePressure) -> Self {
        self.core.negative = mode;
        self
    }
    /// Density estimate (default continuity with MLS every 100 steps, [`DensityMode::default`]).
    pub fn density_mode(mut self, mode: DensityMode) -> Self {
        self.core.density = mode;
        self
    }
    /// MLS settings (condition limit and minimum neighbors; default [`MlsConfig::default`]).
    pub fn mls(mut self, config: MlsConfig) -> Self {
        self.core.mls = config;
        self
    }
    /// The runaway-speed bound, m/s: a fluid particle faster than this after a step is a blow-up
    /// ([`StepError::RunawaySpeed`](crate::StepError::RunawaySpeed), or quarantined). Default:
    /// the equation of state's reference sound speed c0 (a weakly compressible flow stays
    /// below about 0.1 c0); `f64::INFINITY` switches the check off. Must be positive.
    pub fn max_speed(mut self, speed: f64) -> Self {
        self.core.max_speed = Some(speed);
        self
    }
    /// The wall guard against penetration (physics.md §C.5): after each drift, a fluid particle
    /// closer than `fraction * d` to a wall particle is moved back out to that distance along
    /// the line from the wall particle, and its velocity towards it (relative to the wall) is
    /// removed, as an inelastic wall would. `fraction` in (0, 1]; 0.5 keeps fluid out of the
    /// solid's face (wall particles sit d/2 inside it). Default off.
    ///
    /// Why: the Adami wall repels fluid with the pressure it extrapolates from the fluid, and
    /// a thin sheet at a free surface has none (its pressure is clamped to zero), so the tip of
    /// a lamella spreading from a 2 m/s impact slides 0.1-0.3 d into the face
    /// (docs/robustness.md, stress test `penetration`). The guard is a kinematic correction,
    /// not a force: it removes the momentum that would have gone into the wall and moves the
    /// particles it touches (counted in [`StepReport::guarded`](crate::StepReport::guarded)).
    pub fn wall_guard(mut self, fraction: f64) -> Self {
        self.core.wall_guard = Some(fraction);
        self
    }
    /// How the viscous term is advanced (default [`ViscousIntegration::Explicit`]):
    /// [`ViscousIntegration::implicit()`] solves it by backward Euler each step, so dt is no
    /// longer bound by the viscous limit of a stiff (regularised Bingham) model but by the
    /// acoustic one. It pays when the viscous limit is well below the acoustic one: each step
    /// then costs a matrix-free solve of a few tens of sweeps over the neighbor pairs.
    pub fn viscous_integration(mut self, integration: ViscousIntegration) -> Self {
        self.core.viscous_integration = integration;
        self
    }
    /// Reorders the fluid particles into the neighbor grid's cell order every `steps` steps
    /// (0, the default: never), so that neighbours lie close together in memory and each
    /// particle's neighbor list comes out of the grid nearly sorted. Particle indices change
    /// at each reordering: every per-particle quantity the scene holds (columns, external
    /// forces, density methods, shear rates, viscosities, extra passes' fields through
    /// [`Pass::permute`](sph_core::Pass::permute)) follows its particle, and
    /// [`Simulation::sort_permutation`](crate::Simulation::sort_permutation) gives the last
    /// reordering (`new[k] = old[perm[k]]`) for host code that tracks particles by index.
    /// The sums then run in a different order, so results differ from an unsorted run at
    /// round-off (deterministically).
    pub fn sort_every(mut self, steps: u32) -> Self {
        self.core.sort_every = steps;
        self
    }
    /// The Verlet skin of the neighbor lists, m (finite, in [0, 2 h]; default
    /// [`DEFAULT_SKIN_OVER_H`](crate::DEFAULT_SKIN_OVER_H) h, reduced where a periodic box
    /// is too short for it; 0: a cell query at every evaluation).
    ///
    /// With a skin `s` the lists are built by a cell query at radius `2h + s` (Verlet 1967)
    /// and, at every evaluation, cut down to the kernel support by a distance test over those
    /// pairs; they are rebuilt when a fluid or moving wall particle has moved `s / 2` since the
    /// last build (or a set changed). The lists the sweeps read are exactly those of a query at
    /// the support, in the same order, so results are bitwise those of `neighbor_skin(0.0)`.
    /// A larger skin means fewer rebuilds but more pairs scanned per cut (about
    /// `(1 + s / 2h)^D` times the pairs) and that much more list memory; with the acoustic
    /// time-step limit a particle moves at most about `0.25 h Ma` per step, so the default
    /// 0.2 h lasts at least four steps at Mach 0.1 (see
    /// [`Simulation::neighbor_rebuilds`](crate::Simulation::neighbor_rebuilds)).
    /// An explicit skin that does not fit a periodic box (length below `2 (2h + s)`) fails the
    /// build with [`BuildError::Neighbors`].
    pub fn neighbor_skin(mut self, skin: f64) -> Self {
        self.core.skin = Some(skin);
        self
    }
    /// What a step does when a particle blows up (default [`BlowUp::Stop`]; see [`BlowUp`]).
    pub fn on_blow_up(mut self, policy: BlowUp) -> Self {
        self.core.blow_up = policy;
        self
    }
    /// How the velocity-dependent terms and the continuity equation are coupled to the kicks
    /// (default [`TimeScheme::KickDriftKick`](crate::TimeScheme::KickDriftKick), first order
    /// in dt for them; [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder) for second
    /// order).
    pub fn time_scheme(mut self, scheme: crate::TimeScheme) -> Self {
        self.core.time_scheme = scheme;
        self
    }
    /// The continuity equation's form and time rule (default
    /// [`ContinuityForm::Corrected`](crate::ContinuityForm::Corrected);
    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative) for the
    /// energy-conserving pair, which cannot be combined with
    /// [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder):
    /// [`BuildError::ConservativeContinuityWithSecondOrder`] at build).
    pub fn continuity_form(mut self, form: crate::ContinuityForm) -> Self {
        self.core.continuity_form = form;
        self
    }
    /// Time-step control (default adaptive, safety 1, no cap).
    pub fn time_step(mut self, ts: TimeStep) -> Self {
        self.core.time_step = ts;
        self
    }
    /// Periodic axes (default none). Fluid must lie inside the periodic box.
    pub fn periodic(mut self, periodic: Periodicity<S>) -> Self {
        self.core.periodic = periodic;
        self
    }
    /// A domain box `[lo, hi]` (m): fluid outside it is refused at build, and a step that moves
    /// fluid out of it stops with [`StepError::ParticleLeftDomain`](crate::StepError::ParticleLeftDomain).
    pub fn domain(mut self, lo: S::Vector, hi: S::Vector) -> Self {
        self.core.domain = Some((lo, hi));
        self
    }
    /// Adds fluid particles at rest at `positions` (m), each of mass `rho0 d^D` and density rho0.
    pub fn fluid_positions(mut self, positions: &[S::Vector]) -> Self {
        let mass = self.core.rho0 * self.core.spacing.powi(S::DIM as i32);
        let mass = S::Real::from_f64(mass);
        let rho = S::Real::from_f64(self.core.rho0);
        self.core.fluid.extend(positions.iter().map(|&pos| ParticleInit {
            pos,
            vel: S::Vector::ZERO,
            mass,
            density: rho,
        }));
        self
    }
    /// Adds fluid particles with their own velocity, mass and density.
    pub fn fluid_particles(mut self, particles: &[ParticleInit<S>]) -> Self {
        self.core.fluid.extend_from_slice(particles);
        self
    }
    /// Adds a wall set.
    pub fn wall(mut self, wall: WallSet<S>) -> Self {
        self.core.walls.push(wall);
        self
    }
    /// Parallelism of every sweep (default [`Par::Rayon`]); results are bitwise identical.
    pub fn par(mut self, par: Par) -> Self {
        self.core.par = par;
        self
    }
    /// Switches the kernel type (built from h at [`build`](Self::build)).
    pub fn kernel<K2>(self) -> SimulationBuilder<S, K2, E, P, R, T> {
        self.map(PhantomData, |b| b.eos.take(), |b| b.extra, |r| r)
    }
    /// Switches the equation-of-state type (built from rho0 and c0).
    pub fn eos<E2>(self) -> SimulationBuilder<S, K, E2, P, R, T> {
        self.map(PhantomData, |_| None, |b| b.extra, |r| r)
    }
    /// Uses a given equation of state (its own rho0 and c0 override the builder's).
    pub fn equation_of_state<E2: sph_eos::EquationOfState<RealOf<S>>>(
        mut self,
        eos: E2,
    ) -> SimulationBuilder<S, K, E2, P, R, T> {
        self.core.rho0 = eos.reference_density().to_f64();
        self.core.c0 = eos.reference_sound_speed().to_f64();
        self.map(PhantomData, |_| Some(eos), |b| b.extra, |r| r)
    }
    /// Adds an extra pass, run after the built-in forces every time accelerations are
    /// evaluated; it may read every column and add to `acc` (its own forces).
    pub fn pass<P2: Pass<S>>(self, pass: P2) -> SimulationBuilder<S, K, E, (P, P2), R, T>
    where
        P: Pass<S>,
    {
        self.map(PhantomData, |b| b.eos.take(), |b| (b.extra, pass), |r| r)
    }

    /// Moves every setting into a builder of other component types.
    fn map<K2, E2, P2, R2>(
        self,
        kernel: PhantomData<K2>,
        eos: impl FnOnce(&mut Parts<E, P>) -> Option<E2>,
        extra: impl FnOnce(Parts<E, P>) -> P2,
        rheology: impl FnOnce(R) -> R2,
    ) -> SimulationBuilder<S, K2, E2, P2, R2, T> {
        let mut parts = Parts { eos: self.eos, extra: self.extra };
        let eos = eos(&mut parts);
        let extra = extra(parts);
        SimulationBuilder {
            core: self.core,
            rheology: rheology(self.rheology),
            surface: self.surface,
            eos,
            extra,
            kernel,
        }
    }
}

/// The typed parts of a builder that [`SimulationBuilder::map`] hands on.
struct Parts<E, P> {
    eos: Option<E>,
    extra: P,
}

/// `value > 0`, infinity included (NaN is not).
fn positive_or_infinite(value: f64) -> bool {
    value > 0.0
}

fn positive(value: f64) -> bool {
    value.is_finite() && value > 0.0
}

impl<S, K, E, P, R, T> SimulationBuilder<S, K, E, P, R, T>
where
    S: Space,
    K: FromSmoothingLength<S>,
    E: FromReference<RealOf<S>>,
    P: Pass<S>,
    R: Rheology<RealOf<S>>,
    T: SurfaceTension<S>,
{
    /// Validates every parameter and particle, evaluates the initial state (neighbors,
    /// density, pressure, wall states, accelerations) and returns the scene.
    ///
    /// Errors: one [`BuildError`] variant per mistake, naming the value (see its docs).
    pub fn build(self) -> Result<Simulation<S, K, E, P, R, T>, BuildError> {
        if let Some(e) = self.core.deferred {
            return Err(e);
        }
        if !positive(self.core.spacing) {
            return Err(BuildError::SpacingNotPositive { spacing: self.core.spacing });
        }
        if !(self.core.ratio.is_finite() && (1.0..=3.0).contains(&self.core.ratio)) {
            return Err(BuildError::SmoothingRatioOutOfRange { ratio: self.core.ratio });
        }
        let h = self.core.ratio * self.core.spacing;
        let kernel = K::from_smoothing_length(S::Real::from_f64(h))
            .map_err(|_| BuildError::SmoothingLengthNotPositive { smoothing_length: h })?;
        let eos = if let Some(e) = self.eos {
            e
        } else {
            if !positive(self.core.rho0) {
                return Err(BuildError::ReferenceDensityNotPositive { rho0: self.core.rho0 });
            }
            if !positive(self.core.c0) {
                return Err(BuildError::SoundSpeedNotPositive { c0: self.core.c0 });
            }
            E::from_reference(S::Real::from_f64(self.core.rho0), S::Real::from_f64(self.core.c0))?
        };
        self.validate_settings()?;
        if let Some((pass, missing)) = self.extra.unmet(provided()) {
            return Err(BuildError::UnmetNeed { pass, missing });
        }
        let support = kernel.support_radius();
        let skin = self.skin(h, support.to_f64())?;
        let (kappa_p, kappa) = if self.core.lattice_correction {
            crate::forces::lattice_factors(&kernel, self.core.spacing)
        } else {
            (1.0, 1.0)
        };
        let params = Params {
            spacing: self.core.spacing,
            h,
            viscosity_mean: self.core.viscosity_mean,
            gradient: self.core.gradient,
            viscous_factor: kappa,
            viscous_dt: crate::VISCOUS_SAFETY * 2.0
                / crate::forces::viscous_eigenvalue(&kernel, self.core.spacing, kappa),
            pressure_factor: kappa_p,
            shifting: self.core.shifting,
            artificial: self.core.artificial,
            gravity: self.core.gravity,
            background: self.core.background,
            negative: self.core.negative,
            density: self.core.density,
            mls: self.core.mls,
            time_step: self.core.time_step,
            time_scheme: self.core.time_scheme,
            continuity_form: self.core.continuity_form,
            periodic: self.core.periodic,
            domain: self.core.domain,
            par: self.core.par,
            max_density_error: self.core.max_density_error,
            max_speed: self.core.max_speed.unwrap_or_else(|| eos.reference_sound_speed().to_f64()),
            blow_up: self.core.blow_up,
            wall_guard: self.core.wall_guard,
            sort_every: self.core.sort_every,
            skin,
            implicit: match self.core.viscous_integration {
                ViscousIntegration::Implicit { tolerance, max_iterations } => {
                    Some((tolerance, max_iterations))
                }
                ViscousIntegration::Explicit => None,
            },
            reinit_near_walls: self.core.reinit_near_walls,
            reinit_motion: self.core.reinit_motion,
            diffusion: self.core.diffusion,
            volume: self.core.spacing.powi(S::DIM as i32),
        };
        let mut walls = Vec::with_capacity(self.core.walls.len());
        for spec in self.core.walls {
            walls.push(Wall::new(spec, &params, eos.reference_density(), support)?);
        }
        let grid = CellGrid::new(support + S::Real::from_f64(skin), self.core.periodic)?;
        let mut surface = self.surface;
        if T::ACTIVE {
            let cal =
                Calibration::new::<S>(self.core.spacing, support.to_f64(), eos.reference_density().to_f64())
                    .map_err(BuildError::SurfaceTension)?;
            surface.calibrate(&cal).map_err(BuildError::SurfaceTension)?;
        }
        let mut sim =
            Simulation::assemble(params, kernel, eos, self.extra, self.rheology, surface, grid, walls);
        if self.core.fluid.is_empty() {
            return Err(BuildError::EmptyFluid);
        }
        sim.add_fluid(&self.core.fluid)?;
        sim.initialise()?;
        Ok(sim)
    }
}

impl<S: Space, K, E, P, R, T> SimulationBuilder<S, K, E, P, R, T> {
    /// The Verlet skin, m: the user's (checked) or the default, cut to what the periodic
    /// axes allow (`support` in m).
    fn skin(&self, h: f64, support: f64) -> Result<f64, BuildError> {
        if let Some(skin) = self.core.skin {
            if !(skin.is_finite() && (0.0..=2.0 * h).contains(&skin)) {
                return Err(BuildError::NeighborSkinOutOfRange { skin, smoothing_length: h });
            }
            return Ok(skin);
        }
        let p = &self.core.periodic;
        let room = (0..S::DIM)
            .filter(|&k| p.is_periodic(k))
            .map(|k| 0.5 * p.length()[k].to_f64() - support)
            .fold(f64::INFINITY, f64::min);
        // A hair inside the room, so that the grid's own check (length >= 2 radius) passes.
        Ok((crate::DEFAULT_SKIN_OVER_H * h).min(room * (1.0 - 1e-5)).max(0.0))
    }

    /// Checks the physical and numerical settings that do not need the kernel or the EOS.
    fn validate_settings(&self) -> Result<(), BuildError> {
        if !(self.core.background.is_finite() && self.core.background >= 0.0) {
            return Err(BuildError::BackgroundPressureNegative { pressure: self.core.background });
        }
        if !self.core.gravity.is_finite() {
            return Err(BuildError::GravityNotFinite);
        }
        if let DensityMode::Continuity { reinit_every: 0 } = self.core.density {
            return Err(BuildError::ReinitIntervalZero);
        }
        if !(self.core.max_density_error > 0.0 && self.core.max_density_error <= 1.0) {
            return Err(BuildError::DensityBandOutOfRange { band: self.core.max_density_error });
        }
        if let Some(fraction) = self.core.wall_guard {
            if !(fraction > 0.0 && fraction <= 1.0) {
                return Err(BuildError::WallGuardOutOfRange { fraction });
            }
        }
        if let ViscousIntegration::Implicit { tolerance, max_iterations } = self.core.viscous_integration {
            if !(tolerance > 0.0 && tolerance <= 0.1) || max_iterations == 0 {
                return Err(BuildError::ImplicitViscosityInvalid { tolerance, max_iterations });
            }
        }
        if let Some(speed) = self.core.max_speed {
            if !positive_or_infinite(speed) {
                return Err(BuildError::SpeedBoundInvalid { speed });
            }
        }
        if self.core.continuity_form == crate::ContinuityForm::Conservative
            && self.core.time_scheme == crate::TimeScheme::SecondOrder
        {
            return Err(BuildError::ConservativeContinuityWithSecondOrder);
        }
        if !(self.core.reinit_motion.is_finite() && self.core.reinit_motion >= 0.0) {
            return Err(BuildError::ReinitMotionInvalid { fraction: self.core.reinit_motion });
        }
        if !(self.core.diffusion.is_finite() && self.core.diffusion >= 0.0) {
            return Err(BuildError::DensityDiffusionInvalid { delta: self.core.diffusion });
        }
        if !(self.core.artificial.is_finite() && self.core.artificial >= 0.0) {
            return Err(BuildError::ArtificialViscosityInvalid { alpha: self.core.artificial });
        }
        if let Shifting::Fickian { coefficient } | Shifting::FreeSurface { coefficient } = self.core.shifting
        {
            if !(coefficient.is_finite() && coefficient >= 0.0) {
                return Err(BuildError::ShiftingCoefficientInvalid { coefficient });
            }
        }
        match self.core.time_step {
            TimeStep::Fixed(dt) | TimeStep::FixedUnchecked(dt) if !positive(dt) => {
                return Err(BuildError::TimeStepNotPositive { dt });
            }
            TimeStep::Adaptive { safety, .. } if !(safety > 0.0 && safety <= 1.0) => {
                return Err(BuildError::SafetyOutOfRange { safety });
            }
            TimeStep::Adaptive { max, .. } if max.is_nan() || max <= 0.0 => {
                return Err(BuildError::TimeStepNotPositive { dt: max });
            }
            _ => {}
        }
        if let Some((lo, hi)) = self.core.domain {
            for axis in 0..S::DIM {
                let (l, u) = (lo[axis].to_f64(), hi[axis].to_f64());
                if !(l.is_finite() && u.is_finite() && l < u) {
                    return Err(BuildError::DomainInvalid { axis, lo: l, hi: u });
                }
            }
        }
        Ok(())
    }
}

/// What the built-in scheme provides to extra passes.
pub(crate) fn provided() -> Needs {
    Needs::NEIGHBORS | Needs::WALL_NEIGHBORS | Needs::DENSITY | Needs::PRESSURE
}

pub(crate) fn validate_fluid<S: Space>(
    base: usize,
    p: &ParticleInit<S>,
    params: &Params<S>,
) -> Result<(), BuildError> {
    let index = base;
    if !p.pos.is_finite() {
        return Err(BuildError::FluidNotFinite { index, quantity: "position" });
    }
    if !p.vel.is_finite() {
        return Err(BuildError::FluidNotFinite { index, quantity: "velocity" });
    }
    let density = p.density.to_f64();
    if !positive(density) {
        return Err(BuildError::FluidDensityNotPositive { index, density });
    }
    let mass = p.mass.to_f64();
    if !positive(mass) {
        return Err(BuildError::FluidMassNotPositive { index, mass });
    }
    let outside = |position: S::Vector| BuildError::ParticleOutsideDomain {
        index,
        position: position.to_components().map(Real::to_f64),
    };
    if let Some((lo, hi)) = params.domain {
        for k in 0..S::DIM {
            if p.pos[k] < lo[k] || p.pos[k] > hi[k] {
                return Err(outside(p.pos));
            }
        }
    }
    let per = &params.periodic;
    for k in 0..S::DIM {
        if per.is_periodic(k) && (p.pos[k] < per.origin()[k] || p.pos[k] >= per.origin()[k] + per.length()[k])
        {
            return Err(outside(p.pos));
        }
    }
    Ok(())
}

/// Copies validated fluid into a particle store.
pub(crate) fn push_fluid<S: Space>(
    fluid: &mut Particles<S>,
    particles: &[ParticleInit<S>],
) -> Result<(), BuildError> {
    for p in particles {
        fluid.try_push(*p)?;
    }
    Ok(())
}
