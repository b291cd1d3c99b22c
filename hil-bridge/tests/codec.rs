//! The codec: CRC parameters, golden frames of every message type (the same
//! bytes as `docs/protocol.md`), the maximum frame length, and round trips
//! over random field values.

mod common;

use common::{any_f32, encode, message_with};
use controller_core::Status;
use hil_bridge::{
    crc32, BufferTooSmall, Command, Configure, ControllerId, DeviceState, DropCounts, ErrorCode,
    ErrorReport, Frame, FrameError, LinkFlags, Message, MessageType, Options, Sample, StatusReport,
    Telemetry, CRC_ALGORITHM, CRC_LEN, HEADER_LEN, MAX_BODY_LEN, MAX_ENCODED_LEN, MAX_FRAME_LEN,
    MAX_PAYLOAD_LEN,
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

/// The golden frames: one per message type, the bytes written out (and in
/// `docs/protocol.md`). `golden_frames.py` next to this file, an
/// independent encoder written from the protocol document (Python:
/// `struct`, `zlib.crc32` and its COBS), checks these bytes and the
/// document's; `cargo xtask test` runs it.
fn golden() -> Vec<(Frame, &'static [u8])> {
    vec![
        (
            Frame::new(
                0,
                Message::Configure(Configure {
                    controller: ControllerId::OFASTSMC_CORRECTED,
                    param_set: 0,
                    sample_time_us: 1000,
                    options: Options::NONE,
                }),
            ),
            &[
                0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x02, 0x01, 0x03, 0xE8, 0x03, 0x01, 0x05,
                0xCF, 0x15, 0x55, 0xCF, 0x00,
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
                0x04, 0x01, 0x02, 0x02, 0x01, 0x01, 0x0D, 0x6F, 0x12, 0x83, 0x3A, 0xCD, 0xCC, 0xCC,
                0x3D, 0xCD, 0xCC, 0x4C, 0xBE, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x3F, 0x01,
                0x01, 0x02, 0x3F, 0x01, 0x03, 0x80, 0x3F, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x03, 0x80,
                0xBE, 0x01, 0x03, 0x80, 0xBF, 0x01, 0x01, 0x06, 0x40, 0xF5, 0x83, 0xC0, 0xB2, 0x00,
            ],
        ),
        (
            Frame::new(1, Message::Arm),
            &[
                0x04, 0x01, 0x03, 0x01, 0x01, 0x01, 0x05, 0xB3, 0x6F, 0x82, 0x85, 0x00,
            ],
        ),
        (
            Frame::new(3, Message::Disarm),
            &[
                0x04, 0x01, 0x04, 0x03, 0x01, 0x01, 0x05, 0x28, 0x7B, 0xAB, 0x9D, 0x00,
            ],
        ),
        (
            Frame::new(7, Message::Ping),
            &[
                0x04, 0x01, 0x05, 0x07, 0x01, 0x01, 0x05, 0xCF, 0xC5, 0xA9, 0x2F, 0x00,
            ],
        ),
        (
            Frame::new(
                5,
                Message::Command(Command {
                    sample_seq: 2,
                    torque: [12.5, -3.75],
                    s: [0.0625, -0.125],
                    step_cycles: 4321,
                    status: Status::SATURATED,
                    flags: LinkFlags::NONE,
                    telemetry: None,
                }),
            ),
            &[
                0x04, 0x01, 0x81, 0x05, 0x01, 0x01, 0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03, 0x48,
                0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01, 0x04, 0xBE, 0xE1,
                0x10, 0x01, 0x02, 0x04, 0x05, 0xB9, 0x08, 0x9A, 0x63, 0x00,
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
                0x03, 0x01, 0x82, 0x01, 0x01, 0x01, 0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x01,
                0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
                0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x05, 0x95, 0xF0, 0x6B,
                0xEF, 0x00,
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
                0x04, 0x01, 0x83, 0x09, 0x01, 0x01, 0x03, 0x08, 0x29, 0x01, 0x01, 0x03, 0xB9, 0x0B,
                0x01, 0x05, 0x4A, 0x2D, 0x61, 0x27, 0x00,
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
    for (frame, bytes) in vectors {
        let mut out = [0u8; MAX_FRAME_LEN];
        let n = frame.encode(&mut out).expect("fits");
        assert_eq!(&out[..n], bytes, "encoding of {frame:?}");
        let encoded = bytes[..bytes.len() - 1].to_vec();
        assert_eq!(Frame::decode(&encoded), Ok(frame), "decoding");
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
                    controller: ControllerId::OFASTSMC_DIGITAL,
                    param_set: 0,
                    sample_time_us: 1000,
                    options: Options::TELEMETRY,
                }),
            ),
            &[
                0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x04, 0x01, 0x03, 0xE8, 0x03, 0x01, 0x06,
                0x01, 0xA8, 0x5C, 0x7E, 0x68, 0x00,
            ],
        ),
        (
            Frame::new(
                5,
                Message::Command(Command {
                    sample_seq: 2,
                    torque: [12.5, -3.75],
                    s: [0.0625, -0.125],
                    step_cycles: 4321,
                    status: Status::SATURATED,
                    flags: LinkFlags::NONE,
                    telemetry: Some(Telemetry {
                        tau_hat: [1.5, -0.5],
                        k1: [20.0, 10.0],
                        k2: [0.25, 2.0],
                    }),
                }),
            ),
            &[
                0x04, 0x01, 0x81, 0x05, 0x01, 0x01, 0x02, 0x02, 0x01, 0x01, 0x01, 0x01, 0x03, 0x48,
                0x41, 0x01, 0x03, 0x70, 0xC0, 0x01, 0x03, 0x80, 0x3D, 0x01, 0x01, 0x04, 0xBE, 0xE1,
                0x10, 0x01, 0x02, 0x04, 0x01, 0x01, 0x03, 0xC0, 0x3F, 0x01, 0x01, 0x02, 0xBF, 0x01,
                0x03, 0xA0, 0x41, 0x01, 0x03, 0x20, 0x41, 0x01, 0x03, 0x80, 0x3E, 0x01, 0x01, 0x06,
                0x40, 0xF1, 0xBB, 0xC9, 0xDB, 0x00,
            ],
        ),
    ]
}

#[test]
fn golden_frames_of_the_telemetry_extension() {
    for (frame, bytes) in golden_extension() {
        let mut out = [0u8; MAX_FRAME_LEN];
        let n = frame.encode(&mut out).expect("fits");
        assert_eq!(&out[..n], bytes, "encoding of {frame:?}");
        let encoded = bytes[..bytes.len() - 1].to_vec();
        assert_eq!(Frame::decode(&encoded), Ok(frame), "decoding");
    }
    // The same messages without the extension are the plain golden frames
    // of protocol 1.0, unchanged.
    assert_eq!(golden()[0].1.len(), 19);
    assert_eq!(golden()[5].1.len(), 38);
}

#[test]
fn max_frame_len_derivation() {
    assert_eq!(HEADER_LEN, 6);
    assert_eq!(CRC_LEN, 4);
    // The longest body: a Command with telemetry (26 + 24); without the
    // extension, Status (46).
    assert_eq!(MAX_BODY_LEN, Command::BODY_LEN + Telemetry::BODY_LEN);
    assert_eq!(MAX_BODY_LEN, 50);
    assert_eq!(StatusReport::BODY_LEN, 46);
    assert_eq!(MAX_PAYLOAD_LEN, 60);
    assert_eq!(MAX_ENCODED_LEN, 61);
    assert_eq!(MAX_FRAME_LEN, 62);
    for kind in MessageType::ALL {
        assert!(kind.body_len() <= MAX_BODY_LEN, "{kind:?}");
        assert!(kind.extended_body_len().is_none_or(|n| n <= MAX_BODY_LEN));
    }
}

/// The longest message (a `Command` with telemetry) with worst-case
/// content, encoded: its length is exactly `MAX_FRAME_LEN`, and one byte
/// less does not hold it; the longest plain message (`Status`) is 4 bytes
/// shorter (58).
#[test]
fn max_frame_len_is_the_longest_encoded_frame() {
    for v in [0x0101_0101u32, 0, u32::MAX] {
        let x = f32::from_bits(v);
        let frame = Frame::new(
            v,
            Message::Command(Command {
                sample_seq: v,
                torque: [x; 2],
                s: [x; 2],
                step_cycles: v,
                status: Status::from_bits_retain(v as u8),
                flags: LinkFlags::from_bits_retain(v as u8),
                telemetry: Some(Telemetry {
                    tau_hat: [x; 2],
                    k1: [x; 2],
                    k2: [x; 2],
                }),
            }),
        );
        let mut out = [0u8; MAX_FRAME_LEN + 8];
        assert_eq!(frame.encode(&mut out), Ok(MAX_FRAME_LEN));
        let mut short = [0u8; MAX_FRAME_LEN - 1];
        assert_eq!(frame.encode(&mut short), Err(BufferTooSmall));
    }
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
        },
    };
    for (seq, v) in [(0x0101_0101, 0x0101_0101), (0, 0), (u32::MAX, u32::MAX)] {
        let frame = Frame::new(seq, Message::Status(report(v)));
        let mut out = [0u8; MAX_FRAME_LEN + 8];
        assert_eq!(frame.encode(&mut out), Ok(58));
        assert_eq!(out[57], 0, "delimiter last");
        assert!(!out[..57].contains(&0), "no zero inside");
        let mut short = [0u8; 57];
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
}

#[test]
fn decode_rejects_what_is_not_one_frame() {
    let (_, ping) = golden()[4];
    let with_delimiter = ping.to_vec();
    assert_eq!(
        Frame::decode(&with_delimiter),
        Err(FrameError::BadCobs),
        "the delimiter is not part of the encoded frame"
    );
    assert_eq!(Frame::decode(&[]), Err(FrameError::BadCobs));
    assert_eq!(
        Frame::decode(&[0x01; MAX_ENCODED_LEN + 1]),
        Err(FrameError::Oversized)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Any message, any field values (every f32 bit pattern): decode gives
    /// back the same bits, and the frame is no longer than MAX_FRAME_LEN.
    #[test]
    fn round_trip_is_bit_exact(seq in any::<u32>(), message in message_with(any_f32())) {
        let frame = Frame::new(seq, message);
        let bytes = encode(&frame);
        prop_assert!(bytes.len() <= MAX_FRAME_LEN);
        prop_assert_eq!(bytes.len(), HEADER_LEN + message.body_len() + CRC_LEN + 2);
        prop_assert_eq!(bytes.last(), Some(&0));
        prop_assert!(!bytes[..bytes.len() - 1].contains(&0));
        let encoded = bytes[..bytes.len() - 1].to_vec();
        let decoded = Frame::decode(&encoded);
        prop_assert!(decoded.is_ok(), "{:?}", decoded);
        if let Ok(decoded) = decoded {
            prop_assert_eq!(decoded.seq, seq);
            prop_assert_eq!(encode(&decoded), bytes, "bits of every field kept");
        }
    }

    /// The same with finite values: the decoded message equals the original.
    #[test]
    fn round_trip_finite_equals(seq in any::<u32>(), message in message_with(-1.0e30f32..1.0e30f32)) {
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
        message in message_with(any_f32()),
        pos in any::<prop::sample::Index>(),
        flip in 1u8..=255,
    ) {
        let bytes = encode(&Frame::new(seq, message));
        let mut encoded = bytes[..bytes.len() - 1].to_vec();
        let i = pos.index(encoded.len());
        encoded[i] ^= flip;
        prop_assert!(Frame::decode(&encoded).is_err());
    }
}
