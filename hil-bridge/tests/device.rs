//! The device loop with a fake tick source: stepping over the wire is the
//! same as stepping directly, the watchdog reaches the latched safe state
//! within its timeout and stays there until `Arm`, and the requests are
//! checked.

use std::num::{NonZeroU32, NonZeroU64};

use controller_core::{
    ControlLaw, Controller, Ofastsmc, OfastsmcParams, Planar2Dof, Status, StepInput,
};
use hil_bridge::{
    Accumulator, Command, Configure, ControllerId, Device, DeviceConfig, DeviceState, ErrorCode,
    ErrorReport, Frame, LinkFlags, Message, Options, Sample, StatusReport, TickSource,
    MAX_FRAME_LEN,
};
use nalgebra::Vector2;

type Ctrl = Ofastsmc<f32, Planar2Dof<f32>, 2>;

/// A clock that only moves when the test says so; optionally a cycle
/// counter that advances `cycle_step` per read.
struct FakeClock {
    now: u64,
    tps: u32,
    cycles: Option<u32>,
    cycle_step: u32,
}

impl TickSource for FakeClock {
    fn ticks_per_second(&self) -> u32 {
        self.tps
    }
    fn now(&mut self) -> u64 {
        self.now
    }
    fn cycles(&mut self) -> Option<u32> {
        let c = self.cycles?;
        self.cycles = Some(c.wrapping_add(self.cycle_step));
        Some(c)
    }
}

const TS_US: u32 = 1000;
/// 1 MHz: one sample period is 1000 ticks, the default timeout 3000.
const TPS: u32 = 1_000_000;
const PERIOD: u64 = 1000;

fn controller() -> Ctrl {
    let params = OfastsmcParams::<f32> {
        law: ControlLaw::Corrected,
        ..Default::default()
    };
    Ofastsmc::new(params, Planar2Dof::default()).expect("valid parameters")
}

/// The host side of an in-memory link to a device.
struct Host {
    dev: Device<Ctrl, FakeClock>,
    seq: u32,
    rx: Accumulator,
}

impl Host {
    fn new(config: DeviceConfig, tps: u32) -> Self {
        let clock = FakeClock {
            now: 0,
            tps,
            cycles: None,
            cycle_step: 0,
        };
        Self {
            dev: Device::new(controller(), clock, config),
            seq: 0,
            rx: Accumulator::new(),
        }
    }

    fn standard() -> Self {
        Self::new(DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0), TPS)
    }

    fn at(&mut self, tick: u64) -> &mut Self {
        self.dev.ticks_mut().now = tick;
        self
    }

    /// Feeds raw bytes to the device; returns every answer, decoded.
    fn bytes(&mut self, bytes: &[u8]) -> Vec<Message> {
        let mut out = [0u8; MAX_FRAME_LEN];
        let mut wire = Vec::new();
        let mut rest = bytes;
        while !rest.is_empty() {
            let r = self.dev.receive(rest, &mut out);
            wire.extend_from_slice(&out[..r.written]);
            rest = r.remaining;
        }
        self.rx.frames(&wire).map(|f| f.message).collect()
    }

    /// Sends `message` with the next sequence number; returns the one
    /// answer.
    fn send(&mut self, message: Message) -> Message {
        let frame = Frame::<2>::new(self.seq, message);
        self.seq = self.seq.wrapping_add(1);
        let answers = self.bytes(&frame.to_vec());
        assert_eq!(answers.len(), 1, "one answer to {message:?}: {answers:?}");
        answers[0]
    }

    fn poll(&mut self) -> Option<Message> {
        let mut out = [0u8; MAX_FRAME_LEN];
        let n = self.dev.poll(&mut out);
        let frames: Vec<Frame> = self.rx.frames(&out[..n]).collect();
        assert!(frames.len() <= 1);
        frames.first().map(|f| f.message)
    }

    fn configure(&mut self, sample_time_us: u32) -> Message {
        self.send(Message::Configure(Configure {
            joints: 2,
            controller: ControllerId::OFASTSMC_CORRECTED,
            param_set: 0,
            sample_time_us,
            options: Options::NONE,
        }))
    }

    fn sample(&mut self, k: u32) -> Command {
        match self.send(Message::Sample(Sample::from(&input(k)))) {
            Message::Command(c) => c,
            other => panic!("expected a Command, got {other:?}"),
        }
    }

    /// Configured and armed at tick 0.
    fn armed() -> Self {
        let mut h = Self::standard();
        assert!(matches!(h.configure(TS_US), Message::Status(_)));
        assert!(
            matches!(h.send(Message::Arm), Message::Status(s) if s.state == DeviceState::Armed)
        );
        h
    }
}

/// The input of sample `k`: a smooth reference and a lagging measurement.
fn input(k: u32) -> StepInput<f32, 2> {
    let t = f64::from(k) * 1e-3;
    let c = |x: f64| x as f32;
    StepInput {
        t: c(t),
        q: Vector2::new(c(0.4 * (2.0 * t).sin()), c(0.2 * t)),
        dq: Vector2::new(c(0.8 * (2.0 * t).cos()), c(0.2)),
        qd: Vector2::new(c(0.5 * (2.0 * t).sin()), c(0.3 * t.cos())),
        dqd: Vector2::new(c((2.0 * t).cos()), c(-0.3 * t.sin())),
        ddqd: Vector2::new(c(-2.0 * (2.0 * t).sin()), c(-0.3 * t.cos())),
        tau_applied: None,
    }
}

fn bits(v: [f32; 2]) -> [u32; 2] {
    v.map(f32::to_bits)
}

fn is_safe(c: &Command) -> bool {
    c.torque == [0.0; 2] && c.flags.contains(LinkFlags::DISARMED) && c.step_cycles == 0
}

#[test]
fn stepping_over_the_wire_is_bit_identical_to_stepping_directly() {
    let mut h = Host::armed();
    let mut direct = controller();
    for k in 1..=2000 {
        h.at(u64::from(k) * PERIOD);
        let cmd = h.sample(k);
        let out = direct.step(&input(k));
        assert_eq!(bits(cmd.torque), bits(out.torque.into()), "torque at {k}");
        assert_eq!(bits(cmd.s), bits(out.s.into()), "s at {k}");
        assert_eq!(cmd.status, out.status);
        assert_eq!(cmd.flags, LinkFlags::NONE);
        assert_eq!(
            cmd.sample_seq,
            k + 1,
            "echoes the Sample's seq (after Configure, Arm)"
        );
        assert_eq!(bits(h.dev.torque()), bits(cmd.torque), "held torque");
    }
}

#[test]
fn link_loss_reaches_the_safe_state_within_the_timeout() {
    let mut h = Host::armed();
    assert_eq!(h.dev.watchdog_timeout_ticks(), Some(3 * PERIOD));
    for k in 1..=10 {
        h.at(u64::from(k) * PERIOD);
        assert!(!is_safe(&h.sample(k)));
        assert_eq!(h.poll(), None);
    }
    let last = 10 * PERIOD;
    assert_ne!(h.dev.torque(), [0.0; 2]);
    // Link lost: polled every tick, the device stays armed while the last
    // sample is at most 3 periods old ...
    for tick in last + 1..=last + 3 * PERIOD {
        h.at(tick);
        assert_eq!(h.poll(), None, "tick {tick}");
        assert_eq!(h.dev.state(), DeviceState::Armed);
    }
    // ... and is in the safe state one tick later.
    h.at(last + 3 * PERIOD + 1);
    assert_eq!(
        h.poll(),
        Some(Message::Error(ErrorReport {
            code: ErrorCode::WATCHDOG_TIMEOUT,
            ref_seq: 11, // Configure 0, Arm 1, samples 2..=11
            detail: 3001,
        }))
    );
    assert_eq!(h.dev.state(), DeviceState::Tripped);
    assert_eq!(h.dev.torque(), [0.0; 2]);
    assert_eq!(h.dev.status_report().watchdog_trips, 1);
}

#[test]
fn the_watchdog_counts_in_samples() {
    // Without any poll: two lost samples are ridden through (the third comes
    // exactly 3 periods after the last), three lost ones trip the watchdog
    // and the late fourth sample is answered with the safe state.
    let mut h = Host::armed();
    for k in [1, 2, 5, 6] {
        h.at(u64::from(k) * PERIOD);
        assert!(!is_safe(&h.sample(k)), "sample {k}");
    }
    h.at(10 * PERIOD);
    let late = h.sample(10);
    assert!(is_safe(&late));
    assert!(late.flags.contains(LinkFlags::WATCHDOG));
    assert_eq!(h.dev.state(), DeviceState::Tripped);
}

#[test]
fn the_safe_state_is_latched_until_arm() {
    let mut h = Host::armed();
    h.at(PERIOD);
    h.sample(1);
    h.at(5 * PERIOD);
    assert!(matches!(h.poll(), Some(Message::Error(e)) if e.code == ErrorCode::WATCHDOG_TIMEOUT));
    // The link comes back: on-time samples do not leave the safe state.
    for k in 6..=100 {
        h.at(u64::from(k) * PERIOD);
        let cmd = h.sample(k);
        assert!(is_safe(&cmd), "sample {k}: {cmd:?}");
        assert!(cmd.flags.contains(LinkFlags::WATCHDOG));
        assert_eq!(cmd.s, [0.0; 2]);
        assert_eq!(cmd.status, Status::OK);
        assert_eq!(h.dev.state(), DeviceState::Tripped);
        assert_eq!(h.poll(), None, "the timeout is reported once");
    }
    // Only Arm leaves it, with the controller reset: the next step is a
    // fresh controller's first step.
    h.at(100 * PERIOD + 10);
    match h.send(Message::Arm) {
        Message::Status(s) => {
            assert_eq!(s.state, DeviceState::Armed);
            assert_eq!(s.watchdog_trips, 1);
        }
        other => panic!("{other:?}"),
    }
    h.at(101 * PERIOD);
    let cmd = h.sample(101);
    let fresh = controller().step(&input(101));
    assert_eq!(bits(cmd.torque), bits(fresh.torque.into()));
    assert!(!cmd.flags.contains(LinkFlags::DISARMED));
}

#[test]
fn disarm_gives_the_safe_state() {
    let mut h = Host::armed();
    h.at(PERIOD);
    assert!(!is_safe(&h.sample(1)));
    match h.send(Message::Disarm) {
        Message::Status(s) => assert_eq!(s.state, DeviceState::Disarmed),
        other => panic!("{other:?}"),
    }
    assert_eq!(h.dev.torque(), [0.0; 2]);
    h.at(2 * PERIOD);
    let cmd = h.sample(2);
    assert!(is_safe(&cmd));
    assert!(!cmd.flags.contains(LinkFlags::WATCHDOG));
    // Disarmed, the watchdog does not run.
    h.at(100 * PERIOD);
    assert_eq!(h.poll(), None);
    assert_eq!(h.dev.state(), DeviceState::Disarmed);
    assert!(matches!(h.send(Message::Arm), Message::Status(s) if s.state == DeviceState::Armed));
}

#[test]
fn arm_when_armed_is_a_no_op() {
    let mut h = Host::armed();
    let mut direct = controller();
    for k in 1..=5 {
        h.at(u64::from(k) * PERIOD);
        if k == 3 {
            // A duplicated Arm must not reset the controller mid-run.
            assert!(matches!(h.send(Message::Arm), Message::Status(_)));
        }
        let cmd = h.sample(k);
        assert_eq!(bits(cmd.torque), bits(direct.step(&input(k)).torque.into()));
    }
}

#[test]
fn the_watchdog_timeout_is_configurable_and_in_device_ticks() {
    let mut config = DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0);
    config.watchdog_periods = NonZeroU32::new(5).expect("non-zero");
    let mut h = Host::new(config, TPS);
    h.configure(TS_US);
    assert_eq!(h.dev.watchdog_timeout_ticks(), Some(5 * PERIOD));
    // A 32768 Hz watch crystal: ceil(3 * 1 ms * 32768 Hz) = ceil(98.304).
    let mut h = Host::new(
        DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0),
        32_768,
    );
    h.configure(TS_US);
    assert_eq!(h.dev.watchdog_timeout_ticks(), Some(99));
    h.send(Message::Arm);
    h.at(99);
    assert_eq!(h.poll(), None);
    h.at(100);
    assert!(matches!(h.poll(), Some(Message::Error(_))));
}

#[test]
fn requests_are_checked() {
    let mut h = Host::standard();
    assert_eq!(h.dev.watchdog_timeout_ticks(), None);
    let refused = |m: Message| match m {
        Message::Error(e) => (e.code, e.detail),
        other => panic!("expected an Error, got {other:?}"),
    };
    // Before Configure: Arm refused, samples answered with the safe state.
    assert_eq!(
        refused(h.send(Message::Arm)),
        (ErrorCode::NOT_CONFIGURED, 0)
    );
    assert!(is_safe(&h.sample(0)));
    let configure = |controller, param_set, sample_time_us| {
        Message::Configure(Configure {
            joints: 2,
            controller,
            param_set,
            sample_time_us,
            options: Options::NONE,
        })
    };
    let id = ControllerId::OFASTSMC_CORRECTED;
    assert_eq!(
        refused(h.send(configure(ControllerId::AGITSMC, 0, TS_US))),
        (ErrorCode::UNKNOWN_CONTROLLER, 2)
    );
    assert_eq!(
        refused(h.send(configure(id, 7, TS_US))),
        (ErrorCode::UNKNOWN_PARAM_SET, 0)
    );
    assert_eq!(
        refused(h.send(configure(id, 0, 2000))),
        (ErrorCode::SAMPLE_TIME_MISMATCH, 1000)
    );
    assert_eq!(
        refused(h.send(configure(id, 0, 0))),
        (ErrorCode::INVALID_SAMPLE_TIME, TPS)
    );
    assert_eq!(h.dev.state(), DeviceState::Unconfigured);
    // A host sending a device message.
    let cmd = Command {
        sample_seq: 0,
        torque: [0.0; 2],
        s: [0.0; 2],
        step_cycles: 0,
        status: Status::OK,
        flags: LinkFlags::NONE,
        telemetry: None,
    };
    assert_eq!(
        refused(h.send(Message::Command(cmd))),
        (ErrorCode::UNEXPECTED_MESSAGE, 0x81)
    );
    // Accepted, armed: Configure is refused until Disarm.
    assert!(
        matches!(h.send(configure(id, 0, TS_US)), Message::Status(s) if s.state == DeviceState::Disarmed)
    );
    h.send(Message::Arm);
    assert_eq!(
        refused(h.send(configure(id, 0, TS_US))),
        (ErrorCode::ARMED, 0)
    );
    assert_eq!(h.dev.state(), DeviceState::Armed);
    h.send(Message::Disarm);
    assert!(matches!(
        h.send(configure(id, 0, TS_US)),
        Message::Status(_)
    ));
}

#[test]
fn a_time_base_coarser_than_the_sample_time_is_refused() {
    let mut h = Host::new(DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0), 100);
    match h.configure(TS_US) {
        Message::Error(e) => assert_eq!((e.code, e.detail), (ErrorCode::INVALID_SAMPLE_TIME, 100)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn ping_and_heartbeat_report_the_status() {
    let mut config = DeviceConfig::new(ControllerId::OFASTSMC_CORRECTED, 0);
    config.heartbeat_ticks = NonZeroU64::new(100_000);
    let mut h = Host::new(config, TPS);
    assert_eq!(h.poll(), None);
    h.at(100_000);
    let beat = h.poll();
    assert!(matches!(beat, Some(Message::Status(s)) if s.state == DeviceState::Unconfigured));
    h.at(150_000);
    assert_eq!(h.poll(), None);
    h.at(200_000);
    assert!(matches!(h.poll(), Some(Message::Status(_))));
    let expected = StatusReport {
        state: DeviceState::Unconfigured,
        flags: LinkFlags::DISARMED,
        last_sample_seq: 0,
        frames_ok: 1,
        seq_gaps: 0,
        watchdog_trips: 0,
        dropped: Default::default(),
    };
    assert_eq!(h.send(Message::Ping), Message::Status(expected));
}

#[test]
fn lost_and_corrupt_frames_are_flagged_once_and_counted() {
    let mut h = Host::armed();
    h.at(PERIOD);
    assert_eq!(h.sample(1).flags, LinkFlags::NONE);
    // A corrupt frame (bad CRC): no answer, flagged in the next Command.
    let mut bad = Frame::<2>::new(99, Message::Ping).to_vec();
    bad[2] ^= 0x01;
    assert_eq!(h.bytes(&bad), vec![]);
    assert_eq!(h.sample(2).flags, LinkFlags::RX_DROPPED);
    assert_eq!(h.sample(3).flags, LinkFlags::NONE);
    // A lost frame: a gap in the sequence numbers.
    h.seq += 1;
    assert_eq!(h.sample(4).flags, LinkFlags::SEQ_GAP);
    assert_eq!(h.sample(5).flags, LinkFlags::NONE);
    let report = h.dev.status_report();
    assert_eq!(report.dropped.bad_crc, 1);
    assert_eq!(report.seq_gaps, 1);
    assert_eq!(report.last_sample_seq, h.seq - 1);
}

#[test]
fn frames_arriving_byte_by_byte_or_back_to_back_are_all_answered() {
    let mut h = Host::armed();
    let mut stream = Vec::new();
    for k in 1..=3 {
        stream.extend(Frame::<2>::new(k + 1, Message::Sample(Sample::from(&input(k)))).to_vec());
    }
    let together = h.bytes(&stream);
    assert_eq!(together.len(), 3);
    let mut h2 = Host::armed();
    let one_by_one: Vec<Message> = stream.iter().flat_map(|b| h2.bytes(&[*b])).collect();
    assert_eq!(together, one_by_one);
}

#[test]
fn step_cycles_come_from_the_cycle_counter() {
    let mut h = Host::armed();
    h.at(PERIOD);
    assert_eq!(h.sample(1).step_cycles, 0, "no cycle counter");
    let clock = h.dev.ticks_mut();
    clock.cycles = Some(u32::MAX - 100); // wraps during the step
    clock.cycle_step = 4321;
    h.at(2 * PERIOD);
    assert_eq!(h.sample(2).step_cycles, 4321);
}

#[test]
fn a_non_finite_sample_gets_the_controllers_safe_torque_and_feeds_the_watchdog() {
    let mut h = Host::armed();
    h.at(PERIOD);
    let mut s = Sample::from(&input(1));
    s.q[1] = f32::NAN;
    match h.send(Message::Sample(s)) {
        Message::Command(c) => {
            assert_eq!(c.torque, [0.0; 2]);
            assert!(c.status.contains(Status::NONFINITE_INPUT));
            assert!(!c.flags.contains(LinkFlags::DISARMED));
        }
        other => panic!("{other:?}"),
    }
    h.at(4 * PERIOD);
    assert_eq!(h.poll(), None, "the NaN sample was a valid Sample");
}

#[test]
fn a_duplicated_sample_is_answered_again_without_stepping_or_feeding_the_watchdog() {
    let mut h = Host::armed();
    let mut reference = controller();
    reference.reset();
    h.at(PERIOD);
    let frame = Frame::<2>::new(h.seq, Message::Sample(Sample::from(&input(1))));
    h.seq += 1;
    let first = h.bytes(&frame.to_vec());
    // The link delivers the same frame twice, later.
    h.at(2 * PERIOD);
    let again = h.bytes(&frame.to_vec());
    assert_eq!(first, again, "the same Command, re-sent");
    // The controller was stepped once: the next sample's torque is that of
    // a controller stepped with samples 1 and 2 only.
    h.at(3 * PERIOD);
    let c2 = h.sample(2);
    let _ = reference.step(&input(1));
    let want = reference.step(&input(2));
    assert_eq!(bits(c2.torque), bits(want.torque.into()));
    // The duplicate did not feed the watchdog: 3 periods after sample 2 it
    // trips even though a copy of sample 2 arrives in between.
    let dup = Frame::<2>::new(h.seq - 1, Message::Sample(Sample::from(&input(2))));
    h.at(5 * PERIOD);
    assert!(
        matches!(h.bytes(&dup.to_vec())[..], [Message::Command(c)] if c.sample_seq == h.seq - 1)
    );
    h.at(6 * PERIOD + 1);
    assert!(
        matches!(h.poll(), Some(Message::Error(e)) if e.code == ErrorCode::WATCHDOG_TIMEOUT),
        "a replayed sample must not keep the device armed"
    );
}

#[test]
fn an_older_sample_is_refused_and_not_stepped() {
    let mut h = Host::armed();
    h.at(PERIOD);
    let old_seq = h.seq;
    h.sample(1);
    h.at(2 * PERIOD);
    let c2 = h.sample(2);
    // Sample 1 again, after sample 2 (reordered or replayed).
    let old = Frame::<2>::new(old_seq, Message::Sample(Sample::from(&input(1))));
    match h.bytes(&old.to_vec())[..] {
        [Message::Error(e)] => {
            assert_eq!(e.code, ErrorCode::STALE_SAMPLE);
            assert_eq!((e.ref_seq, e.detail), (old_seq, c2.sample_seq));
        }
        ref other => panic!("{other:?}"),
    }
    assert_eq!(bits(h.dev.torque()), bits(c2.torque), "torque unchanged");
}

#[test]
fn a_new_session_may_restart_the_sequence_numbers() {
    let mut h = Host::armed();
    h.at(PERIOD);
    h.seq = 1000;
    h.sample(1);
    assert!(matches!(h.send(Message::Disarm), Message::Status(_)));
    assert!(matches!(h.send(Message::Arm), Message::Status(s) if s.state == DeviceState::Armed));
    h.seq = 0;
    h.at(2 * PERIOD);
    let c = h.sample(1);
    assert_eq!(c.sample_seq, 0);
    assert!(c.torque.iter().any(|&t| t != 0.0), "stepped: {c:?}");
}

/// Defect 1 of issue 10: after `Disarm` or a watchdog trip, a `Sample`
/// repeating the last stepped `seq` got the stored armed `Command` back (its
/// torque, without `DISARMED`), and an older one `STALE_SAMPLE`.
#[test]
fn after_disarm_or_a_trip_duplicated_and_stale_samples_get_the_safe_reply() {
    for trip in [false, true] {
        let mut h = Host::armed();
        h.at(PERIOD);
        let first = h.sample(1);
        h.at(2 * PERIOD);
        let last = h.sample(2);
        assert!(last.torque.iter().any(|&t| t != 0.0));
        if trip {
            h.at(6 * PERIOD);
            assert!(matches!(h.poll(), Some(Message::Error(_))));
        } else {
            assert!(matches!(h.send(Message::Disarm), Message::Status(_)));
        }
        for (seq, k) in [(last.sample_seq, 2), (first.sample_seq, 1)] {
            let frame = Frame::<2>::new(seq, Message::Sample(Sample::from(&input(k))));
            match h.bytes(&frame.to_vec())[..] {
                [Message::Command(c)] => {
                    assert!(is_safe(&c), "trip {trip}, seq {seq}: {c:?}");
                    assert_eq!(c.flags.contains(LinkFlags::WATCHDOG), trip, "{c:?}");
                    assert_eq!((c.s, c.status), ([0.0; 2], Status::OK));
                }
                ref other => panic!("trip {trip}, seq {seq}: {other:?}"),
            }
        }
    }
}

/// Telemetry (docs/protocol.md 9.1): asked for in `Configure`, every
/// `Command` carries the step's `tau_hat` and gains, bit for bit those of
/// the controller stepped directly (zeros in the safe reply); an unknown
/// option is refused naming the supported ones.
#[test]
fn telemetry_carries_the_observer_and_the_gains_when_asked_for() {
    let mut h = Host::standard();
    let ask = |options| {
        Message::Configure(Configure {
            joints: 2,
            controller: ControllerId::OFASTSMC_CORRECTED,
            param_set: 0,
            sample_time_us: TS_US,
            options,
        })
    };
    match h.send(ask(Options::from_bits_retain(0x03))) {
        Message::Error(e) => {
            assert_eq!((e.code, e.detail), (ErrorCode::UNSUPPORTED_OPTION, 1));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        h.send(ask(Options::TELEMETRY)),
        Message::Status(_)
    ));
    let safe = h.sample(0);
    assert_eq!(safe.telemetry, Some(hil_bridge::Telemetry::default()));
    assert!(matches!(h.send(Message::Arm), Message::Status(_)));
    let mut reference = controller();
    reference.reset();
    for k in 1..50 {
        h.at(u64::from(k) * PERIOD);
        let c = h.sample(k);
        let want = reference.step(&input(k));
        let t = c.telemetry.expect("telemetry asked for");
        assert_eq!(bits(t.tau_hat), bits(want.tau_hat.into()), "tau_hat at {k}");
        assert_eq!(bits(t.k1), bits(want.gain1.into()), "k1 at {k}");
        assert_eq!(bits(t.k2), bits(want.gain2.into()), "k2 at {k}");
    }
    // A plain Configure turns it off again.
    assert!(matches!(h.send(Message::Disarm), Message::Status(_)));
    assert!(matches!(h.configure(TS_US), Message::Status(_)));
    assert_eq!(h.sample(99).telemetry, None);
}
