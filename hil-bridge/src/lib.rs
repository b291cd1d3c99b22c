//! The controller over a framed serial protocol: the same
//! [`controller_core::Controller`] that the simulator steps directly, stepped
//! through a byte stream, for hardware-in-the-loop runs.
//!
//! `docs/protocol.md` is the specification (byte layouts, CRC, framing,
//! versioning, the watchdog state machine, example frames); this crate is
//! its implementation. It is `no_std` and allocation-free without its `std`
//! feature (on by default; off it builds for `thumbv7em-none-eabihf`), and
//! sans-I/O: every function works on caller-owned buffers.
//!
//! # Joint count
//!
//! Everything that carries per-joint data is generic over the joint count
//! `N` (1 to [`MAX_JOINTS`]; default 2, the paper's arm, so that
//! `Frame`, `Sample`, `Device<C, K>` written without it are the 2-joint
//! ones): [`Sample<N>`](Sample), [`Command<N>`](Command),
//! [`Message<N>`](Message), [`Frame<N>`](Frame),
//! [`Accumulator<N>`](Accumulator), [`Device<C, K, N>`](Device) over a
//! `Controller<f32, N>`, and the hosts. The frames carry `N`
//! (`docs/protocol.md` section 6.9, protocol version 2): a receiver drops a
//! frame of another joint count as [`FrameError::JointCount`]. Where the
//! compiler cannot infer `N` (a `Frame::new(seq, Message::Ping)` alone),
//! name it: `Frame::<6>::new(..)`. The longest frame is the `const fn`
//! [`max_frame_len`] of `N` (63 bytes for 2 joints, 143 for 6).
//!
//! # Layout
//!
//! - [`message`]: the messages ([`Message`]: `Configure`, `Sample`, `Arm`,
//!   `Disarm`, `Ping` from the host; `Command`, `Status`, `Error` from the
//!   device) and their fields.
//! - [`frame`]: the frame around a message: header (version, type,
//!   sequence number), CRC-32/ISO-HDLC ([`crc`] crate), COBS with a 0x00
//!   delimiter ([`cobs`] crate); [`Frame::encode`], [`Frame::decode`] and
//!   [`max_frame_len`].
//! - [`accumulator`]: the receive side, an [`Accumulator`] that takes bytes
//!   in any chunking, yields whole frames, drops and counts corrupt or
//!   oversized ones, and resynchronises at the next delimiter.
//! - [`device`]: the controller side, a [`Device`] loop that steps a
//!   `Controller<f32, N>` on each `Sample` and answers with a `Command`,
//!   with a watchdog on its own [`TickSource`] that latches zero torque
//!   until the host's next `Arm`.
//! - [`host`] (feature `std`): the host half, a [`host::Transport`] trait,
//!   an in-memory pipe with fault injection, a synchronous
//!   [`host::Loopback`] device, and [`host::BridgeController`], a
//!   `Controller<f64, N>` that steps the device over the link.
//!
//! # Features
//!
//! - `std` (default): host-side conveniences that allocate,
//!   [`Frame::to_vec`] and [`Accumulator::feed_all`], and the [`host`]
//!   module. Without it the crate
//!   is `no_std` and never allocates.
//!
//! # Example
//!
//! ```
//! use hil_bridge::{Accumulator, Frame, Message, MAX_FRAME_LEN};
//!
//! // A frame of the 2-joint protocol (MAX_FRAME_LEN = max_frame_len(2)).
//! let mut wire = [0u8; MAX_FRAME_LEN];
//! let n = Frame::<2>::new(7, Message::Ping).encode(&mut wire).expect("MAX_FRAME_LEN holds any frame");
//! assert_eq!(&wire[..n], &[0x04, 0x02, 0x05, 0x07, 0x01, 0x01, 0x05, 0x61, 0xB7, 0x3D, 0xA9, 0x00]);
//!
//! let mut rx: Accumulator = Accumulator::new();
//! // Any chunking: here one byte at a time.
//! let frames: Vec<Frame> = wire[..n].chunks(1).flat_map(|c| rx.frames(c).collect::<Vec<_>>()).collect();
//! assert_eq!(frames, [Frame::new(7, Message::Ping)]);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

pub mod accumulator;
pub mod device;
pub mod frame;
#[cfg(feature = "std")]
pub mod host;
pub mod message;

pub use accumulator::{Accumulator, Feed, Frames, RxStats};
pub use device::{Device, DeviceConfig, Received, TickSource};
pub use frame::{
    crc32, max_body_len, max_encoded_len, max_frame_len, max_payload_len, BufferTooSmall, Frame,
    FrameError, CRC_ALGORITHM, CRC_LEN, HEADER_LEN, MAX_BODY_LEN, MAX_ENCODED_LEN, MAX_FRAME_LEN,
    MAX_JOINTS, MAX_PAYLOAD_LEN, MAX_RECEIVED_LEN, PROTOCOL_VERSION,
};
pub use message::{
    Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, LinkFlags,
    Message, MessageType, Options, Sample, StatusReport, Telemetry,
};
