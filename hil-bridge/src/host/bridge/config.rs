//! How a [`BridgeController`](super::BridgeController) talks to its
//! device ([`BridgeConfig`]), why a handshake fails ([`BridgeError`]), and
//! the host-side status bits it adds to a step ([`link_status`]).

use std::fmt;
use std::io;
use std::time::Duration;

use crate::message::{ControllerId, ErrorCode, ErrorReport, MessageType};

/// Host-side status bits a [`BridgeController`](super::BridgeController) adds to a step's
/// [`Status`](controller_core::Status), in the bits the protocol reserves (4-7 of
/// `Command.status`): they never go on the wire.
pub mod link_status {
    use controller_core::Status;

    /// No matching `Command` arrived in time: the last torque is held
    /// (at most `hold_samples` steps in a row).
    pub const REPLY_HELD: Status = Status::from_bits_retain(1 << 4);
    /// No matching `Command` for more than `hold_samples` steps in a row:
    /// zero torque.
    pub const REPLY_LOST: Status = Status::from_bits_retain(1 << 5);
    /// The `Command` says the device is in the safe state (`DISARMED`
    /// link flag): its torque is zero.
    pub const DEVICE_SAFE: Status = Status::from_bits_retain(1 << 6);
}

/// How a [`BridgeController`](super::BridgeController) talks to its device.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BridgeConfig {
    /// The controller the device must run (`Configure`).
    pub controller: ControllerId,
    /// Its parameter set (`Configure`).
    pub param_set: u16,
    /// Sample time in microseconds (`Configure`); also the period passed
    /// to [`Transport::advance`](crate::host::Transport::advance) after each step.
    pub sample_time_us: u32,
    /// Steps a missing reply is ridden through by holding the last torque
    /// (default 2); after that, zero torque until a reply arrives.
    pub hold_samples: u32,
    /// How long a step waits for its `Command` (default: one sample
    /// period).
    pub reply_timeout: Duration,
    /// How long a handshake request waits for its answer (default 100 ms).
    pub request_timeout: Duration,
    /// Attempts per handshake request before giving up (default 5).
    pub request_attempts: u32,
    /// Send the samples in real time, one per sample period of the wall
    /// clock (default off: as fast as the device answers). A device whose
    /// watchdog runs on its own clock (a board, an emulator, a
    /// [`DeviceServer`](crate::host::DeviceServer)) needs it: an unpaced host
    /// that stalls for three periods trips it.
    pub pace: bool,
    /// With [`BridgeConfig::pace`], the last part of each period the host
    /// spins on the clock instead of sleeping (the OS wakes a sleeper late
    /// by tens of microseconds idle, by milliseconds loaded); default
    /// 300 us.
    pub pace_spin: Duration,
    /// The largest torque magnitude (N m, per joint) the host applies; a
    /// `Command` beyond it is refused (default `f32::MAX`: every finite
    /// torque).
    pub torque_limit: f32,
    /// Lockstep: `Some(dead)` makes each step wait for its own `Command`,
    /// re-sending the same `Sample` (same `seq`: the device answers the
    /// duplicate with the same `Command` without stepping again) every
    /// [`BridgeConfig::reply_timeout`], and fail the link when no answer
    /// came for `dead`. No reply is then ever missing for lack of time, so
    /// the run does not depend on the wall clock (an emulator). `None`
    /// (default): a real-time run, the policy on missing replies of the
    /// [module](crate::host) docs.
    pub lockstep: Option<Duration>,
    /// Ask the device for telemetry ([`Options::TELEMETRY`](crate::Options::TELEMETRY): `tau_hat` and
    /// the two gains in every `Command`, which the step's output then
    /// carries); a device without it is run without (default off).
    pub telemetry: bool,
}

impl BridgeConfig {
    /// `controller` with `param_set` at `sample_time_us`, and the defaults.
    pub fn new(controller: ControllerId, param_set: u16, sample_time_us: u32) -> Self {
        Self {
            controller,
            param_set,
            sample_time_us,
            hold_samples: 2,
            reply_timeout: Duration::from_micros(u64::from(sample_time_us)),
            request_timeout: Duration::from_millis(100),
            request_attempts: 5,
            pace: false,
            pace_spin: Duration::from_micros(300),
            torque_limit: f32::MAX,
            lockstep: None,
            telemetry: false,
        }
    }
}

/// Why a handshake request failed.
#[derive(Debug)]
pub enum BridgeError {
    /// The transport failed.
    Io(io::Error),
    /// The device refused the request.
    Refused(ErrorReport),
    /// No answer with the expected state after every attempt.
    NoAnswer(MessageType),
}

impl fmt::Display for BridgeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BridgeError::Io(e) => write!(f, "transport error: {e}"),
            BridgeError::Refused(r) if r.code == ErrorCode::JOINT_COUNT_MISMATCH => write!(
                f,
                "device refused the request: it runs an arm of {} joints, not this host's",
                r.detail
            ),
            BridgeError::Refused(r) => write!(
                f,
                "device refused the request: error code {:#04x}, detail {}",
                r.code.0, r.detail
            ),
            BridgeError::NoAnswer(kind) => write!(f, "no answer from the device to {kind:?}"),
        }
    }
}

impl std::error::Error for BridgeError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            BridgeError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<io::Error> for BridgeError {
    fn from(e: io::Error) -> Self {
        BridgeError::Io(e)
    }
}
