//! Parameter validation errors.
//!
//! Every constructor of this crate validates its parameters once and returns a
//! [`ParamError`] that names the offending field (as spelled in the parameter
//! struct, and in the scenario files) and the range it must lie in. A value
//! that passed validation is never checked again on the control path.

use core::fmt;

/// An invalid parameter, naming the field and the allowed range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ParamError {
    /// The value is NaN or infinite.
    NonFinite {
        /// Field name, e.g. `"lambda"` or `"model.m1"`.
        field: &'static str,
        /// The allowed range in interval notation, e.g. `"(0, inf)"`.
        range: &'static str,
    },
    /// The value must be strictly positive.
    NonPositive {
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The value must not be negative.
    Negative {
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The value lies outside an interval.
    OutOfRange {
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range in interval notation, e.g. `"(0, 1)"`.
        range: &'static str,
    },
    /// The field cannot change on a running controller (`set_params`).
    NotAdjustable {
        /// Field name.
        field: &'static str,
    },
}

impl ParamError {
    /// The name of the offending field.
    pub fn field(&self) -> &'static str {
        match *self {
            ParamError::NonFinite { field, .. }
            | ParamError::NonPositive { field, .. }
            | ParamError::Negative { field, .. }
            | ParamError::OutOfRange { field, .. }
            | ParamError::NotAdjustable { field } => field,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::NonFinite { field, range } => {
                write!(f, "`{field}` is not a finite number: must be in {range}")
            }
            ParamError::NonPositive { field, value } => {
                write!(f, "`{field}` = {value} is not allowed: must be in (0, inf)")
            }
            ParamError::Negative { field, value } => {
                write!(f, "`{field}` = {value} is not allowed: must be in [0, inf)")
            }
            ParamError::OutOfRange {
                field,
                value,
                range,
            } => write!(f, "`{field}` = {value} is not allowed: must be in {range}"),
            ParamError::NotAdjustable { field } => write!(
                f,
                "`{field}` cannot change on a running controller: build a new one"
            ),
        }
    }
}

impl core::error::Error for ParamError {}

/// Checks used by the `validate` methods of the parameter structs.
pub(crate) mod check {
    use super::ParamError;
    use crate::Real;

    fn finite<T: Real>(field: &'static str, x: T, range: &'static str) -> Result<f64, ParamError> {
        if x.is_finite() {
            Ok(x.to_f64())
        } else {
            Err(ParamError::NonFinite { field, range })
        }
    }

    /// `x` finite and `x > 0`.
    pub fn positive<T: Real>(field: &'static str, x: T) -> Result<(), ParamError> {
        let value = finite(field, x, "(0, inf)")?;
        if value > 0.0 {
            Ok(())
        } else {
            Err(ParamError::NonPositive { field, value })
        }
    }

    /// No check: a choice (an enum) every value of which is valid.
    pub fn unchecked<X>(_field: &'static str, _x: X) -> Result<(), ParamError> {
        Ok(())
    }

    /// `x` in (0, inf) when it is set (an optional limit); `None` passes.
    pub fn positive_if_set<T: Real>(field: &'static str, x: Option<T>) -> Result<(), ParamError> {
        x.map_or(Ok(()), |x| positive(field, x))
    }

    /// `x` finite and `x >= 0`.
    pub fn non_negative<T: Real>(field: &'static str, x: T) -> Result<(), ParamError> {
        let value = finite(field, x, "[0, inf)")?;
        if value >= 0.0 {
            Ok(())
        } else {
            Err(ParamError::Negative { field, value })
        }
    }

    /// `x` finite and `lo < x < hi`; `range` spells the interval for the message.
    pub fn open<T: Real>(
        field: &'static str,
        x: T,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<(), ParamError> {
        let value = finite(field, x, range)?;
        if value > lo && value < hi {
            Ok(())
        } else {
            Err(ParamError::OutOfRange {
                field,
                value,
                range,
            })
        }
    }

    /// `x` finite and `lo < x <= hi`; `range` spells the interval for the message.
    pub fn open_closed<T: Real>(
        field: &'static str,
        x: T,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<(), ParamError> {
        let value = finite(field, x, range)?;
        if value > lo && value <= hi {
            Ok(())
        } else {
            Err(ParamError::OutOfRange {
                field,
                value,
                range,
            })
        }
    }
}
