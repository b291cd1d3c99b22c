//! The controller side: a sans-I/O device loop around a
//! [`Controller<f32, N>`] of `N` joints (default 2), with the watchdog.
//!
//! The firmware (or a host test) owns the I/O. It hands received bytes to
//! [`Device::receive`], which decodes at most one frame per call and writes
//! at most one answer frame into a caller buffer, and it calls
//! [`Device::poll`] at least once per sample period (from a timer, say),
//! which runs the watchdog and the heartbeat. The torque to apply is
//! [`Device::torque`].
//!
//! Time is the device's own: a [`TickSource`] (a hardware timer on the
//! board, a fake clock in tests). The watchdog expires when, armed, no valid
//! `Sample` arrived for more than `watchdog_periods` sample periods (default
//! 3) of that time base; the device then holds zero torque in the latched
//! state [`DeviceState::Tripped`], which only an `Arm` leaves. See
//! `docs/protocol.md` for the state machine.

use core::num::{NonZeroU32, NonZeroU64};

use controller_core::{Controller, Status, StepInput};

use crate::accumulator::{Accumulator, Feed};
use crate::frame::Frame;
use crate::message::joint_byte;
use crate::message::{
    Command, Configure, ControllerId, DeviceState, ErrorCode, ErrorReport, LinkFlags, Message,
    Options, Sample, StatusReport, Telemetry,
};

/// The device's time base.
pub trait TickSource {
    /// Ticks per second of [`TickSource::now`].
    fn ticks_per_second(&self) -> u32;

    /// Ticks since an arbitrary origin, monotonic (a board extends a 32-bit
    /// hardware timer to 64 bits).
    fn now(&mut self) -> u64;

    /// A free-running 32-bit CPU cycle counter (the Cortex-M DWT `CYCCNT`),
    /// read around each controller step for [`Command::step_cycles`]; `None`
    /// (the default) when the target has none.
    fn cycles(&mut self) -> Option<u32> {
        None
    }
}

/// What a device runs and how its watchdog and heartbeat are set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DeviceConfig {
    /// The controller this device runs; `Configure` must name it.
    pub controller: ControllerId,
    /// The parameter set the controller was built with; `Configure` must
    /// name it.
    pub param_set: u16,
    /// Watchdog timeout in sample periods (of `Configure`'s sample time).
    pub watchdog_periods: NonZeroU32,
    /// Heartbeat period in ticks: [`Device::poll`] sends a `Status` report
    /// this often; `None` for no heartbeat.
    pub heartbeat_ticks: Option<NonZeroU64>,
}

impl DeviceConfig {
    /// The default watchdog timeout: 3 sample periods.
    pub const DEFAULT_WATCHDOG_PERIODS: NonZeroU32 = match NonZeroU32::new(3) {
        Some(n) => n,
        None => NonZeroU32::MIN,
    };

    /// A device running `controller` with `param_set`, the default watchdog
    /// (3 sample periods) and no heartbeat.
    pub const fn new(controller: ControllerId, param_set: u16) -> Self {
        Self {
            controller,
            param_set,
            watchdog_periods: Self::DEFAULT_WATCHDOG_PERIODS,
            heartbeat_ticks: None,
        }
    }
}

/// The result of one [`Device::receive`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Received<'a> {
    /// Bytes of the answer frame written to the output buffer (0: none).
    pub written: usize,
    /// The unconsumed input, to pass to the next call.
    pub remaining: &'a [u8],
}

/// The device loop for an arm of `N` joints (default 2); see the
/// [module](self) docs.
#[derive(Debug)]
pub struct Device<C, K, const N: usize = 2> {
    controller: C,
    ticks: K,
    config: DeviceConfig,
    rx: Accumulator<N>,
    state: DeviceState,
    /// Watchdog timeout in ticks, set by an accepted `Configure`.
    timeout_ticks: u64,
    /// When the last valid `Sample` (or the `Arm`) arrived.
    last_sample_tick: u64,
    last_heartbeat_tick: u64,
    /// The torque held until the next sample.
    torque: [f32; N],
    tx_seq: u32,
    last_rx_seq: Option<u32>,
    /// The `seq` of the last `Sample` stepped (the one that last fed the
    /// watchdog), 0 before any.
    last_sample_seq: u32,
    seq_gaps: u32,
    watchdog_trips: u32,
    /// A sequence gap not yet reported in a `Command`.
    gap_pending: bool,
    /// The drop total last reported in a `Command`.
    drops_reported: u32,
    /// The answer to the last `Sample` stepped while armed, re-sent (the
    /// controller not stepped again) when that `Sample` arrives again;
    /// cleared on every state change ([`Device::enter`]).
    last_command: Option<Command<N>>,
    /// The accepted `Configure` asked for [`Options::TELEMETRY`].
    telemetry: bool,
}

impl<C: Controller<f32, N>, K: TickSource, const N: usize> Device<C, K, N> {
    /// The longest answer frame ([`Frame::MAX_LEN`] of `N`): an `out`
    /// buffer of this length holds every answer.
    pub const MAX_ANSWER_LEN: usize = Frame::<N>::MAX_LEN;

    /// A device, `Unconfigured` with zero torque, running `controller` on
    /// the time base `ticks`.
    pub fn new(controller: C, ticks: K, config: DeviceConfig) -> Self {
        Self {
            controller,
            ticks,
            config,
            rx: Accumulator::new(),
            state: DeviceState::Unconfigured,
            timeout_ticks: 0,
            last_sample_tick: 0,
            last_heartbeat_tick: 0,
            torque: [0.0; N],
            tx_seq: 0,
            last_rx_seq: None,
            last_sample_seq: 0,
            seq_gaps: 0,
            watchdog_trips: 0,
            gap_pending: false,
            drops_reported: 0,
            last_command: None,
            telemetry: false,
        }
    }

    /// Consumes received bytes up to the end of the first frame they
    /// complete, handles a good one, and writes its answer (if any) into
    /// `out`. Call again with [`Received::remaining`] until it is empty.
    ///
    /// Answers: `Sample` gets a `Command`; `Configure`, `Arm`, `Disarm` and
    /// `Ping` get a `Status` report, or an `Error` when refused; a
    /// device-to-host message type gets an `Error`. A dropped frame gets no
    /// answer (it is counted and flagged in the next `Command`).
    ///
    /// `out` must hold [`Device::MAX_ANSWER_LEN`] bytes (the firmware's
    /// `[0u8; MAX_FRAME_LEN]` for 2 joints, `[0u8; max_frame_len(N)]` in
    /// general); an answer that does not fit is not sent (`written` 0).
    pub fn receive<'a>(&mut self, input: &'a [u8], out: &mut [u8]) -> Received<'a> {
        match self.rx.feed(input) {
            Feed::Consumed => Received {
                written: 0,
                remaining: &[],
            },
            Feed::Dropped { remaining, .. } => Received {
                written: 0,
                remaining,
            },
            Feed::Frame { frame, remaining } => {
                let answer = self.handle(frame);
                Received {
                    written: self.send(answer, out),
                    remaining,
                }
            }
        }
    }

    /// Runs the watchdog and the heartbeat; call at least once per sample
    /// period. Writes into `out` and returns the length of an `Error`
    /// (`WATCHDOG_TIMEOUT`) frame when the watchdog expires now, else of a
    /// `Status` report when a heartbeat is due, else 0.
    pub fn poll(&mut self, out: &mut [u8]) -> usize {
        let now = self.ticks.now();
        if let Some(elapsed) = self.watchdog_expired(now) {
            self.trip();
            let report = ErrorReport {
                code: ErrorCode::WATCHDOG_TIMEOUT,
                ref_seq: self.last_sample_seq,
                detail: u32::try_from(elapsed).unwrap_or(u32::MAX),
            };
            return self.send(Message::Error(report), out);
        }
        if let Some(period) = self.config.heartbeat_ticks {
            if now.saturating_sub(self.last_heartbeat_tick) >= period.get() {
                self.last_heartbeat_tick = now;
                return self.send(Message::Status(self.status_report()), out);
            }
        }
        0
    }

    /// The torque to apply now: the last command while armed, zero in every
    /// other state.
    pub fn torque(&self) -> [f32; N] {
        self.torque
    }

    /// The device's state.
    pub fn state(&self) -> DeviceState {
        self.state
    }

    /// The watchdog timeout in ticks, `None` before an accepted `Configure`.
    pub fn watchdog_timeout_ticks(&self) -> Option<u64> {
        (self.state != DeviceState::Unconfigured).then_some(self.timeout_ticks)
    }

    /// The state and counters, as a `Status` frame carries them.
    pub fn status_report(&self) -> StatusReport {
        let rx = self.rx.stats();
        StatusReport {
            state: self.state,
            flags: self.flags(),
            last_sample_seq: self.last_sample_seq,
            frames_ok: rx.frames_ok,
            seq_gaps: self.seq_gaps,
            watchdog_trips: self.watchdog_trips,
            dropped: rx.dropped,
        }
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The time base (a test advances its fake clock through this).
    pub fn ticks_mut(&mut self) -> &mut K {
        &mut self.ticks
    }

    /// The state table of `docs/protocol.md` section 8.2, one row per arm:
    /// the answer to a valid host frame and the transition it makes.
    fn handle(&mut self, frame: Frame<N>) -> Message<N> {
        let now = self.ticks.now();
        // Every valid host frame counts in the gap check, whatever its type.
        if let Some(prev) = self.last_rx_seq {
            if frame.seq != prev.wrapping_add(1) {
                self.seq_gaps = self.seq_gaps.saturating_add(1);
                self.gap_pending = true;
            }
        }
        self.last_rx_seq = Some(frame.seq);
        let refuse = |code: ErrorCode, detail: u32| -> Message<N> {
            Message::Error(ErrorReport {
                code,
                ref_seq: frame.seq,
                detail,
            })
        };
        use DeviceState::{Armed, Disarmed, Tripped, Unconfigured};
        match (self.state, frame.message) {
            (_, Message::Ping) => Message::Status(self.status_report()),
            (Armed, Message::Configure(_)) => refuse(ErrorCode::ARMED, 0),
            (_, Message::Configure(c)) => match self.on_configure(&c) {
                Ok(()) => Message::Status(self.status_report()),
                Err((code, detail)) => refuse(code, detail),
            },
            (Unconfigured, Message::Arm) => refuse(ErrorCode::NOT_CONFIGURED, 0),
            // A duplicated `Arm` does not reset a running controller.
            (Armed, Message::Arm) => Message::Status(self.status_report()),
            (Disarmed | Tripped, Message::Arm) => {
                self.controller.reset();
                // A new session: the host may number from anywhere.
                self.enter(Armed);
                self.last_sample_tick = now;
                Message::Status(self.status_report())
            }
            (Unconfigured, Message::Disarm) => Message::Status(self.status_report()),
            (Disarmed | Armed | Tripped, Message::Disarm) => {
                self.enter(Disarmed);
                Message::Status(self.status_report())
            }
            (Armed, Message::Sample(s)) => self.armed_sample(frame.seq, &s, now),
            // Every Sample outside Armed, new, duplicated or stale, gets the
            // safe reply: never a stored armed `Command`.
            (Unconfigured | Disarmed | Tripped, Message::Sample(_)) => {
                Message::Command(self.safe_command(frame.seq))
            }
            (_, Message::Command(_) | Message::Status(_) | Message::Error(_)) => refuse(
                ErrorCode::UNEXPECTED_MESSAGE,
                u32::from(frame.message.kind().code()),
            ),
        }
    }

    /// Moves to `state`: forgets the stored `Command` (a state change ends
    /// the run of samples it answered) and zeroes the torque outside
    /// `Armed`.
    fn enter(&mut self, state: DeviceState) {
        self.state = state;
        self.last_command = None;
        if state != DeviceState::Armed {
            self.torque = [0.0; N];
        }
    }

    /// A `Sample` while armed. The watchdog is checked first (a late sample
    /// does not rescue the link: it is answered in the safe state). Then a
    /// `Sample` that is not newer than the last one stepped is not stepped
    /// again and does not feed the watchdog: the duplicate of the last one
    /// gets the same `Command` again, an older one an `Error`
    /// (`STALE_SAMPLE`, detail: the last stepped sample's `seq`). A newer
    /// one (ahead by less than half the sequence space) is stepped.
    fn armed_sample(&mut self, seq: u32, sample: &Sample<N>, now: u64) -> Message<N> {
        if self.watchdog_expired(now).is_some() {
            self.trip();
            return Message::Command(self.safe_command(seq));
        }
        if let Some(last) = self.last_command {
            let ahead = seq.wrapping_sub(last.sample_seq);
            if ahead == 0 {
                return Message::Command(last);
            }
            if ahead >= 1 << 31 {
                return Message::Error(ErrorReport {
                    code: ErrorCode::STALE_SAMPLE,
                    ref_seq: seq,
                    detail: last.sample_seq,
                });
            }
        }
        self.last_sample_seq = seq;
        self.last_sample_tick = now;
        let flags = self.take_flags();
        let input = StepInput::from(sample);
        let c0 = self.ticks.cycles();
        let out = self.controller.step(&input);
        let c1 = self.ticks.cycles();
        self.torque = out.torque.into();
        let command = Command {
            sample_seq: seq,
            torque: self.torque,
            s: out.s.into(),
            step_cycles: match (c0, c1) {
                (Some(a), Some(b)) => b.wrapping_sub(a),
                _ => 0,
            },
            status: out.status,
            flags,
            telemetry: self.telemetry.then(|| Telemetry {
                tau_hat: out.tau_hat.into(),
                k1: out.gain1.into(),
                k2: out.gain2.into(),
            }),
        };
        self.last_command = Some(command);
        Message::Command(command)
    }

    /// The safe reply to a `Sample` outside `Armed`: zero torque and `s`,
    /// status 0, step_cycles 0, `DISARMED` (and `WATCHDOG` when
    /// `Tripped`); the controller is not stepped.
    fn safe_command(&mut self, seq: u32) -> Command<N> {
        Command {
            sample_seq: seq,
            torque: [0.0; N],
            s: [0.0; N],
            step_cycles: 0,
            status: Status::OK,
            flags: self.take_flags(),
            telemetry: self.telemetry.then_some(Telemetry::ZERO),
        }
    }

    /// The flags of a new `Command`, which reports (and so clears) the
    /// pending `RX_DROPPED` and `SEQ_GAP`.
    fn take_flags(&mut self) -> LinkFlags {
        let flags = self.flags();
        self.gap_pending = false;
        self.drops_reported = self.rx.stats().dropped.total();
        flags
    }

    /// Accepts a `Configure` (resets the controller, sets the watchdog
    /// timeout, leaves the device `Disarmed`) or refuses it with a code and
    /// detail.
    fn on_configure(&mut self, c: &Configure) -> Result<(), (ErrorCode, u32)> {
        if self.state == DeviceState::Armed {
            return Err((ErrorCode::ARMED, 0));
        }
        let joints = const { joint_byte(N) };
        if c.joints != joints {
            return Err((ErrorCode::JOINT_COUNT_MISMATCH, u32::from(joints)));
        }
        if c.controller != self.config.controller {
            return Err((
                ErrorCode::UNKNOWN_CONTROLLER,
                u32::from(self.config.controller.0),
            ));
        }
        if c.param_set != self.config.param_set {
            return Err((
                ErrorCode::UNKNOWN_PARAM_SET,
                u32::from(self.config.param_set),
            ));
        }
        let tps = self.ticks.ticks_per_second();
        let timeout = watchdog_ticks(c.sample_time_us, tps, self.config.watchdog_periods)
            .ok_or((ErrorCode::INVALID_SAMPLE_TIME, tps))?;
        // The controller's Ts in us, compared within 0.5 us (plus f32
        // rounding of the product for long sample times).
        let own_us = self.controller.sample_time() * 1.0e6;
        let tolerance = 0.5 + own_us * 1.0e-6;
        let diff = own_us - c.sample_time_us as f32;
        if !(-tolerance..=tolerance).contains(&diff) {
            // `as` saturates (and maps NaN to 0): a detail, never a wrap.
            return Err((ErrorCode::SAMPLE_TIME_MISMATCH, own_us as u32));
        }
        let supported = Options::TELEMETRY;
        if c.options.bits() & !supported.bits() != 0 {
            return Err((ErrorCode::UNSUPPORTED_OPTION, u32::from(supported.bits())));
        }
        self.telemetry = c.options.contains(Options::TELEMETRY);
        self.controller.reset();
        self.timeout_ticks = timeout;
        self.enter(DeviceState::Disarmed);
        Ok(())
    }

    /// `Some(ticks since the last valid sample)` when armed and that is more
    /// than the timeout.
    fn watchdog_expired(&self, now: u64) -> Option<u64> {
        let elapsed = now.saturating_sub(self.last_sample_tick);
        (self.state == DeviceState::Armed && elapsed > self.timeout_ticks).then_some(elapsed)
    }

    fn trip(&mut self) {
        self.enter(DeviceState::Tripped);
        self.watchdog_trips = self.watchdog_trips.saturating_add(1);
    }

    fn flags(&self) -> LinkFlags {
        let mut f = LinkFlags::NONE;
        if self.state != DeviceState::Armed {
            f.insert(LinkFlags::DISARMED);
        }
        if self.state == DeviceState::Tripped {
            f.insert(LinkFlags::WATCHDOG);
        }
        if self.rx.stats().dropped.total() != self.drops_reported {
            f.insert(LinkFlags::RX_DROPPED);
        }
        if self.gap_pending {
            f.insert(LinkFlags::SEQ_GAP);
        }
        f
    }

    /// Numbers and encodes `message` into `out`; returns its length.
    fn send(&mut self, message: Message<N>, out: &mut [u8]) -> usize {
        let frame = Frame::new(self.tx_seq, message);
        self.tx_seq = self.tx_seq.wrapping_add(1);
        // An `out` of MAX_ANSWER_LEN holds every frame (the frame tests
        // prove it); a shorter one gets nothing rather than a partial frame.
        frame.encode(out).unwrap_or(0)
    }
}

/// The watchdog timeout in ticks for a sample time of `us` microseconds:
/// `ceil(periods * us * tps / 1e6)`, saturated to `u64::MAX`. `None` when
/// the sample period is 0 or shorter than one tick.
fn watchdog_ticks(us: u32, tps: u32, periods: NonZeroU32) -> Option<u64> {
    // Products of u32 values in u128: below 2^96, no overflow.
    let period = u128::from(us) * u128::from(tps);
    if period < 1_000_000 {
        return None;
    }
    let timeout = (period * u128::from(periods.get())).div_ceil(1_000_000);
    Some(u64::try_from(timeout).unwrap_or(u64::MAX))
}
