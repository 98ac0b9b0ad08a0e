//! [`Simulation`]: the scene, its state, and the embedding API.

use core::ops::ControlFlow;

use sph_boundary::WallSet;
use sph_core::{
    Csr, Par, ParticleInit, Particles, ParticlesMut, Pass, Periodicity, Real, RealOf, Space, Vector,
};
use sph_eos::{EquationOfState, Tait};
use sph_kernels::{DensityMethod, Kernel, MlsConfig, WendlandC4};
use sph_neighbors::CellGrid;
use sph_rheology::{Newtonian, Rheology};
use sph_surface_tension::{FreeSurfaceTest, NoSurfaceTension, SurfaceContext, SurfaceTension};

use crate::builder::{push_fluid, validate_fluid};
use crate::wall::Wall;
use crate::{BuildError, DensityMode, Limits, NegativePressure, StepError, TimeStep};

/// The validated scalar parameters of a scene.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params<S: Space> {
    pub spacing: f64,
    pub h: f64,
    pub viscosity_mean: crate::ViscosityMean,
    pub gradient: crate::VelocityGradient,
    /// Lattice normalisation of the viscous operator (1 when off).
    pub viscous_factor: f64,
    /// `VISCOUS_SAFETY * 2 / (lambda_max / nu)`, m^2: the viscous limit is this over nu_max.
    pub viscous_dt: f64,
    /// Lattice normalisation of the pressure sum (1 when off).
    pub pressure_factor: f64,
    pub shifting: crate::Shifting,
    /// Monaghan artificial-viscosity coefficient alpha (0: off).
    pub artificial: f64,
    pub gravity: S::Vector,
    pub background: f64,
    pub negative: NegativePressure,
    pub density: DensityMode,
    pub mls: MlsConfig,
    pub time_step: TimeStep,
    pub time_scheme: crate::TimeScheme,
    pub continuity_form: crate::ContinuityForm,
    pub periodic: Periodicity<S>,
    pub domain: Option<(S::Vector, S::Vector)>,
    pub par: Par,
    /// Whether MLS re-initialisation also applies to particles with a wall in their support.
    pub reinit_near_walls: bool,
    /// Motion, in h, below which the MLS re-initialisation is skipped (0: never skipped).
    pub reinit_motion: f64,
    /// Molteni-Colagrossi density diffusion coefficient delta (0: off).
    pub diffusion: f64,
    /// Blow-up band on |rho/rho0 - 1|.
    pub max_density_error: f64,
    /// Runaway-speed bound, m/s.
    pub max_speed: f64,
    /// What a blow-up does.
    pub blow_up: crate::BlowUp,
    /// Wall guard: the smallest fluid-to-wall-particle distance kept, in d (`None`: off).
    pub wall_guard: Option<f64>,
    /// Steps between reorderings of the fluid into cell order (0: never).
    pub sort_every: u32,
    /// Verlet skin of the neighbor lists, m (0: a cell query every evaluation).
    pub skin: f64,
    /// Implicit viscosity: `(tolerance, max_iterations)` (`None`: explicit).
    pub implicit: Option<(f64, u32)>,
    /// d^D, m^D: the volume of a lattice particle (wall particles keep it).
    pub volume: f64,
}

/// A weakly compressible SPH scene (physics.md §A): fluid particles, wall sets, and the scheme
/// `K` (kernel), `E` (equation of state), `P` (extra passes). Built by
/// [`SimulationBuilder`](crate::SimulationBuilder); advanced by [`step`](Self::step).
///
/// Each evaluation of the state runs, in order: neighbor search, density (MLS by default),
/// pressure from `E`, wall pressures (Adami 2012 or dynamic), the accelerations of Eq. 6
/// (pressure, viscous, gravity, external forces), then the extra passes, which may add their
/// own accelerations.
#[derive(Debug)]
pub struct Simulation<
    S: Space,
    K = WendlandC4<S>,
    E = Tait<RealOf<S>>,
    P = (),
    R = Newtonian<RealOf<S>>,
    T = NoSurfaceTension,
> {
    pub(crate) params: Params<S>,
    pub(crate) kernel: K,
    pub(crate) eos: E,
    pub(crate) extra: P,
    pub(crate) rheology: R,
    pub(crate) surface: T,
    /// Shear rate per fluid particle, 1/s (empty for a constant-viscosity rheology).
    pub(crate) shear: Vec<S::Real>,
    /// Viscosity per fluid particle, Pa s (empty for a constant-viscosity rheology).
    pub(crate) eta: Vec<S::Real>,
    /// The velocity gradients and velocities kept for
    /// [`ViscosityMean::PairRate`](crate::ViscosityMean::PairRate) (empty otherwise).
    pub(crate) pair_state: crate::state::PairState<S>,
    pub(crate) fluid: Particles<S>,
    pub(crate) walls: Vec<Wall<S>>,
    pub(crate) grid: CellGrid<S>,
    pub(crate) neighbors: Csr,
    /// Verlet lists (unused when the skin is 0).
    pub(crate) skin: crate::lists::Skin<S>,
    /// Cells of the support radius for the reordering when the skin widens `grid`'s (so that
    /// the cell order, and with it the round-off of a sorted run, does not depend on the skin).
    pub(crate) sort_grid: Option<CellGrid<S>>,
    pub(crate) method: Vec<DensityMethod>,
    pub(crate) rho_prev: Vec<S::Real>,
    /// Fluid positions at the last MLS re-initialisation (empty: none since the build, an
    /// edit or a change of the particle count), for [`Params::reinit_motion`].
    pub(crate) reinit_ref: Vec<S::Vector>,
    /// Whether the last density update re-initialised the continuity densities by MLS.
    pub(crate) reinitialised: bool,
    /// Whether the last re-initialisation check of [`Params::reinit_motion`] found the liquid
    /// at rest (the re-initialisation skipped; the continuity equation then takes the plain
    /// divergence until the next check finds motion). Saved in checkpoints.
    pub(crate) resting: bool,
    /// The largest fluid kinetic energy found by a re-initialisation check of
    /// [`Params::reinit_motion`], J (J/m in 2D); the kinetic half of its rest test. Saved in
    /// checkpoints.
    pub(crate) rest_ke_peak: f64,
    pub(crate) drho: Vec<S::Real>,
    /// [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder): the previous step's
    /// continuity rate `D^n` (empty or of another length: none), and scratch for `v^{n+1/2}`.
    pub(crate) drho_prev: Vec<S::Real>,
    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative): the rate at the
    /// start of the drift, `D(x^n, v^{n+1/2})`, kg/(m^D s) (within a step only).
    pub(crate) drho_start: Vec<S::Real>,
    pub(crate) vel_half: Vec<S::Vector>,
    pub(crate) shift: Vec<S::Vector>,
    /// [`Shifting::FreeSurface`](crate::Shifting::FreeSurface): each fluid particle's place
    /// in the free-surface band and the free-surface normals behind it (scratch, within a
    /// step only).
    pub(crate) band: Vec<crate::step::Band<S::Vector, S::Real>>,
    pub(crate) surface_normals: Vec<Option<S::Vector>>,
    /// Velocity corrections of the wall guard (scratch).
    pub(crate) guard_dv: Vec<S::Vector>,
    pub(crate) external: Vec<S::Vector>,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    /// Accelerations are those of the current positions and velocities.
    pub(crate) fresh: bool,
    pub(crate) limits: Limits,
    /// The smallest stability limit of the initial state, s.
    pub(crate) initial_dt: f64,
    /// Particles removed under [`crate::BlowUp::Quarantine`], in order.
    pub(crate) quarantined: Vec<crate::Quarantined>,
    /// Profiling: time per stage.
    pub(crate) stage_times: StageTimes,
    /// The implicit viscous operator and solver vectors (empty for explicit viscosity).
    pub(crate) implicit: crate::implicit::ImplicitSystem<S>,
    /// The permutation of the last reordering into cell order (empty before the first).
    pub(crate) sort_perm: Vec<u32>,
    /// Scratch of the reordering (kept, so that a reordering step does not allocate).
    pub(crate) sort_scratch: SortScratch<S>,
}

/// Reusable buffers of [`Simulation::sort_fluid_by_cell`].
#[derive(Debug)]
pub(crate) struct SortScratch<S: Space> {
    particles: sph_core::PermuteScratch<S>,
    reals: Vec<S::Real>,
    vectors: Vec<S::Vector>,
    methods: Vec<DensityMethod>,
}

impl<S: Space> Default for SortScratch<S> {
    fn default() -> Self {
        Self {
            particles: sph_core::PermuteScratch::default(),
            reals: Vec::new(),
            vectors: Vec::new(),
            methods: Vec::new(),
        }
    }
}

/// The fluid-wide quantities of one state, from [`Simulation::summarise`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Summary {
    pub limits: Limits,
    pub max_speed: f64,
    pub max_density_error: f64,
    /// The first particle outside the blow-up band and its density over rho0.
    pub out_of_band: Option<(usize, f64)>,
    /// The fastest particle.
    pub fastest: usize,
}

/// Running maxima of [`Simulation::summarise`] over a range of fluid particles.
#[derive(Clone, Copy, Debug)]
struct Extremes {
    /// Largest speed squared (m^2/s^2) and its first particle.
    v2: f64,
    fastest: usize,
    /// Largest acceleration squared, m^2/s^4.
    a2: f64,
    /// Largest sound speed (at least c0), m/s.
    c: f64,
    /// Largest |rho/rho0 - 1|.
    drho: f64,
    /// The first particle outside the blow-up band and its density over rho0.
    out_of_band: Option<(usize, f64)>,
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct StepReport {
    /// Step number (1 = the first step).
    pub step: u64,
    /// Time after the step, s.
    pub time: f64,
    /// The dt used, s.
    pub dt: f64,
    /// What set dt.
    pub limit: crate::Limit,
    /// The stability limits of the state after the step, s.
    pub limits: Limits,
    /// Largest fluid speed after the step, m/s.
    pub max_speed: f64,
    /// Largest `|rho / rho0 - 1|` over the fluid after the step.
    pub max_density_error: f64,
    /// Fluid particles whose MLS density fell back to Shepard or kept its previous value.
    pub density_fallbacks: usize,
    /// Whether this step re-initialised the continuity densities by MLS
    /// ([`DensityMode::Continuity`](crate::DensityMode::Continuity): every `reinit_every`-th
    /// step, unless skipped at rest by
    /// [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion);
    /// false under [`DensityMode::Summation`](crate::DensityMode::Summation)).
    pub density_reinitialised: bool,
    /// Fluid particles removed by this step under [`crate::BlowUp::Quarantine`].
    pub quarantined: usize,
    /// Fluid particles the wall guard moved out of a wall this step
    /// ([`SimulationBuilder::wall_guard`](crate::SimulationBuilder::wall_guard); 0 when off).
    pub guarded: usize,
    /// BiCGSTAB iterations of this step's implicit viscous solve
    /// ([`ViscousIntegration::Implicit`](crate::ViscousIntegration::Implicit); 0 when explicit).
    pub viscous_iterations: u32,
    /// Residual the implicit viscous solve reached relative to its initial one (0 when
    /// explicit).
    pub viscous_residual: f64,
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
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn assemble(
        params: Params<S>,
        kernel: K,
        eos: E,
        extra: P,
        rheology: R,
        surface: T,
        grid: CellGrid<S>,
        walls: Vec<Wall<S>>,
    ) -> Self {
        Self {
            params,
            kernel,
            eos,
            extra,
            rheology,
            surface,
            shear: Vec::new(),
            eta: Vec::new(),
            pair_state: crate::state::PairState::default(),
            fluid: Particles::new(),
            walls,
            grid,
            neighbors: Csr::default(),
            skin: crate::lists::Skin::default(),
            sort_grid: None,
            method: Vec::new(),
            rho_prev: Vec::new(),
            reinit_ref: Vec::new(),
            reinitialised: false,
            resting: false,
            rest_ke_peak: 0.0,
            drho: Vec::new(),
            drho_prev: Vec::new(),
            drho_start: Vec::new(),
            vel_half: Vec::new(),
            shift: Vec::new(),
            band: Vec::new(),
            surface_normals: Vec::new(),
            guard_dv: Vec::new(),
            external: Vec::new(),
            time: 0.0,
            steps: 0,
            fresh: false,
            limits: Limits::NONE,
            initial_dt: f64::INFINITY,
            quarantined: Vec::new(),
            stage_times: StageTimes::default(),
            implicit: crate::implicit::ImplicitSystem::default(),
            sort_perm: Vec::new(),
            sort_scratch: SortScratch::default(),
        }
    }

    /// Evaluates the initial state and checks a fixed dt against its limits.
    pub(crate) fn initialise(&mut self) -> Result<(), BuildError> {
        // Twice, so that Adami walls enter the first density with their extrapolated density.
        for _ in 0..2 {
            self.refresh(None).map_err(|e| BuildError::Initial(Box::new(e)))?;
        }
        self.limits = self.evaluate_limits();
        self.initial_dt = self.limits.min().0;
        if let TimeStep::Fixed(dt) = self.params.time_step {
            let (limit, which) = self.limits.min();
            if dt > limit {
                return Err(BuildError::TimeStepAboveLimit { dt, limit, which });
            }
        }
        Ok(())
    }

    // ----- embedding API -------------------------------------------------------------

    /// The fluid particles (read every column).
    pub fn fluid(&self) -> &Particles<S> {
        &self.fluid
    }

    /// Mutable access to every fluid column (positions, velocities, masses, ...). The next
    /// step re-evaluates the state from what you leave there; keep positions inside the
    /// domain and densities, masses positive.
    pub fn fluid_columns_mut(&mut self) -> ParticlesMut<'_, S> {
        self.fresh = false;
        self.drho_prev.clear();
        // Edited positions count as moved: the next re-initialisation runs.
        self.reinit_ref.clear();
        self.resting = false;
        self.fluid.split_mut()
    }

    /// Adds fluid particles, validated as by the builder (finite, positive mass and density,
    /// inside the domain, not inside a wall). On error nothing is added.
    pub fn add_fluid(&mut self, particles: &[ParticleInit<S>]) -> Result<(), BuildError> {
        let base = self.fluid.len();
        for (k, p) in particles.iter().enumerate() {
            validate_fluid(base + k, p, &self.params)?;
        }
        let positions: Vec<S::Vector> = particles.iter().map(|p| p.pos).collect();
        self.check_not_in_walls(&positions, base, 0..self.walls.len())?;
        push_fluid(&mut self.fluid, particles)?;
        self.implicit.forget();
        // New particles count as moved: the next re-initialisation runs.
        self.reinit_ref.clear();
        self.resting = false;
        let n = self.fluid.len();
        self.method.resize(n, DensityMethod::Mls);
        if !self.external.is_empty() {
            self.external.resize(n, S::Vector::ZERO);
        }
        self.extra.resize(n);
        self.fresh = false;
        Ok(())
    }

    /// Removes the fluid particles for which `remove(index, position)` is true (an outflow, a
    /// sink, particles that left the region of interest) and returns how many went. The rest
    /// keep their order, state and the extra passes' fields (which are permuted and resized).
    /// The next step re-evaluates the state.
    pub fn remove_fluid(&mut self, mut remove: impl FnMut(usize, S::Vector) -> bool) -> usize {
        let keep: Vec<bool> = self.fluid.pos().iter().enumerate().map(|(i, &x)| !remove(i, x)).collect();
        let gone = keep.iter().filter(|k| !**k).count();
        if gone == 0 {
            return 0;
        }
        self.implicit.forget();
        // Passes follow a permutation (kept first, in order) and then a resize.
        let perm: Vec<u32> = (0..keep.len() as u32)
            .filter(|&i| keep[i as usize])
            .chain((0..keep.len() as u32).filter(|&i| !keep[i as usize]))
            .collect();
        self.extra.permute(&perm);
        self.extra.resize(keep.len() - gone);
        self.surface.permute(&perm, keep.len() - gone);
        // Lengths agree by construction.
        let _ = self.fluid.retain(&keep);
        for column in
            [&mut self.rho_prev, &mut self.drho, &mut self.drho_prev, &mut self.shear, &mut self.eta]
        {
            if column.len() == keep.len() {
                sph_core::retain_column(column, &keep);
            }
        }
        if self.pair_state.grads.len() == keep.len() && self.pair_state.vel.len() == keep.len() {
            sph_core::retain_column(&mut self.pair_state.grads, &keep);
            sph_core::retain_column(&mut self.pair_state.vel, &keep);
        } else {
            self.pair_state.clear();
        }
        for column in [&mut self.shift, &mut self.external, &mut self.reinit_ref] {
            if column.len() == keep.len() {
                sph_core::retain_column(column, &keep);
            }
        }
        if self.method.len() == keep.len() {
            sph_core::retain_column(&mut self.method, &keep);
        }
        self.fresh = false;
        gone
    }

    /// Adds a wall set and returns its index. Fails if a fluid particle lies inside it.
    pub fn add_wall(&mut self, wall: WallSet<S>) -> Result<usize, BuildError> {
        let rho0 = self.eos.reference_density();
        let w = Wall::new(wall, &self.params, rho0, self.kernel.support_radius())?;
        self.walls.push(w);
        let k = self.walls.len() - 1;
        let positions = self.fluid.pos().to_vec();
        if let Err(e) = self.check_not_in_walls(&positions, 0, k..k + 1) {
            self.walls.pop();
            return Err(e);
        }
        self.fresh = false;
        Ok(k)
    }

    fn check_not_in_walls(
        &self,
        positions: &[S::Vector],
        base: usize,
        walls: core::ops::Range<usize>,
    ) -> Result<(), BuildError> {
        let half = S::Real::from_f64(0.5 * self.params.spacing);
        for k in walls {
            let wall = &self.walls[k];
            let mut grid = CellGrid::new(half, self.params.periodic)?;
            grid.rebuild(wall.particles.pos())?;
            let mut near = Csr::default();
            grid.query_into(positions, self.params.par, &mut near)?;
            for (i, x) in positions.iter().enumerate() {
                if let Some(&j) = sph_core::NeighborList::neighbors(&near, i).first() {
                    let dist =
                        self.params.periodic.displacement(*x, wall.particles.pos()[j as usize]).length();
                    return Err(BuildError::FluidInsideWall {
                        index: base + i,
                        wall: k,
                        distance: dist.to_f64(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Sets the external force on every fluid particle (N; N/m per unit depth in 2D), the hook
    /// for coupling to another solver. It acts, as `F_i / m_i`, until changed or cleared.
    pub fn set_external_forces(&mut self, forces: &[S::Vector]) -> Result<(), BuildError> {
        let n = self.fluid.len();
        if forces.len() != n {
            return Err(BuildError::ExternalForce {
                reason: format!("{} forces for {n} particles", forces.len()),
            });
        }
        if let Some(i) = forces.iter().position(|f| !f.is_finite()) {
            return Err(BuildError::ExternalForce { reason: format!("force on particle {i} is not finite") });
        }
        if self.external.is_empty() {
            self.external.resize(n, S::Vector::ZERO);
        }
        // Keep the current accelerations consistent with the new forces.
        let cols = self.fluid.split_mut();
        for i in 0..n {
            cols.acc[i] += (forces[i] - self.external[i]) / cols.mass[i];
        }
        self.external.copy_from_slice(forces);
        Ok(())
    }

    /// Removes every external force.
    pub fn clear_external_forces(&mut self) {
        if !self.external.is_empty() {
            let zero = vec![S::Vector::ZERO; self.fluid.len()];
            // Cannot fail: right length, finite.
            let _ = self.set_external_forces(&zero);
            self.external.clear();
        }
    }

    /// The external forces in effect, N (empty when none were set).
    pub fn external_forces(&self) -> &[S::Vector] {
        &self.external
    }

    /// Number of wall sets.
    pub fn num_walls(&self) -> usize {
        self.walls.len()
    }

    /// Wall set `k`'s particles: positions, prescribed velocity, mass, density and pressure
    /// as the fluid last saw them.
    pub fn wall(&self, k: usize) -> Option<&Particles<S>> {
        self.walls.get(k).map(|w| &w.particles)
    }

    /// The fluid-fluid neighbor list of the last state evaluation (each particle lists itself).
    pub fn neighbors(&self) -> &Csr {
        &self.neighbors
    }

    /// How each fluid particle's density was obtained in the last evaluation.
    pub fn density_methods(&self) -> &[DensityMethod] {
        &self.method
    }

    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }

    /// The equation of state.
    pub fn eos(&self) -> &E {
        &self.eos
    }

    /// The extra passes.
    pub fn passes(&self) -> &P {
        &self.extra
    }

    /// The extra passes, mutably (to change their settings between steps).
    pub fn passes_mut(&mut self) -> &mut P {
        &mut self.extra
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether the liquid is at rest by the test of
    /// [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion):
    /// the last re-initialisation step found no fluid particle moved more than the set
    /// fraction of h since the last MLS re-initialisation and the kinetic energy at most
    /// [`REST_KINETIC_FRACTION`](crate::REST_KINETIC_FRACTION) of the largest found at any
    /// check. While it is, the densities are not re-initialised and the continuity equation
    /// takes the plain divergence; the next re-initialisation step that finds motion (or an
    /// edit, or added particles) ends it. Always false with the test off
    /// (`reinit_after_motion(0.0)`) or with [`DensityMode::Summation`](crate::DensityMode::Summation).
    pub fn resting(&self) -> bool {
        self.resting
    }

    /// A 64-bit FNV-1a hash of the state: time, steps, and the bytes (native byte order) of
    /// the fluid's positions, velocities, masses and densities and of every wall's positions
    /// and velocities. Equal states hash equal, bit for bit; any changed bit changes it (up to
    /// hash collisions). For determinism checks across thread counts and runs; print it as
    /// `{:016x}`.
    pub fn state_hash(&self) -> u64 {
        use sph_core::Column;
        let mut h = sph_core::Fnv1a::new();
        h.write(&self.time.to_bits().to_le_bytes());
        h.write(&self.steps.to_le_bytes());
        for c in [Column::Pos, Column::Vel, Column::Mass, Column::Density] {
            h.write(self.fluid.column_bytes(c));
        }
        for w in &self.walls {
            h.write(w.particles.column_bytes(Column::Pos));
            h.write(w.particles.column_bytes(Column::Vel));
        }
        h.finish()
    }

    /// The surface-tension model (calibrated).
    pub fn surface_tension(&self) -> &T {
        &self.surface
    }

    /// Each fluid particle's mechanical pressure, Pa: the equation-of-state pressure plus the
    /// surface-tension pair forces' virial `(1/(2 D V_i)) sum_j x_ij . F_ij`
    /// ([`SurfaceTension::virial_pressure_into`]). A pairwise cohesion compresses the liquid
    /// under any surface, flat or curved, so the equation-of-state pressure alone carries a
    /// resolution-dependent offset of order sigma/d; this total removes it where the
    /// particles sit on a lattice. In a disordered arrangement the equation-of-state pressure
    /// is not what the pressure forces transmit (their virial differs from it by the gradient
    /// operator's consistency error, about 1 % of the cohesive pressure), and
    /// [`Simulation::virial_pressure`] is the consistent measure. Equals
    /// [`Particles::pressure`] without surface tension; `None` if the model provides no virial.
    pub fn mechanical_pressure(&mut self) -> Option<Vec<S::Real>> {
        if !T::ACTIVE {
            return Some(self.fluid.pressure().to_vec());
        }
        let mut v = self.surface_virial()?;
        for (v, p) in v.iter_mut().zip(self.fluid.pressure()) {
            *v += *p;
        }
        Some(v)
    }

    /// Each fluid particle's virial pressure, Pa: the virial of the pair forces that act on
    /// it, `P_i = (1/(2 D V_i)) sum_j x_ij . F_ij` (`V_i = m_i / rho_i`, `x_ij = x_i - x_j`),
    /// with `F_ij` the lattice-normalised pressure force
    /// `-kappa_p (p_i V_i^2 + p_j V_j^2) grad_i W_ij` over fluid and wall neighbours plus the
    /// surface-tension pair forces ([`SurfaceTension::virial_pressure_into`]); each pair's
    /// virial is shared equally by its two particles. The viscous and artificial-viscosity
    /// forces are left out (they vanish at rest). `None` if the surface-tension model provides
    /// no virial.
    ///
    /// This is the mechanical pressure of the particle system, the one its forces transmit:
    /// for any arrangement `sum_i V_i P_i = (1/D) sum_i x_i . F_i` (the virial theorem),
    /// so a drop at rest in vacuum has `sum_i V_i P_i = 0` and an interior pressure `sigma/R`
    /// (2D) or `2 sigma/R` (3D) set by the surface tension its pair forces actually produce.
    /// [`Simulation::mechanical_pressure`] uses the equation-of-state pressure instead of the
    /// pressure forces' virial; the two agree on the initial lattice (the lattice
    /// normalisation `kappa_p` makes them equal there) and differ, in a disordered
    /// arrangement, by the pressure-gradient operator's consistency error times the pressure,
    /// which under a pairwise cohesion (pressures of order sigma/d) exceeds sigma/R.
    pub fn virial_pressure(&mut self) -> Option<Vec<S::Real>> {
        let mut v = self.pressure_virial();
        if T::ACTIVE {
            for (v, c) in v.iter_mut().zip(self.surface_virial()?) {
                *v += c;
            }
        }
        Some(v)
    }

    /// The outward unit normal of every fluid particle on the free surface, `None` for the
    /// others, by `test` ([`FreeSurfaceTest`]: the fluid colour gradient's gate and an empty
    /// cone on the gas side; [`SurfaceContext::free_surface_normal`]), at the current
    /// positions over the neighbor list of the last state evaluation. Any surface-tension
    /// model, [`NoSurfaceTension`] included: the walls are not read, so the liquid's row along
    /// a wall counts as free surface (it faces the wall; a caller that must not count it
    /// filters it by height or with [`SurfaceContext::wall_contact`]).
    pub fn free_surface(&self, test: &FreeSurfaceTest) -> Vec<Option<S::Vector>> {
        let mut out = Vec::new();
        self.free_surface_into(test, &mut out);
        out
    }

    /// [`free_surface`](Self::free_surface) into `out` (cleared and resized to the fluid).
    pub(crate) fn free_surface_into(&self, test: &FreeSurfaceTest, out: &mut Vec<Option<S::Vector>>) {
        let fl = &self.fluid;
        let periodic = &self.params.periodic;
        let ctx = SurfaceContext::new(
            fl.pos(),
            fl.mass(),
            fl.density(),
            &self.neighbors,
            &[],
            periodic,
            self.params.par,
        );
        let spacing = S::Real::from_f64(self.params.spacing);
        let kernel = &self.kernel;
        out.clear();
        out.resize(fl.len(), None);
        self.params.par.for_each_mut(out, |i, n| *n = ctx.free_surface_normal(kernel, spacing, test, i));
    }

    /// Initial particle spacing d, m.
    pub fn spacing(&self) -> f64 {
        self.params.spacing
    }

    /// Smoothing length h, m.
    pub fn smoothing_length(&self) -> f64 {
        self.params.h
    }

    /// Gravity, m/s^2.
    pub fn gravity(&self) -> S::Vector {
        self.params.gravity
    }

    /// The viscosity model.
    pub fn rheology(&self) -> &R {
        &self.rheology
    }

    /// Shear rate of each fluid particle at the last evaluation, 1/s (empty when the rheology
    /// is constant: no shear rate is computed).
    pub fn shear_rates(&self) -> &[S::Real] {
        &self.shear
    }

    /// Viscosity of each fluid particle at the last evaluation, Pa s (empty when constant).
    pub fn viscosities(&self) -> &[S::Real] {
        &self.eta
    }

    /// The viscous time-step limit's coefficient `C` in `dt <= C h^2 / nu_max`:
    /// [`VISCOUS_SAFETY`](crate::VISCOUS_SAFETY) times the exact stability bound of this scene's
    /// viscous operator on its lattice (0.157 for Wendland C4 at h/d = 1.15 in 2D, 0.136 in 3D;
    /// Morris et al.'s general 0.125 sits at 0.48 and 0.55 of those bounds).
    pub fn viscous_coefficient(&self) -> f64 {
        self.params.viscous_dt / (self.params.h * self.params.h)
    }

    /// The constants `(kappa_p, kappa_v)` the pressure and viscous sums are scaled by (1 and 1
    /// without the lattice correction); see
    /// [`SimulationBuilder::lattice_correction`](crate::SimulationBuilder::lattice_correction).
    pub fn lattice_factors(&self) -> (f64, f64) {
        (self.params.pressure_factor, self.params.viscous_factor)
    }

    /// Periodic axes.
    pub fn periodicity(&self) -> &Periodicity<S> {
        &self.params.periodic
    }

    /// The stability limits of the current state, s.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// The fluid particles removed under [`BlowUp::Quarantine`](crate::BlowUp::Quarantine), in
    /// the order they went (empty under the default [`BlowUp::Stop`](crate::BlowUp::Stop)).
    /// Not saved in checkpoints.
    pub fn quarantined(&self) -> &[crate::Quarantined] {
        &self.quarantined
    }

    /// Steps until `time() >= t_end` (s), calling `observer` after every step; the observer
    /// stops the run early by returning [`ControlFlow::Break`]. Returns the last report, or
    /// `None` if no step was needed.
    pub fn run_until<F>(&mut self, t_end: f64, mut observer: F) -> Result<Option<StepReport>, StepError>
    where
        F: FnMut(&Self, &StepReport) -> ControlFlow<()>,
    {
        let mut last = None;
        while self.time < t_end * (1.0 - 1e-12) {
            let r = self.step()?;
            last = Some(r);
            if observer(self, &r).is_break() {
                break;
            }
        }
        Ok(last)
    }

    // ----- state evaluation ------------------------------------------------------------

    pub(crate) fn evaluate_limits(&self) -> Limits {
        self.summarise().limits
    }

    /// One pass over the fluid: the stability limits, the largest speed and density error, and
    /// the first particle outside the blow-up density band.
    pub(crate) fn summarise(&self) -> Summary {
        let rho0 = self.eos.reference_density().to_f64();
        let band = self.params.max_density_error;
        let c0 = self.eos.reference_sound_speed().to_f64();
        let (f, eos) = (&self.fluid, &self.eos);
        let leaf = |range: core::ops::Range<usize>| {
            let mut m = Extremes { v2: 0.0, fastest: 0, a2: 0.0, c: c0, drho: 0.0, out_of_band: None };
            for i in range {
                let s2 = f.vel()[i].length_squared().to_f64();
                if s2 > m.v2 {
                    m.v2 = s2;
                    m.fastest = i;
                }
                m.a2 = m.a2.max(f.acc()[i].length_squared().to_f64());
                m.c = m.c.max(eos.sound_speed(f.density()[i]).to_f64());
                let ratio = f.density()[i].to_f64() / rho0;
                m.drho = m.drho.max((ratio - 1.0).abs());
                if m.out_of_band.is_none() && (ratio - 1.0).abs() > band {
                    m.out_of_band = Some((i, ratio));
                }
            }
            m
        };
        // Maxima are exact in any grouping; ties and firsts go to the lower indices.
        let combine = |a: Extremes, b: Extremes| Extremes {
            v2: a.v2.max(b.v2),
            fastest: if b.v2 > a.v2 { b.fastest } else { a.fastest },
            a2: a.a2.max(b.a2),
            c: a.c.max(b.c),
            drho: a.drho.max(b.drho),
            out_of_band: a.out_of_band.or(b.out_of_band),
        };
        let Extremes { v2, fastest, a2, c, drho, out_of_band } =
            self.params.par.reduce(f.len(), 4096, &leaf, &combine);
        // Implicit viscosity has no viscous limit.
        let nu =
            if self.params.implicit.is_some() { 0.0 } else { self.rheology.max_viscosity().to_f64() / rho0 };
        Summary {
            limits: {
                let l = Limits::evaluate_with_viscous(
                    self.params.h,
                    c,
                    v2.sqrt(),
                    nu,
                    a2.sqrt(),
                    self.params.viscous_dt,
                );
                if T::ACTIVE {
                    let s = self.surface.limits();
                    l.with_surface(s.capillary, s.pair_spring)
                } else {
                    l
                }
            },
            max_speed: v2.sqrt(),
            max_density_error: drho,
            out_of_band,
            fastest,
        }
    }

    /// Neighbors, density, pressure, walls, accelerations, extra passes. `dt` is the step just
    /// drifted (for the continuity equation); `None` when evaluating without a step.
    pub(crate) fn refresh(&mut self, dt: Option<f64>) -> Result<(), StepError> {
        let par = self.params.par;
        let mut clock = std::time::Instant::now();
        let mut lap = |slot: &mut f64| {
            let now = std::time::Instant::now();
            *slot += (now - clock).as_secs_f64();
            clock = now;
        };
        self.rebuild_neighbors(false)?;
        lap(&mut self.stage_times.neighbors);
        self.update_density(dt);
        lap(&mut self.stage_times.density);
        self.update_pressure();
        self.update_walls();
        lap(&mut self.stage_times.walls);
        // With implicit viscosity a step's viscosities come from its solved velocities
        // (Simulation::step), so that a steady state is the explicit scheme's.
        if !R::CONSTANT && (self.params.implicit.is_none() || dt.is_none()) {
            self.update_viscosity();
            lap(&mut self.stage_times.viscosity);
        }
        self.update_accelerations();
        lap(&mut self.stage_times.forces);
        let mut ctx = sph_core::PassContext::new(
            &mut self.fluid,
            &self.neighbors,
            S::Real::from_f64(self.time),
            S::Real::from_f64(dt.unwrap_or(0.0)),
            par,
        );
        self.extra.run(&mut ctx)?;
        lap(&mut self.stage_times.passes);
        self.fresh = true;
        Ok(())
    }

    /// Reorders the fluid particles into the cell order of a grid of the kernel support (cells
    /// of half the support, x fastest, then y, then z; within a cell by index; the same order
    /// whatever the Verlet skin), carrying every
    /// per-particle quantity along (see
    /// [`SimulationBuilder::sort_every`](crate::SimulationBuilder::sort_every)), and returns
    /// the permutation (`new[k] = old[perm[k]]`). The state stays evaluated: the next step
    /// rebuilds the neighbor lists as every step does.
    ///
    /// Errors: a non-finite position ([`StepError::Neighbors`]).
    pub fn sort_fluid_by_cell(&mut self) -> Result<&[u32], StepError> {
        self.reorder_fluid()?;
        // The lists index the old order: rebuilt now, so that accessors and the shifting and
        // wall-guard sweeps of the next step see the new one.
        self.rebuild_neighbors(false)?;
        Ok(&self.sort_perm)
    }

    /// [`Simulation::sort_fluid_by_cell`] without the neighbor lists (a step rebuilds them
    /// right after).
    pub(crate) fn reorder_fluid(&mut self) -> Result<(), StepError> {
        let grid = if self.params.skin > 0.0 {
            match &mut self.sort_grid {
                Some(grid) => grid,
                slot @ None => {
                    slot.insert(CellGrid::new(self.kernel.support_radius(), self.params.periodic)?)
                }
            }
        } else {
            &mut self.grid
        };
        grid.rebuild(self.fluid.pos())?;
        let mut perm = core::mem::take(&mut self.sort_perm);
        perm.clear();
        perm.extend_from_slice(grid.cell_order());
        let scratch = &mut self.sort_scratch;
        // The grid's order is a permutation of 0..len by construction.
        let _ = self.fluid.permute(&perm, &mut scratch.particles);
        self.extra.permute(&perm);
        self.surface.permute(&perm, perm.len());
        for column in [&mut self.shear, &mut self.eta, &mut self.drho_prev, &mut self.drho_start] {
            if column.len() == perm.len() {
                sph_core::permute_column(column, &perm, &mut scratch.reals);
            }
        }
        if self.pair_state.grads.len() == perm.len() && self.pair_state.vel.len() == perm.len() {
            let old = core::mem::take(&mut self.pair_state.grads);
            self.pair_state.grads.extend(perm.iter().map(|&p| old[p as usize]));
            sph_core::permute_column(&mut self.pair_state.vel, &perm, &mut scratch.vectors);
        } else {
            self.pair_state.clear();
        }
        if self.external.len() == perm.len() {
            sph_core::permute_column(&mut self.external, &perm, &mut scratch.vectors);
        }
        if self.reinit_ref.len() == perm.len() {
            sph_core::permute_column(&mut self.reinit_ref, &perm, &mut scratch.vectors);
        }
        if self.method.len() == perm.len() {
            sph_core::permute_column(&mut self.method, &perm, &mut scratch.methods);
        }
        self.implicit.forget();
        self.invalidate_skin();
        self.sort_perm = perm;
        Ok(())
    }

    /// The permutation of the last reordering into cell order (`new[k] = old[perm[k]]`;
    /// empty before the first); see [`Simulation::sort_fluid_by_cell`].
    pub fn sort_permutation(&self) -> &[u32] {
        &self.sort_perm
    }

    /// Wall-clock time spent in each stage of the state evaluation since the build or the last
    /// [`reset_stage_times`](Self::reset_stage_times), for profiling (not part of the state).
    pub fn stage_times(&self) -> StageTimes {
        self.stage_times
    }

    /// Zeroes [`stage_times`](Self::stage_times).
    pub fn reset_stage_times(&mut self) {
        self.stage_times = StageTimes::default();
    }

    /// The current neighbor-list sizes: fluid-fluid pairs (each particle with itself
    /// included), fluid-wall pairs (fluid targets) and wall-fluid pairs (wall targets).
    pub fn neighbour_counts(&self) -> (u64, u64, u64) {
        let ff = self.neighbors.indices().len() as u64;
        let fw: u64 = self.walls.iter().map(|w| w.from_fluid.indices().len() as u64).sum();
        let wf: u64 = self.walls.iter().map(|w| w.to_fluid.indices().len() as u64).sum();
        (ff, fw, wf)
    }

    /// Neighbor-pair evaluations one state evaluation makes with the current lists, counting
    /// every pass over them: the continuity (or summation) density and the accelerations each
    /// visit every fluid-fluid and fluid-wall pair, the wall extrapolation every wall-fluid
    /// pair, and the shear-rate sweep (non-constant rheology) the fluid-fluid and fluid-wall
    /// pairs again. The MLS re-initialisation's extra pass every `reinit_every` steps is not
    /// counted, nor are the sweeps of an implicit viscous solve (two per BiCGSTAB iteration
    /// over the stored fluid and wall pairs; [`StepReport::viscous_iterations`]).
    pub fn pair_evaluations(&self) -> u64 {
        let (ff, fw, wf) = self.neighbour_counts();
        let sweeps = if R::CONSTANT { 2 } else { 3 };
        sweeps * (ff + fw) + wf
    }
}

/// Cumulative wall-clock seconds per stage of the state evaluation
/// ([`Simulation::stage_times`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Neighbor search (cell queries at list builds, the Verlet-list cut every evaluation), s.
    pub neighbors: f64,
    /// Of `neighbors`, the cell queries at the widened radius that build the Verlet lists (0
    /// when the skin is 0, where every query is counted in `neighbors` alone), s.
    pub list_builds: f64,
    /// Density (continuity or summation, MLS re-initialisation, dynamic walls), s.
    pub density: f64,
    /// Pressure from the equation of state and the wall extrapolation, s.
    pub walls: f64,
    /// Shear rate and viscosity (non-constant rheology only), s.
    pub viscosity: f64,
    /// Accelerations (pressure, viscous, surface tension, gravity, external), s.
    pub forces: f64,
    /// The implicit viscous solve (assembly and BiCGSTAB; 0 when explicit), s.
    pub viscous_solve: f64,
    /// The user's extra passes, s.
    pub passes: f64,
}

impl StageTimes {
    /// The sum of the stages, s.
    pub fn total(&self) -> f64 {
        self.neighbors
            + self.density
            + self.walls
            + self.viscosity
            + self.forces
            + self.viscous_solve
            + self.passes
    }
}
