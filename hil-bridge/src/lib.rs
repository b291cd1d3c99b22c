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
//! # Layout
//!
//! - [`message`]: the messages ([`Message`]: `Configure`, `Sample`, `Arm`,
//!   `Disarm`, `Ping` from the host; `Command`, `Status`, `Error` from the
//!   device) and their fields.
//! - [`frame`]: the frame around a message: header (version, type,
//!   sequence number), CRC-32/ISO-HDLC ([`crc`] crate), COBS with a 0x00
//!   delimiter ([`cobs`] crate); [`Frame::encode`], [`Frame::decode`] and
//!   [`MAX_FRAME_LEN`].
//! - [`accumulator`]: the receive side, an [`Accumulator`] that takes bytes
//!   in any chunking, yields whole frames, drops and counts corrupt or
//!   oversized ones, and resynchronises at the next delimiter.
//! - [`device`]: the controller side, a [`Device`] loop that steps a
//!   `Controller<f32, 2>` on each `Sample` and answers with a `Command`,
//!   with a watchdog on its own [`TickSource`] that latches zero torque
//!   until the host's next `Arm`.
//! - [`host`] (feature `std`): the host half, a [`host::Transport`] trait,
//!   an in-memory pipe with fault injection, a synchronous
//!   [`host::Loopback`] device, and [`host::BridgeController`], a
//!   `Controller<f64, 2>` that steps the device over the link.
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
//! let mut wire = [0u8; MAX_FRAME_LEN];
//! let n = Frame::new(7, Message::Ping).encode(&mut wire).expect("MAX_FRAME_LEN holds any frame");
//! assert_eq!(&wire[..n], &[0x04, 0x01, 0x05, 0x07, 0x01, 0x01, 0x05, 0xCF, 0xC5, 0xA9, 0x2F, 0x00]);
//!
//! let mut rx = Accumulator::new();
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
    crc32, BufferTooSmall, Frame, FrameError, CRC_ALGORITHM, CRC_LEN, HEADER_LEN, MAX_BODY_LEN,
    MAX_ENCODED_LEN, MAX_FRAME_LEN, MAX_PAYLOAD_LEN, PROTOCOL_VERSION,
};
pub use message::{
    Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, LinkFlags,
    Message, MessageType, Options, Sample, StatusReport, Telemetry,
};
