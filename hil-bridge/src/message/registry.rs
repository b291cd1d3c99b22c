//! The registries of `docs/protocol.md` section 7 (controller ids, error
//! codes, flag bits, extension bits) and the device's state and drop
//! counters: the code sets the message bodies carry.

use super::FrameError;

/// Which controller a [`Configure`](super::Configure) selects: a registry of ids (the run ids
/// of `cargo xtask sil`). Unknown ids travel unchanged; the device answers
/// an id it does not run with [`ErrorCode::UNKNOWN_CONTROLLER`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ControllerId(pub u8);

impl ControllerId {
    /// `ofastsmc-paper`: OFASTSMC, the law (9) and the observer (7) as printed.
    pub const OFASTSMC_PAPER: ControllerId = ControllerId(1);
    /// `ofastsmc-corrected`: OFASTSMC with the equivalent control.
    pub const OFASTSMC_CORRECTED: ControllerId = ControllerId(2);
    /// `ofastsmc-eso`: OFASTSMC with the finite-time ESO.
    pub const OFASTSMC_ESO: ControllerId = ControllerId(3);
    /// `ofastsmc-digital`: OFASTSMC designed for the sampled loop.
    pub const OFASTSMC_DIGITAL: ControllerId = ControllerId(4);
    /// `agitsmc`: the AGITSMC baseline (reconstruction).
    pub const AGITSMC: ControllerId = ControllerId(5);
    /// `pid`: PID with gravity compensation.
    pub const PID: ControllerId = ControllerId(6);
    /// `computed-torque`: PD on the error plus the nominal inverse dynamics.
    pub const COMPUTED_TORQUE: ControllerId = ControllerId(7);
    /// `smc`: boundary-layer sliding mode control.
    pub const SMC: ControllerId = ControllerId(8);
    /// `sta`: the standard super-twisting algorithm.
    pub const STA: ControllerId = ControllerId(9);

    /// The protocol id of run `id` (its entry in `controller_core`'s
    /// registry).
    pub const fn of(id: controller_core::RunId) -> ControllerId {
        ControllerId(id.protocol_id())
    }
}

/// Why the device refused a request, or what went wrong: the code of an
/// [`ErrorReport`](super::ErrorReport). A registry; unknown codes travel unchanged and a host
/// must accept them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ErrorCode(pub u8);

impl ErrorCode {
    /// `Arm` before a successful `Configure`. Detail: 0.
    pub const NOT_CONFIGURED: ErrorCode = ErrorCode(0x01);
    /// `Configure` names a controller this device does not run. Detail: the
    /// id the device runs.
    pub const UNKNOWN_CONTROLLER: ErrorCode = ErrorCode(0x02);
    /// `Configure` names a parameter set this device does not have. Detail:
    /// the parameter set the device has.
    pub const UNKNOWN_PARAM_SET: ErrorCode = ErrorCode(0x03);
    /// `Configure`'s sample time differs (by more than 0.5 us) from the
    /// sample time the controller was designed for. Detail: the controller's
    /// sample time in us.
    pub const SAMPLE_TIME_MISMATCH: ErrorCode = ErrorCode(0x04);
    /// `Configure`'s sample time is 0, or shorter than one tick of the
    /// device's time base. Detail: the device's ticks per second.
    pub const INVALID_SAMPLE_TIME: ErrorCode = ErrorCode(0x05);
    /// `Configure` while armed: disarm first. Detail: 0.
    pub const ARMED: ErrorCode = ErrorCode(0x06);
    /// The host sent a device-to-host message type. Detail: the type byte.
    pub const UNEXPECTED_MESSAGE: ErrorCode = ErrorCode(0x07);
    /// The watchdog expired: no valid `Sample` within the timeout; the device
    /// is in the latched safe state. Detail: ticks since the last valid
    /// `Sample` (saturated to `u32::MAX`).
    pub const WATCHDOG_TIMEOUT: ErrorCode = ErrorCode(0x08);
    /// A `Sample` older than the last one stepped (replayed or reordered):
    /// not stepped, the watchdog not fed; `detail` is the last stepped
    /// sample's `seq`.
    pub const STALE_SAMPLE: ErrorCode = ErrorCode(0x09);
    /// `Configure` asks for an option this device does not have. Detail:
    /// the option bits the device supports.
    pub const UNSUPPORTED_OPTION: ErrorCode = ErrorCode(0x0A);
    /// `Configure` names a joint count other than the device's (protocol
    /// 2). Detail: the device's joint count.
    pub const JOINT_COUNT_MISMATCH: ErrorCode = ErrorCode(0x0B);
}

/// The device's state (the watchdog state machine of `docs/protocol.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
#[non_exhaustive]
pub enum DeviceState {
    /// No accepted `Configure` yet: safe output, `Arm` refused.
    Unconfigured = 0,
    /// Configured, output safe (after `Configure` or `Disarm`).
    Disarmed = 1,
    /// Output enabled: each `Sample` steps the controller.
    Armed = 2,
    /// The watchdog expired while armed: safe output, latched until `Arm`.
    Tripped = 3,
}

impl DeviceState {
    /// The state of a state byte, `None` for an unknown one.
    pub const fn from_code(code: u8) -> Option<DeviceState> {
        Some(match code {
            0 => DeviceState::Unconfigured,
            1 => DeviceState::Disarmed,
            2 => DeviceState::Armed,
            3 => DeviceState::Tripped,
            _ => return None,
        })
    }
}

bitflags::bitflags! {
    /// The bridge's own flags in a [`Command`] and a [`StatusReport`], beside
    /// the controller's [`Status`]. Unknown bits are kept.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub struct LinkFlags: u8 {
        /// The output is the safe state (zero torque): the device is not armed.
        /// The controller was not stepped.
        const DISARMED = 1 << 0;
        /// The safe state was entered by the watchdog (state `Tripped`), latched
        /// until `Arm`.
        const WATCHDOG = 1 << 1;
        /// The device dropped at least one corrupt or oversized frame since its
        /// previous `Command`.
        const RX_DROPPED = 1 << 2;
        /// The host's sequence numbers had a gap (a lost or reordered frame)
        /// since the device's previous `Command`.
        const SEQ_GAP = 1 << 3;
        // Bits of a later version are kept, not dropped.
        const _ = !0;
    }
}

impl LinkFlags {
    /// No flag set.
    pub const NONE: LinkFlags = LinkFlags::empty();
}

/// How many received frames were dropped, by reason (see
/// [`FrameError`]). Each counter saturates at `u32::MAX`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct DropCounts {
    /// Invalid COBS encoding.
    pub bad_cobs: u32,
    /// CRC mismatch.
    pub bad_crc: u32,
    /// Protocol version other than [`crate::PROTOCOL_VERSION`].
    pub bad_version: u32,
    /// Unknown message type.
    pub unknown_type: u32,
    /// Payload or body length wrong for the type.
    pub bad_length: u32,
    /// A field value outside its code set.
    pub bad_field: u32,
    /// More than the receiver's maximum encoded length
    /// ([`crate::max_encoded_len`] of its joint count) before a delimiter.
    pub oversized: u32,
    /// A `Sample` or `Command` whose joint count is not the receiver's.
    pub bad_joints: u32,
}

impl DropCounts {
    /// No frame dropped.
    pub const ZERO: DropCounts = DropCounts {
        bad_cobs: 0,
        bad_crc: 0,
        bad_version: 0,
        unknown_type: 0,
        bad_length: 0,
        bad_field: 0,
        oversized: 0,
        bad_joints: 0,
    };

    /// Counts one dropped frame.
    pub fn count(&mut self, error: FrameError) {
        let c = match error {
            FrameError::BadCobs => &mut self.bad_cobs,
            FrameError::BadCrc => &mut self.bad_crc,
            FrameError::BadVersion => &mut self.bad_version,
            FrameError::UnknownType => &mut self.unknown_type,
            FrameError::BadLength => &mut self.bad_length,
            FrameError::BadField => &mut self.bad_field,
            FrameError::Oversized => &mut self.oversized,
            FrameError::JointCount => &mut self.bad_joints,
        };
        *c = c.saturating_add(1);
    }

    /// All dropped frames (saturating).
    pub fn total(&self) -> u32 {
        [
            self.bad_cobs,
            self.bad_crc,
            self.bad_version,
            self.unknown_type,
            self.bad_length,
            self.bad_field,
            self.oversized,
            self.bad_joints,
        ]
        .iter()
        .fold(0u32, |acc, &c| acc.saturating_add(c))
    }
}

bitflags::bitflags! {
    /// The optional extensions a host asks for in [`Configure`] (its 8th body
    /// byte; a `Configure` without options is the 7-byte body of protocol 1.0).
    /// Each bit is one extension in one format version; a device refuses bits
    /// it does not know ([`ErrorCode::UNSUPPORTED_OPTION`]). Unknown bits are
    /// kept (`from_bits_retain`), so that a device can refuse them.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub struct Options: u8 {
        /// Telemetry, format 1: every [`Command`] carries a [`Telemetry`]
        /// block (the observer's estimate and the two adaptive gains).
        const TELEMETRY = 1 << 0;
        // Bits of a later version are kept, not dropped.
        const _ = !0;
    }
}

impl Options {
    /// No extension: the plain protocol.
    pub const NONE: Options = Options::empty();
}
