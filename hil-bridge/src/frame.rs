//! Framing: header, CRC-32 and COBS around a [`Message`].
//!
//! On the wire a frame is
//!
//! ```text
//! COBS( version:u8 | type:u8 | seq:u32le | body | crc32:u32le ) | 0x00
//! ```
//!
//! where the CRC covers every byte before it (header and body), and COBS
//! (Consistent Overhead Byte Stuffing, via the [`cobs`] crate) removes every
//! 0x00 so that 0x00 delimits frames. The "payload" is everything inside the
//! COBS encoding: header, body and CRC.

use crc::{Algorithm, Crc, CRC_32_ISO_HDLC};

pub use crate::message::{FrameError, MAX_JOINTS};
use crate::message::{Message, MessageType, Writer};

/// The protocol version this crate speaks, the first header byte. A frame
/// of any other version is dropped ([`FrameError::BadVersion`]). Version 2
/// added the joint count to `Configure`, `Sample` and `Command`
/// (`docs/protocol.md` section 9).
pub const PROTOCOL_VERSION: u8 = 2;

/// Header length: version (1), message type (1), sequence number (4).
pub const HEADER_LEN: usize = 1 + 1 + 4;

/// CRC length: a CRC-32, little-endian.
pub const CRC_LEN: usize = 4;

/// The longest body of any message for `joints` joints
/// ([`MessageType::max_body_len`]): `max(11 + 20 joints, 50)`, the longer
/// of a `Command` with telemetry and a `Status`; 51 bytes for 2 joints,
/// 131 for 6.
pub const fn max_body_len(joints: usize) -> usize {
    MessageType::max_body_len(joints)
}

/// The longest payload for `joints` joints: header (6) + longest body +
/// CRC (4): 61 bytes for 2 joints, 141 for 6.
pub const fn max_payload_len(joints: usize) -> usize {
    HEADER_LEN + max_body_len(joints) + CRC_LEN
}

/// The longest COBS encoding of a payload for `joints` joints, without the
/// delimiter: COBS adds one code byte per started block of 254 payload
/// bytes ([`cobs::max_encoding_length`]): 62 bytes for 2 joints, 142 for
/// 6. For a payload shorter than 254 bytes (every payload up to
/// [`MAX_JOINTS`]) the overhead is exactly one byte whatever the content.
/// A sender of `joints` joints never sends a longer frame (a receiver
/// takes up to [`MAX_RECEIVED_LEN`], the bound of every joint count).
pub const fn max_encoded_len(joints: usize) -> usize {
    cobs::max_encoding_length(max_payload_len(joints))
}

/// The longest frame on the wire for `joints` joints, delimiter included:
/// `max_encoded_len(joints) + 1`, 63 bytes for 2 joints, 143 for 6. A
/// buffer of this size holds any frame of that joint count.
///
/// Derivation for `N` joints: payload = header (6) + longest body (`11 +
/// 20 N`, a `Command` with telemetry, or 50, a `Status`, whichever is
/// longer) + CRC (4); COBS overhead `ceil(payload / 254)` = 1 byte; the
/// 0x00 delimiter 1 byte. For N = 2: 6 + 51 + 4 + 1 + 1 = 63; for N = 6:
/// 6 + 131 + 4 + 1 + 1 = 143.
pub const fn max_frame_len(joints: usize) -> usize {
    max_encoded_len(joints) + 1
}

/// The longest body for the default 2 joints: 51 bytes.
pub const MAX_BODY_LEN: usize = max_body_len(2);

/// The longest payload for the default 2 joints: 61 bytes.
pub const MAX_PAYLOAD_LEN: usize = max_payload_len(2);

/// The longest COBS encoding for the default 2 joints: 62 bytes.
pub const MAX_ENCODED_LEN: usize = max_encoded_len(2);

/// The longest frame on the wire for the default 2 joints: 63 bytes
/// ([`max_frame_len`] of 2; [`Frame::MAX_LEN`] for any `N`).
pub const MAX_FRAME_LEN: usize = max_frame_len(2);

/// The longest encoded frame a receiver takes before the delimiter,
/// whatever its own joint count: [`max_encoded_len`] of [`MAX_JOINTS`], 182
/// bytes. A frame of any joint count the protocol allows so reaches the
/// joint-count check and is dropped as [`FrameError::JointCount`] when it
/// is not the receiver's; only a longer one is [`FrameError::Oversized`].
pub const MAX_RECEIVED_LEN: usize = max_encoded_len(MAX_JOINTS);

/// The longest payload of any joint count up to [`MAX_JOINTS`]: the size
/// of the encoder's and decoder's scratch buffers (181 bytes).
const SCRATCH_LEN: usize = max_payload_len(MAX_JOINTS);

/// The CRC's parameters: CRC-32/ISO-HDLC (the CRC of zlib, Ethernet, PNG):
/// width 32, poly 0x04C11DB7, init 0xFFFFFFFF, refin true, refout true,
/// xorout 0xFFFFFFFF, check (CRC of ASCII "123456789") 0xCBF43926.
pub const CRC_ALGORITHM: &Algorithm<u32> = &CRC_32_ISO_HDLC;

/// The table-driven CRC engine (one 1 KiB table, in flash on a target).
static CRC: Crc<u32> = Crc::<u32>::new(CRC_ALGORITHM);

/// The CRC ([`CRC_ALGORITHM`]) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    CRC.checksum(bytes)
}

/// COBS-decodes `encoded` (one frame's bytes, without the delimiter) into
/// `out` and returns the decoded length; `None` for a malformed encoding (a
/// 0x00 inside, a block longer than what is left) or an `out` too short.
///
/// Each block is a code byte `c` (1-255) and `c - 1` data bytes, followed
/// by a 0x00 in the decoded data unless `c` is 255 or the block is the
/// last: the same decoding as the `cobs` crate's (the property tests of
/// `tests/accumulator.rs` check it against `cobs::decode`). Written here
/// because neither of that crate's decoders fits the firmware: the
/// in-place one keeps two bounds checks the optimiser cannot remove (a
/// panic path in the control loop, see `firmware/README.md`, "No panic
/// path"), and the streaming one, fed byte by byte, doubled the codec's
/// cost (`docs/performance.md`). This one has no panic path: every access
/// is `get`, and the copy is a zip.
fn cobs_decode(encoded: &[u8], out: &mut [u8]) -> Option<usize> {
    let mut rest = encoded;
    let mut n = 0usize;
    while let Some((&code, tail)) = rest.split_first() {
        let run = usize::from(code).checked_sub(1)?;
        let (block, after) = (tail.get(..run)?, tail.get(run..)?);
        let dest = out.get_mut(n..n.checked_add(run)?)?;
        for (d, &b) in dest.iter_mut().zip(block) {
            if b == 0 {
                return None;
            }
            *d = b;
        }
        n += run;
        rest = after;
        if code != 0xFF && !rest.is_empty() {
            *out.get_mut(n)? = 0;
            n += 1;
        }
    }
    Some(n)
}

/// The output buffer cannot hold the encoded frame ([`MAX_FRAME_LEN`]
/// bytes always suffice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BufferTooSmall;

impl core::fmt::Display for BufferTooSmall {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("output buffer shorter than the encoded frame")
    }
}

impl core::error::Error for BufferTooSmall {}

/// A message with the sender's sequence number: what one frame carries,
/// for an arm of `N` joints (default 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<const N: usize = 2> {
    /// The sender's sequence number: each side numbers its own frames,
    /// +1 per frame sent, modulo 2^32.
    pub seq: u32,
    /// The message.
    pub message: Message<N>,
}

impl<const N: usize> Frame<N> {
    /// The longest frame of `N` joints on the wire ([`max_frame_len`]).
    pub const MAX_LEN: usize = max_frame_len(N);

    /// The longest encoded frame of `N` joints, without the delimiter
    /// ([`max_encoded_len`]; a receiver takes longer ones, up to
    /// [`MAX_RECEIVED_LEN`], to tell another joint count from garbage).
    pub const MAX_ENCODED_LEN: usize = max_encoded_len(N);

    /// A frame of `message` numbered `seq`.
    pub const fn new(seq: u32, message: Message<N>) -> Self {
        Self { seq, message }
    }

    /// Encodes the frame into `out`, trailing 0x00 delimiter included, and
    /// returns its length (at most [`Frame::MAX_LEN`]).
    ///
    /// # Errors
    ///
    /// [`BufferTooSmall`] when `out` is shorter than the frame (never for
    /// `out.len() >= Frame::<N>::MAX_LEN`); `out` then holds a partial frame.
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, BufferTooSmall> {
        let mut payload = [0u8; SCRATCH_LEN];
        let mut w = Writer::new(&mut payload);
        w.u8(PROTOCOL_VERSION);
        w.u8(self.message.kind().code());
        w.u32(self.seq);
        self.message.write_body(&mut w);
        let crc = crc32(w.written());
        w.u32(crc);
        let n = cobs::try_encode(w.written(), out).map_err(|_| BufferTooSmall)?;
        *out.get_mut(n).ok_or(BufferTooSmall)? = 0;
        Ok(n + 1)
    }

    /// Decodes one COBS-encoded frame, without its delimiter.
    ///
    /// # Errors
    ///
    /// The first check the frame fails, in the order [`FrameError::Oversized`]
    /// (longer than [`MAX_RECEIVED_LEN`]), [`FrameError::BadCobs`],
    /// then those of the payload: [`FrameError::BadLength`] (shorter than
    /// header + CRC), [`FrameError::BadCrc`], [`FrameError::BadVersion`],
    /// [`FrameError::UnknownType`], [`FrameError::JointCount`] (a `Sample`
    /// or `Command` of another joint count), [`FrameError::BadLength`]
    /// (body length), [`FrameError::BadField`].
    pub fn decode(encoded: &[u8]) -> Result<Frame<N>, FrameError> {
        if encoded.len() > MAX_RECEIVED_LEN {
            return Err(FrameError::Oversized);
        }
        if encoded.is_empty() {
            return Err(FrameError::BadCobs);
        }
        // A COBS encoding is never shorter than its payload plus one byte,
        // so `MAX_RECEIVED_LEN` bytes decode into fewer than `SCRATCH_LEN`.
        let mut payload = [0u8; SCRATCH_LEN];
        let n = cobs_decode(encoded, &mut payload).ok_or(FrameError::BadCobs)?;
        Self::from_payload(payload.get(..n).ok_or(FrameError::BadCobs)?)
    }

    /// Parses a payload (header, body, CRC). The checks run in this order:
    /// length >= header + CRC, CRC, version, type, joint count, body
    /// length, fields.
    fn from_payload(payload: &[u8]) -> Result<Frame<N>, FrameError> {
        let (content, crc) = payload
            .split_last_chunk::<CRC_LEN>()
            .ok_or(FrameError::BadLength)?;
        let (header, body) = content
            .split_first_chunk::<HEADER_LEN>()
            .ok_or(FrameError::BadLength)?;
        if u32::from_le_bytes(*crc) != crc32(content) {
            return Err(FrameError::BadCrc);
        }
        let [version, kind, s0, s1, s2, s3] = *header;
        if version != PROTOCOL_VERSION {
            return Err(FrameError::BadVersion);
        }
        let kind = MessageType::from_code(kind).ok_or(FrameError::UnknownType)?;
        Ok(Frame {
            seq: u32::from_le_bytes([s0, s1, s2, s3]),
            message: Message::read_body(kind, body)?,
        })
    }

    /// The encoded frame in a new vector (host side).
    #[cfg(feature = "std")]
    pub fn to_vec(&self) -> std::vec::Vec<u8> {
        let mut buf = [0u8; max_frame_len(MAX_JOINTS)];
        let n = self.encode(&mut buf).unwrap_or(0);
        buf.get(..n).unwrap_or_default().to_vec()
    }
}
