//! The codec: CRC parameters, golden frames of every message type for 2
//! joints and of the per-joint messages for 6 (the same bytes as
//! `docs/protocol.md`), the maximum frame length per joint count, and round
//! trips over random field values.

mod common;

use common::{any_f32, encode, message_with};
use controller_core::Status;
use hil_bridge::{
    crc32, max_body_len, max_encoded_len, max_frame_len, max_payload_len, BufferTooSmall, Command,
    Configure, ControllerId, DeviceState, DropCounts, ErrorCode, ErrorReport, Frame, FrameError,
    LinkFlags, Message, MessageType, Options, Sample, StatusReport, Telemetry, CRC_ALGORITHM,
    CRC_LEN, HEADER_LEN, MAX_BODY_LEN, MAX_ENCODED_LEN, MAX_FRAME_LEN, MAX_JOINTS, MAX_PAYLOAD_LEN,
    MAX_RECEIVED_LEN, PROTOCOL_VERSION,
};
use proptest::prelude::*;

#[test]
fn crc_is_crc32_iso_hdlc_with_its_check_value() {
    let a = CRC_ALGORITHM;
    assert_eq!(
        (a.width, a.poly, a.init, a.refin, a.refout, a.xorout),
        (32, 0x04C1_1DB7, 0xFFFF_FFFF, true, true, 0xFFFF_FFFF)
    );
    assert_eq!(a.check, 0xCBF4_3926);
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

#[test]
fn the_protocol_version_is_2() {
    assert_eq!(PROTOCOL_VERSION, 2);
}

/// The 2-joint command of the golden frames.
fn command2(telemetry: Option<Telemetry>) -> Command {
    Command {
        sample_seq: 2,
        torque: [12.5, -3.75],
        s: [0.0625, -0.125],
        step_cycles: 4321,
        status: Status::SATURATED,
        flags: LinkFlags::NONE,
        telemetry,
    }
}

/// The golden frames: one per message type, the bytes written out (and in
/// `docs/protocol.md` section 10). `golden_frames.py` next to this file, an
/// independent encoder written from the protocol document (Python:
/// `struct`, `zlib.crc32` and its COBS), checks these bytes and the
/// document's; `cargo xtask test` runs it. Protocol version 2: every frame
/// differs from version 1's (the version byte, and the joint count in
/// `Configure`, `Sample`, `Command`, the eighth drop counter in `Status`).
fn golden() -> Vec<(Frame, &'static [u8])> {
    vec![
        (
            Frame::new(
                0,
                Message::Configure(Configure {
                    joints: 2,
                    controller: ControllerId::OFASTSMC_CORRECTED,
                    param_set: 0,
                    sample_time_us: 1000,
                    options: Options::NONE,
                }),
            ),
            &[
                0x03, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03, 0x02, 0x02, 0x01, 0x03, 0xE8, 0x03, 0x01,
                0x05, 0x35, 0xA5, 0x74, 0x29, 0x00,
            ],
        ),
        (
            Frame::new(
                2,
                Message::Sample(Sample {
                    t: 0.001,
                    q: [0.1, -0.2],
                    dq: [0.0, 0.5],
                    qd: [0.5, 1.0],
                    dqd: [0.25, -0.25],
                    ddqd: [-1.0, 2.0],
                }),
            ),
            &[
                0x04, 0x02, 0x02, 0x02, 0x01, 0x01, 0x0E, 0x02, 0x6F, 0x12, 0x83, 0x3A, 0xCD, 0xCC,
                0xCC, 0x3D, 0xCD, 0xCC, 0x4C, 0xBE, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x3F,
                0x01, 0x01, 0x02, 0x3F, 0x01, 0x03, 0x80, 0x3F, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x03,
                0x80, 0xBE, 0x01, 0x03, 0x80, 0xBF, 0x01, 0x01, 0x06, 0x40, 0x2D, 0xE8, 0x45, 0x7A,
                0x00,
            ],
        ),
        (
            Frame::new(1, Message::Arm),
            &[
                0x04, 0x02, 0x03, 0x01, 0x01, 0x01, 0x05, 0x1D, 0x1D, 0x16, 0x03, 0x00,
            ],
        ),
        (
            Frame::new(3, Message::Disarm),
            &[
                0x04, 0x02, 0x04, 0x03, 0x01, 0x01, 0x05, 0x86, 0x09, 0x3F, 0x1B, 0x00,
            ],
        ),
        (
            Frame::new(7, Message::Ping),
            &[
                0x04, 0x02, 0x05, 0x07, 0x01, 0x01, 0x05, 0x61, 0xB7, 0x3D, 0xA9, 0x00,
            ],
        ),
        (
            Frame::new(5, Message::Command(command2(None))),
            &[
                0x04, 0x02, 0x81, 0x05, 0x01, 0x01, 0x03, 0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03,
                0x48, 0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01, 0x04, 0xBE,
                0xE1, 0x10, 0x01, 0x02, 0x04, 0x05, 0x5D, 0xBA, 0x96, 0xB2, 0x00,
            ],
        ),
        (
            Frame::new(
                0,
                Message::Status(StatusReport {
                    state: DeviceState::Disarmed,
                    flags: LinkFlags::DISARMED,
                    last_sample_seq: 0,
                    frames_ok: 1,
                    seq_gaps: 0,
                    watchdog_trips: 0,
                    dropped: DropCounts {
                        bad_crc: 2,
                        ..DropCounts::default()
                    },
                }),
            ),
            &[
                0x03, 0x02, 0x82, 0x01, 0x01, 0x01, 0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x01,
                0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x05, 0xA6, 0xC4, 0x1D, 0x8E, 0x00,
            ],
        ),
        (
            Frame::new(
                9,
                Message::Error(ErrorReport {
                    code: ErrorCode::WATCHDOG_TIMEOUT,
                    ref_seq: 41,
                    detail: 3001,
                }),
            ),
            &[
                0x04, 0x02, 0x83, 0x09, 0x01, 0x01, 0x03, 0x08, 0x29, 0x01, 0x01, 0x03, 0xB9, 0x0B,
                0x01, 0x05, 0x33, 0x47, 0x1C, 0x36, 0x00,
            ],
        ),
    ]
}

#[test]
fn golden_frames_of_every_message_type() {
    let vectors = golden();
    let mut kinds: Vec<MessageType> = vectors.iter().map(|(f, _)| f.message.kind()).collect();
    kinds.sort_by_key(|k| k.code());
    assert_eq!(kinds, MessageType::ALL, "one golden frame per message type");
    check_golden(vectors);
}

/// Encodes each frame and compares the bytes, and decodes the bytes back.
fn check_golden<const N: usize>(vectors: Vec<(Frame<N>, &'static [u8])>) {
    for (frame, bytes) in vectors {
        let mut out = [0u8; max_frame_len(MAX_JOINTS)];
        let n = frame.encode(&mut out).expect("fits");
        assert_eq!(&out[..n], bytes, "encoding of {frame:?}");
        let encoded = bytes[..bytes.len() - 1].to_vec();
        assert_eq!(Frame::<N>::decode(&encoded), Ok(frame), "decoding");
    }
}

/// The golden frames of the telemetry extension (docs/protocol.md 9.1):
/// a `Configure` asking for it and a `Command` carrying it. Cross-checked
/// by the same independent Python encoder (`golden_frames.py`).
fn golden_extension() -> Vec<(Frame, &'static [u8])> {
    vec![
        (
            Frame::new(
                0,
                Message::Configure(Configure {
                    joints: 2,
                    controller: ControllerId::OFASTSMC_DIGITAL,
                    param_set: 0,
                    sample_time_us: 1000,
                    options: Options::TELEMETRY,
                }),
            ),
            &[
                0x03, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03, 0x02, 0x04, 0x01, 0x03, 0xE8, 0x03, 0x01,
                0x06, 0x01, 0x1A, 0x66, 0xF0, 0x35, 0x00,
            ],
        ),
        (
            Frame::new(
                5,
                Message::Command(command2(Some(Telemetry {
                    tau_hat: [1.5, -0.5],
                    k1: [20.0, 10.0],
                    k2: [0.25, 2.0],
                }))),
            ),
            &[
                0x04, 0x02, 0x81, 0x05, 0x01, 0x01, 0x03, 0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03,
                0x48, 0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01, 0x04, 0xBE,
                0xE1, 0x10, 0x01, 0x02, 0x04, 0x01, 0x01, 0x03, 0xC0, 0x3F, 0x01, 0x01, 0x02, 0xBF,
                0x01, 0x03, 0xA0, 0x41, 0x01, 0x03, 0x20, 0x41, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01,
                0x06, 0x40, 0x76, 0x4B, 0x67, 0x35, 0x00,
            ],
        ),
    ]
}

#[test]
fn golden_frames_of_the_telemetry_extension() {
    check_golden(golden_extension());
    // The same messages without the extension are the plain golden frames,
    // one byte (the options) and 24 bytes (the block) shorter.
    assert_eq!(golden()[0].1.len(), 20);
    assert_eq!(golden_extension()[0].1.len(), 21);
    assert_eq!(golden()[5].1.len(), 39);
    assert_eq!(golden_extension()[1].1.len(), 39 + 24);
}

/// The 6-joint command of the golden frames.
fn command6(telemetry: Option<Telemetry<6>>) -> Command<6> {
    Command {
        sample_seq: 2,
        torque: [12.5, -3.75, 100.0, -0.5, 7.25, -64.0],
        s: [0.0625, -0.125, 0.25, -0.5, 1.0, -2.0],
        step_cycles: 9876,
        status: Status::SATURATED,
        flags: LinkFlags::NONE,
        telemetry,
    }
}

/// The golden frames of a 6-joint arm (docs/protocol.md 10.3): the
/// messages whose layout depends on `N` (`Sample`, `Command` with and
/// without telemetry) and a `Configure` naming 6 joints. Cross-checked by
/// `golden_frames.py`.
fn golden_six_joints() -> Vec<(Frame<6>, &'static [u8])> {
    vec![
        (
            Frame::new(
                0,
                Message::Configure(Configure {
                    joints: 6,
                    controller: ControllerId::OFASTSMC_DIGITAL,
                    param_set: 0,
                    sample_time_us: 1000,
                    options: Options::NONE,
                }),
            ),
            &[
                0x03, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03, 0x06, 0x04, 0x01, 0x03, 0xE8, 0x03, 0x01,
                0x05, 0xF5, 0x9E, 0xEE, 0xCE, 0x00,
            ],
        ),
        (
            Frame::new(
                2,
                Message::Sample(Sample {
                    t: 0.002,
                    q: [0.1, -0.2, 0.3, -0.4, 0.5, -0.6],
                    dq: [0.0, 0.5, -0.5, 1.0, -1.0, 2.0],
                    qd: [0.5, 1.0, 1.5, -0.5, -1.0, -1.5],
                    dqd: [0.25, -0.25, 0.0, 0.125, -0.125, 0.0],
                    ddqd: [-1.0, 2.0, -4.0, 8.0, -16.0, 32.0],
                }),
            ),
            &[
                0x04, 0x02, 0x02, 0x02, 0x01, 0x01, 0x16, 0x06, 0x6F, 0x12, 0x03, 0x3B, 0xCD, 0xCC,
                0xCC, 0x3D, 0xCD, 0xCC, 0x4C, 0xBE, 0x9A, 0x99, 0x99, 0x3E, 0xCD, 0xCC, 0xCC, 0xBE,
                0x01, 0x01, 0x06, 0x3F, 0x9A, 0x99, 0x19, 0xBF, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x02, 0x3F, 0x01, 0x01, 0x02, 0xBF, 0x01, 0x03, 0x80, 0x3F, 0x01, 0x03, 0x80, 0xBF,
                0x01, 0x01, 0x02, 0x40, 0x01, 0x01, 0x02, 0x3F, 0x01, 0x03, 0x80, 0x3F, 0x01, 0x03,
                0xC0, 0x3F, 0x01, 0x01, 0x02, 0xBF, 0x01, 0x03, 0x80, 0xBF, 0x01, 0x03, 0xC0, 0xBF,
                0x01, 0x03, 0x80, 0x3E, 0x01, 0x03, 0x80, 0xBE, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x02, 0x3E, 0x01, 0x01, 0x02, 0xBE, 0x01, 0x01, 0x01, 0x01, 0x01, 0x03, 0x80, 0xBF,
                0x01, 0x01, 0x02, 0x40, 0x01, 0x03, 0x80, 0xC0, 0x01, 0x01, 0x02, 0x41, 0x01, 0x03,
                0x80, 0xC1, 0x01, 0x01, 0x06, 0x42, 0x87, 0x5A, 0x60, 0x1E, 0x00,
            ],
        ),
        (
            Frame::new(5, Message::Command(command6(None))),
            &[
                0x04, 0x02, 0x81, 0x05, 0x01, 0x01, 0x03, 0x06, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03,
                0x48, 0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0xC8, 0x42, 0x01, 0x01, 0x02, 0xBF,
                0x01, 0x03, 0xE8, 0x40, 0x01, 0x03, 0x80, 0xC2, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01,
                0x02, 0xBE, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x02, 0xBF, 0x01, 0x03, 0x80, 0x3F,
                0x01, 0x01, 0x04, 0xC0, 0x94, 0x26, 0x01, 0x02, 0x04, 0x05, 0xE1, 0x77, 0xC8, 0xE4,
                0x00,
            ],
        ),
        (
            Frame::new(
                5,
                Message::Command(command6(Some(Telemetry {
                    tau_hat: [1.5, -0.5, 3.0, -6.0, 0.75, 0.0],
                    k1: [20.0, 10.0, 30.0, 40.0, 50.0, 60.0],
                    k2: [0.25, 2.0, 0.5, 1.0, 4.0, 8.0],
                }))),
            ),
            &[
                0x04, 0x02, 0x81, 0x05, 0x01, 0x01, 0x03, 0x06, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03,
                0x48, 0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0xC8, 0x42, 0x01, 0x01, 0x02, 0xBF,
                0x01, 0x03, 0xE8, 0x40, 0x01, 0x03, 0x80, 0xC2, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01,
                0x02, 0xBE, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x02, 0xBF, 0x01, 0x03, 0x80, 0x3F,
                0x01, 0x01, 0x04, 0xC0, 0x94, 0x26, 0x01, 0x02, 0x04, 0x01, 0x01, 0x03, 0xC0, 0x3F,
                0x01, 0x01, 0x02, 0xBF, 0x01, 0x03, 0x40, 0x40, 0x01, 0x03, 0xC0, 0xC0, 0x01, 0x03,
                0x40, 0x3F, 0x01, 0x01, 0x01, 0x01, 0x01, 0x03, 0xA0, 0x41, 0x01, 0x03, 0x20, 0x41,
                0x01, 0x03, 0xF0, 0x41, 0x01, 0x03, 0x20, 0x42, 0x01, 0x03, 0x48, 0x42, 0x01, 0x03,
                0x70, 0x42, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x02, 0x40, 0x01, 0x01, 0x02, 0x3F,
                0x01, 0x03, 0x80, 0x3F, 0x01, 0x03, 0x80, 0x40, 0x01, 0x01, 0x06, 0x41, 0x30, 0x27,
                0x9E, 0x95, 0x00,
            ],
        ),
    ]
}

#[test]
fn golden_frames_of_six_joints() {
    let vectors = golden_six_joints();
    // 5 + 20 N, 11 + 8 N and 11 + 20 N body bytes, + 12 of framing.
    let lengths: Vec<usize> = vectors.iter().map(|(_, b)| b.len()).collect();
    assert_eq!(lengths, [20, 125 + 12, 59 + 12, 131 + 12]);
    check_golden(vectors);
}

#[test]
fn max_frame_len_derivation() {
    assert_eq!(HEADER_LEN, 6);
    assert_eq!(CRC_LEN, 4);
    // The per-joint bodies: joint count (1), then the fields.
    assert_eq!(Sample::<2>::BODY_LEN, 1 + 4 + 5 * 2 * 4);
    assert_eq!(Sample::<6>::BODY_LEN, 125);
    assert_eq!(Command::<2>::BODY_LEN, 1 + 4 + 2 * 2 * 4 + 4 + 1 + 1);
    assert_eq!(Command::<6>::BODY_LEN, 59);
    assert_eq!(Telemetry::<2>::BODY_LEN, 24);
    assert_eq!(Telemetry::<6>::BODY_LEN, 72);
    assert_eq!(StatusReport::BODY_LEN, 50);
    // The longest body for 2 joints: a Command with telemetry (27 + 24 =
    // 51); without the extension, Status (50).
    assert_eq!(
        MAX_BODY_LEN,
        Command::<2>::BODY_LEN + Telemetry::<2>::BODY_LEN
    );
    assert_eq!(MAX_BODY_LEN, 51);
    assert_eq!(MAX_PAYLOAD_LEN, 61);
    assert_eq!(MAX_ENCODED_LEN, 62);
    assert_eq!(MAX_FRAME_LEN, 63);
    assert_eq!(Frame::<2>::MAX_LEN, MAX_FRAME_LEN);
    // For 6 joints: 59 + 72 = 131, 141, 142, 143.
    assert_eq!(
        max_body_len(6),
        Command::<6>::BODY_LEN + Telemetry::<6>::BODY_LEN
    );
    assert_eq!(
        (
            max_body_len(6),
            max_payload_len(6),
            max_encoded_len(6),
            max_frame_len(6)
        ),
        (131, 141, 142, 143)
    );
    assert_eq!(Frame::<6>::MAX_LEN, 143);
    // For 1 joint the Status report is the longest (50 > 31).
    assert_eq!(max_body_len(1), StatusReport::BODY_LEN);
    // The formula of docs/protocol.md 4.1 for every joint count.
    for n in 1..=MAX_JOINTS {
        let payload = 6 + (11 + 20 * n).max(50) + 4;
        assert_eq!(
            max_frame_len(n),
            payload + payload.div_ceil(254) + 1,
            "N = {n}"
        );
        for kind in MessageType::ALL {
            assert!(kind.body_len(n) <= max_body_len(n), "{kind:?}");
            assert!(kind
                .extended_body_len(n)
                .is_none_or(|b| b <= max_body_len(n)));
        }
    }
    // Every payload of up to MAX_JOINTS is one COBS block (< 254 bytes).
    assert_eq!(max_payload_len(MAX_JOINTS), 181);
}

/// The longest message (a `Command` with telemetry) of `N` joints with
/// worst-case content (no zero byte, all zero bytes, all 0xFF), encoded:
/// exactly `max_frame_len(N)` bytes, and one byte less does not hold it.
fn longest_frame_is_max_frame_len<const N: usize>() {
    for v in [0x0101_0101u32, 0, u32::MAX] {
        let x = f32::from_bits(v);
        let frame: Frame<N> = Frame::new(
            v,
            Message::Command(Command {
                sample_seq: v,
                torque: [x; N],
                s: [x; N],
                step_cycles: v,
                status: Status::from_bits_retain(v as u8),
                flags: LinkFlags::from_bits_retain(v as u8),
                telemetry: Some(Telemetry {
                    tau_hat: [x; N],
                    k1: [x; N],
                    k2: [x; N],
                }),
            }),
        );
        let mut out = [0u8; max_frame_len(MAX_JOINTS) + 8];
        assert_eq!(frame.encode(&mut out), Ok(Frame::<N>::MAX_LEN), "N = {N}");
        let mut short = vec![0u8; Frame::<N>::MAX_LEN - 1];
        assert_eq!(frame.encode(&mut short), Err(BufferTooSmall));
    }
}

/// For 2 and 6 joints (63 and 143 bytes); the longest plain message for 2
/// joints (`Status`) is 1 byte shorter (62), whatever its content.
#[test]
fn max_frame_len_is_the_longest_encoded_frame() {
    longest_frame_is_max_frame_len::<2>();
    longest_frame_is_max_frame_len::<6>();
    longest_frame_is_max_frame_len::<MAX_JOINTS>();
    // COBS overhead does not depend on the content below 254 bytes: no zero
    // (every counter 0x01010101) and all zeros (every counter 0) both give
    // the maximum, as does every byte 0xFF.
    let report = |v: u32| StatusReport {
        state: DeviceState::Tripped,
        flags: LinkFlags::from_bits_retain(0xFF),
        last_sample_seq: v,
        frames_ok: v,
        seq_gaps: v,
        watchdog_trips: v,
        dropped: DropCounts {
            bad_cobs: v,
            bad_crc: v,
            bad_version: v,
            unknown_type: v,
            bad_length: v,
            bad_field: v,
            oversized: v,
            bad_joints: v,
        },
    };
    for (seq, v) in [(0x0101_0101, 0x0101_0101), (0, 0), (u32::MAX, u32::MAX)] {
        let frame: Frame = Frame::new(seq, Message::Status(report(v)));
        let mut out = [0u8; MAX_FRAME_LEN + 8];
        assert_eq!(frame.encode(&mut out), Ok(62));
        assert_eq!(out[61], 0, "delimiter last");
        assert!(!out[..61].contains(&0), "no zero inside");
        let mut short = [0u8; 61];
        assert_eq!(frame.encode(&mut short), Err(BufferTooSmall));
    }
}

/// Every message type encodes to header + body + CRC + 1 COBS byte + 1
/// delimiter.
#[test]
fn every_frame_length_is_its_body_plus_overhead() {
    for (frame, bytes) in golden().into_iter().chain(golden_extension()) {
        let body = frame.message.body_len();
        assert_eq!(bytes.len(), HEADER_LEN + body + CRC_LEN + 2, "{frame:?}");
    }
    for (frame, bytes) in golden_six_joints() {
        let body = frame.message.body_len();
        assert_eq!(bytes.len(), HEADER_LEN + body + CRC_LEN + 2, "{frame:?}");
    }
}

#[test]
fn decode_rejects_what_is_not_one_frame() {
    let (_, ping) = golden()[4];
    let with_delimiter = ping.to_vec();
    assert_eq!(
        Frame::<2>::decode(&with_delimiter),
        Err(FrameError::BadCobs),
        "the delimiter is not part of the encoded frame"
    );
    assert_eq!(Frame::<2>::decode(&[]), Err(FrameError::BadCobs));
    // A receiver takes up to MAX_RECEIVED_LEN (182) bytes whatever its
    // joint count; one more is oversized.
    assert_eq!(MAX_RECEIVED_LEN, max_encoded_len(MAX_JOINTS));
    assert_eq!(MAX_RECEIVED_LEN, 182);
    for long in [MAX_RECEIVED_LEN + 1, 300] {
        assert_eq!(
            Frame::<2>::decode(&vec![0x01; long]),
            Err(FrameError::Oversized)
        );
        assert_eq!(
            Frame::<6>::decode(&vec![0x01; long]),
            Err(FrameError::Oversized)
        );
    }
    // 0x01 bytes are a valid COBS run of zeros: the longest accepted
    // length is a payload of 181 zeros, which fails the CRC, not the size.
    assert_eq!(
        Frame::<2>::decode(&[0x01; MAX_RECEIVED_LEN]),
        Err(FrameError::BadCrc)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Any message, any field values (every f32 bit pattern): decode gives
    /// back the same bits, and the frame is no longer than MAX_FRAME_LEN.
    #[test]
    fn round_trip_is_bit_exact(seq in any::<u32>(), message in message_with::<2>(any_f32())) {
        round_trip_bits(seq, message, MAX_FRAME_LEN)?;
    }

    /// The same for 6 joints, within `max_frame_len(6)`.
    #[test]
    fn round_trip_is_bit_exact_for_six_joints(seq in any::<u32>(), message in message_with::<6>(any_f32())) {
        round_trip_bits(seq, message, max_frame_len(6))?;
    }

    /// The same with finite values: the decoded message equals the original.
    #[test]
    fn round_trip_finite_equals(seq in any::<u32>(), message in message_with::<2>(-1.0e30f32..1.0e30f32)) {
        let frame = Frame::new(seq, message);
        let bytes = encode(&frame);
        let encoded = bytes[..bytes.len() - 1].to_vec();
        prop_assert_eq!(Frame::decode(&encoded), Ok(frame));
    }

    /// Any single corrupted byte of a frame is detected (CRC-32 detects every
    /// burst of up to 32 bits): the frame never decodes to another message.
    #[test]
    fn a_corrupted_byte_never_decodes(
        seq in any::<u32>(),
        message in message_with::<6>(any_f32()),
        pos in any::<prop::sample::Index>(),
        flip in 1u8..=255,
    ) {
        let bytes = encode(&Frame::new(seq, message));
        let mut encoded = bytes[..bytes.len() - 1].to_vec();
        let i = pos.index(encoded.len());
        encoded[i] ^= flip;
        prop_assert!(Frame::<6>::decode(&encoded).is_err());
    }
}

fn round_trip_bits<const N: usize>(
    seq: u32,
    message: Message<N>,
    max_len: usize,
) -> Result<(), TestCaseError> {
    let frame = Frame::new(seq, message);
    let bytes = encode(&frame);
    prop_assert!(bytes.len() <= max_len);
    prop_assert_eq!(bytes.len(), HEADER_LEN + message.body_len() + CRC_LEN + 2);
    prop_assert_eq!(bytes.last(), Some(&0));
    prop_assert!(!bytes[..bytes.len() - 1].contains(&0));
    let encoded = bytes[..bytes.len() - 1].to_vec();
    let decoded = Frame::<N>::decode(&encoded);
    prop_assert!(decoded.is_ok(), "{:?}", decoded);
    if let Ok(decoded) = decoded {
        prop_assert_eq!(decoded.seq, seq);
        prop_assert_eq!(encode(&decoded), bytes, "bits of every field kept");
    }
    Ok(())
}
