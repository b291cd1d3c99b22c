//! `[board]`: what the controllers are told about their hardware, and
//! nothing else of the plant (the plant's truth is in `[sensor]`,
//! `[actuator]`, `[noise]`, ...). Every controller may read it:
//!
//! ```toml
//! [board]
//! torque_limit = [80.0, 80.0]     # N m per joint, > 0 (absent: unlimited)
//! q_resolution = [9.6e-5, 9.6e-5] # rad, >= 0 (0: exact positions)
//! delay = 1                       # samples of measurement delay, <= MAX_DELAY
//! velocity = "differenced"        # or "measured" (default)
//! dq_noise = [2e-3, 2e-3]         # rad/s RMS of the measured velocity, >= 0
//!                                 # (0: not stated); only with "measured", no delay
//! ```
//!
//! A board's torque limit is clipped by every controller (with its
//! anti-windup); `ofastsmc-digital` uses the rest to estimate its state
//! (`controller_core::Ofastsmc::with_board`). The baselines use the velocity
//! as given.

use controller_core::board::MAX_DELAY;
use controller_core::{Board, Real, VelocitySource};
use nalgebra::SVector;
use serde::Deserialize;

/// `[board]`, see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoardSection<const N: usize = 2> {
    /// Per-joint torque limit (N m), each > 0; `None`: unlimited.
    #[serde(default, deserialize_with = "crate::per_joint::option_array")]
    pub torque_limit: Option<[f64; N]>,
    /// Per-joint encoder resolution (rad), each >= 0.
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub q_resolution: [f64; N],
    /// Measurement delay (samples), in `[0, MAX_DELAY]`.
    #[serde(default)]
    pub delay: u32,
    /// Whether the board measures velocity.
    #[serde(default)]
    pub velocity: VelocitySource,
    /// Per-joint noise of the measured velocity (rad/s RMS), each >= 0.
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub dq_noise: [f64; N],
}

impl<const N: usize> Default for BoardSection<N> {
    /// No torque limit, exact positions, no delay, measured velocity.
    fn default() -> Self {
        Self {
            torque_limit: None,
            q_resolution: [0.0; N],
            delay: 0,
            velocity: VelocitySource::default(),
            dq_noise: [0.0; N],
        }
    }
}

impl<const N: usize> BoardSection<N> {
    /// Checks the values; the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if let Some(x) = self
            .torque_limit
            .iter()
            .flatten()
            .find(|l| !(l.is_finite() && **l > 0.0))
        {
            return Err((
                "torque_limit",
                format!("= {x} is not allowed: must be in (0, inf)"),
            ));
        }
        for (key, values) in [
            ("q_resolution", &self.q_resolution),
            ("dq_noise", &self.dq_noise),
        ] {
            if let Some(x) = values.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
                return Err((key, format!("= {x} is not allowed: must be in [0, inf)")));
            }
        }
        let stated = self.dq_noise.iter().any(|&n| n > 0.0);
        if stated && (self.velocity == VelocitySource::Differenced || self.delay > 0) {
            return Err((
                "dq_noise",
                "is not allowed with velocity = \"differenced\" or a delay: it states the \
                 noise of a measured velocity, which the controllers then use without delay"
                    .into(),
            ));
        }
        if self.delay as usize > MAX_DELAY {
            return Err((
                "delay",
                format!(
                    "= {} is not allowed: must be in [0, {MAX_DELAY}]",
                    self.delay
                ),
            ));
        }
        Ok(())
    }

    /// The controllers' [`Board`] in scalar type `T`.
    pub fn board<T: Real>(&self) -> Board<T, N> {
        Board {
            torque_limit: self
                .torque_limit
                .map(|l| SVector::<f64, N>::from(l).map(T::c)),
            q_resolution: SVector::<f64, N>::from(self.q_resolution).map(T::c),
            delay: self.delay as usize,
            velocity: self.velocity,
            dq_noise: SVector::<f64, N>::from(self.dq_noise).map(T::c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_key_and_rejects_unknown_ones() {
        let b: BoardSection = toml::from_str(
            "torque_limit = [80.0, 60.0]\nq_resolution = [1e-4, 2e-4]\ndelay = 1\nvelocity = \"differenced\"",
        )
        .unwrap();
        assert_eq!(b.torque_limit, Some([80.0, 60.0]));
        assert_eq!(b.velocity, VelocitySource::Differenced);
        assert_eq!(b.board::<f32>().delay, 1);
        assert!(toml::from_str::<BoardSection>("latency = 1").is_err());
        assert!(toml::from_str::<BoardSection>("velocity = \"guessed\"").is_err());
        let n: BoardSection = toml::from_str("dq_noise = [2e-3, 1e-3]").unwrap();
        assert_eq!(
            n.board::<f64>().dq_noise,
            nalgebra::Vector2::new(2e-3, 1e-3)
        );
        assert!(toml::from_str::<BoardSection>("dq_noise = [2e-3]").is_err());
    }

    #[test]
    fn out_of_range_values_name_their_key() {
        let bad = |b: BoardSection| b.validate().unwrap_err().0;
        let d = BoardSection::default();
        assert_eq!(
            bad(BoardSection {
                torque_limit: Some([80.0, 0.0]),
                ..d
            }),
            "torque_limit"
        );
        assert_eq!(
            bad(BoardSection {
                q_resolution: [-1e-4, 0.0],
                ..d
            }),
            "q_resolution"
        );
        assert_eq!(
            bad(BoardSection {
                delay: MAX_DELAY as u32 + 1,
                ..d
            }),
            "delay"
        );
        assert_eq!(
            bad(BoardSection {
                dq_noise: [f64::NAN, 0.0],
                ..d
            }),
            "dq_noise"
        );
        assert_eq!(
            bad(BoardSection {
                dq_noise: [2e-3, 2e-3],
                velocity: VelocitySource::Differenced,
                ..d
            }),
            "dq_noise"
        );
        assert_eq!(
            bad(BoardSection {
                dq_noise: [2e-3, 2e-3],
                delay: 1,
                ..d
            }),
            "dq_noise"
        );
        assert!(BoardSection {
            dq_noise: [2e-3, 0.0],
            ..d
        }
        .validate()
        .is_ok());
        assert!(d.validate().is_ok());
    }
}
