//! The device's state table (docs/protocol.md section 8) against a small
//! reference model written from the document: random valid frame sequences
//! of every host message type, in any order, with duplicated, stale and
//! skipped sequence numbers, wrap-around, time steps and polls. Every answer,
//! the device's torque and its `Status` counters must be the model's.
//!
//! The controller is a counter (torque = number of steps since the last
//! reset, and the sample's `t`), so the model knows every torque exactly
//! and a second step of the same sample, or a missed reset, shows.

use controller_core::{Controller, Status, StepInput, StepOutput};
use hil_bridge::{
    Accumulator, Command, Configure, ControllerId, Device, DeviceConfig, DeviceState, ErrorCode,
    Frame, LinkFlags, Message, Options, Sample, TickSource, MAX_FRAME_LEN,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// Sample time of the device's controller, us; 1 MHz ticks: one period is
/// 1000 ticks and the default watchdog 3000.
const TS_US: u32 = 1000;
const TPS: u32 = 1_000_000;
const WATCHDOG_PERIODS: u64 = 3;
const ID: ControllerId = ControllerId::OFASTSMC_DIGITAL;

/// torque = (steps since reset, t), s = (t, 0).
#[derive(Debug, Default)]
struct Counter {
    steps: u32,
}

impl Controller<f32, 2> for Counter {
    fn step(&mut self, input: &StepInput<f32, 2>) -> StepOutput<f32, 2> {
        self.steps += 1;
        let mut out = StepOutput::safe(Status::OK);
        out.torque = Vector2::new(self.steps as f32, input.t);
        out.s = Vector2::new(input.t, 0.0);
        out.tau_hat = Vector2::new(1.0, 2.0);
        out.gain1 = Vector2::new(3.0, 4.0);
        out.gain2 = Vector2::new(5.0, input.t);
        out
    }
    fn reset(&mut self) {
        self.steps = 0;
    }
    fn sample_time(&self) -> f32 {
        TS_US as f32 * 1e-6
    }
}

struct Clock(u64);

impl TickSource for Clock {
    fn ticks_per_second(&self) -> u32 {
        TPS
    }
    fn now(&mut self) -> u64 {
        self.0
    }
}

/// One event of a sequence.
#[derive(Debug, Clone)]
enum Event {
    /// `Configure`: 0 valid, 1 unknown controller, 2 unknown parameter set,
    /// 3 sample time 0, 4 sample time mismatch, 5 valid with telemetry, 6
    /// an unknown option, 7 another joint count (6) and another controller.
    Configure(u8),
    Arm,
    Disarm,
    Ping,
    /// A `Sample` with the host's next `seq`.
    NewSample,
    /// The last `Sample` sent, again (same `seq`, same body).
    Duplicate,
    /// A `Sample` `k` behind the last one sent.
    Stale(u32),
    /// The host skips `k` sequence numbers (lost frames).
    Gap(u32),
    /// A device-to-host type sent to the device.
    Unexpected,
    /// The device's clock moves on by that many ticks.
    Advance(u64),
    /// `Device::poll`.
    Poll,
}

fn event() -> impl Strategy<Value = Event> {
    prop_oneof![
        3 => (0u8..8).prop_map(Event::Configure),
        3 => Just(Event::Arm),
        2 => Just(Event::Disarm),
        1 => Just(Event::Ping),
        10 => Just(Event::NewSample),
        3 => Just(Event::Duplicate),
        2 => (1u32..4).prop_map(Event::Stale),
        1 => (1u32..5).prop_map(Event::Gap),
        1 => Just(Event::Unexpected),
        6 => (0u64..2500).prop_map(Event::Advance),
        3 => Just(Event::Poll),
    ]
}

/// The reference model: section 8 as written.
#[derive(Debug)]
struct Model {
    state: DeviceState,
    timeout: u64,
    /// Tick of the `Arm` or of the last stepped `Sample`.
    r: u64,
    now: u64,
    /// The last stepped `Command` of this Armed run (cleared on every state
    /// change).
    stored: Option<Command>,
    /// Steps of the controller since its last reset.
    steps: u32,
    last_stepped_seq: u32,
    last_rx_seq: Option<u32>,
    seq_gaps: u32,
    trips: u32,
    /// The accepted `Configure` asked for telemetry.
    telemetry: bool,
}

impl Model {
    fn new() -> Self {
        Self {
            state: DeviceState::Unconfigured,
            timeout: 0,
            r: 0,
            now: 0,
            stored: None,
            steps: 0,
            last_stepped_seq: 0,
            last_rx_seq: None,
            seq_gaps: 0,
            trips: 0,
            telemetry: false,
        }
    }

    fn expired(&self) -> bool {
        self.state == DeviceState::Armed && self.now - self.r > self.timeout
    }

    fn enter(&mut self, s: DeviceState) {
        self.state = s;
        self.stored = None;
    }

    fn trip(&mut self) {
        self.enter(DeviceState::Tripped);
        self.trips += 1;
    }

    fn count_seq(&mut self, seq: u32) {
        if let Some(p) = self.last_rx_seq {
            if seq != p.wrapping_add(1) {
                self.seq_gaps += 1;
            }
        }
        self.last_rx_seq = Some(seq);
    }
}

/// What the model expects as the answer.
#[derive(Debug, PartialEq)]
enum Want {
    Status(DeviceState),
    Error(ErrorCode),
    /// The safe reply (`WATCHDOG` when true).
    Safe(bool),
    /// A stepped `Command` with this torque.
    Stepped([f32; 2]),
    /// Exactly this stored `Command` again.
    Again(Command),
    Nothing,
}

fn configure(variant: u8) -> Configure {
    let mut c = Configure {
        joints: 2,
        controller: ID,
        param_set: 0,
        sample_time_us: TS_US,
        options: Options::NONE,
    };
    match variant {
        1 => c.controller = ControllerId(99),
        2 => c.param_set = 7,
        3 => c.sample_time_us = 0,
        4 => c.sample_time_us = 2 * TS_US,
        5 => c.options = Options::TELEMETRY,
        6 => c.options = Options::from_bits_retain(0x81),
        7 => (c.joints, c.controller) = (6, ControllerId(99)),
        _ => {}
    }
    c
}

fn sample(t: f32) -> Sample {
    Sample {
        t,
        q: [0.0; 2],
        dq: [0.0; 2],
        qd: [0.0; 2],
        dqd: [0.0; 2],
        ddqd: [0.0; 2],
    }
}

/// Runs one sequence from host `seq` `start`; returns every violation.
fn run(start: u32, events: &[Event]) -> Vec<String> {
    let mut dev = Device::new(Counter::default(), Clock(0), DeviceConfig::new(ID, 0));
    let mut m = Model::new();
    let mut rx = Accumulator::new();
    let mut out = [0u8; MAX_FRAME_LEN];
    let mut next_seq = start;
    // The last Sample sent: its seq and t.
    let mut last_sample: Option<(u32, f32)> = None;
    let mut violations = Vec::new();

    for (i, ev) in events.iter().enumerate() {
        let (seq, msg) = match *ev {
            Event::Advance(dt) => {
                m.now += dt;
                dev.ticks_mut().0 = m.now;
                continue;
            }
            Event::Poll => {
                let n = dev.poll(&mut out);
                let got: Vec<Message> = rx.frames(&out[..n]).map(|f| f.message).collect();
                let want = if m.expired() {
                    m.trip();
                    Want::Error(ErrorCode::WATCHDOG_TIMEOUT)
                } else {
                    Want::Nothing
                };
                check(&mut violations, i, ev, &want, &got, &m);
                continue;
            }
            Event::Gap(k) => {
                next_seq = next_seq.wrapping_add(k);
                continue;
            }
            Event::Configure(v) => (next_seq, Message::Configure(configure(v))),
            Event::Arm => (next_seq, Message::Arm),
            Event::Disarm => (next_seq, Message::Disarm),
            Event::Ping => (next_seq, Message::Ping),
            Event::Unexpected => (
                next_seq,
                Message::Error(hil_bridge::ErrorReport {
                    code: ErrorCode(1),
                    ref_seq: 0,
                    detail: 0,
                }),
            ),
            Event::NewSample => {
                let t = i as f32;
                last_sample = Some((next_seq, t));
                (next_seq, Message::Sample(sample(t)))
            }
            Event::Duplicate => match last_sample {
                Some((s, t)) => (s, Message::Sample(sample(t))),
                None => continue,
            },
            Event::Stale(k) => match last_sample {
                Some((s, t)) => (s.wrapping_sub(k), Message::Sample(sample(t - k as f32))),
                None => continue,
            },
        };
        if !matches!(ev, Event::Duplicate | Event::Stale(_)) {
            next_seq = next_seq.wrapping_add(1);
        }

        // The model's answer.
        m.count_seq(seq);
        use DeviceState::*;
        let want = match (m.state, msg) {
            (_, Message::Ping) => Want::Status(m.state),
            (Armed, Message::Configure(_)) => Want::Error(ErrorCode::ARMED),
            (_, Message::Configure(c)) => match c {
                c if c.joints != 2 => Want::Error(ErrorCode::JOINT_COUNT_MISMATCH),
                c if c.controller != ID => Want::Error(ErrorCode::UNKNOWN_CONTROLLER),
                c if c.param_set != 0 => Want::Error(ErrorCode::UNKNOWN_PARAM_SET),
                c if c.sample_time_us == 0 => Want::Error(ErrorCode::INVALID_SAMPLE_TIME),
                c if c.sample_time_us != TS_US => Want::Error(ErrorCode::SAMPLE_TIME_MISMATCH),
                c if c.options.bits() & !Options::TELEMETRY.bits() != 0 => {
                    Want::Error(ErrorCode::UNSUPPORTED_OPTION)
                }
                c => {
                    m.telemetry = c.options == Options::TELEMETRY;
                    m.timeout = WATCHDOG_PERIODS * u64::from(TS_US) * u64::from(TPS) / 1_000_000;
                    m.steps = 0;
                    m.enter(Disarmed);
                    Want::Status(Disarmed)
                }
            },
            (Unconfigured, Message::Arm) => Want::Error(ErrorCode::NOT_CONFIGURED),
            (Armed, Message::Arm) => Want::Status(Armed),
            (_, Message::Arm) => {
                m.steps = 0;
                m.enter(Armed);
                m.r = m.now;
                Want::Status(Armed)
            }
            (Unconfigured, Message::Disarm) => Want::Status(Unconfigured),
            (_, Message::Disarm) => {
                m.enter(Disarmed);
                Want::Status(Disarmed)
            }
            (Armed, Message::Sample(s)) => {
                if m.expired() {
                    m.trip();
                    Want::Safe(true)
                } else {
                    match m.stored {
                        Some(c) if c.sample_seq == seq => Want::Again(c),
                        Some(c) if seq.wrapping_sub(c.sample_seq) >= 1 << 31 => {
                            Want::Error(ErrorCode::STALE_SAMPLE)
                        }
                        _ => {
                            m.steps += 1;
                            m.r = m.now;
                            m.last_stepped_seq = seq;
                            Want::Stepped([m.steps as f32, s.t])
                        }
                    }
                }
            }
            (state, Message::Sample(_)) => Want::Safe(state == Tripped),
            (_, _) => Want::Error(ErrorCode::UNEXPECTED_MESSAGE),
        };

        let bytes = Frame::<2>::new(seq, msg).to_vec();
        let mut got = Vec::new();
        let mut rest: &[u8] = &bytes;
        while !rest.is_empty() {
            let r = dev.receive(rest, &mut out);
            got.extend(rx.frames(&out[..r.written]).map(|f| f.message));
            rest = r.remaining;
        }
        if let (Want::Stepped(_), [Message::Command(c)]) = (&want, &got[..]) {
            m.stored = Some(*c);
        }
        check(&mut violations, i, ev, &want, &got, &m);

        // The state, the torque applied and the counters.
        let report = dev.status_report();
        let torque = dev.torque();
        if dev.state() != m.state || report.state != m.state {
            violations.push(format!(
                "#{i} {ev:?}: state {:?}, model {:?}",
                dev.state(),
                m.state
            ));
        }
        if m.state != Armed && torque != [0.0; 2] {
            violations.push(format!("#{i} {ev:?}: torque {torque:?} in {:?}", m.state));
        }
        if report.last_sample_seq != m.last_stepped_seq
            || report.seq_gaps != m.seq_gaps
            || report.watchdog_trips != m.trips
        {
            violations.push(format!(
                "#{i} {ev:?}: status {report:?}, model last {} gaps {} trips {}",
                m.last_stepped_seq, m.seq_gaps, m.trips
            ));
        }
    }
    violations
}

/// Compares one answer with the model's.
fn check(v: &mut Vec<String>, i: usize, ev: &Event, want: &Want, got: &[Message], m: &Model) {
    let telemetry_ok = got.iter().all(|g| match g {
        Message::Command(c) => c.telemetry.is_some() == m.telemetry,
        _ => true,
    });
    let ok = telemetry_ok
        && match (want, got) {
            (Want::Nothing, []) => true,
            (Want::Status(s), [Message::Status(r)]) => r.state == *s,
            (Want::Error(code), [Message::Error(e)]) => e.code == *code,
            (Want::Safe(watchdog), [Message::Command(c)]) => {
                c.torque == [0.0; 2]
                    && c.telemetry
                        .is_none_or(|x| x == hil_bridge::Telemetry::default())
                    && c.s == [0.0; 2]
                    && c.step_cycles == 0
                    && c.status == Status::OK
                    && c.flags.contains(LinkFlags::DISARMED)
                    && c.flags.contains(LinkFlags::WATCHDOG) == *watchdog
            }
            (Want::Stepped(t), [Message::Command(c)]) => {
                c.torque.map(f32::to_bits) == t.map(f32::to_bits)
                    && c.telemetry
                        .is_none_or(|x| x.k2[1] == t[1] && x.tau_hat == [1.0, 2.0])
                    && !c.flags.contains(LinkFlags::DISARMED)
                    && !c.flags.contains(LinkFlags::WATCHDOG)
            }
            (Want::Again(c0), [Message::Command(c)]) => c == c0,
            _ => false,
        };
    if !ok {
        v.push(format!(
            "#{i} {ev:?} in {:?}: want {want:?}, got {got:?}",
            m.state
        ));
    }
}

/// Sequences per run: 100 000 (the acceptance count); the
/// environment variable `STATE_TABLE_CASES` changes it.
fn cases() -> u32 {
    std::env::var("STATE_TABLE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_device_follows_the_state_table_of_section_8(
        // Start anywhere, wrap-around included (a third of the runs start
        // within 20 of 2^32).
        start in prop_oneof![any::<u32>(), (u32::MAX - 20)..=u32::MAX, 0u32..4],
        events in proptest::collection::vec(event(), 1..60),
    ) {
        let violations = run(start, &events);
        prop_assert!(violations.is_empty(), "{} violations: {:#?}", violations.len(), violations);
    }
}
