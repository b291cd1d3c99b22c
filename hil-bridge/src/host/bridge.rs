//! The host's controller: each step goes over a [`Transport`] to a device.

use std::collections::VecDeque;
use std::fmt;
use std::io;
use std::time::{Duration, Instant};

use controller_core::{Controller, StepInput, StepOutput};
use nalgebra::SVector;

mod check;
mod config;

use check::{check, Refusal};
pub use config::{link_status, BridgeConfig, BridgeError};

use super::pipe::Transport;
use super::stats::{LinkStats, Rtt};
use crate::accumulator::{Accumulator, Feed};
use crate::frame::Frame;
use crate::message::joint_byte;
use crate::message::{
    Command, Configure, DeviceState, ErrorCode, ErrorReport, LinkFlags, Message, Options, Sample,
    StatusReport,
};

/// How many recent `Sample` sequence numbers the host remembers, to tell a
/// late or duplicated `Command` from one for a `Sample` it never sent.
const RECENT_SAMPLES: usize = 64;

/// A [`Controller<f64, N>`] of `N` joints (default 2) whose steps run on a
/// device over a [`Transport`]; see the [module](super) docs for the
/// policy on missing replies.
#[derive(Debug)]
pub struct BridgeController<T, const N: usize = 2> {
    transport: T,
    config: BridgeConfig,
    rx: Accumulator<N>,
    tx_seq: u32,
    /// The sequence number of the current step's `Sample`.
    sample_seq: Option<u32>,
    /// The last [`RECENT_SAMPLES`] `Sample` sequence numbers sent, newest
    /// last, each with whether its `Command` was received.
    recent: VecDeque<(u32, bool)>,
    last_torque: [f32; N],
    missed_in_row: u32,
    stats: LinkStats,
    rtt: Rtt,
    last_status: Option<StatusReport>,
    last_error: Option<ErrorReport>,
    /// When the next paced `Sample` is due.
    next_send: Option<Instant>,
    /// When the previous `Sample` was first sent (paced runs).
    last_send: Option<Instant>,
    /// Gaps between consecutive paced `Sample` sends.
    gaps: Rtt,
    /// The first transport failure; after it no step touches the link.
    failure: Option<String>,
    /// The device accepted [`Options::TELEMETRY`].
    telemetry: bool,
    /// `Command::step_cycles` of the accepted replies that measured one.
    step_cycles: Vec<u32>,
}

impl<T: Transport, const N: usize> BridgeController<T, N> {
    /// Connects: sends a lone 0x00 and `Ping`, then `Configure` and `Arm`
    /// (each retried up to [`BridgeConfig::request_attempts`] times), and
    /// returns the bridge armed.
    pub fn connect(transport: T, config: BridgeConfig) -> Result<Self, BridgeError> {
        let mut bridge = Self {
            transport,
            config,
            rx: Accumulator::new(),
            tx_seq: 0,
            sample_seq: None,
            recent: VecDeque::with_capacity(RECENT_SAMPLES),
            last_torque: [0.0; N],
            missed_in_row: 0,
            stats: LinkStats::default(),
            rtt: Rtt::default(),
            last_status: None,
            last_error: None,
            next_send: None,
            last_send: None,
            gaps: Rtt::default(),
            failure: None,
            telemetry: false,
            step_cycles: Vec::new(),
        };
        bridge.transport.send(&[0])?;
        bridge.ping()?;
        let configure = |options| {
            Message::Configure(Configure {
                joints: const { joint_byte(N) },
                controller: config.controller,
                param_set: config.param_set,
                sample_time_us: config.sample_time_us,
                options,
            })
        };
        let disarmed = Some(DeviceState::Disarmed);
        if config.telemetry {
            // A device without the extension refuses the option, or (a
            // protocol 1.0 device) drops the 8-byte body unanswered: then
            // the plain Configure.
            match bridge.request(configure(Options::TELEMETRY), disarmed) {
                Ok(_) => bridge.telemetry = true,
                Err(BridgeError::NoAnswer(_)) => {}
                Err(BridgeError::Refused(e)) if e.code == ErrorCode::UNSUPPORTED_OPTION => {}
                Err(e) => return Err(e),
            }
        }
        if !bridge.telemetry {
            bridge.request(configure(Options::NONE), disarmed)?;
        }
        bridge.arm()?;
        Ok(bridge)
    }

    /// Whether the device sends [`Telemetry`](crate::Telemetry) (asked for
    /// with [`BridgeConfig::telemetry`] and accepted).
    pub fn telemetry(&self) -> bool {
        self.telemetry
    }

    /// Sends `Arm` until the device reports `Armed` (the way out of the
    /// safe state; the device resets its controller); the host forgets the
    /// held torque.
    pub fn arm(&mut self) -> Result<StatusReport, BridgeError> {
        self.last_torque = [0.0; N];
        self.missed_in_row = 0;
        self.request(Message::Arm, Some(DeviceState::Armed))
    }

    /// Sends `Disarm` until the device answers with a `Status` (state
    /// `Disarmed`, or `Unconfigured` if it never was configured).
    pub fn disarm(&mut self) -> Result<StatusReport, BridgeError> {
        self.request(Message::Disarm, None)
    }

    /// Asks the device for its state and counters.
    pub fn ping(&mut self) -> Result<StatusReport, BridgeError> {
        self.request(Message::Ping, None)
    }

    /// The link's counters so far.
    pub fn stats(&self) -> LinkStats {
        let mut s = self.stats;
        s.corrupt = self.rx.stats().dropped;
        s.latency = self.rtt.summary();
        s.send_gap = self.gaps.summary();
        s
    }

    /// The first transport failure of a step (an I/O error, the peer
    /// closed the link, a lockstep device dead), `None` while the link
    /// works. After it every step outputs the missing-reply policy's
    /// torque without touching the link.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// Why the link failed, in one line: a transport failure, or more than
    /// `max_missing_share` (0..1) of the steps without an applicable reply
    /// (missing or refused). `None` for a good link.
    pub fn link_failure(&self, max_missing_share: f64) -> Option<String> {
        if let Some(f) = &self.failure {
            return Some(f.clone());
        }
        let s = &self.stats;
        let share = s.replies_missing as f64 / s.steps.max(1) as f64;
        (share > max_missing_share).then(|| {
            format!(
                "{} of {} replies missing or refused ({:.2} %; {} refused), more than the {} % allowed",
                s.replies_missing,
                s.steps,
                100.0 * share,
                s.refused.total(),
                100.0 * max_missing_share
            )
        })
    }

    /// The step cost the device measured (`Command::step_cycles`, in its
    /// counter's unit), one per accepted reply that carried one (non-zero),
    /// in order.
    pub fn step_cycles(&self) -> &[u32] {
        &self.step_cycles
    }

    /// Counts a transport failure the caller saw outside a step (in
    /// [`LinkStats::io_errors`]) and records it as the link's failure.
    pub fn count_io_error(&mut self, what: &dyn fmt::Display) {
        self.stats.io_errors += 1;
        self.failure.get_or_insert_with(|| what.to_string());
    }

    /// The last `Status` report received.
    pub fn last_status(&self) -> Option<StatusReport> {
        self.last_status
    }

    /// The last `Error` report received (a watchdog timeout, say).
    pub fn last_error(&self) -> Option<ErrorReport> {
        self.last_error
    }

    /// The transport.
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// The transport, mutably.
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    fn send(&mut self, message: Message<N>) -> io::Result<u32> {
        let seq = self.tx_seq;
        self.tx_seq = self.tx_seq.wrapping_add(1);
        self.transport.send(&Frame::new(seq, message).to_vec())?;
        self.stats.frames_sent += 1;
        Ok(seq)
    }

    /// Sends `message` and waits for a `Status` (with state `want`, if
    /// given) or an `Error`, retrying.
    fn request(
        &mut self,
        message: Message<N>,
        want: Option<DeviceState>,
    ) -> Result<StatusReport, BridgeError> {
        for _ in 0..self.config.request_attempts.max(1) {
            let seq = self.send(message)?;
            let deadline = Instant::now() + self.config.request_timeout;
            while let Some(frames) = self.receive(deadline)? {
                for frame in frames {
                    match frame.message {
                        Message::Status(r) if want.is_none_or(|s| s == r.state) => return Ok(r),
                        // The watchdog's unasked `Error` names the last
                        // sample, not this request.
                        Message::Error(e)
                            if e.ref_seq == seq && e.code != ErrorCode::WATCHDOG_TIMEOUT =>
                        {
                            return Err(BridgeError::Refused(e))
                        }
                        _ => {}
                    }
                }
            }
        }
        Err(BridgeError::NoAnswer(message.kind()))
    }

    /// Waits until `deadline` for bytes and returns the frames they
    /// complete (also filing `Status`, `Error` and stray `Command` frames);
    /// `None` when nothing more arrived.
    fn receive(&mut self, deadline: Instant) -> io::Result<Option<Vec<Frame<N>>>> {
        let mut buf = [0u8; 256];
        let timeout = deadline.saturating_duration_since(Instant::now());
        let n = self.transport.recv(&mut buf, timeout)?;
        if n == 0 {
            return Ok(None);
        }
        let mut frames = Vec::new();
        let mut rest = buf.get(..n).unwrap_or_default();
        loop {
            match self.rx.feed(rest) {
                Feed::Consumed => break,
                Feed::Dropped { remaining, .. } => rest = remaining,
                Feed::Frame { frame, remaining } => {
                    rest = remaining;
                    self.stats.frames_received += 1;
                    match frame.message {
                        Message::Status(r) => self.last_status = Some(r),
                        Message::Error(e) => {
                            self.last_error = Some(e);
                            self.stats.errors += 1;
                        }
                        _ => {}
                    }
                    frames.push(frame);
                }
            }
        }
        Ok(Some(frames))
    }

    /// Classifies a `Command`: `true` when it answers the current sample
    /// for the first time and passes [`check`]. A `Command` for no
    /// `Sample` this host sent (recently) is refused as unsolicited.
    fn accept(&mut self, c: &Command<N>) -> bool {
        let current = self.sample_seq;
        let Some(entry) = self.recent.iter_mut().find(|(s, _)| *s == c.sample_seq) else {
            self.stats.refused.unsolicited += 1;
            return false;
        };
        if entry.1 {
            self.stats.duplicates += 1;
            return false;
        }
        entry.1 = true;
        if current != Some(c.sample_seq) {
            self.stats.late += 1;
            return false;
        }
        match check(c, self.config.torque_limit) {
            Ok(()) => true,
            Err(r) => {
                let n = &mut self.stats.refused;
                match r {
                    Refusal::NonFinite => n.non_finite += 1,
                    Refusal::OverLimit => n.over_limit += 1,
                    Refusal::Inconsistent => n.inconsistent += 1,
                }
                false
            }
        }
    }

    /// With [`BridgeConfig::pace`], waits until the next sample is due:
    /// sleeps to [`BridgeConfig::pace_spin`] before it, then spins (never
    /// to catch up: a late sample goes at once and the schedule restarts
    /// from it); records the gap since the previous send.
    fn pace(&mut self) {
        if !self.config.pace {
            return;
        }
        let now = Instant::now();
        let due = self.next_send.unwrap_or(now);
        if let Some(nap) = due
            .checked_sub(self.config.pace_spin)
            .and_then(|wake| wake.checked_duration_since(now))
        {
            std::thread::sleep(nap);
        }
        while Instant::now() < due {
            std::hint::spin_loop();
        }
        let sent = Instant::now();
        if let Some(prev) = self.last_send {
            self.gaps.record(sent - prev);
        }
        self.last_send = Some(sent);
        self.next_send = Some(due.max(sent) + self.sample_period());
    }

    /// Sends the sample and waits for its `Command` (the first that
    /// [`accept`](Self::accept)s, or a refusal); in lockstep re-sends the
    /// same frame every reply timeout until then.
    fn exchange(&mut self, sample: Sample<N>) -> io::Result<Option<Command<N>>> {
        self.pace();
        let seq = self.tx_seq;
        self.tx_seq = self.tx_seq.wrapping_add(1);
        let frame = Frame::new(seq, Message::Sample(sample)).to_vec();
        self.sample_seq = Some(seq);
        if self.recent.len() == RECENT_SAMPLES {
            self.recent.pop_front();
        }
        self.recent.push_back((seq, false));
        let first = Instant::now();
        loop {
            self.transport.send(&frame)?;
            self.stats.frames_sent += 1;
            let deadline = Instant::now() + self.config.reply_timeout;
            let refused_before = self.stats.refused.total();
            let mut reply = None;
            while let Some(frames) = self.receive(deadline)? {
                // Every frame of the batch is classified (a duplicate right
                // behind the reply is counted).
                for frame in frames {
                    if let Message::Command(c) = frame.message {
                        if self.accept(&c) {
                            self.rtt.record(first.elapsed());
                            reply = Some(c);
                        }
                    }
                }
                if reply.is_some() {
                    return Ok(reply);
                }
                if self.stats.refused.total() != refused_before
                    && self.recent.back().is_some_and(|&(_, answered)| answered)
                {
                    // The device answered this sample, unacceptably: asking
                    // again would bring the same answer.
                    return Ok(None);
                }
            }
            match self.config.lockstep {
                Some(dead) if first.elapsed() < dead => self.stats.resent += 1,
                Some(dead) => {
                    return Err(io::Error::new(
                        io::ErrorKind::TimedOut,
                        format!("no answer to Sample {seq} for {dead:?}: the device is dead"),
                    ))
                }
                None => return Ok(None),
            }
        }
    }

    fn sample_period(&self) -> Duration {
        Duration::from_micros(u64::from(self.config.sample_time_us))
    }
}

/// `x as f32` per element, as `Real::c` rounds for an `f32` controller.
fn narrow<const N: usize>(v: &SVector<f64, N>) -> [f32; N] {
    v.map(|x| x as f32).into()
}

/// Exact widening per element.
fn widen<const N: usize>(v: [f32; N]) -> SVector<f64, N> {
    SVector::from(v).map(f64::from)
}

impl<T: Transport, const N: usize> Controller<f64, N> for BridgeController<T, N> {
    fn step(&mut self, input: &StepInput<f64, N>) -> StepOutput<f64, N> {
        let sample = Sample {
            t: input.t as f32,
            q: narrow(&input.q),
            dq: narrow(&input.dq),
            qd: narrow(&input.qd),
            dqd: narrow(&input.dqd),
            ddqd: narrow(&input.ddqd),
        };
        self.stats.steps += 1;
        let reply = if self.failure.is_some() {
            None
        } else {
            self.exchange(sample).unwrap_or_else(|e| {
                self.count_io_error(&format_args!("transport error in a step: {e}"));
                None
            })
        };
        let out = match reply {
            Some(c) => {
                self.missed_in_row = 0;
                self.last_torque = c.torque;
                self.stats.commands += 1;
                if c.step_cycles != 0 {
                    self.step_cycles.push(c.step_cycles);
                }
                let mut out = StepOutput::safe(c.status);
                out.torque = widen(c.torque);
                out.s = widen(c.s);
                if let Some(t) = c.telemetry {
                    out.tau_hat = widen(t.tau_hat);
                    out.gain1 = widen(t.k1);
                    out.gain2 = widen(t.k2);
                }
                if c.flags.contains(LinkFlags::DISARMED) {
                    self.stats.device_safe += 1;
                    out.status.insert(link_status::DEVICE_SAFE);
                }
                out
            }
            None => {
                self.stats.replies_missing += 1;
                self.missed_in_row = self.missed_in_row.saturating_add(1);
                if self.missed_in_row <= self.config.hold_samples {
                    self.stats.held += 1;
                    let mut out = StepOutput::safe(link_status::REPLY_HELD);
                    out.torque = widen(self.last_torque);
                    out
                } else {
                    self.stats.zeroed += 1;
                    self.last_torque = [0.0; N];
                    StepOutput::safe(link_status::REPLY_LOST)
                }
            }
        };
        let period = self.sample_period();
        self.transport.advance(period);
        out
    }

    /// Disarms and re-arms the device (which resets its controller); a
    /// failure leaves the device in the safe state and is counted in
    /// [`LinkStats::io_errors`].
    fn reset(&mut self) {
        if let Err(e) = self.disarm().and_then(|_| self.arm()) {
            self.count_io_error(&format_args!("reset: {e}"));
        }
    }

    fn sample_time(&self) -> f64 {
        f64::from(self.config.sample_time_us) * 1e-6
    }
}
