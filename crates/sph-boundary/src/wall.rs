//! Wall particle sets: their geometry, motion, pressure treatment and slip condition.

use sph_core::{Real, Space, Vector};

use crate::GeometryError;

/// How a wall set's particles obtain the pressure (and density) that the fluid sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum WallTreatment {
    /// Adami, Hu & Adams (2012), J. Comput. Phys. 231:7057, Eq. 27 (default): each wall
    /// particle's pressure is extrapolated from the fluid around it,
    /// `p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f x_wf W_wf] / sum_f W_wf`,
    /// and its density follows from the inverse equation of state. No-slip walls also get a
    /// mirrored velocity for the viscous term ([`adami_extrapolate_into`](crate::adami_extrapolate_into)).
    #[default]
    Adami2012,
    /// Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, CMC 5:173): the
    /// wall particle's density is its own density estimate over the fluid and its wall set,
    /// and its pressure comes from the equation of state, as for a fluid particle.
    Dynamic,
}

/// The tangential condition a wall imposes through the viscous term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Slip {
    /// No slip (default): the viscous term sees the wall velocity. With
    /// [`WallTreatment::Adami2012`] the wall particles carry `2 v_wall - v~` (v~ the
    /// Shepard-extrapolated fluid velocity) so the zero relative velocity sits on the wall
    /// surface; with [`WallTreatment::Dynamic`] they carry `v_wall`.
    #[default]
    NoSlip,
    /// Free slip: the wall contributes no viscous stress (pressure only).
    FreeSlip,
}

/// How a liquid wets a wall: what a surface-tension model's fluid-wall (adhesion) coefficient
/// is derived from. Models without wall adhesion ignore it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Wetting {
    /// The static contact angle theta, degrees, in [0, 180] (default 90). A model maps it to
    /// its adhesion coefficient, e.g. the Young-equation factor `(1 + cos theta) / 2` of Kondo
    /// et al. (2007) (0 deg: full wetting, factor 1; 90 deg: 0.5; 180 deg: none).
    ContactAngle(f64),
    /// The fluid-wall coefficient relative to the fluid-fluid one, dimensionless, finite and
    /// >= 0 (e.g. 0 for a literal phase Kronecker delta: no adhesion).
    Factor(f64),
}

impl Default for Wetting {
    fn default() -> Self {
        Wetting::ContactAngle(90.0)
    }
}

impl Wetting {
    /// The Young-equation factor `(1 + cos theta) / 2` for a contact angle, or the factor given.
    pub fn young_factor(self) -> f64 {
        match self {
            Wetting::ContactAngle(theta) => 0.5 * (1.0 + theta.to_radians().cos()),
            Wetting::Factor(f) => f,
        }
    }

    /// Checks the value: an angle in [0, 180] deg, a factor finite and >= 0.
    pub fn validate(self) -> Result<Self, GeometryError> {
        let ok = match self {
            Wetting::ContactAngle(t) => (0.0..=180.0).contains(&t),
            Wetting::Factor(f) => f.is_finite() && f >= 0.0,
        };
        if ok { Ok(self) } else { Err(GeometryError::InvalidWetting { wetting: self }) }
    }
}

/// A wall or solid body: particle positions filling the solid to at least the kernel support,
/// its prescribed motion, pressure treatment and slip condition.
///
/// This is a description; a solver turns it into particles with mass `rho0 d^D` and density
/// `rho0` (d the fluid spacing). Sample positions with [`sample`](crate::sample) or
/// [`shapes`](crate::shapes).
#[derive(Clone, Debug, PartialEq)]
pub struct WallSet<S: Space> {
    positions: Vec<S::Vector>,
    velocity: S::Vector,
    treatment: WallTreatment,
    slip: Slip,
    wetting: Wetting,
}

impl<S: Space> WallSet<S> {
    /// A fixed, no-slip wall with the [`WallTreatment::Adami2012`] treatment at `positions` (m).
    ///
    /// Errors: [`GeometryError::Empty`] for no particles, [`GeometryError::NonFinitePosition`]
    /// naming the first non-finite position.
    pub fn new(positions: Vec<S::Vector>) -> Result<Self, GeometryError> {
        if positions.is_empty() {
            return Err(GeometryError::Empty);
        }
        if let Some(index) = positions.iter().position(|x| !x.is_finite()) {
            return Err(GeometryError::NonFinitePosition { index });
        }
        Ok(Self {
            positions,
            velocity: S::Vector::ZERO,
            treatment: WallTreatment::default(),
            slip: Slip::default(),
            wetting: Wetting::default(),
        })
    }

    /// The wall translates rigidly at `velocity` (m/s, finite; default zero), e.g. the moving
    /// plate of Couette flow. Along a periodic axis the particles wrap around.
    pub fn with_velocity(mut self, velocity: S::Vector) -> Result<Self, GeometryError> {
        if !velocity.is_finite() {
            return Err(GeometryError::NonFiniteVelocity);
        }
        self.velocity = velocity;
        Ok(self)
    }

    /// Sets the pressure treatment (default [`WallTreatment::Adami2012`]).
    pub fn with_treatment(mut self, treatment: WallTreatment) -> Self {
        self.treatment = treatment;
        self
    }

    /// Sets the slip condition (default [`Slip::NoSlip`]).
    pub fn with_slip(mut self, slip: Slip) -> Self {
        self.slip = slip;
        self
    }

    /// Sets how the liquid wets this wall (default [`Wetting::ContactAngle`]`(90.0)`).
    ///
    /// Errors: [`GeometryError::InvalidWetting`] for an angle outside [0, 180] deg or a negative
    /// or non-finite factor.
    pub fn with_wetting(mut self, wetting: Wetting) -> Result<Self, GeometryError> {
        self.wetting = wetting.validate()?;
        Ok(self)
    }

    /// How the liquid wets this wall.
    pub fn wetting(&self) -> Wetting {
        self.wetting
    }

    /// Particle positions, m.
    pub fn positions(&self) -> &[S::Vector] {
        &self.positions
    }

    /// Prescribed velocity, m/s.
    pub fn velocity(&self) -> S::Vector {
        self.velocity
    }

    /// True when the wall moves.
    pub fn is_moving(&self) -> bool {
        self.velocity.length_squared() > S::Real::ZERO
    }

    /// The pressure treatment.
    pub fn treatment(&self) -> WallTreatment {
        self.treatment
    }

    /// The slip condition.
    pub fn slip(&self) -> Slip {
        self.slip
    }

    /// Takes the positions out.
    pub fn into_positions(self) -> Vec<S::Vector> {
        self.positions
    }
}
