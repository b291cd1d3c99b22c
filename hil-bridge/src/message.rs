//! The messages of the protocol, their fields, and the encoding of their
//! bodies (the bytes after the header; `docs/protocol.md` has the tables).
//!
//! Every multi-byte field is little-endian. Physical quantities are IEEE 754
//! binary32 (`f32`) carried bit for bit: the controller runs in `f32`, so the
//! wire adds no rounding of its own (see `docs/protocol.md`, "Field
//! encoding").

use controller_core::{Status, StepInput};
use nalgebra::Vector2;

use crate::frame::FrameError;

/// Which message a frame carries: the second header byte. Host-to-device
/// types have the high bit clear, device-to-host types have it set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
#[non_exhaustive]
pub enum MessageType {
    /// Host to device: select the controller, parameter set and sample time.
    Configure = 0x01,
    /// Host to device: one sample of measurement and reference.
    Sample = 0x02,
    /// Host to device: leave the safe state (reset the controller, enable
    /// the output).
    Arm = 0x03,
    /// Host to device: enter the safe state.
    Disarm = 0x04,
    /// Host to device: ask for a [`StatusReport`].
    Ping = 0x05,
    /// Device to host: the answer to a [`Sample`].
    Command = 0x81,
    /// Device to host: state and counters (answer or heartbeat).
    Status = 0x82,
    /// Device to host: a refused request or a watchdog timeout.
    Error = 0x83,
}

impl MessageType {
    /// Every message type, in code order.
    pub const ALL: [MessageType; 8] = [
        MessageType::Configure,
        MessageType::Sample,
        MessageType::Arm,
        MessageType::Disarm,
        MessageType::Ping,
        MessageType::Command,
        MessageType::Status,
        MessageType::Error,
    ];

    /// The type byte on the wire.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The type of a type byte, `None` for an unknown one.
    pub const fn from_code(code: u8) -> Option<MessageType> {
        Some(match code {
            0x01 => MessageType::Configure,
            0x02 => MessageType::Sample,
            0x03 => MessageType::Arm,
            0x04 => MessageType::Disarm,
            0x05 => MessageType::Ping,
            0x81 => MessageType::Command,
            0x82 => MessageType::Status,
            0x83 => MessageType::Error,
            _ => return None,
        })
    }

    /// `true` for the messages a host sends to the device.
    pub const fn is_host_to_device(self) -> bool {
        self.code() & 0x80 == 0
    }

    /// The length of this type's plain body (bytes after the header,
    /// before the CRC). A frame with a body length other than this and
    /// [`MessageType::extended_body_len`] is dropped.
    pub const fn body_len(self) -> usize {
        match self {
            MessageType::Configure => Configure::BODY_LEN,
            MessageType::Sample => Sample::BODY_LEN,
            MessageType::Arm | MessageType::Disarm | MessageType::Ping => 0,
            MessageType::Command => Command::BODY_LEN,
            MessageType::Status => StatusReport::BODY_LEN,
            MessageType::Error => ErrorReport::BODY_LEN,
        }
    }

    /// The length of this type's body with its negotiated extension, for
    /// the types that have one: a [`Configure`] with [`Options`] (8 bytes),
    /// a [`Command`] with [`Telemetry`] (50 bytes).
    pub const fn extended_body_len(self) -> Option<usize> {
        match self {
            MessageType::Configure => Some(Configure::BODY_LEN + 1),
            MessageType::Command => Some(Command::BODY_LEN + Telemetry::BODY_LEN),
            _ => None,
        }
    }

    /// The longest body of any message type (50 bytes, a [`Command`] with
    /// [`Telemetry`]).
    pub const fn max_body_len() -> usize {
        let mut max = 0;
        let mut rest: &[MessageType] = &Self::ALL;
        while let [kind, tail @ ..] = rest {
            let len = match kind.extended_body_len() {
                Some(n) if n > kind.body_len() => n,
                _ => kind.body_len(),
            };
            if len > max {
                max = len;
            }
            rest = tail;
        }
        max
    }
}

/// Which controller a [`Configure`] selects: a registry of ids (the run ids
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
}

/// Why the device refused a request, or what went wrong: the code of an
/// [`ErrorReport`]. A registry; unknown codes travel unchanged and a host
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

/// The bridge's own flags in a [`Command`] and a [`StatusReport`], beside
/// the controller's [`Status`]. Unknown bits are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct LinkFlags(u8);

impl LinkFlags {
    /// No flag set.
    pub const NONE: LinkFlags = LinkFlags(0);
    /// The output is the safe state (zero torque): the device is not armed.
    /// The controller was not stepped.
    pub const DISARMED: LinkFlags = LinkFlags(1 << 0);
    /// The safe state was entered by the watchdog (state `Tripped`), latched
    /// until `Arm`.
    pub const WATCHDOG: LinkFlags = LinkFlags(1 << 1);
    /// The device dropped at least one corrupt or oversized frame since its
    /// previous `Command`.
    pub const RX_DROPPED: LinkFlags = LinkFlags(1 << 2);
    /// The host's sequence numbers had a gap (a lost or reordered frame)
    /// since the device's previous `Command`.
    pub const SEQ_GAP: LinkFlags = LinkFlags(1 << 3);

    /// The raw bits.
    pub const fn bits(self) -> u8 {
        self.0
    }
    /// Flags from raw bits (unknown bits are kept).
    pub const fn from_bits(bits: u8) -> LinkFlags {
        LinkFlags(bits)
    }
    /// `true` when every flag of `other` is set in `self`.
    pub const fn contains(self, other: LinkFlags) -> bool {
        self.0 & other.0 == other.0
    }
    /// Sets the flags of `other`.
    pub fn insert(&mut self, other: LinkFlags) {
        self.0 |= other.0;
    }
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
    /// More than [`crate::MAX_FRAME_LEN`] bytes before a delimiter.
    pub oversized: u32,
}

impl DropCounts {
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
        ]
        .iter()
        .fold(0u32, |acc, &c| acc.saturating_add(c))
    }
}

/// The optional extensions a host asks for in [`Configure`] (its 8th body
/// byte; a `Configure` without options is the 7-byte body of protocol 1.0).
/// Each bit is one extension in one format version; a device refuses bits
/// it does not know ([`ErrorCode::UNSUPPORTED_OPTION`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Options(u8);

impl Options {
    /// No extension: the plain protocol.
    pub const NONE: Options = Options(0);
    /// Telemetry, format 1: every [`Command`] carries a [`Telemetry`]
    /// block (the observer's estimate and the two adaptive gains).
    pub const TELEMETRY: Options = Options(1 << 0);

    /// The raw bits.
    pub const fn bits(self) -> u8 {
        self.0
    }
    /// Options from raw bits (unknown bits are kept).
    pub const fn from_bits(bits: u8) -> Options {
        Options(bits)
    }
    /// `true` when every option of `other` is set in `self`.
    pub const fn contains(self, other: Options) -> bool {
        self.0 & other.0 == other.0
    }
}

/// Host to device: which controller with which parameters at which sample
/// time, and which extensions. Accepted only when not armed; it resets the
/// controller and leaves the device `Disarmed`.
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
    /// The extensions asked for: [`Options::NONE`] sends the 7-byte body,
    /// any other value an 8th byte with the bits.
    pub options: Options,
}

impl Configure {
    /// Body length on the wire without options.
    pub const BODY_LEN: usize = 1 + 2 + 4;
}

/// Host to device: one sample `t_k` (the header's sequence number numbers
/// it): the measurement and the reference of [`StepInput`] for 2 joints.
/// Every field is an `f32` carried bit for bit (non-finite values included:
/// the controller answers them with zero torque and a fault flag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Sample time `t_k` (s).
    pub t: f32,
    /// Measured joint positions `q` (rad).
    pub q: [f32; 2],
    /// Measured joint velocities `q'` (rad/s).
    pub dq: [f32; 2],
    /// Reference positions `qd` (rad).
    pub qd: [f32; 2],
    /// Reference velocities `qd'` (rad/s).
    pub dqd: [f32; 2],
    /// Reference accelerations `qd''` (rad/s^2).
    pub ddqd: [f32; 2],
}

impl Sample {
    /// Body length on the wire.
    pub const BODY_LEN: usize = 11 * 4;
}

impl From<&StepInput<f32, 2>> for Sample {
    fn from(x: &StepInput<f32, 2>) -> Self {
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

impl From<&Sample> for StepInput<f32, 2> {
    fn from(s: &Sample) -> Self {
        Self {
            t: s.t,
            q: Vector2::from(s.q),
            dq: Vector2::from(s.dq),
            qd: Vector2::from(s.qd),
            dqd: Vector2::from(s.dqd),
            ddqd: Vector2::from(s.ddqd),
        }
    }
}

/// Device to host: the answer to one [`Sample`], the torque to hold until
/// the next one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The sequence number of the `Sample` this answers (echoed).
    pub sample_seq: u32,
    /// Commanded joint torque (N m); zero in the safe state.
    pub torque: [f32; 2],
    /// Sliding variable `s` of the step; zero in the safe state.
    pub s: [f32; 2],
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
    pub telemetry: Option<Telemetry>,
}

impl Command {
    /// Body length on the wire without telemetry.
    pub const BODY_LEN: usize = 4 + 2 * 4 + 2 * 4 + 4 + 1 + 1;
}

/// The controller's diagnostics of a step that the log of SPEC section 7
/// needs beyond the torque and `s`: appended to a [`Command`] when the host
/// asked for [`Options::TELEMETRY`] (format 1, 24 bytes). Zero where the
/// controller has no such quantity, and in the safe state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// The disturbance estimate `tau_hat` (N m).
    pub tau_hat: [f32; 2],
    /// The first adaptive gain used at the step (OFASTSMC `K1`, AGITSMC
    /// `K_hat`).
    pub k1: [f32; 2],
    /// The second adaptive gain (OFASTSMC `K2`; 0 for AGITSMC).
    pub k2: [f32; 2],
}

impl Telemetry {
    /// Body length of the block.
    pub const BODY_LEN: usize = 6 * 4;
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
    /// Body length on the wire.
    pub const BODY_LEN: usize = 1 + 1 + 4 * 4 + 7 * 4;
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

/// One message of the protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    /// Host to device, see [`Configure`].
    Configure(Configure),
    /// Host to device, see [`Sample`].
    Sample(Sample),
    /// Host to device: reset the controller and enable the output (the only
    /// way out of the safe state). A no-op when already armed.
    Arm,
    /// Host to device: enter the safe state (zero torque).
    Disarm,
    /// Host to device: ask for a [`StatusReport`].
    Ping,
    /// Device to host, see [`Command`].
    Command(Command),
    /// Device to host, see [`StatusReport`].
    Status(StatusReport),
    /// Device to host, see [`ErrorReport`].
    Error(ErrorReport),
}

impl Message {
    /// The type of this message.
    pub const fn kind(&self) -> MessageType {
        match self {
            Message::Configure(_) => MessageType::Configure,
            Message::Sample(_) => MessageType::Sample,
            Message::Arm => MessageType::Arm,
            Message::Disarm => MessageType::Disarm,
            Message::Ping => MessageType::Ping,
            Message::Command(_) => MessageType::Command,
            Message::Status(_) => MessageType::Status,
            Message::Error(_) => MessageType::Error,
        }
    }

    /// The length of this message's body on the wire: the type's
    /// [`MessageType::body_len`], or its
    /// [`MessageType::extended_body_len`] for a `Configure` with options or
    /// a `Command` with telemetry.
    pub const fn body_len(&self) -> usize {
        match self {
            Message::Configure(c) if c.options.0 != 0 => Configure::BODY_LEN + 1,
            Message::Command(c) if c.telemetry.is_some() => Command::BODY_LEN + Telemetry::BODY_LEN,
            m => m.kind().body_len(),
        }
    }

    /// Writes the body (exactly [`Message::body_len`] bytes).
    pub(crate) fn write_body(&self, w: &mut Writer<'_>) {
        match self {
            Message::Configure(c) => {
                w.u8(c.controller.0);
                w.u16(c.param_set);
                w.u32(c.sample_time_us);
                if c.options != Options::NONE {
                    w.u8(c.options.bits());
                }
            }
            Message::Sample(s) => {
                w.f32(s.t);
                for v in [s.q, s.dq, s.qd, s.dqd, s.ddqd] {
                    w.f32x2(v);
                }
            }
            Message::Arm | Message::Disarm | Message::Ping => {}
            Message::Command(c) => {
                w.u32(c.sample_seq);
                w.f32x2(c.torque);
                w.f32x2(c.s);
                w.u32(c.step_cycles);
                w.u8(c.status.bits());
                w.u8(c.flags.bits());
                if let Some(t) = &c.telemetry {
                    for v in [t.tau_hat, t.k1, t.k2] {
                        w.f32x2(v);
                    }
                }
            }
            Message::Status(r) => {
                w.u8(r.state as u8);
                w.u8(r.flags.bits());
                for v in [r.last_sample_seq, r.frames_ok, r.seq_gaps, r.watchdog_trips] {
                    w.u32(v);
                }
                let d = &r.dropped;
                for v in [
                    d.bad_cobs,
                    d.bad_crc,
                    d.bad_version,
                    d.unknown_type,
                    d.bad_length,
                    d.bad_field,
                    d.oversized,
                ] {
                    w.u32(v);
                }
            }
            Message::Error(e) => {
                w.u8(e.code.0);
                w.u32(e.ref_seq);
                w.u32(e.detail);
            }
        }
    }

    /// Reads the body of a message of type `kind`: its length must be
    /// `kind.body_len()` or `kind.extended_body_len()`.
    pub(crate) fn read_body(kind: MessageType, body: &[u8]) -> Result<Message, FrameError> {
        let extended = match kind.extended_body_len() {
            Some(n) if n == body.len() => true,
            _ if body.len() == kind.body_len() => false,
            _ => return Err(FrameError::BadLength),
        };
        let mut r = Reader { rest: body };
        let msg = match kind {
            MessageType::Configure => Message::Configure(Configure {
                controller: ControllerId(r.u8()?),
                param_set: r.u16()?,
                sample_time_us: r.u32()?,
                options: if extended {
                    Options::from_bits(r.u8()?)
                } else {
                    Options::NONE
                },
            }),
            MessageType::Sample => Message::Sample(Sample {
                t: r.f32()?,
                q: r.f32x2()?,
                dq: r.f32x2()?,
                qd: r.f32x2()?,
                dqd: r.f32x2()?,
                ddqd: r.f32x2()?,
            }),
            MessageType::Arm => Message::Arm,
            MessageType::Disarm => Message::Disarm,
            MessageType::Ping => Message::Ping,
            MessageType::Command => Message::Command(Command {
                sample_seq: r.u32()?,
                torque: r.f32x2()?,
                s: r.f32x2()?,
                step_cycles: r.u32()?,
                status: Status::from_bits(r.u8()?),
                flags: LinkFlags::from_bits(r.u8()?),
                telemetry: if extended {
                    Some(Telemetry {
                        tau_hat: r.f32x2()?,
                        k1: r.f32x2()?,
                        k2: r.f32x2()?,
                    })
                } else {
                    None
                },
            }),
            MessageType::Status => Message::Status(StatusReport {
                state: DeviceState::from_code(r.u8()?).ok_or(FrameError::BadField)?,
                flags: LinkFlags::from_bits(r.u8()?),
                last_sample_seq: r.u32()?,
                frames_ok: r.u32()?,
                seq_gaps: r.u32()?,
                watchdog_trips: r.u32()?,
                dropped: DropCounts {
                    bad_cobs: r.u32()?,
                    bad_crc: r.u32()?,
                    bad_version: r.u32()?,
                    unknown_type: r.u32()?,
                    bad_length: r.u32()?,
                    bad_field: r.u32()?,
                    oversized: r.u32()?,
                },
            }),
            MessageType::Error => Message::Error(ErrorReport {
                code: ErrorCode(r.u8()?),
                ref_seq: r.u32()?,
                detail: r.u32()?,
            }),
        };
        Ok(msg)
    }
}

/// Sequential little-endian writer into a caller buffer. A write that does
/// not fit is not made, and [`Writer::written`] then falls short: the frame
/// layer sizes its buffer from [`MessageType::max_body_len`], so this cannot
/// happen, and the encoded-length tests check it.
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl<'a> Writer<'a> {
    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        Self { buf, len: 0 }
    }
    fn put<const N: usize>(&mut self, bytes: [u8; N]) {
        let start = self.len;
        if let Some(dst) = self
            .buf
            .get_mut(start..)
            .and_then(|rest| rest.first_chunk_mut::<N>())
        {
            *dst = bytes;
            self.len = start + N;
        }
    }
    pub(crate) fn u8(&mut self, v: u8) {
        self.put([v]);
    }
    pub(crate) fn u16(&mut self, v: u16) {
        self.put(v.to_le_bytes());
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.put(v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.put(v.to_le_bytes());
    }
    fn f32x2(&mut self, v: [f32; 2]) {
        for x in v {
            self.f32(x);
        }
    }
    /// The bytes written so far.
    pub(crate) fn written(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or_default()
    }
}

/// Sequential little-endian reader; each read is `Err(BadLength)` past the
/// end (which [`Message::read_body`]'s length check rules out).
struct Reader<'a> {
    rest: &'a [u8],
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], FrameError> {
        let (head, tail) = self
            .rest
            .split_first_chunk::<N>()
            .ok_or(FrameError::BadLength)?;
        self.rest = tail;
        Ok(*head)
    }
    fn u8(&mut self) -> Result<u8, FrameError> {
        self.take::<1>().map(|[b]| b)
    }
    fn u16(&mut self) -> Result<u16, FrameError> {
        self.take().map(u16::from_le_bytes)
    }
    fn u32(&mut self) -> Result<u32, FrameError> {
        self.take().map(u32::from_le_bytes)
    }
    fn f32(&mut self) -> Result<f32, FrameError> {
        self.take().map(f32::from_le_bytes)
    }
    fn f32x2(&mut self) -> Result<[f32; 2], FrameError> {
        Ok([self.f32()?, self.f32()?])
    }
}
