//! The accumulator: every kind of bad frame is dropped, counted and followed
//! by a good frame that is not lost; arbitrary streams never panic and give
//! exactly what an independent model of the framing gives (so no frame with
//! a wrong CRC is ever yielded); the result does not depend on the chunking.

mod common;

use common::{any_f32, encode, message_with};
use hil_bridge::{
    crc32, Accumulator, DropCounts, Feed, Frame, FrameError, Message, MessageType, RxStats,
    CRC_LEN, HEADER_LEN, MAX_RECEIVED_LEN, PROTOCOL_VERSION,
};
use proptest::prelude::*;

/// A frame built by hand with a valid CRC and valid COBS: any version, type
/// byte and body.
fn raw_frame(version: u8, kind: u8, seq: u32, body: &[u8]) -> Vec<u8> {
    let mut payload = vec![version, kind];
    payload.extend_from_slice(&seq.to_le_bytes());
    payload.extend_from_slice(body);
    let crc = crc32(&payload);
    payload.extend_from_slice(&crc.to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(payload.len())];
    let n = cobs::encode(&payload, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

fn ping(seq: u32) -> Frame {
    Frame::<2>::new(seq, Message::Ping)
}

/// `bad`, then a good frame: the bad one is dropped as `error` and counted
/// once, and the good one comes out.
fn check_resync(bad: &[u8], error: FrameError) {
    let mut stream = bad.to_vec();
    stream.extend(encode(&ping(42)));
    let mut acc = Accumulator::new();
    let out = acc.feed_all(&stream);
    assert_eq!(out, vec![Err(error), Ok(ping(42))], "{error:?}");
    let mut expected = DropCounts::default();
    expected.count(error);
    assert_eq!(
        acc.stats(),
        RxStats {
            frames_ok: 1,
            dropped: expected
        }
    );
}

#[test]
fn bad_cobs_is_dropped_and_the_next_frame_kept() {
    // The code byte 0x05 announces 4 data bytes, 2 follow.
    check_resync(&[0x05, 0x11, 0x22, 0x00], FrameError::BadCobs);
}

#[test]
fn bad_crc_is_dropped_and_the_next_frame_kept() {
    let mut bad = encode(&ping(1));
    bad[3] ^= 0x40; // the sequence number's first byte
    check_resync(&bad, FrameError::BadCrc);
}

#[test]
fn wrong_version_is_dropped_and_the_next_frame_kept() {
    let bad = raw_frame(PROTOCOL_VERSION + 1, MessageType::Ping.code(), 1, &[]);
    check_resync(&bad, FrameError::BadVersion);
}

#[test]
fn unknown_type_is_dropped_and_the_next_frame_kept() {
    check_resync(
        &raw_frame(PROTOCOL_VERSION, 0x42, 1, &[]),
        FrameError::UnknownType,
    );
}

#[test]
fn wrong_body_length_is_dropped_and_the_next_frame_kept() {
    let bad = raw_frame(PROTOCOL_VERSION, MessageType::Ping.code(), 1, &[7]);
    check_resync(&bad, FrameError::BadLength);
    // A 2-joint Sample one byte short (44 of 45 bytes).
    let short = raw_frame(PROTOCOL_VERSION, MessageType::Sample.code(), 1, &[2; 44]);
    check_resync(&short, FrameError::BadLength);
    // A Sample with no body at all: not even the joint count.
    let empty = raw_frame(PROTOCOL_VERSION, MessageType::Sample.code(), 1, &[]);
    check_resync(&empty, FrameError::BadLength);
}

#[test]
fn wrong_joint_count_is_dropped_and_the_next_frame_kept() {
    // A well-formed 6-joint Sample (125 bytes) and a 1-joint Command whose
    // length (19) is no 2-joint length either: both are of another arm.
    let mut six = vec![6u8];
    six.resize(125, 0x3F);
    check_resync(
        &raw_frame(PROTOCOL_VERSION, MessageType::Sample.code(), 1, &six),
        FrameError::JointCount,
    );
    let mut one = vec![1u8];
    one.resize(19, 0);
    check_resync(
        &raw_frame(PROTOCOL_VERSION, MessageType::Command.code(), 1, &one),
        FrameError::JointCount,
    );
}

#[test]
fn runt_payload_is_dropped_and_the_next_frame_kept() {
    // 9 payload bytes: shorter than header + CRC.
    check_resync(
        &[0x0A, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0x00],
        FrameError::BadLength,
    );
}

#[test]
fn bad_field_is_dropped_and_the_next_frame_kept() {
    let mut body = vec![9u8]; // no such device state
    body.resize(MessageType::Status.body_len(2), 0);
    let bad = raw_frame(PROTOCOL_VERSION, MessageType::Status.code(), 1, &body);
    check_resync(&bad, FrameError::BadField);
}

#[test]
fn oversized_is_dropped_and_the_next_frame_kept() {
    let mut bad = vec![0x11; 300];
    bad.push(0);
    check_resync(&bad, FrameError::Oversized);
    // The longest accepted encoding is MAX_RECEIVED_LEN; one more byte is
    // oversized.
    let mut just_over = vec![0x11; MAX_RECEIVED_LEN + 1];
    just_over.push(0);
    check_resync(&just_over, FrameError::Oversized);
}

#[test]
fn garbage_then_delimiter_resynchronises() {
    let mut stream = vec![0xDE, 0xAD, 0xBE, 0xEF, 0x00];
    stream.extend(encode(&ping(1)));
    stream.extend(encode(&ping(2)));
    let mut acc = Accumulator::new();
    let frames: Vec<Frame> = acc.frames(&stream).collect();
    assert_eq!(frames, vec![ping(1), ping(2)]);
    assert_eq!(acc.stats().dropped.total(), 1);
}

#[test]
fn empty_frames_are_skipped_silently() {
    let mut stream = vec![0, 0, 0];
    stream.extend(encode(&ping(1)));
    stream.extend([0, 0]);
    let mut acc = Accumulator::new();
    assert_eq!(acc.feed_all(&stream), vec![Ok(ping(1))]);
    assert_eq!(acc.stats().dropped.total(), 0);
}

#[test]
fn feed_stops_after_each_frame_and_returns_the_rest() {
    let first = encode(&ping(1));
    let mut stream = first.clone();
    stream.extend(encode(&ping(2)));
    let mut acc = Accumulator::new();
    match acc.feed(&stream) {
        Feed::Frame { frame, remaining } => {
            assert_eq!(frame, ping(1));
            assert_eq!(remaining, &stream[first.len()..]);
        }
        other => panic!("expected a frame, got {other:?}"),
    }
}

#[test]
fn a_frame_split_anywhere_is_reassembled() {
    let bytes = encode(&ping(5));
    for cut in 0..=bytes.len() {
        let mut acc = Accumulator::new();
        let (a, b) = bytes.split_at(cut);
        let mut out = acc.feed_all(a);
        out.extend(acc.feed_all(b));
        assert_eq!(out, vec![Ok(ping(5))], "cut at {cut}");
    }
}

/// The model's verdict on one chunk between delimiters, computed without the
/// accumulator: the cobs crate's other decoder, the crc crate, and the
/// header rules of `docs/protocol.md`.
fn model(chunk: &[u8]) -> Result<Vec<u8>, FrameError> {
    if chunk.len() > MAX_RECEIVED_LEN {
        return Err(FrameError::Oversized);
    }
    let mut payload = vec![0u8; chunk.len()];
    let report = cobs::decode(chunk, &mut payload).map_err(|_| FrameError::BadCobs)?;
    payload.truncate(report.frame_size());
    if payload.len() < HEADER_LEN + CRC_LEN {
        return Err(FrameError::BadLength);
    }
    let (content, crc) = payload.split_at(payload.len() - CRC_LEN);
    if crc32(content) != u32::from_le_bytes(crc.try_into().expect("4 bytes")) {
        return Err(FrameError::BadCrc);
    }
    if content[0] != PROTOCOL_VERSION {
        return Err(FrameError::BadVersion);
    }
    let Some(kind) = MessageType::from_code(content[1]) else {
        return Err(FrameError::UnknownType);
    };
    let body = content.len() - HEADER_LEN;
    // Sample and Command: the joint-count byte first (here 2 joints).
    if kind == MessageType::Sample || kind == MessageType::Command {
        match content.get(HEADER_LEN) {
            None => return Err(FrameError::BadLength),
            Some(&j) if j != 2 => return Err(FrameError::JointCount),
            Some(_) => {}
        }
    }
    if body != kind.body_len(2) && Some(body) != kind.extended_body_len(2) {
        return Err(FrameError::BadLength);
    }
    if kind == MessageType::Status && content[HEADER_LEN] > 3 {
        return Err(FrameError::BadField);
    }
    Ok(payload)
}

/// The model's outcomes for a whole stream: one per non-empty chunk ended by
/// a delimiter, plus an oversized trailing partial chunk.
fn model_stream(stream: &[u8]) -> Vec<Result<Vec<u8>, FrameError>> {
    let mut chunks: Vec<&[u8]> = stream.split(|&b| b == 0).collect();
    let tail = chunks.pop().unwrap_or_default();
    let mut out: Vec<_> = chunks
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(model)
        .collect();
    if tail.len() > MAX_RECEIVED_LEN {
        out.push(Err(FrameError::Oversized));
    }
    out
}

/// A yielded frame as its payload (the bytes its CRC covers, and the CRC).
fn payload_of(frame: &Frame) -> Vec<u8> {
    let bytes = encode(frame);
    let mut payload = vec![0u8; bytes.len()];
    let report = cobs::decode(&bytes, &mut payload).expect("valid");
    payload.truncate(report.frame_size());
    payload
}

fn normalise(out: Vec<Result<Frame, FrameError>>) -> Vec<Result<Vec<u8>, FrameError>> {
    out.into_iter().map(|r| r.map(|f| payload_of(&f))).collect()
}

/// Streams that mix good frames with every kind of damage.
fn stream() -> impl Strategy<Value = Vec<u8>> {
    let frame =
        (any::<u32>(), message_with(any_f32())).prop_map(|(s, m)| encode(&Frame::<2>::new(s, m)));
    let segment = prop_oneof![
        4 => frame.clone(),
        2 => (frame.clone(), any::<prop::sample::Index>(), 1u8..=255).prop_map(|(mut f, i, x)| {
            let i = i.index(f.len());
            f[i] ^= x;
            f
        }),
        1 => (frame, any::<prop::sample::Index>()).prop_map(|(f, i)| f[..i.index(f.len())].to_vec()),
        1 => prop::collection::vec(any::<u8>(), 0..80),
        1 => prop::collection::vec(Just(0u8), 1..3),
        1 => prop::collection::vec(1u8..=255, 50..200),
        1 => (any::<u8>(), any::<u8>(), prop::collection::vec(any::<u8>(), 0..50))
            .prop_map(|(v, t, body)| raw_frame(v, t, 0, &body)),
    ];
    prop::collection::vec(segment, 0..24).prop_map(|s| s.concat())
}

fn check_against_model(stream: &[u8]) -> Result<(), TestCaseError> {
    let mut acc = Accumulator::new();
    let got = acc.feed_all(stream);
    let ok = got.iter().filter(|r| r.is_ok()).count();
    let mut dropped = DropCounts::default();
    for e in got.iter().filter_map(|r| r.err()) {
        dropped.count(e);
    }
    prop_assert_eq!(
        acc.stats(),
        RxStats {
            frames_ok: u32::try_from(ok).expect("small"),
            dropped
        }
    );
    // Every yielded frame's payload passed the model's CRC check (it is the
    // payload of its chunk), and every drop has the model's reason.
    prop_assert_eq!(normalise(got), model_stream(stream));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// Arbitrary bytes: no panic, and exactly the model's outcomes.
    #[test]
    fn arbitrary_bytes_match_the_model(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        check_against_model(&bytes)?;
    }

    /// Mixed streams of good and damaged frames: exactly the model's
    /// outcomes, so every intact frame after a delimiter comes out.
    #[test]
    fn mixed_streams_match_the_model(stream in stream()) {
        check_against_model(&stream)?;
    }

    /// The same stream fed in random chunk sizes gives the same outcomes and
    /// the same counts as fed whole.
    #[test]
    fn chunking_does_not_matter(
        stream in stream(),
        sizes in prop::collection::vec(1usize..70, 1..64),
    ) {
        let mut whole = Accumulator::new();
        let expected = normalise(whole.feed_all(&stream));
        let mut chunked = Accumulator::new();
        let mut got = Vec::new();
        let mut rest = &stream[..];
        for size in sizes.iter().cycle() {
            if rest.is_empty() {
                break;
            }
            let (chunk, tail) = rest.split_at((*size).min(rest.len()));
            got.extend(chunked.feed_all(chunk));
            got.extend(chunked.feed_all(&[]));
            rest = tail;
        }
        prop_assert_eq!(normalise(got), expected);
        prop_assert_eq!(chunked.stats(), whole.stats());
    }
}
