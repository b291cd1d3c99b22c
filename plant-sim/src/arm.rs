//! The arm a scenario simulates, named by `[arm] model`:
//!
//! | `model` | joints | model | `[plant]` / `[controller_model]` | `[payload]` |
//! |---|---|---|---|---|
//! | `"planar2"` (default) | 2 | [`Planar2Dof`], the paper's (35)-(37) | its parameters | yes |
//! | `"puma560"` | 6 | [`Puma560`], `controller_core::puma560` | refused (a fixed table) | refused |
//!
//! [`ArmModel`] is what the simulator needs of an arm beyond
//! [`Manipulator`]: its name, the same model in the controllers' scalar
//! type, and the scenario keys it accepts. The file decides the joint count
//! at run time; [`crate::AnyScenario`] dispatches on `[arm] model`.

use core::fmt::Debug;

use controller_core::{
    puma560, Dynamics, Manipulator, ModelTerms, ParamError, Planar2Dof, Real, SerialChain,
};
use nalgebra::SVector;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer};

/// `[arm]`: which arm the scenario simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ArmKind {
    /// The paper's 2-link planar arm, [`Planar2Dof`].
    #[default]
    Planar2,
    /// The 6-joint PUMA 560 of the Robotics Toolbox, [`Puma560`].
    Puma560,
}

impl ArmKind {
    /// Every arm, in the order the error messages list them.
    pub const ALL: [ArmKind; 2] = [ArmKind::Planar2, ArmKind::Puma560];

    /// The `[arm] model` value.
    pub fn name(self) -> &'static str {
        match self {
            ArmKind::Planar2 => "planar2",
            ArmKind::Puma560 => "puma560",
        }
    }

    /// The number of joints.
    pub fn joints(self) -> usize {
        match self {
            ArmKind::Planar2 => 2,
            ArmKind::Puma560 => 6,
        }
    }

    /// The arm of a `[arm] model` value; the error lists the allowed ones.
    pub fn from_name(name: &str) -> Result<ArmKind, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let allowed: Vec<String> = Self::ALL
                    .iter()
                    .map(|k| format!("\"{}\"", k.name()))
                    .collect();
                format!(
                    "= \"{name}\" is not allowed: must be one of {}",
                    allowed.join(", ")
                )
            })
    }
}

/// `[arm]` of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ArmSection {
    /// The arm (`"planar2"` when absent).
    pub model: ArmKind,
}

/// An arm model a scenario can simulate (module docs).
pub trait ArmModel<const N: usize>:
    Manipulator<f64, N> + Clone + Debug + PartialEq + DeserializeOwned
{
    /// The arm's `[arm] model`.
    const KIND: ArmKind;

    /// The same model in the controllers' scalar type `T`.
    type In<T: Real>: Manipulator<T, N> + Clone + Debug;

    /// The model in `T`.
    fn cast<T: Real>(&self) -> Self::In<T>;

    /// The model when the scenario gives no `[plant]`.
    fn default_model() -> Self;

    /// The model carrying a payload of `mass` (kg), or `None` if the arm
    /// does not model one (then `[payload]` is refused).
    fn with_payload(&self, mass: f64) -> Option<Self>;

    /// The model's parameters as TOML (each checked against the
    /// controllers' scalar range), or `None` for a fixed table.
    fn parameters(&self) -> Option<toml::Value>;
}

impl ArmModel<2> for Planar2Dof<f64> {
    const KIND: ArmKind = ArmKind::Planar2;
    type In<T: Real> = Planar2Dof<T>;

    fn cast<T: Real>(&self) -> Planar2Dof<T> {
        Planar2Dof::cast(self)
    }

    fn default_model() -> Self {
        Planar2Dof::default()
    }

    /// The masses are lumped at the tips: the payload adds to `m2`.
    fn with_payload(&self, mass: f64) -> Option<Self> {
        Some(Planar2Dof {
            m2: self.m2 + mass,
            ..*self
        })
    }

    fn parameters(&self) -> Option<toml::Value> {
        toml::Value::try_from(self).ok()
    }
}

/// The PUMA 560 of `controller_core::puma560` (the Robotics Toolbox's
/// table), in `f64`, as a scenario's arm: a fixed table, so a scenario
/// cannot set its parameters (`[plant]` in a `puma560` scenario is an
/// error naming the key).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Puma560(pub SerialChain<f64, 6>);

impl Default for Puma560 {
    fn default() -> Self {
        Puma560(puma560())
    }
}

impl<'de> Deserialize<'de> for Puma560 {
    /// Always an error: the table is fixed.
    fn deserialize<D: Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        Err(serde::de::Error::custom(
            "is not allowed for `[arm] model = \"puma560\"`: the PUMA 560 is the Robotics \
             Toolbox's fixed table (controller_core::puma560)",
        ))
    }
}

impl Manipulator<f64, 6> for Puma560 {
    fn dynamics(&self, q: &SVector<f64, 6>, dq: &SVector<f64, 6>) -> Dynamics<f64, 6> {
        self.0.dynamics(q, dq)
    }
    /// The chain's `O(N)` velocity terms, not the default through `C`.
    fn terms(&self, q: &SVector<f64, 6>, dq: &SVector<f64, 6>) -> ModelTerms<f64, 6> {
        self.0.terms(q, dq)
    }
    /// The chain's forward dynamics (one Newton-Euler bias pass, `H`, a
    /// Cholesky solve), not the default through `terms`.
    fn acceleration(
        &self,
        q: &SVector<f64, 6>,
        dq: &SVector<f64, 6>,
        tau: &SVector<f64, 6>,
    ) -> Option<SVector<f64, 6>> {
        self.0.acceleration(q, dq, tau)
    }
    /// The chain's Newton-Euler inverse dynamics, not the default through
    /// `terms`.
    fn inverse_dynamics(
        &self,
        q: &SVector<f64, 6>,
        dq: &SVector<f64, 6>,
        ddq: &SVector<f64, 6>,
    ) -> SVector<f64, 6> {
        self.0.inverse_dynamics(q, dq, ddq)
    }
    fn potential_energy(&self, q: &SVector<f64, 6>) -> f64 {
        self.0.potential_energy(q)
    }
    fn validate(&self) -> Result<(), ParamError> {
        self.0.validate()
    }
    fn inertia_lower_bound(&self) -> f64 {
        self.0.inertia_lower_bound()
    }
}

impl ArmModel<6> for Puma560 {
    const KIND: ArmKind = ArmKind::Puma560;
    type In<T: Real> = SerialChain<T, 6>;

    fn cast<T: Real>(&self) -> SerialChain<T, 6> {
        self.0.cast()
    }

    fn default_model() -> Self {
        Puma560::default()
    }

    fn with_payload(&self, _: f64) -> Option<Self> {
        None
    }

    fn parameters(&self) -> Option<toml::Value> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_names_round_trip_and_unknown_ones_list_the_allowed() {
        for k in ArmKind::ALL {
            assert_eq!(ArmKind::from_name(k.name()), Ok(k));
        }
        let e = ArmKind::from_name("scara").unwrap_err();
        assert!(e.contains("\"planar2\", \"puma560\""), "{e}");
    }

    #[test]
    fn the_puma_in_f32_is_the_same_table() {
        let arm = Puma560::default();
        assert!(arm.validate().is_ok());
        let q = SVector::<f64, 6>::from_fn(|j, _| 0.1 * j as f64);
        let g64 = arm.dynamics(&q, &SVector::zeros()).g;
        let g32 = arm
            .cast::<f32>()
            .dynamics(&q.map(|x| x as f32), &SVector::zeros())
            .g;
        // f32 rounding of a 6-link chain: ~1e-6 relative of the largest
        // gravity torque (~40 N m); 1e-4 N m is ample and far below any
        // modelling error.
        assert!((g64 - g32.map(f64::from)).amax() < 1e-4);
    }
}
