//! The link's counters, refusals, round-trip latencies and send gaps.

use std::time::Duration;

use crate::message::DropCounts;

/// A distribution of wall-clock durations: [`LinkStats::latency`] (the
/// round trip, first send of a `Sample` to receipt of its `Command`; for a
/// [`Loopback`](super::Loopback), the time the device took in the same
/// thread, encoding and decoding included) or [`LinkStats::send_gap`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Latency {
    /// Round trips measured.
    pub count: u64,
    /// Shortest.
    pub min: Duration,
    /// Median (the lower one for an even count).
    pub median: Duration,
    /// 99th percentile (nearest rank).
    pub p99: Duration,
    /// Longest.
    pub max: Duration,
}

/// What a [`BridgeController`](super::BridgeController) saw on its link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct LinkStats {
    /// Frames sent (lone delimiters not counted).
    pub frames_sent: u64,
    /// Good frames received, of every type.
    pub frames_received: u64,
    /// Frames received and dropped, by reason (the host accumulator's
    /// counts): none of them is acted upon.
    pub corrupt: DropCounts,
    /// Steps (samples) run.
    pub steps: u64,
    /// `Command` frames accepted: the first answer to the current sample,
    /// checked.
    pub commands: u64,
    /// Steps without an applicable `Command`: none arrived within the
    /// reply timeout, or the one that came was refused.
    pub replies_missing: u64,
    /// `Command` frames refused, by reason: never applied.
    pub refused: Refusals,
    /// `Sample` frames sent again in lockstep (same `seq`).
    pub resent: u64,
    /// Of those, steps that held the last torque.
    pub held: u64,
    /// Of those, steps that output zero torque (more than `hold_samples`
    /// missing in a row).
    pub zeroed: u64,
    /// `Command` frames for an earlier sample that had had no answer in
    /// time (ignored).
    pub late: u64,
    /// `Command` frames for a sample already answered (ignored).
    pub duplicates: u64,
    /// Accepted `Command` frames with the `DISARMED` flag (device in the
    /// safe state).
    pub device_safe: u64,
    /// `Error` frames received.
    pub errors: u64,
    /// Transport errors in steps, and failed resets.
    pub io_errors: u64,
    /// Round-trip latency of the accepted `Command` frames, `None` before
    /// the first.
    pub latency: Option<Latency>,
    /// Gaps between consecutive paced `Sample` sends (wall clock), `None`
    /// unpaced.
    pub send_gap: Option<Latency>,
}

/// `Command` frames the host refused, by reason (docs/protocol.md 8.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Refusals {
    /// A torque or `s` NaN or infinite.
    pub non_finite: u64,
    /// A torque beyond the host's limit.
    pub over_limit: u64,
    /// `DISARMED`, `WATCHDOG` or a controller fault flag with a non-zero
    /// torque.
    pub inconsistent: u64,
    /// For no `Sample` the host sent (among its last 64).
    pub unsolicited: u64,
}

impl Refusals {
    /// All refused frames.
    pub fn total(&self) -> u64 {
        self.non_finite + self.over_limit + self.inconsistent + self.unsolicited
    }
}

/// The round-trip times recorded so far.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rtt(Vec<Duration>);

impl Rtt {
    pub(crate) fn record(&mut self, d: Duration) {
        self.0.push(d);
    }

    pub(crate) fn summary(&self) -> Option<Latency> {
        let mut v = self.0.clone();
        v.sort_unstable();
        let n = v.len();
        // Nearest rank: the smallest value with at least p % at or below.
        let rank = |p: usize| v.get((n * p).div_ceil(100).saturating_sub(1)).copied();
        Some(Latency {
            count: n as u64,
            min: *v.first()?,
            median: rank(50)?,
            p99: rank(99)?,
            max: *v.last()?,
        })
    }
}
