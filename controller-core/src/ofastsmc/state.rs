//! The mutable state of OFASTSMC: adaptive gains (8), observer memory and
//! the digital law's state estimate.

use nalgebra::{SMatrix, SVector};

use crate::controller::StepInput;
use crate::eso::EsoState;
use crate::predictor::TorqueHistory;
use crate::Real;

/// The mutable state of [`Ofastsmc`](super::Ofastsmc).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct OfastsmcState<T: Real, const N: usize> {
    /// Adaptive gain `K1` to be used at the next step.
    pub k1: SVector<T, N>,
    /// Adaptive gain `K2` to be used at the next step.
    pub k2: SVector<T, N>,
    /// `s` of the previous step, for the paper observer (7).
    pub s_prev: SVector<T, N>,
    /// Torque commanded at the previous step (the ESO's input).
    pub u_prev: SVector<T, N>,
    /// ESO memory ([`ObserverKind::Eso`](super::ObserverKind::Eso)).
    pub eso: EsoState<T, N>,
    /// The disturbance compensation of the digital law, `d_hat` filtered
    /// (see [`OfastsmcParams::inertia_uncertainty`](super::OfastsmcParams::inertia_uncertainty)).
    pub compensation: SVector<T, N>,
    /// State estimate from the positions ([`Board::needs_estimation`](crate::Board::needs_estimation)).
    pub estimate: StateEstimate<T, N>,
    /// The torques sent, newest first (the delay predictor's input).
    pub history: TorqueHistory<T, N>,
    /// `false` until the first valid step (then `s_prev` is meaningful).
    pub started: bool,
}

/// The digital law's own estimate of the measured-time state, when the
/// board's measurements are not the exact present state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StateEstimate<T: Real, const N: usize> {
    /// Position estimate at the measurement's time (rad).
    pub q: SVector<T, N>,
    /// Velocity estimate at the measurement's time (rad/s).
    pub v: SVector<T, N>,
    /// Disturbance estimate (N m), within `observer_bound`.
    pub d_hat: SVector<T, N>,
    /// Acceleration over the next sample from the model, the torque applied
    /// then and `d_hat` (rad/s^2).
    pub a_next: SVector<T, N>,
    /// The torque `a_next` assumes (the one commanded for that sample).
    pub u_next: SVector<T, N>,
    /// The inverse nominal inertia at the estimate, with which a measured
    /// applied torque corrects `a_next`.
    pub h_inv: SMatrix<T, N, N>,
}

impl<T: Real, const N: usize> StateEstimate<T, N> {
    pub(super) fn zeros() -> Self {
        let z = SVector::zeros();
        Self {
            q: z,
            v: z,
            d_hat: z,
            a_next: z,
            u_next: z,
            h_inv: SMatrix::zeros(),
        }
    }
}

/// What a controller taking over a running arm starts from (see
/// [`Ofastsmc::reset_with`](super::Ofastsmc::reset_with)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Takeover<T: Real, const N: usize> {
    /// The sample of the takeover: the input of the first step.
    pub input: StepInput<T, N>,
    /// The torque applied until now (N m): the previous controller's last
    /// command, or the torque holding the arm.
    pub torque: SVector<T, N>,
    /// Adaptive gains `(K1, K2)` to start from (clamped to their ranges);
    /// `None`: the initial gains `K(0)`.
    pub gains: Option<(SVector<T, N>, SVector<T, N>)>,
}
