//! Reference trajectories: paper (40), its time-scaled form, and per-joint
//! sinusoids for an arm of any joint count.
//!
//! `PaperScaled { speed: c }` is (40) run `c` times faster:
//! `qd_c(t) = qd(c t)`, `qd_c'(t) = c qd'(c t)`, `qd_c''(t) = c^2 qd''(c t)`
//! (exact derivatives of the scaled reference). (40) is defined for 2
//! joints only; [`Trajectory::validate`] rejects it on another arm.
//!
//! `Sinusoid` is, per joint `j`,
//! `qd_j = offset_j + amplitude_j sin(omega_j t + phase_j)`, with its exact
//! derivatives `qd_j' = amplitude_j omega_j cos(omega_j t + phase_j)` and
//! `qd_j'' = -amplitude_j omega_j^2 sin(omega_j t + phase_j)`; it stays in
//! `[offset_j - |amplitude_j|, offset_j + |amplitude_j|]`.

use nalgebra::SVector;
use serde::Deserialize;

/// The reference at one instant: position, velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<const N: usize = 2> {
    /// `qd` (rad).
    pub q: SVector<f64, N>,
    /// `qd'` (rad/s).
    pub dq: SVector<f64, N>,
    /// `qd''` (rad/s^2).
    pub ddq: SVector<f64, N>,
}

/// A reference trajectory for an arm of `N` joints.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trajectory<const N: usize = 2> {
    /// The paper's (40):
    /// `qd = [1.5 - e^-t, 1 + 0.5 sin(0.5 t)]`, with its exact derivatives
    /// `qd' = [e^-t, 0.25 cos(0.5 t)]`, `qd'' = [-e^-t, -0.125 sin(0.5 t)]`.
    #[default]
    Paper,
    /// (40) time-scaled by `speed` (> 0): `qd(speed t)` with its exact
    /// derivatives.
    PaperScaled {
        /// Time-scaling factor `c` (1 is (40) itself), > 0.
        speed: f64,
    },
    /// Per-joint sinusoids (module docs).
    Sinusoid {
        /// Centre `offset_j` of each joint's motion (rad).
        #[serde(deserialize_with = "crate::per_joint::array")]
        offset: [f64; N],
        /// Amplitude `amplitude_j` (rad).
        #[serde(deserialize_with = "crate::per_joint::array")]
        amplitude: [f64; N],
        /// Angular frequency `omega_j` (rad/s).
        #[serde(deserialize_with = "crate::per_joint::array")]
        omega: [f64; N],
        /// Phase `phase_j` (rad).
        #[serde(deserialize_with = "crate::per_joint::array")]
        phase: [f64; N],
    },
}

impl<const N: usize> Trajectory<N> {
    /// The reference at time `t`.
    pub fn at(&self, t: f64) -> Reference<N> {
        match *self {
            Trajectory::Paper => paper(t),
            Trajectory::PaperScaled { speed } => {
                let r = paper(speed * t);
                Reference {
                    q: r.q,
                    dq: r.dq * speed,
                    ddq: r.ddq * (speed * speed),
                }
            }
            Trajectory::Sinusoid {
                offset,
                amplitude,
                omega,
                phase,
            } => {
                let sc: [(f64, f64); N] =
                    core::array::from_fn(|j| (omega[j] * t + phase[j]).sin_cos());
                Reference {
                    q: SVector::from_fn(|j, _| offset[j] + amplitude[j] * sc[j].0),
                    dq: SVector::from_fn(|j, _| amplitude[j] * omega[j] * sc[j].1),
                    ddq: SVector::from_fn(|j, _| -amplitude[j] * omega[j] * omega[j] * sc[j].0),
                }
            }
        }
    }

    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match *self {
            Trajectory::Paper | Trajectory::PaperScaled { .. } if N != 2 => Err((
                "kind",
                format!(
                    "= \"{}\" is the paper's reference (40) for 2 joints; the arm has {N}: \
                     use kind = \"sinusoid\"",
                    if matches!(self, Trajectory::Paper) {
                        "paper"
                    } else {
                        "paper_scaled"
                    }
                ),
            )),
            Trajectory::Paper => Ok(()),
            Trajectory::PaperScaled { speed } if speed.is_finite() && speed > 0.0 => Ok(()),
            Trajectory::PaperScaled { speed } => Err((
                "speed",
                format!("= {speed} is not allowed: must be in (0, inf)"),
            )),
            Trajectory::Sinusoid {
                offset,
                amplitude,
                omega,
                phase,
            } => {
                for (key, v) in [
                    ("offset", offset),
                    ("amplitude", amplitude),
                    ("omega", omega),
                    ("phase", phase),
                ] {
                    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                        return Err((key, format!("= {x} is not allowed: must be finite")));
                    }
                }
                Ok(())
            }
        }
    }
}

/// The reference (40) at `t` on joints 1 and 2; an arm with other joint
/// counts is refused by [`Trajectory::validate`], and gets zeros on any
/// further joint if unvalidated.
fn paper<const N: usize>(t: f64) -> Reference<N> {
    let ex = (-t).exp();
    let (s, c) = (0.5 * t).sin_cos();
    let pick = |a: f64, b: f64| SVector::from_fn(|j, _| [a, b].get(j).copied().unwrap_or(0.0));
    Reference {
        q: pick(1.5 - ex, 1.0 + 0.5 * s),
        dq: pick(ex, 0.25 * c),
        ddq: pick(-ex, -0.125 * s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sinusoid_derivatives_match_central_differences() {
        let tr = Trajectory::<3>::Sinusoid {
            offset: [0.1, -0.2, 0.3],
            amplitude: [0.5, 0.25, -0.4],
            omega: [1.0, 2.0, 0.5],
            phase: [0.0, 0.3, -1.0],
        };
        assert!(tr.validate().is_ok());
        // Central differences with h = 1e-5: truncation ~ h^2 |q'''| / 6
        // <= 1e-10 * 2, rounding ~ 1e-16 / 1e-5 = 1e-11; 1e-8 covers both.
        let h = 1e-5;
        for t in [0.0, 0.7, 3.3] {
            let (a, b, r) = (tr.at(t - h), tr.at(t + h), tr.at(t));
            assert!(((b.q - a.q) / (2.0 * h) - r.dq).amax() < 1e-8);
            assert!(((b.dq - a.dq) / (2.0 * h) - r.ddq).amax() < 1e-8);
        }
    }

    #[test]
    fn the_paper_reference_is_refused_on_another_joint_count() {
        let (key, message) = Trajectory::<6>::Paper.validate().unwrap_err();
        assert_eq!(key, "kind");
        assert!(message.contains("the arm has 6"), "{message}");
        assert!(Trajectory::<2>::Paper.validate().is_ok());
    }
}
