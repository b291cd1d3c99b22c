//! External disturbance torques `tau_d(t)`, paper (38).
//!
//! A disturbance is a sum of terms, each acting on one joint. The paper's is
//! `tau_d = [sin t, 0.5 cos 2t]` ([`Disturbance::paper`]). It is a continuous
//! plant input: the integrator evaluates it at every RK4 stage time.

use nalgebra::Vector2;
use serde::Deserialize;

use crate::JOINTS;

/// One term of a disturbance, acting on one joint (1-based, as in the log's
/// column names).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceTerm {
    /// `amplitude * sin(omega t + phase)`.
    Sine {
        /// Joint, 1-based.
        joint: usize,
        /// Amplitude (N m).
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
    },
    /// `amplitude * cos(omega t + phase)`.
    Cosine {
        /// Joint, 1-based.
        joint: usize,
        /// Amplitude (N m).
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
    },
    /// A constant torque.
    Constant {
        /// Joint, 1-based.
        joint: usize,
        /// Torque (N m).
        value: f64,
    },
}

impl DisturbanceTerm {
    /// The joint this term acts on (1-based).
    pub fn joint(&self) -> usize {
        match *self {
            DisturbanceTerm::Sine { joint, .. }
            | DisturbanceTerm::Cosine { joint, .. }
            | DisturbanceTerm::Constant { joint, .. } => joint,
        }
    }

    fn value(&self, t: f64) -> f64 {
        match *self {
            DisturbanceTerm::Sine {
                amplitude,
                omega,
                phase,
                ..
            } => amplitude * (omega * t + phase).sin(),
            DisturbanceTerm::Cosine {
                amplitude,
                omega,
                phase,
                ..
            } => amplitude * (omega * t + phase).cos(),
            DisturbanceTerm::Constant { value, .. } => value,
        }
    }

    /// Checks the values; the error names the key and why it is wrong.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let j = self.joint();
        if !(1..=JOINTS).contains(&j) {
            return Err((
                "joint",
                format!("= {j} is not allowed: must be in [1, {JOINTS}]"),
            ));
        }
        let fields: &[(&'static str, f64)] = match *self {
            DisturbanceTerm::Sine {
                amplitude,
                omega,
                phase,
                ..
            }
            | DisturbanceTerm::Cosine {
                amplitude,
                omega,
                phase,
                ..
            } => &[("amplitude", amplitude), ("omega", omega), ("phase", phase)],
            DisturbanceTerm::Constant { value, .. } => &[("value", value)],
        };
        match fields.iter().find(|(_, v)| !v.is_finite()) {
            Some(&(key, _)) => Err((key, "must be a finite number".into())),
            None => Ok(()),
        }
    }
}

/// The sum of its terms, per joint.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbance {
    /// The terms; an empty list is no disturbance.
    pub terms: Vec<DisturbanceTerm>,
}

impl Disturbance {
    /// The paper's (38): `tau_d = [sin t, 0.5 cos 2t]`.
    pub fn paper() -> Self {
        Self {
            terms: vec![
                DisturbanceTerm::Sine {
                    joint: 1,
                    amplitude: 1.0,
                    omega: 1.0,
                    phase: 0.0,
                },
                DisturbanceTerm::Cosine {
                    joint: 2,
                    amplitude: 0.5,
                    omega: 2.0,
                    phase: 0.0,
                },
            ],
        }
    }

    /// `tau_d(t)`.
    pub fn at(&self, t: f64) -> Vector2<f64> {
        let mut tau = Vector2::zeros();
        for term in &self.terms {
            // `validate` guarantees 1 <= joint <= JOINTS; an unvalidated
            // out-of-range term is ignored rather than indexed.
            if let Some(slot) = tau.get_mut(term.joint().wrapping_sub(1)) {
                *slot += term.value(t);
            }
        }
        tau
    }
}
