//! Reference trajectories, paper (40), and its time-scaled form.
//!
//! `PaperScaled { speed: c }` is (40) run `c` times faster:
//! `qd_c(t) = qd(c t)`, `qd_c'(t) = c qd'(c t)`, `qd_c''(t) = c^2 qd''(c t)`
//! (exact derivatives of the scaled reference).

use nalgebra::Vector2;
use serde::Deserialize;

/// The reference at one instant: position, velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// `qd` (rad).
    pub q: Vector2<f64>,
    /// `qd'` (rad/s).
    pub dq: Vector2<f64>,
    /// `qd''` (rad/s^2).
    pub ddq: Vector2<f64>,
}

/// A reference trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trajectory {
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
}

impl Trajectory {
    /// The reference at time `t`.
    pub fn at(&self, t: f64) -> Reference {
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
        }
    }

    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        match *self {
            Trajectory::Paper => Ok(()),
            Trajectory::PaperScaled { speed } if speed.is_finite() && speed > 0.0 => Ok(()),
            Trajectory::PaperScaled { speed } => Err((
                "speed",
                format!("= {speed} is not allowed: must be in (0, inf)"),
            )),
        }
    }
}

/// The reference (40) at `t`.
fn paper(t: f64) -> Reference {
    let ex = (-t).exp();
    let (s, c) = (0.5 * t).sin_cos();
    Reference {
        q: Vector2::new(1.5 - ex, 1.0 + 0.5 * s),
        dq: Vector2::new(ex, 0.25 * c),
        ddq: Vector2::new(-ex, -0.125 * s),
    }
}
