//! Scheme options: density estimate, negative pressure, time-step control and its limits.

use core::fmt;

/// How fluid density is obtained each step (physics.md §A.2).
///
/// The first-order MLS (CLS) estimate `rho_i = sum_j m_j W~_ij`, with the volumes
/// `V_j = m_j / rho_j` of the previous densities in its moment matrix, is the MLS
/// *interpolant of the previous density field*: for a uniform previous field it returns that
/// field whatever the particles did (a uniformly compressed block keeps rho0). Used alone every
/// step it therefore freezes the density, and no pressure ever builds. It is used here as
/// Colagrossi & Landrini (2003) use it: as a periodic re-initialisation (a filter that is exact
/// for linear fields) of a density integrated by the continuity equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DensityMode {
    /// Plain summation `rho_i = sum_j m_j W_ij` over fluid and walls (Natsui et al. 2020,
    /// Eq. 3); biased low by about 18 % at a free surface, 2 % high in the bulk at h/d = 1.15.
    Summation,
    /// Continuity equation `d rho_i/dt = -rho_i (div v)_i` with the gradient-corrected
    /// divergence, re-initialised by MLS every `reinit_every` steps (>= 1; default 100;
    /// Colagrossi & Landrini 2003 use about 20). The initial densities are the ones given.
    /// Each re-initialisation feeds a slow instability next to side walls (a resting 2D
    /// column at H/20 grows spurious currents at ~1.5 /s with every 20 steps, ~0.3 /s with
    /// none), while filtering helps free-surface flows; 100 is the compromise measured in
    /// docs/verification.md. Under a pairwise cohesion (surface tension) each
    /// re-initialisation also jolts the liquid, whose continuity densities carry the cohesive
    /// compression in a balance that the MLS estimate (a function of positions only) does
    /// not reproduce: a sessile drop that settles to 1e-10 rho g R^3 of kinetic energy with
    /// [`DensityMode::CONTINUITY_ALONE`] (the continuity equation alone) keeps 1e-2 when
    /// re-initialised every 100 steps whatever moved (docs/robustness.md, `long-run`). So by
    /// default the re-initialisation is skipped while the liquid rests (no fluid particle has
    /// moved 0.02 h since the last one and the kinetic energy is at most half the largest
    /// found; [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion),
    /// where 0 turns the test off; the continuity equation then takes the plain divergence
    /// while the liquid rests): that drop rests at 5.5e-12, a free resting drop keeps 1.4e-10
    /// of its surface energy, and moving liquid is filtered as before.
    /// `reinit_every = 1` (MLS every step, the paper's estimator) with
    /// [`MlsConfig::max_condition`](sph_kernels::MlsConfig::max_condition) = 10 also keeps that
    /// drop at rest (1.2e-9), but not hydrostatic columns (and MLS every step puts the
    /// Taylor-Green decay 13 % off at 20^2 particles, 2.3 % at 50^2). The MLS estimate
    /// reproduces the previous densities (its volumes are `m_j / rho_j`), so it cannot see a
    /// uniform compression: with `reinit_every = 1` and the default condition bound a 3D
    /// Kondo drop (the `laplace-3d` cube, R/d = 10) collapses, every particle inside
    /// `R - 2h` of the centroid by 0.075 s with its interior pressure near zero
    /// (docs/verification.md).
    Continuity {
        /// Steps between MLS re-initialisations, >= 1.
        reinit_every: u32,
    },
}

impl Default for DensityMode {
    fn default() -> Self {
        DensityMode::Continuity { reinit_every: 100 }
    }
}

impl DensityMode {
    /// The continuity equation alone: [`DensityMode::Continuity`] with `reinit_every =
    /// u32::MAX`, i.e. no MLS re-initialisation within 4.29e9 steps (a sessile cohesive drop
    /// keeps 1e-10 rho g R^3 of kinetic energy with it, against 5.5e-12 with the default,
    /// whose re-initialisation is skipped at rest, and 1e-2 with the re-initialisation every
    /// 100 steps whatever moved,
    /// [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion)`(0.0)`;
    /// docs/robustness.md). Moving free-surface flows need the default's filter.
    pub const CONTINUITY_ALONE: DensityMode = DensityMode::Continuity { reinit_every: u32::MAX };
}

/// The default motion fraction of
/// [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion),
/// in h: the MLS re-initialisation is skipped while the liquid rests, i.e. while no fluid
/// particle has moved more than 0.02 h since the last one and the kinetic energy is at most
/// [`REST_KINETIC_FRACTION`] of the largest found so far.
pub const DEFAULT_REINIT_MOTION: f64 = 0.02;

/// The kinetic half of the rest test of
/// [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion):
/// the liquid counts as resting only while its kinetic energy `sum m v^2 / 2` is at most this
/// fraction of the largest found at any re-initialisation check so far (and no particle has
/// moved the set fraction of h), i.e. only once it has slowed down. A displacement test alone
/// cannot tell a slow start from rest (a slag block released on a wall at a viscous time step
/// of 4e-6 s moves far less than 0.02 h in its first hundred steps), while a liquid that is
/// speeding up is always at its largest kinetic energy. Measured (the fraction scanned on
/// the full-tier free resting drops of `cohesion-stability`, 1e5 steps): 0.5 leaves the
/// Akinci-type drop at 3.3e-5 of its surface energy, as without the kinetic half, where 0.1
/// gives 1.2e-4 and 0.01 4.1e-4 (bound 1e-4): that drop rings at a few tenths of its start-up
/// energy while its particles stay within 0.02 h, and a check that keeps re-initialising it
/// keeps it ringing. With 0.5 (and with 0.01) the flows of the quick verification and stress
/// tiers that start from rest (the Bingham and power-law slots, the yield-stress sweep, the
/// dam break, Couette start-up) end bit for bit as with the test off, and the sessile and
/// free resting drops rest (docs/robustness.md).
pub const REST_KINETIC_FRACTION: f64 = 0.5;

/// Largest Frobenius condition number of the moment matrix `M_i` for which the continuity
/// equation uses the gradient-corrected divergence; above it the plain divergence is used.
///
/// The bulk of a lattice has a condition number of about D; free-surface particles tens. A
/// sparse particle (spray, a film over an obstacle) can have a nearly singular `M_i` whose
/// inverse amplifies its divergence: with the kernels' general limit of 1e6, a slag particle
/// crossing a rib in the `yield-stress-sweep` case was compressed to 1.5 rho0 (blow-up) at 12
/// particles across; with 100 every run of that sweep stays finite, and the Taylor-Green and
/// dam-break figures do not change (to 4 digits and 1e-3 respectively).
pub const CONTINUITY_MAX_CONDITION: f64 = 100.0;

/// Fraction of the viscous operator's exact stability bound used as the viscous time-step
/// limit.
///
/// For uniform viscosity the Morris operator is `a_i = -nu sum_j c_j (v_i - v_j)`, and the
/// kick-drift-kick step multiplies a mode of eigenvalue `lambda` by `1 - dt lambda` per step:
/// stable while `dt <= 2 / lambda_max`. On the lattice `lambda_max` is the checkerboard mode's:
/// `lambda_max h^2 / nu = 7.64` (2D) and 8.81 (3D) for Wendland C4 at h/d = 1.15, i.e.
/// `dt_crit = 0.262 h^2 / nu` (2D) and 0.227 (3D), computed at build for the scene's kernel,
/// h/d and lattice normalisation. The limit is 0.6 of that: 0.157 and 0.136 h^2 / nu, below the
/// Gershgorin bound `1 / max_i sum_j c_ij` of the same lattice (0.220, 0.166), which holds
/// for any mode shape. Twice the limit (1.2 dt_crit) is unstable, so the check is necessary,
/// not merely conservative (physics.md §C.2); Morris et al.'s general 0.125 would be 0.48 of the
/// 2D bound, where twice it is still stable.
pub const VISCOUS_SAFETY: f64 = 0.6;

/// Default Verlet skin of the neighbor lists in smoothing lengths (dimensionless; the skin is
/// `0.2 h`). See [`SimulationBuilder::neighbor_skin`](crate::SimulationBuilder::neighbor_skin):
/// the lists are built at `2h + 0.2 h` and rebuilt once a particle has moved `0.1 h`.
pub const DEFAULT_SKIN_OVER_H: f64 = 0.2;

/// Smallest support fill `tr(M_i) / D` (about 1 in the bulk) at which the continuity equation
/// uses the gradient-corrected divergence; below it the plain divergence is used.
///
/// Liquid keeps far more than this: a flat free surface 0.68 (2D) and 0.75 (3D) of the bulk
/// value, the outer ring of a 2D drop of R/d = 10 0.50, a corner 0.43 (2D) and 0.38 (3D)
/// (Wendland C4, h/d = 1.15). A sparse particle does not: a lone slag particle 1.7 d from coke
/// in the coke-bed scene (one fluid neighbour near the edge of its support) had 0.003-0.08. For
/// such a particle `L_i = M_i^-1` is large and anisotropic even at a modest condition number
/// (5-60, under [`CONTINUITY_MAX_CONDITION`]) and mixes the shear of the particle sliding past
/// static wall particles into its divergence: a corrected divergence of -100 to -570 1/s where
/// the plain one was -3 to -9 1/s compressed it to 1.5 rho0 (the tau_B = 0 run stopped at
/// t = 0.147 s). With this gate that run continues past 0.5 s with the largest density below
/// 1.04 rho0 (docs/coke-bed.md).
pub const CONTINUITY_MIN_SUPPORT: f64 = 0.2;

/// What happens to negative pressures from the equation of state (physics.md §A.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum NegativePressure {
    /// Keep them (default): tension is allowed.
    #[default]
    Allow,
    /// No tension: pressures are clamped to zero and fluid densities floored at rho0, so a
    /// particle that separates from the bulk (spray, a thinning front) keeps the rest density
    /// instead of drifting to a low density whose large volume would disturb its neighbours.
    /// For free-surface flows of liquids without surface tension (dam breaks).
    ClampToZero,
}

/// How a step couples the velocity-dependent terms and the continuity equation to its two
/// velocity kicks (physics.md §A.6).
///
/// Both schemes kick, drift and kick as velocity Verlet does
/// (`v^{n+1/2} = v^n + dt/2 a^n`, `x^{n+1} = x^n + dt v^{n+1/2}`, `v^{n+1} = v^{n+1/2} + dt/2
/// a^{n+1}`); they differ in what the state at `x^{n+1}` is evaluated with. Measured on a 2D
/// Taylor-Green vortex (20 x 20, Re = 100, c = 10 m/s, continuity density without
/// re-initialisation, t = 0.05 and 0.2 s), halving dt from the acoustic limit down to 1/8 of
/// it: the particle positions' difference between successive halvings falls by 2.00, 2.00
/// with [`KickDriftKick`](Self::KickDriftKick) (first order) and by about 4 with
/// [`SecondOrder`](Self::SecondOrder) (docs/verification.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum TimeScheme {
    /// The viscous, artificial-viscosity, shear-rate and wall-velocity terms at `x^{n+1}` use
    /// the half-step velocity `v^{n+1/2}`, and the continuity equation advances by
    /// `rho^{n+1} = rho^n + dt D(x^{n+1}, v^{n+1/2})` (default; what every figure in
    /// docs/verification.md was measured with). First order in dt for those terms: the
    /// error is small at the acoustic step but grows with it.
    #[default]
    KickDriftKick,
    /// The same kicks, with the state at `x^{n+1}` evaluated with the predicted velocity
    /// `v* = v^{n+1/2} + dt/2 a^n` (the velocity then returns to `v^{n+1/2}` for the second
    /// kick; extra passes see `v*`), and the continuity equation advanced by the trapezoidal
    /// rule `rho^{n+1} = rho^n + dt/2 (D^n + D^{n+1})`, `D^n` the rate of the previous step
    /// (kept in checkpoints). Second order in dt. The first step, and the first after
    /// [`Simulation::fluid_columns_mut`](crate::Simulation::fluid_columns_mut) or after fluid
    /// particles are added, has no `D^n` and takes `dt D^{n+1}` (removed particles take
    /// theirs with them). Dynamic wall particles keep
    /// the first-order update. Costs one extra velocity and density-rate column.
    ///
    /// Less robust with pairwise cohesion: the trapezoidal density update loses the damping
    /// the default's end-point rate gives acoustic noise, and in the `cohesion-stability`
    /// stress case (sigma x 10, resting drops) the run stops with a density blow-up or the
    /// particles pair (docs/verification.md). For smooth flows where accuracy in dt matters.
    SecondOrder,
}

/// The form of the continuity equation `d rho_i / dt = D_i` (with
/// [`DensityMode::Continuity`]) and how a step integrates it (physics.md §A.2, §B.10).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ContinuityForm {
    /// `D_i = -rho_i sum_j V_j (v_j - v_i) . (L_i grad_i W_ij)`, the gradient-corrected
    /// divergence (`L_i = M_i^-1`, plain where `M_i` is ill-conditioned), taken at the end of
    /// the drift, `rho^{n+1} = rho^n + dt D(x^{n+1}, v^{n+1/2})` (or by the rule of
    /// [`TimeScheme::SecondOrder`]). Default: exact for linear velocity fields on any
    /// arrangement, which the Taylor-Green vortex and the dam break need; not the adjoint of
    /// the pressure force, so it does not conserve energy (docs/verification.md, `energy`).
    #[default]
    Corrected,
    /// The energy-conserving form: `D_i = kappa_p m_i sum_j (v_i - v_j) . grad_i W_ij` over
    /// fluid and walls, the adjoint of the lattice-normalised Hu-Adams pressure force
    /// (`sum_i m_i (p_i / rho_i^2) D_i = -sum_i v_i . F_p,i` for any arrangement; on the
    /// lattice `kappa_p` makes it exact for linear fields as well), integrated by the
    /// trapezoidal rule over the drift,
    /// `rho^{n+1} = rho^n + dt/2 [D(x^n, v^{n+1/2}) + D(x^{n+1}, v^{n+1/2})]`, which follows
    /// the positions' motion to second order (one more continuity sweep per step). With the
    /// MLS re-initialisation off ([`DensityMode::CONTINUITY_ALONE`]) the energy audit closes up
    /// to the time integration's error, second order in dt: in the `energy` case's Kondo drop
    /// (R/d = 10) the residual is 0.17 (viscous) and 0.086 (inviscid) times the ellipse's excess
    /// surface energy (0.11 % and 0.06 % of its whole surface energy), against 43.5 and 59.8
    /// with the default, and halving dt divided it by 4 (measured without the lattice factor);
    /// the dam break's is 0.39 % of `M g a` against 4.07 %; the Taylor-Green vortex of the
    /// sph-sim tests 0.14 % of its kinetic energy against 55 %. Not exact for linear fields off the lattice: a disordered
    /// stagnation-point flow sees a spurious divergence (the plain divergence failed the
    /// Taylor-Green vortex, docs/verification.md): run in place of the default in every
    /// quick-tier case, the shifted Taylor-Green vortex's decay rate is 272 % off (0.54 %
    /// with the default) and the dam-break front 5 points further off, while with the
    /// re-initialisation on the drop's energy residual grows (68 against 43.5). For energy
    /// budgets with [`DensityMode::CONTINUITY_ALONE`]. The step whose fluid particles were
    /// removed between the drift and the evaluation (quarantine, domain) takes the end-point
    /// rate.
    Conservative,
}

/// Time-step control (physics.md §A.6).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum TimeStep {
    /// Each step takes `safety` times the smallest stability limit, capped at `max` (s).
    /// `safety` in (0, 1], default 1 (the limits already carry their safety constants).
    Adaptive {
        /// Fraction of the smallest limit, in (0, 1].
        safety: f64,
        /// Upper bound on dt, s (> 0; `f64::INFINITY` for none).
        max: f64,
    },
    /// A constant dt (s). The builder refuses one above the stability limits of the initial
    /// state, and a step that finds it above the limits of the state it produced stops with
    /// [`StepError::TimeStepAboveLimit`](crate::StepError::TimeStepAboveLimit).
    Fixed(f64),
    /// A constant dt (s) with the stability check switched off: for negative controls that show
    /// what the limits prevent (physics.md §C.2). Blow-up is still detected and reported.
    FixedUnchecked(f64),
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::Adaptive { safety: 1.0, max: f64::INFINITY }
    }
}

/// What a step does when a fluid particle blows up: a non-finite position, velocity,
/// acceleration, density or pressure, a density outside `rho0 (1 +- max_density_error)`, or a
/// speed above the runaway bound ([`SimulationBuilder::max_speed`](crate::SimulationBuilder::max_speed)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum BlowUp {
    /// The step returns the [`StepError`](crate::StepError) naming the first offending particle
    /// (the default). The state is left as the failing step produced it.
    #[default]
    Stop,
    /// The offending particles are removed from the fluid, each recorded (step, index,
    /// quantity, value, position) in [`Simulation::quarantined`](crate::Simulation::quarantined),
    /// the state is re-evaluated without them, and the run goes on; the step reports how many
    /// went ([`StepReport::quarantined`](crate::StepReport::quarantined)). Once more than
    /// `max_particles` have been removed in all, the step stops with
    /// [`StepError::QuarantineFull`](crate::StepError::QuarantineFull).
    Quarantine {
        /// The most particles the run may lose before it stops (0 stops at the first).
        max_particles: usize,
    },
}

/// One fluid particle removed by [`BlowUp::Quarantine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quarantined {
    /// The step that produced the blow-up (1 = the first step).
    pub step: u64,
    /// The particle's index in the fluid at that step (before its removal).
    pub particle: usize,
    /// `"position"`, `"velocity"`, `"acceleration"`, `"density"`, `"pressure"` (non-finite),
    /// `"density band"` (value: rho/rho0) or `"speed"` (value: m/s).
    pub quantity: &'static str,
    /// The offending value (NaN or infinite for a non-finite quantity).
    pub value: f64,
    /// Its position when removed, m (components past the dimension are 0; may be non-finite).
    pub position: [f64; 3],
}

/// Which stability limit (or setting) fixed a step's dt.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Limit {
    /// Acoustic CFL `0.25 h / (c_max + v_max)` (Monaghan 1992; Morris et al. 1997).
    Acoustic,
    /// Viscous `C h^2 / nu_max`, C = [`VISCOUS_SAFETY`] times the viscous operator's exact
    /// stability bound on the lattice (see [`VISCOUS_SAFETY`]).
    Viscous,
    /// Body force `0.25 sqrt(h / a_max)` (Monaghan 1992), a_max the largest acceleration.
    BodyForce,
    /// Capillary waves `0.25 sqrt(rho h^3 / (2 pi sigma))` (Brackbill et al. 1992; Morris 2000).
    Capillary,
    /// The surface-tension pair spring `0.1 * 2 pi / sqrt(2 k / m)` (physics.md §A.6).
    PairSpring,
    /// The adaptive cap [`TimeStep::Adaptive::max`].
    Cap,
    /// A fixed dt chosen by the user.
    Fixed,
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Limit::Acoustic => "acoustic",
            Limit::Viscous => "viscous",
            Limit::BodyForce => "body force",
            Limit::Capillary => "capillary",
            Limit::PairSpring => "pair spring",
            Limit::Cap => "cap",
            Limit::Fixed => "fixed",
        })
    }
}

/// The stability limits of one state, s (`f64::INFINITY` where a limit does not apply).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// `0.25 h / (c_max + v_max)`.
    pub acoustic: f64,
    /// `C h^2 / nu_max`, `nu_max = eta_max / rho0` (the largest viscosity the rheology can
    /// produce; eta0 for Cross). [`Limits::evaluate`] uses Morris et al.'s `C = 0.125`; a
    /// simulation uses [`VISCOUS_SAFETY`] times its operator's exact bound
    /// ([`Simulation::viscous_coefficient`](crate::Simulation::viscous_coefficient)).
    pub viscous: f64,
    /// `0.25 sqrt(h / a_max)`.
    pub body_force: f64,
    /// Capillary-wave limit of the surface-tension model (infinite without one).
    pub capillary: f64,
    /// Pair-spring limit of the surface-tension model (infinite without one).
    pub pair_spring: f64,
}

impl Limits {
    /// The limits for smoothing length `h` (m), largest sound speed `c_max` and speed `v_max`
    /// (m/s), kinematic viscosity `nu_max` (m^2/s) and acceleration `a_max` (m/s^2).
    pub fn evaluate(h: f64, c_max: f64, v_max: f64, nu_max: f64, a_max: f64) -> Self {
        Self::evaluate_with_viscous(h, c_max, v_max, nu_max, a_max, 0.125 * h * h)
    }

    /// [`Limits::evaluate`] with the viscous limit `viscous_area / nu_max`, where
    /// `viscous_area = C h^2` (m^2; a simulation uses
    /// [`Simulation::viscous_coefficient`](crate::Simulation::viscous_coefficient) for C).
    pub fn evaluate_with_viscous(
        h: f64,
        c_max: f64,
        v_max: f64,
        nu_max: f64,
        a_max: f64,
        viscous_area: f64,
    ) -> Self {
        let acoustic = 0.25 * h / (c_max + v_max);
        let viscous = if nu_max > 0.0 { viscous_area / nu_max } else { f64::INFINITY };
        let body_force = if a_max > 0.0 { 0.25 * (h / a_max).sqrt() } else { f64::INFINITY };
        Self { acoustic, viscous, body_force, capillary: f64::INFINITY, pair_spring: f64::INFINITY }
    }

    /// No limit at all.
    pub const NONE: Self = Self {
        acoustic: f64::INFINITY,
        viscous: f64::INFINITY,
        body_force: f64::INFINITY,
        capillary: f64::INFINITY,
        pair_spring: f64::INFINITY,
    };

    /// These limits with a surface-tension model's capillary and pair-spring limits, s.
    pub fn with_surface(mut self, capillary: f64, pair_spring: f64) -> Self {
        self.capillary = capillary;
        self.pair_spring = pair_spring;
        self
    }

    /// The smallest limit and which one it is.
    pub fn min(&self) -> (f64, Limit) {
        let mut best = (self.acoustic, Limit::Acoustic);
        if self.viscous < best.0 {
            best = (self.viscous, Limit::Viscous);
        }
        if self.body_force < best.0 {
            best = (self.body_force, Limit::BodyForce);
        }
        if self.capillary < best.0 {
            best = (self.capillary, Limit::Capillary);
        }
        if self.pair_spring < best.0 {
            best = (self.pair_spring, Limit::PairSpring);
        }
        best
    }
}

/// Particle shifting: a small displacement down the particle-concentration gradient after each
/// drift that keeps the particle distribution regular (physics.md §B.6 notes plain WCSPH
/// develops disorder along the stagnation lines of a Taylor-Green vortex).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum Shifting {
    /// No shifting (default; the paper's scheme).
    #[default]
    Off,
    /// Fickian shifting of Lind et al. (2012), J. Comput. Phys. 231:1499, with the diffusion
    /// coefficient of Skillen et al. (2013), CMAME 265:163:
    /// `dr_i = -A h |v_i| dt sum_j V_j (1 + 0.2 (W_ij / W(d))^4) grad_i W_ij`.
    /// Applied only to particles with a full neighbourhood (Shepard sum `sum_j V_j W_ij >=
    /// 0.95`, walls included), so free surfaces are not smeared; each shift is capped at 0.1 d.
    /// Near a fast free surface the rows beneath it (full Shepard sums) are shifted outward
    /// through it: at A = 2 each `contact-angle` drop at R/d = 20 loses a particle from the
    /// top of its collapsing block (docs/verification.md, the line tension's rows), so for
    /// free-surface flows use [`FreeSurface`](Self::FreeSurface).
    Fickian {
        /// Dimensionless coefficient A, typically 1..6 (Skillen et al. use 2).
        coefficient: f64,
    },
    /// The Fickian shift with a free-surface band (after the free-surface treatments of
    /// Lind et al. 2012 §3.3 and the delta+-SPH of Sun et al. 2017, J. Comput. Phys.
    /// 340:439). The free-surface particles are those of the default `FreeSurfaceTest`
    /// (fluid colour gradient `|g| h >= 0.2` and an empty 45 deg cone on the gas side,
    /// [`Simulation::free_surface`](crate::Simulation::free_surface)) with no wall particle
    /// in that cone either; they are not shifted. A particle with one of them within its
    /// support loses the outward part of its shift in proportion to how close they are,
    /// `dr_i <- dr_i - w_i n_i max(0, n_i . dr_i)`, with `s_i = sum_s W_is n_s` over those
    /// surface particles `s` (outward normals `n_s`), `n_i = s_i / |s_i|` and
    /// `w_i = min(1, |s_i| / W(d))`: all of it on the first row under a flat lattice surface,
    /// 4e-4 of it on the second, whatever the Shepard sum. A particle with a wall particle
    /// within its support is not shifted either (the contact line, and the liquid's rows
    /// along a wall, which the Fickian shift slides along it towards the line); the others
    /// are shifted as by [`Fickian`](Self::Fickian).
    /// So no row is pushed out through the surface (the `contact-angle` drops at R/d = 20
    /// keep every particle, where the Fickian shift throws one off each), while a hole under
    /// the surface can still be filled. Measured (docs/verification.md, the line tension's
    /// rows): removing the whole outward part from every particle within the support (the
    /// first rule, 2h deep) took the Laplace jump 4.2 points further from `sigma / R` at
    /// R/d = 10 and 2.0 at R/d = 20 than the unshifted drop (at R/d = 10 the second row,
    /// held from moving out, read 173 Pa and the rows inside it 158-165 Pa, where the
    /// unshifted drop reads 168-176 Pa throughout), where the weighted removal puts it 1.0 /
    /// 1.4 / 0.9 points closer than unshifted at R/d = 10 / 20 / 40; the weighted removal
    /// holding only the band's particles at walls let the 60 deg `contact-angle` drop at
    /// R/d = 20 contract to 71 deg; keeping only the tangential part
    /// instead tore the R/d = 40 Laplace square
    /// (holes near its surface read as free surface and stayed open; a particle at
    /// 0.496 rho0, step 7,025), and shifting the surface particles along the surface as
    /// well raised a resting drop's kinetic energy to 1.3e-3 of its surface energy (with
    /// the re-initialisation every 100 steps), and shifting the particles at a contact line
    /// grew a foot along the wall under the 150 deg drop at R/d = 8 (the liquid's row along
    /// the wall, full by its Shepard sum, shifted out past the line). Without a free surface
    /// and walls it is [`Fickian`](Self::Fickian) bitwise; with them it costs a free-surface
    /// test and one more sweep over the neighbor pairs per step. The `sph-verify` cases run
    /// the line tension with it (A = 2); their 60 deg drop at R/d = 20 is the one sensitive
    /// to A (it reads within 1.1 deg at A = 2, 2.5 and 3 and breaks up at A = 1).
    FreeSurface {
        /// Dimensionless coefficient A, as for [`Fickian`](Self::Fickian).
        coefficient: f64,
    },
}

/// How the viscosity of a pair enters the Morris viscous sum (physics.md §A.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ViscosityMean {
    /// The receiving particle's own `eta_i` (Natsui et al. 2020): not antisymmetric when eta
    /// varies, so momentum is not conserved; in the Bingham slot (H/8) the plug velocity is
    /// 92 % off.
    Own,
    /// `(eta_i + eta_j) / 2` (Morris et al. 1997); favours the stiff side: in the Bingham slot
    /// the plug is 7.1 % slow at H/8, 4.6 % at H/10.
    Arithmetic,
    /// `2 eta_i eta_j / (eta_i + eta_j)` (Hu & Adams 2006); favours the less viscous side: the
    /// Bingham slot's plug is 1.9 % fast at H/12 (eta0 = 100 eta_B) and 4.3 % at
    /// eta0 = 1e4 eta_B, and the yield surface is smeared over 2.5 d.
    Harmonic,
    /// `sqrt(eta_i eta_j)` (default): between the two above (harmonic <= geometric <=
    /// arithmetic). In the Bingham slot (physics.md §B.4) the plug velocity is 0.48 % off at
    /// H/12 and 0.52 % at H/36 with eta0 = 100 eta_B, 0.78 % / 0.34 % / 0.56 % at
    /// H/12 / H/24 / H/36 with eta0 = 1e4 eta_B (harmonic: 1.9 %, 0.87 %; 4.3 %, 2.5 %,
    /// 1.9 %), and the plug edge sits 1.5 d inside tau_B / G instead of 2.5 d
    /// (docs/verification.md). Equal viscosities give that viscosity to round-off.
    #[default]
    Geometric,
    /// The model's viscosity at the pair's own shear rate, `eta_ij = eta(gdot_ij)` with
    /// `gdot_ij` of [`sph_rheology::pair_shear_rate`]: the pair's mean velocity gradient
    /// scaled to the velocity difference the pair actually has, so that a pair straddling a
    /// yield surface carries the rate of its own two-point difference (a finite-volume face
    /// rate) instead of a mean of its particles' viscosities. One viscosity evaluation per
    /// pair instead of per particle, and the velocity gradient of every fluid particle is
    /// kept (walls take the receiving particle's gradient and their viscous velocity). In the
    /// Bingham slot (physics.md §B.4) it puts the plug edge (`gdot < 0.01 tau_B / eta_B`)
    /// 0.5 d inside tau_B / G with the plug velocity within 1.2 % (0.8 % from H/24 on), where
    /// the geometric and harmonic means leave the edge 1.5 d and 2.5 d inside and the
    /// arithmetic one reaches 0.5 d only by slowing the plug 11.6 % (docs/verification.md). Reduces to the particles' common viscosity for a linear
    /// velocity field; constant-viscosity models ignore it.
    PairRate,
}

/// The velocity gradient behind the shear rate (physics.md §A.5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum VelocityGradient {
    /// `G_i = sum_j V_j (v_j - v_i) (x) grad W`, as in the paper: low at sparse surfaces.
    Plain,
    /// `G_i L_i^T` with the gradient correction, exact for linear fields (default).
    #[default]
    Corrected,
}

/// How the viscous term of Eq. 6 is advanced in time (physics.md §A.6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum ViscousIntegration {
    /// With the other forces in the kick-drift-kick step (default). dt is bound by the viscous
    /// limit `dt <= C h^2 / nu_max` ([`Limits::viscous`]), and `nu_max = eta0 / rho0` for a
    /// regularised Bingham model, so eta0 = 1000 eta_B costs 1000 times the steps.
    #[default]
    Explicit,
    /// Backward Euler for the viscous term alone, after the kick-drift-kick step of the
    /// other forces (Lie splitting, first order in dt for the viscous part):
    ///
    /// ```text
    /// v_i + dt sum_j c_ij (v_i - v_j) + dt sum_w c_iw (v_i - v_w(v)) = v_i**
    /// c_ij = -kappa_v eta_ij (V_i^2 + V_j^2) F_ij r_ij^2 / ((r_ij^2 + 0.01 h^2) m_i) >= 0
    /// ```
    ///
    /// where `v**` is the velocity after the step's inviscid kicks, `F = (1/r) dW/dr`, eta_ij
    /// the pair viscosity of [`ViscosityMean`] at the shear rate of the step's mid-point
    /// velocity (lagged, so a non-Newtonian model is linearised once per step), and `v_w` the
    /// no-slip wall velocity of Adami et al. (2012), `2 v_wall - sum_f v_f W_wf / sum_f W_wf`,
    /// taken implicitly as well. The operator is the Morris one of the explicit scheme, so a
    /// steady state is the same; the solve is matrix-free BiCGSTAB (van der Vorst 1992) with
    /// a Jacobi preconditioner (the system is not symmetric: the wall extrapolation and
    /// [`ViscosityMean::Own`]), in the spirit of the implicit SPH viscosity of Weiler et al.
    /// (2018). The viscous limit is dropped from [`Limits`]: dt is acoustic.
    ///
    /// `tolerance`: the solve stops at `|b - A v| <= max(tolerance |b - A v**|, 16 eps |b|)`
    /// (2-norms over all components, eps the precision of the scene's `Real`): relative to
    /// the step's initial residual, the viscous impulse, so that a steady state carries no
    /// bias from the solve (relative to `|b|`, a Couette flow at the acoustic dt was 10x less
    /// accurate). Dimensionless, in (0, 0.1]; default 1e-6 ([`ViscousIntegration::implicit`]).
    /// `max_iterations`: BiCGSTAB iterations allowed per step (at least 1; default 500); a
    /// solve that does not converge within them is a
    /// [`StepError::ViscousSolveFailed`](crate::StepError::ViscousSolveFailed).
    Implicit {
        /// Relative residual at which the solve stops (dimensionless).
        tolerance: f64,
        /// Most BiCGSTAB iterations per step.
        max_iterations: u32,
    },
}

impl ViscousIntegration {
    /// [`ViscousIntegration::Implicit`] with the default tolerance 1e-6 and at most 500
    /// iterations per step.
    pub const fn implicit() -> Self {
        ViscousIntegration::Implicit { tolerance: 1e-6, max_iterations: 500 }
    }
}
