//! The parameter structs' shared shape, written once: [`params!`] declares a
//! struct from one line per field (its type, default and check) and derives
//! the struct, `Default`, `validate()` and `cast()` from it.
//!
//! A field's check is a function of [`crate::error::check`] called with the
//! field's name, its value and the check's arguments, in the order of the
//! declaration; the first failing check's [`ParamError`](crate::ParamError)
//! names the field and the range. A check's arguments may use the values of
//! the other fields by name (e.g. `k1_0` in `(0, k_max]`).

use crate::Real;

/// A field converted to the same field in another scalar type: a scalar is
/// rounded to nearest through `f64`, an option element-wise, a choice (an
/// enum of the crate) copied.
pub trait Cast<Out> {
    /// The converted value.
    fn cast(self) -> Out;
}

impl<T: Real, U: Real> Cast<U> for T {
    fn cast(self) -> U {
        U::c(self.to_f64())
    }
}

impl<T: Real, U: Real> Cast<Option<U>> for Option<T> {
    fn cast(self) -> Option<U> {
        self.map(|x| U::c(x.to_f64()))
    }
}

/// `Cast` as a copy for the enums that choose a variant of a law.
macro_rules! cast_as_copy {
    ($($ty:ty),*) => {
        $(impl $crate::params::Cast<$ty> for $ty {
            fn cast(self) -> $ty {
                self
            }
        })*
    };
}
pub(crate) use cast_as_copy;

/// Declares a parameter struct `Name<T>` with its `Default`, `validate` and
/// `cast`, from one line per field:
/// `/// doc` `name: Type = default; check(args...)`.
///
/// The check is a function of [`crate::error::check`] taking the field's
/// name and value first (`positive`, `non_negative`, `open(lo, hi, "range")`,
/// `open_closed(...)`, `positive_if_set`, `unchecked`).
macro_rules! params {
    (
        $(#[$attr:meta])*
        pub struct $name:ident<T> {
            $(
                $(#[$field_attr:meta])*
                $field:ident: $ty:ty = $default:expr; $check:ident $(($($arg:expr),* $(,)?))?
            ),* $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[cfg_attr(feature = "defmt", derive(defmt::Format))]
        #[cfg_attr(
            feature = "serde",
            derive(serde::Serialize, serde::Deserialize),
            serde(deny_unknown_fields, default)
        )]
        pub struct $name<T> {
            $($(#[$field_attr])* pub $field: $ty,)*
        }

        impl<T: $crate::Real> Default for $name<T> {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }

        impl<T: $crate::Real> $name<T> {
            /// Checks every field in the order of declaration; the error names
            /// the first invalid one and its range.
            pub fn validate(&self) -> Result<(), $crate::ParamError> {
                #[allow(unused_variables)]
                let Self { $($field),* } = *self;
                $($crate::error::check::$check(stringify!($field), $field $($(, $arg)*)?)?;)*
                Ok(())
            }

            /// The same parameters in another scalar type (rounded to nearest).
            pub fn cast<U: $crate::Real>(&self) -> $name<U> {
                $name { $($field: $crate::params::Cast::cast(self.$field),)* }
            }
        }
    };
}
pub(crate) use params;

/// The accessors every controller `Name<T, M, N>` has: `params()`, `model()`
/// and, for a controller with a state struct, `state()`.
///
/// With `; set_params` it adds `set_params`, which validates the new
/// parameters, makes them the controller's and calls the controller's own
/// `fn carry_over(&mut self)`, which brings the state within the new
/// parameters (and documents what carries over).
macro_rules! accessors {
    ($name:ident, $params:ident $(, $state:ident)?; set_params) => {
        $crate::params::accessors!($name, $params $(, $state)?);

        impl<T: $crate::Real, M: $crate::Manipulator<T, N>, const N: usize> $name<T, M, N> {
            /// Changes the parameters of the running controller: validated,
            /// they take effect at the next step with the state carried over
            /// (see the controller's `carry_over`); on an error nothing
            /// changes.
            pub fn set_params(&mut self, params: $params<T>) -> Result<(), $crate::ParamError> {
                params.validate()?;
                self.params = params;
                self.carry_over();
                Ok(())
            }
        }
    };
    ($name:ident, $params:ident $(, $state:ident)?) => {
        impl<T: $crate::Real, M: $crate::Manipulator<T, N>, const N: usize> $name<T, M, N> {
            /// The parameters.
            pub fn params(&self) -> &$params<T> {
                &self.params
            }

            /// The nominal model.
            pub fn model(&self) -> &M {
                &self.model
            }

            $(
                /// The current state.
                pub fn state(&self) -> &$state<T, N> {
                    &self.state
                }
            )?
        }
    };
}
pub(crate) use accessors;
