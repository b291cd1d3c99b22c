//! The receive side: an accumulator that takes bytes in any chunking and
//! yields whole decoded frames (in the manner of postcard's
//! `CobsAccumulator`, on a fixed buffer inside it).
//!
//! Bytes are buffered up to the next 0x00 delimiter, then the buffer is
//! COBS-decoded and checked ([`Frame::decode`]). A frame that fails
//! any check is dropped and counted by reason ([`DropCounts`]); a frame that
//! grows past [`MAX_RECEIVED_LEN`] (182 bytes, the longest frame of any
//! joint count, so that a frame of another arm is told apart as
//! [`FrameError::JointCount`]) is dropped as
//! [`FrameError::Oversized`] at once and the bytes up to the next delimiter
//! are discarded. Either way decoding starts afresh after the next
//! delimiter, so the frame that follows is not lost. Empty frames (two
//! delimiters in a row, or a leading delimiter a sender uses to flush) are
//! skipped without counting.

use crate::frame::{Frame, FrameError, MAX_RECEIVED_LEN};
use crate::message::DropCounts;

/// What an accumulator has received: good frames and drops by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct RxStats {
    /// Frames decoded and yielded (saturating).
    pub frames_ok: u32,
    /// Frames dropped, by reason.
    pub dropped: DropCounts,
}

/// The result of one [`Accumulator::feed`] call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Feed<'a, const N: usize = 2> {
    /// All input was consumed without completing a frame (a partial frame
    /// stays buffered for the next call).
    Consumed,
    /// A frame was completed and decoded; `remaining` is the input after its
    /// delimiter, to feed next.
    Frame {
        /// The decoded frame.
        frame: Frame<N>,
        /// The unconsumed input.
        remaining: &'a [u8],
    },
    /// A frame was dropped (and counted); `remaining` is the unconsumed
    /// input.
    Dropped {
        /// Why.
        error: FrameError,
        /// The unconsumed input.
        remaining: &'a [u8],
    },
}

/// A frame accumulator for frames of `N` joints (default 2) on a fixed
/// buffer; see the [module](self) docs.
#[derive(Debug, Clone)]
pub struct Accumulator<const N: usize = 2> {
    buf: [u8; MAX_RECEIVED_LEN],
    len: usize,
    /// The current frame overflowed: discard up to the next delimiter.
    discarding: bool,
    stats: RxStats,
}

impl<const N: usize> Default for Accumulator<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Accumulator<N> {
    /// An empty accumulator.
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_RECEIVED_LEN],
            len: 0,
            discarding: false,
            stats: RxStats {
                frames_ok: 0,
                dropped: DropCounts::ZERO,
            },
        }
    }

    /// The counts of frames received and dropped so far.
    pub fn stats(&self) -> RxStats {
        self.stats
    }

    /// Consumes `input` up to and including the end of the first frame it
    /// completes (decoded or dropped), or all of it.
    pub fn feed<'a>(&mut self, input: &'a [u8]) -> Feed<'a, N> {
        let mut rest = input;
        loop {
            let mut parts = rest.splitn(2, |&b| b == 0);
            let run = parts.next().unwrap_or_default();
            let overflowed = self.append(run);
            let Some(after) = parts.next() else {
                return if overflowed {
                    self.dropped(FrameError::Oversized, &[])
                } else {
                    Feed::Consumed
                };
            };
            // A delimiter: the buffered bytes are one whole frame.
            rest = after;
            let was_discarding = core::mem::replace(&mut self.discarding, false);
            let len = core::mem::take(&mut self.len);
            if overflowed {
                return self.dropped(FrameError::Oversized, after);
            }
            if was_discarding || len == 0 {
                continue;
            }
            let decoded = self
                .buf
                .get_mut(..len)
                .map_or(Err(FrameError::Oversized), |f| Frame::decode(f));
            return match decoded {
                Ok(frame) => {
                    self.stats.frames_ok = self.stats.frames_ok.saturating_add(1);
                    Feed::Frame {
                        frame,
                        remaining: after,
                    }
                }
                Err(error) => self.dropped(error, after),
            };
        }
    }

    /// Every good frame of `input`, in order (drops are counted, not
    /// yielded); a trailing partial frame stays buffered.
    pub fn frames<'s, 'a>(&'s mut self, input: &'a [u8]) -> Frames<'s, 'a, N> {
        Frames {
            acc: self,
            rest: input,
        }
    }

    /// Every frame of `input` completed, decoded or dropped, in order (host
    /// side).
    #[cfg(feature = "std")]
    pub fn feed_all(&mut self, input: &[u8]) -> std::vec::Vec<Result<Frame<N>, FrameError>> {
        let mut out = std::vec::Vec::new();
        let mut rest = input;
        loop {
            match self.feed(rest) {
                Feed::Consumed => return out,
                Feed::Frame { frame, remaining } => {
                    out.push(Ok(frame));
                    rest = remaining;
                }
                Feed::Dropped { error, remaining } => {
                    out.push(Err(error));
                    rest = remaining;
                }
            }
        }
    }

    /// Appends a run of non-delimiter bytes; `true` when this run made the
    /// frame overflow (the frame is then discarded up to its delimiter).
    fn append(&mut self, run: &[u8]) -> bool {
        if self.discarding {
            return false;
        }
        let start = self.len;
        let end = start.checked_add(run.len());
        match end.and_then(|end| Some((end, self.buf.get_mut(start..end)?))) {
            Some((end, dst)) => {
                dst.copy_from_slice(run);
                self.len = end;
                false
            }
            None => {
                self.discarding = true;
                self.len = 0;
                true
            }
        }
    }

    fn dropped<'a>(&mut self, error: FrameError, remaining: &'a [u8]) -> Feed<'a, N> {
        self.stats.dropped.count(error);
        Feed::Dropped { error, remaining }
    }
}

/// The iterator of [`Accumulator::frames`].
#[derive(Debug)]
pub struct Frames<'s, 'a, const N: usize = 2> {
    acc: &'s mut Accumulator<N>,
    rest: &'a [u8],
}

impl<const N: usize> Iterator for Frames<'_, '_, N> {
    type Item = Frame<N>;

    fn next(&mut self) -> Option<Frame<N>> {
        loop {
            match self.acc.feed(self.rest) {
                Feed::Consumed => {
                    self.rest = &[];
                    return None;
                }
                Feed::Frame { frame, remaining } => {
                    self.rest = remaining;
                    return Some(frame);
                }
                Feed::Dropped { remaining, .. } => self.rest = remaining,
            }
        }
    }
}
