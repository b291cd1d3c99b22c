//! Criterion benchmarks of the link:
//!
//! - `codec/sample+command`: encode a `Sample` frame, decode it, encode a
//!   `Command` frame, decode it (what one exchange costs in codec work on
//!   both sides together). Target: under 1 us.
//! - `lockstep/mem`: one `BridgeController::step` over the in-memory
//!   [`Loopback`]: encode the `Sample`, the device decodes it, steps
//!   `ofastsmc-digital` in `f32`, encodes the `Command`, the host decodes
//!   and accepts it. Target: under 5 us per sample.
//! - `lockstep/tcp`: the same over loopback TCP (`TCP_NODELAY`) to a
//!   [`DeviceServer`] thread, unpaced: the kernel's socket round trip and
//!   two thread wake-ups dominate.
//!
//! The inputs are the paper reference (40) at successive sample instants
//! with a small tracking error, so the controller sees a run's data.
//!
//! Run with (results in `docs/performance.md`):
//!
//! ```text
//! cargo bench -p hil-bridge --bench link
//! ```

use std::hint::black_box;
use std::net::TcpListener;

use controller_core::{Controller, StepInput};
use criterion::{criterion_group, criterion_main, Criterion};
use hil_bridge::host::{
    BridgeConfig, BridgeController, DeviceServer, FaultConfig, Loopback, TcpTransport,
};
use hil_bridge::{
    Command, ControllerId, DeviceConfig, Frame, LinkFlags, Message, Sample, MAX_FRAME_LEN,
};
use nalgebra::Vector2;
use plant_sim::{RunId, Scenario, Trajectory};

const ID: RunId = RunId::OFASTSMC_DIGITAL;
const CID: ControllerId = ControllerId::OFASTSMC_DIGITAL;

/// The input of sample `k`: the reference at `t = k Ts` with a 1 mrad,
/// 1 mrad/s error on each joint.
fn input(k: u64) -> StepInput<f64, 2> {
    let t = k as f64 * 1e-3;
    let r = Trajectory::Paper.at(t);
    StepInput {
        t,
        q: r.q + Vector2::new(1e-3, -1e-3),
        dq: r.dq + Vector2::new(1e-3, 1e-3),
        qd: r.q,
        dqd: r.dq,
        ddqd: r.ddq,
        tau_applied: None,
    }
}

fn codec(c: &mut Criterion) {
    let sample = Frame::new(
        7,
        Message::Sample(Sample {
            t: 1.234,
            q: [0.5, -0.25],
            dq: [0.1, 0.2],
            qd: [0.5, -0.25],
            dqd: [0.1, 0.2],
            ddqd: [-0.3, 0.4],
        }),
    );
    let command = Frame::new(
        9,
        Message::Command(Command {
            sample_seq: 7,
            torque: [12.5, -3.25],
            s: [1e-4, -2e-4],
            step_cycles: 0,
            status: controller_core::Status::from_bits_retain(0),
            flags: LinkFlags::NONE,
            telemetry: None,
        }),
    );
    let mut buf = [0u8; MAX_FRAME_LEN];
    c.bench_function("codec/sample+command", |b| {
        b.iter(|| {
            let mut decoded = [None; 2];
            for (slot, frame) in decoded.iter_mut().zip([&sample, &command]) {
                let n = black_box(frame).encode(&mut buf).unwrap_or(0);
                // Decode without the delimiter, as the accumulator does.
                let body = buf.get_mut(..n.saturating_sub(1)).unwrap_or_default();
                *slot = Frame::<2>::decode(black_box(body)).ok();
            }
            decoded
        })
    });
}

fn lockstep(c: &mut Criterion) {
    let sc = Scenario::default();
    let controller = || sc.controller::<f32>(ID).expect("valid parameters");
    let config = BridgeConfig::new(CID, 0, 1000);

    let device = Loopback::new(
        controller(),
        DeviceConfig::new(CID, 0),
        FaultConfig::NONE,
        FaultConfig::NONE,
    );
    let mut bridge = BridgeController::connect(device, config).expect("handshake");
    let mut k = 0u64;
    c.bench_function("lockstep/mem", |b| {
        b.iter(|| {
            k += 1;
            bridge.step(black_box(&input(k % 10_000)))
        })
    });

    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let host = TcpTransport::connect(listener.local_addr().expect("address")).expect("connect");
    let (stream, _) = listener.accept().expect("accept");
    let server = DeviceServer::spawn(
        controller(),
        DeviceConfig {
            // Unpaced, and criterion pauses between its phases: no watchdog
            // trip may end the measurement.
            watchdog_periods: std::num::NonZeroU32::MAX,
            ..DeviceConfig::new(CID, 0)
        },
        TcpTransport::new(stream).expect("device end"),
    );
    let mut bridge = BridgeController::connect(
        host,
        BridgeConfig {
            reply_timeout: std::time::Duration::from_millis(100),
            ..config
        },
    )
    .expect("handshake");
    let mut k = 0u64;
    c.bench_function("lockstep/tcp", |b| {
        b.iter(|| {
            k += 1;
            bridge.step(black_box(&input(k % 10_000)))
        })
    });
    // A reply later than 100 ms (the machine stalled) makes that
    // iteration a timeout, not a round trip: say how many there were.
    let missing = bridge.stats().replies_missing;
    drop(bridge);
    drop(server);
    if missing > 0 {
        eprintln!("lockstep/tcp: {missing} replies later than 100 ms (timeouts in the figure)");
    }
}

criterion_group!(benches, codec, lockstep);
criterion_main!(benches);
