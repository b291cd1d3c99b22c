//! The byte layout of every message body (`docs/protocol.md` section 6):
//! [`Message::write_body`] and [`Message::read_body`], on a little-endian
//! [`Writer`] and `Reader`.

use controller_core::Status;

use super::joint_byte;
use super::{
    Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, FrameError,
    LinkFlags, Message, MessageType, Options, Sample, StatusReport, Telemetry,
};

impl<const N: usize> Message<N> {
    /// The joint-count byte of the per-joint bodies.
    const JOINTS: u8 = joint_byte(N);

    /// Writes the body (exactly [`Message::body_len`] bytes).
    pub(crate) fn write_body(&self, w: &mut Writer<'_>) {
        match self {
            Message::Configure(c) => {
                w.u8(c.joints);
                w.u8(c.controller.0);
                w.u16(c.param_set);
                w.u32(c.sample_time_us);
                if c.options != Options::NONE {
                    w.u8(c.options.bits());
                }
            }
            Message::Sample(s) => {
                w.u8(Self::JOINTS);
                w.f32(s.t);
                for v in [&s.q, &s.dq, &s.qd, &s.dqd, &s.ddqd] {
                    w.f32s(v);
                }
            }
            Message::Arm | Message::Disarm | Message::Ping => {}
            Message::Command(c) => {
                w.u8(Self::JOINTS);
                w.u32(c.sample_seq);
                w.f32s(&c.torque);
                w.f32s(&c.s);
                w.u32(c.step_cycles);
                w.u8(c.status.bits());
                w.u8(c.flags.bits());
                if let Some(t) = &c.telemetry {
                    for v in [&t.tau_hat, &t.k1, &t.k2] {
                        w.f32s(v);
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
                    d.bad_joints,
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

    /// Reads the body of a message of type `kind`. For a type with
    /// per-joint data the first byte must be `N` (else
    /// [`FrameError::JointCount`], checked first: an empty body is
    /// [`FrameError::BadLength`]); then the length must be
    /// `kind.body_len(N)` or `kind.extended_body_len(N)`.
    pub(crate) fn read_body(kind: MessageType, body: &[u8]) -> Result<Message<N>, FrameError> {
        let mut r = Reader { rest: body };
        if kind.carries_joints() && r.u8()? != Self::JOINTS {
            return Err(FrameError::JointCount);
        }
        let extended = match kind.extended_body_len(N) {
            Some(n) if n == body.len() => true,
            _ if body.len() == kind.body_len(N) => false,
            _ => return Err(FrameError::BadLength),
        };
        let msg = match kind {
            MessageType::Configure => Message::Configure(Configure {
                joints: r.u8()?,
                controller: ControllerId(r.u8()?),
                param_set: r.u16()?,
                sample_time_us: r.u32()?,
                options: if extended {
                    Options::from_bits_retain(r.u8()?)
                } else {
                    Options::NONE
                },
            }),
            MessageType::Sample => Message::Sample(Sample {
                t: r.f32()?,
                q: r.f32s()?,
                dq: r.f32s()?,
                qd: r.f32s()?,
                dqd: r.f32s()?,
                ddqd: r.f32s()?,
            }),
            MessageType::Arm => Message::Arm,
            MessageType::Disarm => Message::Disarm,
            MessageType::Ping => Message::Ping,
            MessageType::Command => Message::Command(Command {
                sample_seq: r.u32()?,
                torque: r.f32s()?,
                s: r.f32s()?,
                step_cycles: r.u32()?,
                status: Status::from_bits_retain(r.u8()?),
                flags: LinkFlags::from_bits_retain(r.u8()?),
                telemetry: if extended {
                    Some(Telemetry {
                        tau_hat: r.f32s()?,
                        k1: r.f32s()?,
                        k2: r.f32s()?,
                    })
                } else {
                    None
                },
            }),
            MessageType::Status => Message::Status(StatusReport {
                state: DeviceState::from_code(r.u8()?).ok_or(FrameError::BadField)?,
                flags: LinkFlags::from_bits_retain(r.u8()?),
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
                    bad_joints: r.u32()?,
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
/// layer sizes its buffer from [`MessageType::max_body_len`] of [`crate::MAX_JOINTS`], so this cannot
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
    fn f32s(&mut self, v: &[f32]) {
        for &x in v {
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
    fn f32s<const N: usize>(&mut self) -> Result<[f32; N], FrameError> {
        let mut v = [0.0; N];
        for x in &mut v {
            *x = self.f32()?;
        }
        Ok(v)
    }
}
