//! The bridge for an arm of 6 joints: a `Device<_, _, 6>` steps a
//! `Controller<f32, 6>` bit for bit as the controller stepped directly, with
//! telemetry; the host (`BridgeController<_, 6>` over `Loopback<_, 6>`)
//! gives the direct `f32` run's torques; and a mismatch of joint counts
//! fails loudly in both directions: `Configure` is refused naming the
//! device's count, a `Sample` or `Command` of another count is dropped as
//! `bad_joints`, never read as this arm's.
//!
//! The controller is a test double (the crate has no 6-joint model yet):
//! a PI-D law with an integral state, so that a step taken twice would
//! show, and a status flag that depends on the input.

use controller_core::{Controller, Status, StepInput, StepOutput};
use hil_bridge::host::{BridgeConfig, BridgeController, FaultConfig, Loopback};
use hil_bridge::{
    max_frame_len, Accumulator, Command, Configure, ControllerId, Device, DeviceConfig,
    DeviceState, ErrorCode, Frame, FrameError, Message, Options, Sample, TickSource,
};
use nalgebra::SVector;

const ID: ControllerId = ControllerId::PID;
const TS_US: u32 = 1000;

/// PI-D per joint: `u = kp e + ki sum(e) Ts + kd e'`, `e = qd - q`,
/// `s = e' + e`, clipped to +-2 N m (then SATURATED). Telemetry: `tau_hat`
/// the integral, `k1` = kp, `k2` = kd. Generic over `N` so that the same
/// law is run for 2 and 6 joints.
#[derive(Debug, Clone)]
struct Pid<const N: usize> {
    integral: SVector<f32, N>,
}

impl<const N: usize> Pid<N> {
    const KP: f32 = 40.0;
    const KI: f32 = 5.0;
    const KD: f32 = 8.0;
    const LIMIT: f32 = 2.0;

    fn new() -> Self {
        Self {
            integral: SVector::zeros(),
        }
    }
}

impl<const N: usize> Controller<f32, N> for Pid<N> {
    fn step(&mut self, x: &StepInput<f32, N>) -> StepOutput<f32, N> {
        let e = x.qd - x.q;
        let de = x.dqd - x.dq;
        if !(e.iter().chain(de.iter()).all(|v| v.is_finite()) && x.t.is_finite()) {
            return StepOutput::safe(Status::NONFINITE_INPUT);
        }
        self.integral += e * 1e-3;
        let raw = e * Self::KP + self.integral * Self::KI + de * Self::KD;
        let torque = raw.map(|u| u.clamp(-Self::LIMIT, Self::LIMIT));
        let mut out = StepOutput::safe(if torque == raw {
            Status::OK
        } else {
            Status::SATURATED
        });
        out.torque = torque;
        out.s = de + e;
        out.tau_hat = self.integral;
        out.gain1 = SVector::repeat(Self::KP);
        out.gain2 = SVector::repeat(Self::KD);
        out
    }

    fn reset(&mut self) {
        self.integral = SVector::zeros();
    }

    fn sample_time(&self) -> f32 {
        1e-3
    }
}

/// A clock that moves only when the test says so.
struct FakeClock(u64);

impl TickSource for FakeClock {
    fn ticks_per_second(&self) -> u32 {
        1_000_000
    }
    fn now(&mut self) -> u64 {
        self.0
    }
}

/// A smooth 6-joint input at sample `k` (f64 rounded to f32).
fn input6(k: u32) -> StepInput<f64, 6> {
    let t = f64::from(k) * 1e-3;
    let joint =
        |i: usize, f: fn(f64) -> f64| f(t * (1.0 + 0.3 * i as f64)) * (0.2 + 0.1 * i as f64);
    StepInput {
        t,
        q: SVector::from_fn(|i, _| joint(i, f64::sin) * 0.9),
        dq: SVector::from_fn(|i, _| joint(i, f64::cos) * 0.8),
        qd: SVector::from_fn(|i, _| joint(i, f64::sin)),
        dqd: SVector::from_fn(|i, _| joint(i, f64::cos)),
        ddqd: SVector::from_fn(|i, _| -joint(i, f64::sin)),
        tau_applied: None,
    }
}

fn narrow(x: &StepInput<f64, 6>) -> StepInput<f32, 6> {
    let c = |v: &SVector<f64, 6>| v.map(|y| y as f32);
    StepInput {
        t: x.t as f32,
        q: c(&x.q),
        dq: c(&x.dq),
        qd: c(&x.qd),
        dqd: c(&x.dqd),
        ddqd: c(&x.ddqd),
        tau_applied: None,
    }
}

/// A host of `N` joints talking to a device of `M` joints (equal or not).
struct Link<const N: usize, const M: usize> {
    dev: Device<Pid<M>, FakeClock, M>,
    seq: u32,
    rx: Accumulator<N>,
}

impl<const N: usize, const M: usize> Link<N, M> {
    fn new() -> Self {
        Self {
            dev: Device::new(Pid::new(), FakeClock(0), DeviceConfig::new(ID, 0)),
            seq: 0,
            rx: Accumulator::new(),
        }
    }

    /// Sends `message` as a frame of `N` joints; returns the answers
    /// decoded as frames of `N` joints.
    fn send(&mut self, message: Message<N>) -> Vec<Message<N>> {
        let frame = Frame::new(self.seq, message);
        self.seq = self.seq.wrapping_add(1);
        self.bytes(&frame.to_vec())
    }

    fn bytes(&mut self, bytes: &[u8]) -> Vec<Message<N>> {
        let mut out = [0u8; max_frame_len(6)];
        let mut wire = Vec::new();
        let mut rest = bytes;
        while !rest.is_empty() {
            let r = self.dev.receive(rest, &mut out);
            wire.extend_from_slice(&out[..r.written]);
            rest = r.remaining;
        }
        self.rx.frames(&wire).map(|f| f.message).collect()
    }

    fn configure(&mut self, options: Options) -> Vec<Message<N>> {
        self.send(Message::Configure(Configure {
            joints: N as u8,
            controller: ID,
            param_set: 0,
            sample_time_us: TS_US,
            options,
        }))
    }
}

fn bits<const N: usize>(v: [f32; N]) -> [u32; N] {
    v.map(f32::to_bits)
}

#[test]
fn a_six_joint_device_steps_bit_for_bit_as_the_controller_with_telemetry() {
    let mut link = Link::<6, 6>::new();
    assert!(matches!(
        link.configure(Options::TELEMETRY)[..],
        [Message::Status(r)] if r.state == DeviceState::Disarmed
    ));
    assert!(
        matches!(link.send(Message::Arm)[..], [Message::Status(r)] if r.state == DeviceState::Armed)
    );
    let mut direct = Pid::<6>::new();
    let mut saturated = 0;
    for k in 1..=500 {
        link.dev.ticks_mut().0 = u64::from(k) * 1000;
        let x = narrow(&input6(k));
        let answers = link.send(Message::Sample(Sample::from(&x)));
        let [Message::Command(c)] = answers[..] else {
            panic!("one Command for sample {k}: {answers:?}");
        };
        let out = direct.step(&x);
        assert_eq!(bits(c.torque), bits(out.torque.into()), "torque at {k}");
        assert_eq!(bits(c.s), bits(out.s.into()), "s at {k}");
        assert_eq!(c.status, out.status);
        let t = c.telemetry.expect("asked for");
        assert_eq!(bits(t.tau_hat), bits(out.tau_hat.into()), "tau_hat at {k}");
        assert_eq!(bits(t.k1), bits(out.gain1.into()));
        assert_eq!(bits(t.k2), bits(out.gain2.into()));
        assert_eq!(bits(link.dev.torque()), bits(c.torque));
        saturated += usize::from(c.status.contains(Status::SATURATED));
        // The same Sample again (a duplicate): the stored Command, the
        // controller not stepped twice.
        let frame = Frame::<6>::new(link.seq.wrapping_sub(1), Message::Sample(Sample::from(&x)));
        assert_eq!(link.bytes(&frame.to_vec()), [Message::Command(c)]);
    }
    // The law's clip is reached on some steps but not all: the status is
    // the step's, not a constant.
    assert!(
        saturated > 0 && saturated < 500,
        "{saturated} saturated steps"
    );
}

#[test]
fn a_configure_of_another_joint_count_is_refused_naming_the_devices() {
    // A 2-joint host and a 6-joint device: refused with detail 6.
    let mut link = Link::<2, 6>::new();
    let answers = link.configure(Options::NONE);
    let [Message::Error(e)] = answers[..] else {
        panic!("{answers:?}");
    };
    assert_eq!((e.code, e.detail), (ErrorCode::JOINT_COUNT_MISMATCH, 6));
    // Nothing changed: still unconfigured, Arm refused.
    assert_eq!(link.dev.state(), DeviceState::Unconfigured);
    // And the reverse: a 6-joint host, a 2-joint device: detail 2.
    let mut link = Link::<6, 2>::new();
    let answers = link.configure(Options::NONE);
    assert!(
        matches!(answers[..], [Message::Error(e)] if e.code == ErrorCode::JOINT_COUNT_MISMATCH && e.detail == 2),
        "{answers:?}"
    );
    // The host's handshake fails with the reason.
    let device = Loopback::new(
        Pid::<6>::new(),
        DeviceConfig::new(ID, 0),
        FaultConfig::NONE,
        FaultConfig::NONE,
    );
    let refused = BridgeController::<_, 2>::connect(device, BridgeConfig::new(ID, 0, TS_US))
        .expect_err("a 2-joint host and a 6-joint device");
    assert_eq!(
        refused.to_string(),
        "device refused the request: it runs an arm of 6 joints, not this host's"
    );
    // The check comes before the controller's (section 7.4 order).
    let mut link = Link::<6, 2>::new();
    let answers = link.send(Message::Configure(Configure {
        joints: 6,
        controller: ControllerId(99),
        param_set: 0,
        sample_time_us: TS_US,
        options: Options::NONE,
    }));
    assert!(
        matches!(answers[..], [Message::Error(e)] if e.code == ErrorCode::JOINT_COUNT_MISMATCH),
        "{answers:?}"
    );
}

/// docs/protocol.md 10.3: the 6-joint `Sample` golden frame, given to an
/// armed 2-joint device, is dropped as bad joints (no answer, no step) and
/// reported as such; the 2-joint session goes on.
#[test]
fn a_six_joint_sample_to_a_two_joint_device_is_dropped_as_bad_joints() {
    let mut link = Link::<2, 2>::new();
    link.configure(Options::NONE);
    link.send(Message::Arm);
    let six =
        Frame::<6>::new(link.seq, Message::Sample(Sample::from(&narrow(&input6(1))))).to_vec();
    assert_eq!(six.len(), 137);
    assert_eq!(link.bytes(&six), vec![], "no answer");
    link.seq += 1;
    assert_eq!(link.dev.torque(), [0.0; 2], "not stepped");
    let answers = link.send(Message::Ping);
    let [Message::Status(r)] = answers[..] else {
        panic!("{answers:?}");
    };
    assert_eq!(r.dropped.bad_joints, 1);
    assert_eq!(r.dropped.total(), 1, "counted as nothing else");
    assert_eq!(r.state, DeviceState::Armed);
}

/// The host side: a 6-joint host's accumulator drops a 2-joint `Command`
/// as bad joints (not as a bad length: the count is checked first).
#[test]
fn a_two_joint_command_to_a_six_joint_host_is_dropped_as_bad_joints() {
    let two: Frame = Frame::new(
        4,
        Message::Command(Command {
            sample_seq: 3,
            torque: [1.0, 2.0],
            s: [0.0; 2],
            step_cycles: 0,
            status: Status::OK,
            flags: hil_bridge::LinkFlags::NONE,
            telemetry: None,
        }),
    );
    let mut rx = Accumulator::<6>::new();
    assert_eq!(
        rx.feed_all(&two.to_vec()),
        vec![Err(FrameError::JointCount)]
    );
    assert_eq!(rx.stats().dropped.bad_joints, 1);
}

/// The host over `N` = 6: `BridgeController<_, 6>` over a `Loopback` of a
/// 6-joint device gives, step for step, the torques of the same controller
/// stepped directly on the inputs rounded to f32 (`as f32`), widened
/// exactly; nothing missing or refused.
#[test]
fn a_six_joint_bridge_run_equals_the_direct_f32_run() {
    let device = Loopback::new(
        Pid::<6>::new(),
        DeviceConfig::new(ID, 0),
        FaultConfig::NONE,
        FaultConfig::NONE,
    );
    let config = BridgeConfig {
        telemetry: true,
        ..BridgeConfig::new(ID, 0, TS_US)
    };
    let mut bridge: BridgeController<_, 6> =
        BridgeController::connect(device, config).expect("handshake");
    assert!(bridge.telemetry());
    let mut direct = Pid::<6>::new();
    for k in 0..1000 {
        let x = input6(k);
        let got = bridge.step(&x);
        let want = direct.step(&narrow(&x));
        assert_eq!(got.torque, want.torque.map(f64::from), "torque at {k}");
        assert_eq!(got.s, want.s.map(f64::from), "s at {k}");
        assert_eq!(got.tau_hat, want.tau_hat.map(f64::from), "tau_hat at {k}");
    }
    let stats = bridge.stats();
    assert_eq!((stats.commands, stats.replies_missing), (1000, 0));
    assert_eq!(stats.corrupt.total(), 0);
    assert_eq!(bridge.transport().device().state(), DeviceState::Armed);
}
