//! The errors of building a scene and of stepping it.

use sph_boundary::GeometryError;
use sph_core::{Needs, ParticleError, PassError, PeriodicError};
use sph_eos::EosError;
use sph_neighbors::NeighborError;

use crate::Limit;

/// Everything the builder (and the embedding calls that add particles) can refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// The particle spacing d is zero, negative or not finite.
    #[error("particle spacing {spacing} m must be finite and positive")]
    SpacingNotPositive {
        /// The offending spacing, m.
        spacing: f64,
    },
    /// The smoothing length h is zero, negative or not finite.
    #[error("smoothing length {smoothing_length} m must be finite and positive")]
    SmoothingLengthNotPositive {
        /// The offending h, m.
        smoothing_length: f64,
    },
    /// h/d outside the supported range [1, 3].
    #[error("smoothing-length ratio h/d = {ratio} is outside [1, 3]")]
    SmoothingRatioOutOfRange {
        /// The offending ratio.
        ratio: f64,
    },
    /// The reference density is zero, negative or not finite.
    #[error("reference density {rho0} kg/m^3 must be finite and positive")]
    ReferenceDensityNotPositive {
        /// The offending value, kg/m^3.
        rho0: f64,
    },
    /// The sound speed is zero, negative or not finite.
    #[error("sound speed {c0} m/s must be finite and positive")]
    SoundSpeedNotPositive {
        /// The offending value, m/s.
        c0: f64,
    },
    /// The dynamic viscosity is negative or not finite.
    #[error("dynamic viscosity {viscosity} Pa s must be finite and non-negative")]
    ViscosityNegative {
        /// The offending value, Pa s.
        viscosity: f64,
    },
    /// The background pressure is negative or not finite.
    #[error("background pressure {pressure} Pa must be finite and non-negative")]
    BackgroundPressureNegative {
        /// The offending value, Pa.
        pressure: f64,
    },
    /// The gravity vector has a non-finite component.
    #[error("gravity must be finite")]
    GravityNotFinite,
    /// No fluid particles were given.
    #[error("the scene has no fluid particles")]
    EmptyFluid,
    /// A fluid particle's density is zero, negative or not finite.
    #[error("fluid particle {index}: density {density} kg/m^D must be finite and positive")]
    FluidDensityNotPositive {
        /// The particle.
        index: usize,
        /// The offending density.
        density: f64,
    },
    /// A fluid particle's mass is zero, negative or not finite.
    #[error("fluid particle {index}: mass {mass} kg must be finite and positive")]
    FluidMassNotPositive {
        /// The particle.
        index: usize,
        /// The offending mass.
        mass: f64,
    },
    /// A fluid particle has a non-finite position or velocity.
    #[error("fluid particle {index}: {quantity} is not finite")]
    FluidNotFinite {
        /// The particle.
        index: usize,
        /// `"position"` or `"velocity"`.
        quantity: &'static str,
    },
    /// The domain box is empty or not finite.
    #[error("domain box: axis {axis} has lower {lo} m not below upper {hi} m")]
    DomainInvalid {
        /// The axis.
        axis: usize,
        /// Lower bound, m.
        lo: f64,
        /// Upper bound, m.
        hi: f64,
    },
    /// A fluid particle lies outside the domain box (or outside the periodic box).
    #[error("fluid particle {index} at {position:?} m lies outside the domain")]
    ParticleOutsideDomain {
        /// The particle.
        index: usize,
        /// Its position, m (padded to three components).
        position: [f64; 3],
    },
    /// A fluid particle lies within half a spacing of a wall particle, i.e. inside a wall.
    #[error("fluid particle {index} lies {distance} m from a particle of wall {wall} (inside the wall)")]
    FluidInsideWall {
        /// The fluid particle.
        index: usize,
        /// The wall set.
        wall: usize,
        /// Distance to the nearest wall particle, m (below half the spacing).
        distance: f64,
    },
    /// A fixed time step is zero, negative or not finite.
    #[error("time step {dt} s must be finite and positive")]
    TimeStepNotPositive {
        /// The offending dt, s.
        dt: f64,
    },
    /// An adaptive time-step safety factor outside (0, 1].
    #[error("time-step safety factor {safety} is outside (0, 1]")]
    SafetyOutOfRange {
        /// The offending factor.
        safety: f64,
    },
    /// A fixed time step above a stability limit of the initial state.
    #[error("fixed time step {dt} s exceeds the {which} limit {limit} s")]
    TimeStepAboveLimit {
        /// The requested dt, s.
        dt: f64,
        /// The limit it exceeds, s.
        limit: f64,
        /// Which limit.
        which: Limit,
    },
    /// A blow-up density band outside (0, 1].
    #[error("blow-up density band {band} is outside (0, 1]")]
    DensityBandOutOfRange {
        /// The offending band.
        band: f64,
    },
    /// A wall-guard distance outside (0, 1] spacings.
    #[error("wall-guard distance {fraction} d is outside (0, 1]")]
    WallGuardOutOfRange {
        /// The offending fraction of d.
        fraction: f64,
    },
    /// A Verlet skin that is not finite, negative or above 2 h
    /// ([`SimulationBuilder::neighbor_skin`](crate::SimulationBuilder::neighbor_skin)).
    #[error("neighbor skin {skin} m is outside [0, 2 h] with h = {smoothing_length} m")]
    NeighborSkinOutOfRange {
        /// The offending skin, m.
        skin: f64,
        /// The smoothing length, m.
        smoothing_length: f64,
    },
    /// Implicit-viscosity settings out of range: a tolerance outside (0, 0.1] or zero
    /// iterations ([`ViscousIntegration::Implicit`](crate::ViscousIntegration::Implicit)).
    #[error(
        "implicit viscosity: tolerance {tolerance} must be in (0, 0.1] and max_iterations {max_iterations} at least 1"
    )]
    ImplicitViscosityInvalid {
        /// The offending relative tolerance.
        tolerance: f64,
        /// The offending iteration bound.
        max_iterations: u32,
    },
    /// A runaway-speed bound that is not positive (NaN, zero or negative).
    #[error("runaway-speed bound {speed} m/s must be positive")]
    SpeedBoundInvalid {
        /// The offending bound, m/s.
        speed: f64,
    },
    /// A negative or non-finite artificial-viscosity coefficient.
    #[error("artificial-viscosity coefficient {alpha} must be finite and non-negative")]
    ArtificialViscosityInvalid {
        /// The offending alpha.
        alpha: f64,
    },
    /// A negative or non-finite shifting coefficient.
    #[error("shifting coefficient {coefficient} must be finite and non-negative")]
    ShiftingCoefficientInvalid {
        /// The offending coefficient.
        coefficient: f64,
    },
    /// `DensityMode::Continuity` with `reinit_every = 0`.
    #[error("continuity-density re-initialisation interval must be at least one step")]
    ReinitIntervalZero,
    /// An external-force array of the wrong length or with a non-finite entry.
    #[error("external forces: {reason}")]
    ExternalForce {
        /// What is wrong.
        reason: String,
    },
    /// A pass needs a field that nothing in the scheme provides.
    #[error("pass `{pass}` needs {missing:?}, which the scheme does not provide")]
    UnmetNeed {
        /// The pass.
        pass: &'static str,
        /// What is missing.
        missing: Needs,
    },
    /// Invalid wall geometry.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A custom equation of state refused its parameters.
    #[error(transparent)]
    Eos(#[from] EosError),
    /// Invalid particle data.
    #[error(transparent)]
    Particles(#[from] ParticleError),
    /// An invalid periodic box.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// Neighbor search refused the setup (periodic box too small, too many particles).
    #[error(transparent)]
    Neighbors(#[from] NeighborError),
    /// [`ContinuityForm::Conservative`](crate::ContinuityForm::Conservative) was combined with
    /// [`TimeScheme::SecondOrder`](crate::TimeScheme::SecondOrder), whose continuity rule it
    /// replaces.
    #[error(
        "the conservative continuity form has its own time rule and cannot be combined with TimeScheme::SecondOrder"
    )]
    ConservativeContinuityWithSecondOrder,
    /// The motion fraction of [`SimulationBuilder::reinit_after_motion`](crate::SimulationBuilder::reinit_after_motion) is negative or not finite.
    #[error("re-initialisation motion fraction {fraction} (of h) must be finite and >= 0")]
    ReinitMotionInvalid {
        /// The offending value.
        fraction: f64,
    },
    /// The density diffusion coefficient is negative or not finite.
    #[error("density diffusion delta {delta} must be finite and >= 0")]
    DensityDiffusionInvalid {
        /// The offending value.
        delta: f64,
    },
    /// The surface-tension model could not be calibrated for this lattice.
    #[error("surface tension: {0}")]
    SurfaceTension(sph_surface_tension::SurfaceTensionError),
    /// The initial state did not evaluate.
    #[error("initial state: {0}")]
    Initial(Box<StepError>),
}

/// Why a step stopped. The state is left as the failing step produced it, for inspection.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A particle quantity became NaN or infinite (numerical blow-up).
    #[error("step {step}: fluid particle {particle} has non-finite {quantity}")]
    NonFinite {
        /// The step that produced it (1 = the first step).
        step: u64,
        /// The first offending particle.
        particle: usize,
        /// `"position"`, `"velocity"`, `"acceleration"`, `"density"` or `"pressure"`.
        quantity: &'static str,
    },
    /// With a fixed dt, the state now needs a smaller step.
    #[error("step {step}: fixed time step {dt} s exceeds the {which} limit {limit} s")]
    TimeStepAboveLimit {
        /// The step.
        step: u64,
        /// The fixed dt, s.
        dt: f64,
        /// The limit, s.
        limit: f64,
        /// Which limit.
        which: Limit,
    },
    /// A fluid density left the band `rho0 (1 +- max_density_error)`: the weakly compressible
    /// assumption has failed (numerical blow-up, or a sound speed far too low).
    #[error("step {step}: fluid particle {particle} has density {ratio} rho0, beyond the blow-up band")]
    DensityBlowUp {
        /// The step.
        step: u64,
        /// The first offending particle.
        particle: usize,
        /// Its density over rho0.
        ratio: f64,
    },
    /// The adaptive dt collapsed below 1e-6 of the first step's limit (runaway velocities or
    /// accelerations).
    #[error("step {step}: time step {dt} s collapsed below 1e-6 of the initial {initial} s")]
    TimeStepCollapsed {
        /// The step.
        step: u64,
        /// The dt the limits now allow, s.
        dt: f64,
        /// The first step's limit, s.
        initial: f64,
    },
    /// A fluid particle moves faster than the runaway bound
    /// ([`SimulationBuilder::max_speed`](crate::SimulationBuilder::max_speed), default the
    /// reference sound speed): the weakly compressible scheme has failed.
    #[error(
        "step {step}: fluid particle {particle} moves at {speed} m/s, above the runaway bound {bound} m/s"
    )]
    RunawaySpeed {
        /// The step.
        step: u64,
        /// The fastest particle.
        particle: usize,
        /// Its speed, m/s.
        speed: f64,
        /// The bound, m/s.
        bound: f64,
    },
    /// Under [`BlowUp::Quarantine`](crate::BlowUp::Quarantine), more particles blew up than the
    /// run may lose. The particles of this step are removed and recorded as well.
    #[error("step {step}: {count} fluid particles quarantined in all, more than the allowed {allowed}")]
    QuarantineFull {
        /// The step.
        step: u64,
        /// Particles removed so far, this step's included.
        count: usize,
        /// The `max_particles` of the policy.
        allowed: usize,
    },
    /// The implicit viscous solve ([`ViscousIntegration::Implicit`](crate::ViscousIntegration::Implicit))
    /// did not reach its tolerance within its iterations, or broke down on a non-finite
    /// residual. The positions have moved; the velocities are the last iterate. Too few
    /// iterations for a very stiff system (eta dt / (rho h^2) of 1e4 and more) is the usual
    /// cause.
    #[error(
        "step {step}: implicit viscous solve stopped at relative residual {residual:e} after {iterations} iterations (tolerance {tolerance:e})"
    )]
    ViscousSolveFailed {
        /// The step.
        step: u64,
        /// Iterations made.
        iterations: u32,
        /// Residual reached relative to the initial one, `|b - A v| / |b - A v**|` (NaN after
        /// a breakdown).
        residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// A fluid particle left the domain box.
    #[error("step {step}: fluid particle {particle} left the domain at {position:?} m")]
    ParticleLeftDomain {
        /// The step.
        step: u64,
        /// The particle.
        particle: usize,
        /// Its position, m.
        position: [f64; 3],
    },
    /// The neighbor search failed (e.g. a non-finite position).
    #[error(transparent)]
    Neighbors(#[from] NeighborError),
    /// A user pass failed.
    #[error(transparent)]
    Pass(#[from] PassError),
}
