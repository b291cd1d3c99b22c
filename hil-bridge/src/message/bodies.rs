//! The bodies of the messages: one struct per message type with fields,
//! generic over the joint count `N` where they carry per-joint data
//! ([`Sample`], [`Command`], [`Telemetry`]); `N = 2` by default.

use controller_core::{Status, StepInput};
use nalgebra::SVector;

use super::{ControllerId, DeviceState, DropCounts, ErrorCode, LinkFlags, MessageType, Options};

/// Host to device: which controller with which parameters at which sample
/// time for how many joints, and which extensions. Accepted only when not
/// armed; it resets the controller and leaves the device `Disarmed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configure {
    /// The controller (a [`ControllerId`] of the registry).
    pub controller: ControllerId,
    /// The parameter set id (0: the run id's parameters of
    /// `scenarios/paper.toml`).
    pub param_set: u16,
    /// Sample time `Ts` in microseconds, 1 ..= 4 294 967 295 (resolution
    /// 1 us); 0 is refused. Sets the watchdog timeout.
    pub sample_time_us: u32,
    /// The joint count `N` the host's `Sample` frames carry, 1 ..=
    /// [`MAX_JOINTS`](crate::MAX_JOINTS); a device of another joint count
    /// refuses it ([`ErrorCode::JOINT_COUNT_MISMATCH`]).
    pub joints: u8,
    /// The extensions asked for: [`Options::NONE`] sends the 8-byte body,
    /// any other value a 9th byte with the bits.
    pub options: Options,
}

impl Configure {
    /// Body length on the wire without options: joints, controller,
    /// param_set, sample_time_us.
    pub const BODY_LEN: usize = 1 + 1 + 2 + 4;
}

/// Host to device: one sample `t_k` (the header's sequence number numbers
/// it): the measurement and the reference of [`StepInput`] for `N` joints.
/// Every field is an `f32` carried bit for bit (non-finite values included:
/// the controller answers them with zero torque and a fault flag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize = 2> {
    /// Sample time `t_k` (s).
    pub t: f32,
    /// Measured joint positions `q` (rad).
    pub q: [f32; N],
    /// Measured joint velocities `q'` (rad/s).
    pub dq: [f32; N],
    /// Reference positions `qd` (rad).
    pub qd: [f32; N],
    /// Reference velocities `qd'` (rad/s).
    pub dqd: [f32; N],
    /// Reference accelerations `qd''` (rad/s^2).
    pub ddqd: [f32; N],
}

impl<const N: usize> Sample<N> {
    /// Body length on the wire: the joint count (1 byte), `t`, then five
    /// vectors of `N` f32: `5 + 20 N` (45 for N = 2, 125 for N = 6).
    pub const BODY_LEN: usize = MessageType::Sample.body_len(N);
}

impl<const N: usize> From<&StepInput<f32, N>> for Sample<N> {
    fn from(x: &StepInput<f32, N>) -> Self {
        Self {
            t: x.t,
            q: x.q.into(),
            dq: x.dq.into(),
            qd: x.qd.into(),
            dqd: x.dqd.into(),
            ddqd: x.ddqd.into(),
        }
    }
}

impl<const N: usize> From<&Sample<N>> for StepInput<f32, N> {
    fn from(s: &Sample<N>) -> Self {
        Self {
            t: s.t,
            q: SVector::from(s.q),
            dq: SVector::from(s.dq),
            qd: SVector::from(s.qd),
            dqd: SVector::from(s.dqd),
            ddqd: SVector::from(s.ddqd),
            // The frame has no measured torque (the protocol predates it).
            tau_applied: None,
        }
    }
}

/// Device to host: the answer to one [`Sample`], the torque to hold until
/// the next one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<const N: usize = 2> {
    /// The sequence number of the `Sample` this answers (echoed).
    pub sample_seq: u32,
    /// Commanded joint torque (N m); zero in the safe state.
    pub torque: [f32; N],
    /// Sliding variable `s` of the step; zero in the safe state.
    pub s: [f32; N],
    /// CPU cycles the controller step took, 0 when the target does not
    /// measure them or the controller was not stepped. Wraps with the
    /// target's 32-bit cycle counter, which cannot be longer than one wrap.
    pub step_cycles: u32,
    /// The controller's status flags of the step ([`Status`]).
    pub status: Status,
    /// The bridge's flags ([`LinkFlags`]).
    pub flags: LinkFlags,
    /// The step's diagnostics, when the host asked for them
    /// ([`Options::TELEMETRY`]): then every `Command` carries them (zeros
    /// in the safe state), else none does.
    pub telemetry: Option<Telemetry<N>>,
}

impl<const N: usize> Command<N> {
    /// Body length on the wire without telemetry: the joint count (1
    /// byte), `sample_seq`, two vectors of `N` f32, `step_cycles`, status,
    /// flags: `11 + 8 N` (27 for N = 2, 59 for N = 6).
    pub const BODY_LEN: usize = MessageType::Command.body_len(N);
}

/// The controller's diagnostics of a step that the log of SPEC section 7
/// needs beyond the torque and `s`: appended to a [`Command`] when the host
/// asked for [`Options::TELEMETRY`] (format 1, `12 N` bytes). Zero where
/// the controller has no such quantity, and in the safe state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry<const N: usize = 2> {
    /// The disturbance estimate `tau_hat` (N m).
    pub tau_hat: [f32; N],
    /// The first adaptive gain used at the step (OFASTSMC `K1`, AGITSMC
    /// `K_hat`).
    pub k1: [f32; N],
    /// The second adaptive gain (OFASTSMC `K2`; 0 for AGITSMC).
    pub k2: [f32; N],
}

impl<const N: usize> Telemetry<N> {
    /// Body length of the block: three vectors of `N` f32, `12 N` (24 for
    /// N = 2, 72 for N = 6).
    pub const BODY_LEN: usize = 3 * 4 * N;

    /// All zero: the safe state's block.
    pub const ZERO: Telemetry<N> = Telemetry {
        tau_hat: [0.0; N],
        k1: [0.0; N],
        k2: [0.0; N],
    };
}

impl<const N: usize> Default for Telemetry<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// Device to host: the device's state and counters, the answer to
/// `Configure`, `Arm`, `Disarm` and `Ping`, and the periodic heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StatusReport {
    /// The device's state.
    pub state: DeviceState,
    /// The bridge's flags as they stand (sticky flags are not cleared by a
    /// report).
    pub flags: LinkFlags,
    /// Sequence number of the last `Sample` received (0 before any).
    pub last_sample_seq: u32,
    /// Valid frames received (saturating).
    pub frames_ok: u32,
    /// Gaps seen in the host's sequence numbers (saturating).
    pub seq_gaps: u32,
    /// Times the watchdog expired (saturating).
    pub watchdog_trips: u32,
    /// Frames the device dropped, by reason.
    pub dropped: DropCounts,
}

impl StatusReport {
    /// Body length on the wire: state, flags, four counters, eight drop
    /// counts.
    pub const BODY_LEN: usize = 1 + 1 + 4 * 4 + 8 * 4;
}

/// Device to host: a refused request or a watchdog timeout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ErrorReport {
    /// What happened.
    pub code: ErrorCode,
    /// The sequence number of the host frame it concerns (for a watchdog
    /// timeout: of the last valid `Sample`, 0 before any).
    pub ref_seq: u32,
    /// A code-specific detail (see [`ErrorCode`]).
    pub detail: u32,
}

impl ErrorReport {
    /// Body length on the wire.
    pub const BODY_LEN: usize = 1 + 4 + 4;
}
