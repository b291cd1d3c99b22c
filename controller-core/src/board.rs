//! What a controller is told about its hardware: the motor board's torque
//! limits, encoder resolution, measurement delay and whether it has a
//! velocity signal. Nothing else of the plant reaches a controller.
//!
//! A [`Board`] is configuration, apart from the controllers' state; its
//! default ([`Board::ideal`]) is the simulation of the paper: no limit, exact
//! positions, no delay, a measured velocity.

use nalgebra::SVector;

use crate::error::{check, ParamError};
use crate::Real;

/// Largest measurement delay (samples) a controller can compensate: the
/// length of its torque history (no allocation).
pub const MAX_DELAY: usize = 4;

/// Where the velocity the controller receives comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
#[non_exhaustive]
pub enum VelocitySource {
    /// The board measures the joint velocity (a tachometer or an
    /// encoder-interface velocity estimate).
    #[default]
    Measured,
    /// The board has no velocity signal: what arrives as `dq` is the
    /// difference of two positions over `Ts` and is not to be trusted.
    Differenced,
}

/// The board's description, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Board<T: Real, const N: usize> {
    /// Largest torque each actuator delivers (N m), > 0; `None`: unlimited.
    pub torque_limit: Option<SVector<T, N>>,
    /// Encoder resolution per joint (rad), >= 0 (0: exact positions).
    pub q_resolution: SVector<T, N>,
    /// Measurement delay (whole samples), in `[0, MAX_DELAY]`.
    pub delay: usize,
    /// Whether the board measures velocity.
    pub velocity: VelocitySource,
    /// Noise of the measured velocity per joint (rad/s RMS, what the board's
    /// datasheet states), >= 0; 0 on every joint: the velocity is used as
    /// measured. Used only with [`VelocitySource::Measured`] and no delay,
    /// by the digital law's velocity filter ([`crate::velocity_filter`]).
    pub dq_noise: SVector<T, N>,
}

impl<T: Real, const N: usize> Default for Board<T, N> {
    fn default() -> Self {
        Self::ideal()
    }
}

impl<T: Real, const N: usize> Board<T, N> {
    /// The paper's simulation: no limit, exact positions, no delay, a
    /// measured velocity.
    pub fn ideal() -> Self {
        Self {
            torque_limit: None,
            q_resolution: SVector::zeros(),
            delay: 0,
            velocity: VelocitySource::Measured,
            dq_noise: SVector::zeros(),
        }
    }

    /// Checks every field; the error names the first invalid one.
    ///
    /// ```
    /// use controller_core::board::{Board, MAX_DELAY};
    /// let b = Board::<f64, 2> { delay: MAX_DELAY + 1, ..Board::ideal() };
    /// assert_eq!(b.validate().unwrap_err().field(), "board.delay");
    /// ```
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(l) = &self.torque_limit {
            for &x in l.iter() {
                check::positive("board.torque_limit", x)?;
            }
        }
        for &r in self.q_resolution.iter() {
            check::non_negative("board.q_resolution", r)?;
        }
        for &n in self.dq_noise.iter() {
            check::non_negative("board.dq_noise", n)?;
        }
        if self.delay > MAX_DELAY {
            return Err(ParamError::OutOfRange {
                field: "board.delay",
                value: self.delay as f64,
                range: "[0, 4] samples (MAX_DELAY)",
            });
        }
        Ok(())
    }

    /// `true` when the measurements are not the present state a controller
    /// can act on: a delay, or no velocity signal. A controller that
    /// estimates its state does so then, and uses the measurements as given
    /// otherwise: quantised positions with a measured velocity are used as
    /// they are (chosen by measurement: on `sensor_noise.toml`, 16-bit
    /// encoders and a measured velocity with noise, the estimator from the
    /// positions gave `ofastsmc-digital` e_max_1s 9.8e-4 rad and tv_1s 3 255
    /// N m/s, the measurements as given 4.5e-4 rad and 1 135 N m/s: a
    /// measured velocity is better than one differentiated from counts;
    /// with a stated `dq_noise` it is fused with the positions instead,
    /// [`Board::filters_velocity`]).
    pub fn needs_estimation(&self) -> bool {
        self.delay > 0 || self.velocity == VelocitySource::Differenced
    }

    /// `true` when the velocity is measured, without delay, and its noise
    /// is stated (`dq_noise` non-zero on some joint): a controller that
    /// fuses it with the positions and its model does so then
    /// ([`crate::velocity_filter`]).
    pub fn filters_velocity(&self) -> bool {
        !self.needs_estimation() && self.dq_noise.iter().any(|&n| n > T::zero())
    }

    /// The per-joint limit vector, `+inf` where there is none.
    pub fn limits(&self) -> SVector<T, N> {
        self.torque_limit
            .unwrap_or_else(|| SVector::repeat(T::max_value().unwrap_or(T::one())))
    }

    /// The same board in another scalar type (rounded to nearest).
    pub fn cast<U: Real>(&self) -> Board<U, N> {
        Board {
            torque_limit: self.torque_limit.map(|l| l.map(|x| U::c(x.to_f64()))),
            q_resolution: self.q_resolution.map(|x| U::c(x.to_f64())),
            delay: self.delay,
            velocity: self.velocity,
            dq_noise: self.dq_noise.map(|x| U::c(x.to_f64())),
        }
    }
}

/// `with_board` for a controller that uses a board's torque limits only
/// (the baselines: they take the measurements as given). The type has a
/// field `board_limit: SVector<T, N>` ([`Board::limits`] of the board it was
/// told about, `Board::ideal()`'s at construction) that its step passes to
/// `commanded_torque`.
macro_rules! board_limits_only {
    ($ty:ident) => {
        impl<T: $crate::Real, M: $crate::Manipulator<T, N>, const N: usize> $ty<T, M, N> {
            /// Tells the controller its hardware ([`crate::Board`]): it clips
            /// each joint to the smaller of its own `torque_limit` and the
            /// board's (with its anti-windup); the rest of the board is not
            /// used (the measurements are taken as given). Resets the state.
            pub fn with_board(
                mut self,
                board: $crate::Board<T, N>,
            ) -> Result<Self, $crate::ParamError> {
                board.validate()?;
                self.board_limit = board.limits();
                $crate::Controller::reset(&mut self);
                Ok(self)
            }
        }
    };
}
pub(crate) use board_limits_only;
