//! The frame accumulator against arbitrary bytes in arbitrary chunking.
//!
//! Input: the first byte sets the chunk length (1 to 64) the rest is fed
//! in. Checked: no panic; the frames that come out are exactly those of
//! the delimited chunks that pass every check when decoded on their own
//! (`Frame::decode`: COBS, length, CRC-32, version, type, joint count,
//! fields; frames of 2 joints), in
//! order; every other non-empty chunk is counted as dropped.
//!
//! ```text
//! cd hil-bridge/fuzz && cargo +nightly fuzz run decoder corpus/decoder seeds -- -max_total_time=60
//! ```
#![no_main]

use hil_bridge::{Accumulator, Feed, Frame, MAX_RECEIVED_LEN};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, stream)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(first % 64) + 1;

    // The accumulator, fed in chunks.
    let mut acc = Accumulator::<2>::new();
    let mut frames = Vec::new();
    for piece in stream.chunks(chunk) {
        let mut rest = piece;
        loop {
            match acc.feed(rest) {
                Feed::Consumed => break,
                Feed::Frame { frame, remaining } => {
                    frames.push(frame);
                    rest = remaining;
                }
                Feed::Dropped { remaining, .. } => rest = remaining,
            }
        }
    }

    // The oracle: each delimited chunk decoded alone.
    let mut parts: Vec<&[u8]> = stream.split(|&b| b == 0).collect();
    let tail = parts.pop().unwrap_or_default();
    let mut expected = Vec::new();
    let mut bad = 0u32;
    for part in parts.into_iter().filter(|p| !p.is_empty()) {
        match Frame::<2>::decode(part) {
            Ok(f) => expected.push(f),
            Err(_) => bad += 1,
        }
    }
    if tail.len() > MAX_RECEIVED_LEN {
        bad += 1;
    }
    // NaN fields compare unequal: compare the encodings.
    let enc = |f: &Frame| {
        let mut b = [0u8; hil_bridge::MAX_FRAME_LEN];
        let n = f.encode(&mut b).expect("fits");
        b[..n].to_vec()
    };
    let got: Vec<_> = frames.iter().map(enc).collect();
    let want: Vec<_> = expected.iter().map(enc).collect();
    assert_eq!(got, want);
    assert_eq!(acc.stats().dropped.total(), bad);
});
