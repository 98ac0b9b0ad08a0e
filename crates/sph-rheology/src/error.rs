//! Errors of model construction.

/// A model parameter out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RheologyError {
    /// A parameter that must be finite and positive is not.
    #[error("{what} = {value} must be finite and positive")]
    NotPositive {
        /// The parameter's name.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter that must be finite and non-negative is not.
    #[error("{what} = {value} must be finite and non-negative")]
    Negative {
        /// The parameter's name.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Two parameters are out of order (e.g. eta_inf above eta0).
    #[error("{what}: {low} must not exceed {high}")]
    Order {
        /// Which pair.
        what: &'static str,
        /// The value that should be the smaller.
        low: f64,
        /// The value that should be the larger.
        high: f64,
    },
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), RheologyError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(RheologyError::NotPositive { what, value }) }
}

pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<(), RheologyError> {
    if value.is_finite() && value >= 0.0 { Ok(()) } else { Err(RheologyError::Negative { what, value }) }
}

pub(crate) fn ordered(what: &'static str, low: f64, high: f64) -> Result<(), RheologyError> {
    if low <= high { Ok(()) } else { Err(RheologyError::Order { what, low, high }) }
}
