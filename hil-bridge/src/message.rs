//! The messages of the protocol, their fields, and the encoding of their
//! bodies (the bytes after the header; `docs/protocol.md` has the tables).
//!
//! Every multi-byte field is little-endian. Physical quantities are IEEE 754
//! binary32 (`f32`) carried bit for bit: the controller runs in `f32`, so the
//! wire adds no rounding of its own (see `docs/protocol.md`, "Field
//! encoding").
//!
//! The messages with per-joint data ([`Sample`], [`Command`] and its
//! [`Telemetry`]) are generic over the joint count `N` (default 2, the
//! paper's arm), and their bodies start with `N` as one byte: a receiver
//! drops a frame of another joint count as [`FrameError::JointCount`]
//! before it reads any other byte of the body, so it never reinterprets
//! one arm's vectors as another's (`docs/protocol.md`, section 6.9).
//!
//! - [`bodies`]: the structs of the message bodies;
//! - [`registry`]: the code sets (controller ids, error codes, flags,
//!   extensions, device states, drop counters);
//! - `codec`: the byte layout of every body (crate-private).

pub mod bodies;
mod codec;
pub mod registry;

pub use bodies::{Command, Configure, ErrorReport, Sample, StatusReport, Telemetry};
pub(crate) use codec::Writer;
pub use registry::{ControllerId, DeviceState, DropCounts, ErrorCode, LinkFlags, Options};

/// The most joints a frame may carry: 8 (a 6-DOF arm, a 7-DOF redundant
/// arm, one spare). The bound keeps every payload (at most
/// `max_payload_len(8)` = 181 bytes = 1448 bits) within the lengths for
/// which CRC-32/ISO-HDLC detects every error of up to 4 bits (Hamming
/// distance 5 up to 2974 data bits) and within one COBS block (254 bytes),
/// and sizes the crate's internal buffers. A `Frame<N>` with `N` of 0 or
/// above this fails to compile.
pub const MAX_JOINTS: usize = 8;

/// The joint-count byte of `N` joints; a compile-time error (where a
/// `Message<N>` is encoded or decoded) unless `1 <= n <= MAX_JOINTS`.
pub(crate) const fn joint_byte(n: usize) -> u8 {
    assert!(
        n >= 1 && n <= MAX_JOINTS,
        "the joint count must be 1..=MAX_JOINTS"
    );
    // In range: at most 8.
    n as u8
}

/// Why a received frame was dropped (here, below [`crate::frame`], since
/// decoding a message body fails with it too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FrameError {
    /// Not a valid COBS encoding (a code byte points past the frame end, a
    /// 0x00 inside, or empty).
    BadCobs,
    /// The CRC does not match the header and body.
    BadCrc,
    /// The version byte is not [`PROTOCOL_VERSION`](crate::frame::PROTOCOL_VERSION).
    BadVersion,
    /// The type byte is not a [`MessageType`].
    UnknownType,
    /// The payload is shorter than header + CRC, or the body length is not
    /// the type's.
    BadLength,
    /// A field holds a value outside its code set (a `Status` report's
    /// state byte).
    BadField,
    /// More than the receiver's [`max_encoded_len`](crate::frame::max_encoded_len)
    /// bytes before the delimiter.
    Oversized,
    /// A `Sample` or `Command` whose joint-count byte is not the
    /// receiver's `N`: checked before the body length, so the frame of an
    /// arm with other joints is never read as this arm's.
    JointCount,
}

impl core::fmt::Display for FrameError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            FrameError::BadCobs => "invalid COBS encoding",
            FrameError::BadCrc => "CRC mismatch",
            FrameError::BadVersion => "unsupported protocol version",
            FrameError::UnknownType => "unknown message type",
            FrameError::BadLength => "wrong length for the message type",
            FrameError::BadField => "field value outside its code set",
            FrameError::Oversized => "frame longer than the maximum encoded length",
            FrameError::JointCount => "joint count other than the receiver's",
        })
    }
}

impl core::error::Error for FrameError {}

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

    /// `true` for the types whose body carries per-joint data and starts
    /// with the joint count: `Sample` and `Command`.
    pub const fn carries_joints(self) -> bool {
        matches!(self, MessageType::Sample | MessageType::Command)
    }

    /// The length of this type's plain body (bytes after the header,
    /// before the CRC) for `joints` joints. A frame with a body length
    /// other than this and [`MessageType::extended_body_len`] is dropped.
    pub const fn body_len(self, joints: usize) -> usize {
        match self {
            MessageType::Configure => Configure::BODY_LEN,
            MessageType::Sample => 1 + 4 + 5 * 4 * joints,
            MessageType::Arm | MessageType::Disarm | MessageType::Ping => 0,
            MessageType::Command => 1 + 4 + 2 * 4 * joints + 4 + 1 + 1,
            MessageType::Status => StatusReport::BODY_LEN,
            MessageType::Error => ErrorReport::BODY_LEN,
        }
    }

    /// The length of this type's body with its negotiated extension, for
    /// the types that have one: a [`Configure`] with [`Options`] (9 bytes),
    /// a [`Command`] with [`Telemetry`] (`11 + 20 joints`: 51 for 2 joints,
    /// 131 for 6).
    pub const fn extended_body_len(self, joints: usize) -> Option<usize> {
        match self {
            MessageType::Configure => Some(Configure::BODY_LEN + 1),
            MessageType::Command => Some(self.body_len(joints) + 3 * 4 * joints),
            _ => None,
        }
    }

    /// The longest body of any message type for `joints` joints: the
    /// longer of a [`Command`] with [`Telemetry`] (`11 + 20 joints`) and a
    /// [`StatusReport`] (50): 51 bytes for 2 joints, 131 for 6.
    pub const fn max_body_len(joints: usize) -> usize {
        let mut max = 0;
        let mut rest: &[MessageType] = &Self::ALL;
        while let [kind, tail @ ..] = rest {
            let len = match kind.extended_body_len(joints) {
                Some(n) if n > kind.body_len(joints) => n,
                _ => kind.body_len(joints),
            };
            if len > max {
                max = len;
            }
            rest = tail;
        }
        max
    }
}

/// One message of the protocol.
///
/// `N` is the joint count of [`Sample`] and [`Command`] (default 2); the
/// other messages are the same for every `N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message<const N: usize = 2> {
    /// Host to device, see [`Configure`].
    Configure(Configure),
    /// Host to device, see [`Sample`].
    Sample(Sample<N>),
    /// Host to device: reset the controller and enable the output (the only
    /// way out of the safe state). A no-op when already armed.
    Arm,
    /// Host to device: enter the safe state (zero torque).
    Disarm,
    /// Host to device: ask for a [`StatusReport`].
    Ping,
    /// Device to host, see [`Command`].
    Command(Command<N>),
    /// Device to host, see [`StatusReport`].
    Status(StatusReport),
    /// Device to host, see [`ErrorReport`].
    Error(ErrorReport),
}

impl<const N: usize> Message<N> {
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
            Message::Configure(c) if !c.options.is_empty() => Configure::BODY_LEN + 1,
            Message::Command(c) if c.telemetry.is_some() => {
                Command::<N>::BODY_LEN + Telemetry::<N>::BODY_LEN
            }
            m => m.kind().body_len(N),
        }
    }
}
