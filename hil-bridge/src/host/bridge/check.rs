//! The checks a reply passes before the host applies it
//! (`docs/protocol.md` section 8.5).

use controller_core::Status;

use crate::message::{Command, LinkFlags};

/// Why a [`Command`] was refused (never applied).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Refusal {
    /// A torque or `s` that is NaN or infinite.
    NonFinite,
    /// A torque beyond [`BridgeConfig::torque_limit`](super::BridgeConfig::torque_limit).
    OverLimit,
    /// `DISARMED`, `WATCHDOG` or a controller fault flag with a non-zero
    /// torque: the flags say the torque is zero, the torque says not.
    Inconsistent,
}

/// Checks a `Command` before it is applied.
pub(super) fn check<const N: usize>(c: &Command<N>, limit: f32) -> Result<(), Refusal> {
    let values = c.torque.iter().chain(&c.s);
    if !values.clone().all(|v| v.is_finite()) {
        return Err(Refusal::NonFinite);
    }
    if c.torque.iter().any(|t| t.abs() > limit) {
        return Err(Refusal::OverLimit);
    }
    let safe = c.flags.contains(LinkFlags::DISARMED)
        || c.flags.contains(LinkFlags::WATCHDOG)
        || c.status.contains(Status::NONFINITE_INPUT)
        || c.status.contains(Status::NONFINITE_OUTPUT);
    if safe && c.torque.iter().any(|&t| t != 0.0) {
        return Err(Refusal::Inconsistent);
    }
    Ok(())
}
