//! External disturbance torques `tau_d(t)`, paper (38).
//!
//! A disturbance is a sum of terms, each acting on one joint. The paper's is
//! `tau_d = [sin t, 0.5 cos 2t]` ([`Disturbance::paper`]). It is a continuous
//! plant input: the integrator evaluates it at every RK4 stage time.

use nalgebra::SVector;
use serde::Deserialize;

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

    /// Checks the values for an arm of `joints` joints; the error names the
    /// key and why it is wrong.
    pub fn validate(&self, joints: usize) -> Result<(), (&'static str, String)> {
        let j = self.joint();
        if !(1..=joints).contains(&j) {
            return Err((
                "joint",
                format!("= {j} is not allowed: must be in [1, {joints}]"),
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
        Self::paper_pattern(2)
    }

    /// The paper's pattern (38) on every joint of an arm of `joints`
    /// joints: odd joints (1, 3, ...) `sin t`, even joints `0.5 cos 2t`
    /// ([`Disturbance::paper`] for 2 joints).
    pub fn paper_pattern(joints: usize) -> Self {
        let terms = (1..=joints)
            .map(|joint| {
                if joint % 2 == 1 {
                    DisturbanceTerm::Sine {
                        joint,
                        amplitude: 1.0,
                        omega: 1.0,
                        phase: 0.0,
                    }
                } else {
                    DisturbanceTerm::Cosine {
                        joint,
                        amplitude: 0.5,
                        omega: 2.0,
                        phase: 0.0,
                    }
                }
            })
            .collect();
        Self { terms }
    }

    /// `tau_d(t)` on an arm of `N` joints.
    pub fn at<const N: usize>(&self, t: f64) -> SVector<f64, N> {
        let mut tau = SVector::<f64, N>::zeros();
        for term in &self.terms {
            // `validate` guarantees 1 <= joint <= N; an unvalidated
            // out-of-range term is ignored rather than indexed.
            if let Some(slot) = tau.get_mut(term.joint().wrapping_sub(1)) {
                *slot += term.value(t);
            }
        }
        tau
    }
}
