//! The bridge over real byte streams, TCP on loopback and a
//! pseudo-terminal pair, to a [`DeviceServer`] running in real time on its
//! own thread: the handshake, a paced run, and the trajectories against the
//! direct `f32` run.

use std::net::TcpListener;
use std::num::NonZeroU32;
use std::time::Duration;

use hil_bridge::host::link_status::{REPLY_HELD, REPLY_LOST};
use hil_bridge::host::{
    BridgeConfig, BridgeController, DeviceServer, SerialTransport, TcpTransport, Transport,
};
use hil_bridge::{ControllerId, DeviceConfig, DeviceState};
use plant_sim::{Log, RunId, Scenario};

const ID: RunId = RunId::OFASTSMC_DIGITAL;
const CID: ControllerId = ControllerId::OFASTSMC_DIGITAL;

/// The paper scenario cut to its first 0.5 s (500 paced samples, 0.5 s of
/// wall time per run): the reaching phase, the hardest part to track.
fn scenario() -> Scenario {
    let mut sc = Scenario::default();
    sc.timing.duration = 0.5;
    sc
}

fn device_config() -> DeviceConfig {
    DeviceConfig {
        // The watchdog is tested on a simulated clock (tests/host.rs);
        // here the device runs on the wall clock of a shared 2-core CI
        // machine, where a descheduled host thread can miss three 1 ms
        // periods without the link being lost (stalls of up to 794 ms
        // measured, and a 100-period watchdog tripped once). 2000 periods
        // (2 s, the default of `cargo xtask hil` over a real-time link)
        // keeps a real loss detectable and scheduling jitter out of the
        // result.
        watchdog_periods: NonZeroU32::new(2000).expect("non-zero"),
        ..DeviceConfig::new(CID, 0)
    }
}

fn bridge_config() -> BridgeConfig {
    BridgeConfig {
        pace: true,
        // Generous for the same reason as the watchdog: a reply later than
        // this counts as missing and the torque is held, so the run would
        // no longer be comparable sample by sample.
        reply_timeout: Duration::from_millis(50),
        ..BridgeConfig::new(CID, 0, 1000)
    }
}

fn direct(sc: &Scenario) -> Log {
    let mut c = sc.controller::<f32>(ID).expect("valid parameters");
    plant_sim::run(&sc.plant_setup(), &mut c, ID.as_str()).expect("direct run")
}

/// The fewest samples a paced run must compare bit for bit with the direct
/// run (of 500): the first 0.25 s, the reaching phase. Before the first
/// reply that misses its deadline the runs must agree; a run whose host
/// stalled earlier than this is repeated (up to [`ATTEMPTS`] runs), so that
/// a loaded machine cannot make the test pass on a handful of samples.
const MIN_COMPARED: usize = 250;

/// Runs of a paced test before it fails for lack of compared samples.
const ATTEMPTS: usize = 3;

/// Runs the paced scenario over fresh transport pairs from `connect` until
/// one run compares at least [`MIN_COMPARED`] samples (each run checked by
/// [`run_over`]).
fn run_until_compared<H: Transport, D: Transport + Send + 'static>(connect: impl Fn() -> (H, D)) {
    let mut compared = Vec::new();
    for _ in 0..ATTEMPTS {
        let (host, device) = connect();
        let n = run_over(host, device);
        if n >= MIN_COMPARED {
            return;
        }
        compared.push(n);
    }
    panic!("every run stalled before {MIN_COMPARED} samples: compared {compared:?}");
}

/// Runs the scenario over `host`, the device served over `device`, and
/// checks the run against the direct `f32` run; returns how many samples
/// were compared bit for bit (those before the first missed reply).
fn run_over(host: impl Transport, device: impl Transport + Send + 'static) -> usize {
    let sc = scenario();
    let server = DeviceServer::spawn(
        sc.controller::<f32>(ID).expect("valid parameters"),
        device_config(),
        device,
    );
    let mut bridge = BridgeController::connect(host, bridge_config()).expect("handshake");
    let got = plant_sim::run(&sc.plant_setup(), &mut bridge, ID.as_str()).expect("bridge run");
    // The end of the session (docs/protocol.md 8.4): from here on the
    // watchdog is off, however long the test takes to stop the server.
    let end = bridge.disarm().expect("disarm");
    assert_eq!(end.state, DeviceState::Disarmed);
    let stats = bridge.stats();
    // The device is stopped while the link is still open: closing the host's
    // end first races the device's last flush (a pty answers it with an
    // error, which is the peer hanging up, not a fault of the run).
    let report = server.stop().expect("device thread");
    drop(bridge);

    let want = direct(&sc);
    let n = want.rows.len() as u64;
    assert_eq!(got.rows.len(), want.rows.len());
    // A byte stream neither drops nor damages bytes: every frame arrives
    // whole, every sample gets exactly one Command.
    assert_eq!(stats.corrupt.total(), 0, "{stats:?}");
    assert_eq!(stats.commands + stats.replies_missing, n, "{stats:?}");
    assert_eq!(report.status.dropped.total(), 0, "{report:?}");
    assert_eq!(report.status.watchdog_trips, 0, "{report:?}");
    assert_eq!(report.state, DeviceState::Disarmed, "{report:?}");
    // Until the first reply missing its deadline (if the machine stalled
    // for 50 ms) the run is the direct f32 run bit for bit: the wire
    // carries f32 exactly.
    let first_miss = got
        .rows
        .iter()
        .position(|r| r.status & (REPLY_HELD.bits() | REPLY_LOST.bits()) != 0)
        .unwrap_or(got.rows.len());
    if stats.replies_missing == 0 {
        assert_eq!(first_miss, got.rows.len());
    }
    for (k, (g, w)) in got.rows.iter().zip(&want.rows).take(first_miss).enumerate() {
        assert_eq!(g.q.map(f64::to_bits), w.q.map(f64::to_bits), "q at {k}");
        assert_eq!(g.u.map(f64::to_bits), w.u.map(f64::to_bits), "u at {k}");
    }
    let lat = stats.latency.expect("round trips measured");
    assert_eq!(lat.count, stats.commands);
    assert!(lat.min <= lat.median && lat.median <= lat.p99 && lat.p99 <= lat.max);
    first_miss
}

#[test]
fn paced_run_over_tcp_matches_the_direct_run() {
    run_until_compared(|| {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = listener.local_addr().expect("address");
        let host = TcpTransport::connect(addr).expect("connect");
        let (stream, _) = listener.accept().expect("accept");
        let device = TcpTransport::new(stream).expect("device end");
        assert!(host.stream().nodelay().expect("nodelay"));
        (host, device)
    });
}

#[test]
fn paced_run_over_a_pty_pair_matches_the_direct_run() {
    run_until_compared(|| {
        let (host, device) = SerialTransport::pty_pair().expect("pty pair");
        assert!(device.name().is_some_and(|n| n.starts_with("/dev/pts/")));
        (host, device)
    });
}

/// The watchdog a host that is not real-time gets (`cargo xtask hil
/// --transport tcp` and `pty`: 2 s, docs/protocol.md 8.3) still latches
/// the safe state when the host stalls: the device trips between 2 s and
/// 2 s plus a scheduling allowance after the last sample, on its own clock,
/// and answers from then on with the safe reply.
#[test]
fn a_stalled_host_trips_the_realtime_watchdog_within_its_bound() {
    const TIMEOUT_US: u32 = 2_000_000;
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let host = TcpTransport::connect(listener.local_addr().expect("address")).expect("connect");
    let (stream, _) = listener.accept().expect("accept");
    let sc = scenario();
    let server = DeviceServer::spawn(
        sc.controller::<f32>(ID).expect("valid parameters"),
        DeviceConfig {
            watchdog_periods: NonZeroU32::new(TIMEOUT_US / 1000).expect("non-zero"),
            ..DeviceConfig::new(CID, 0)
        },
        TcpTransport::new(stream).expect("device end"),
    );
    let mut bridge = BridgeController::connect(host, bridge_config()).expect("handshake");
    let x = controller_core::StepInput {
        t: 0.0,
        q: nalgebra::Vector2::new(0.1, 0.0),
        dq: nalgebra::Vector2::zeros(),
        qd: nalgebra::Vector2::zeros(),
        dqd: nalgebra::Vector2::zeros(),
        ddqd: nalgebra::Vector2::zeros(),
        tau_applied: None,
    };
    use controller_core::Controller;
    for _ in 0..100 {
        let _ = bridge.step(&x);
    }
    // The host stalls for 1.5 times the watchdog.
    std::thread::sleep(Duration::from_micros(3 * u64::from(TIMEOUT_US) / 2));
    let status = bridge.ping().expect("ping");
    assert_eq!(status.state, DeviceState::Tripped, "{status:?}");
    assert_eq!(status.watchdog_trips, 1);
    let e = bridge.last_error().expect("the unasked WATCHDOG_TIMEOUT");
    assert_eq!(e.code, hil_bridge::ErrorCode::WATCHDOG_TIMEOUT);
    // Ticks (us) since the last sample when it tripped: more than the
    // timeout by definition, and at most 100 ms more (the server polls
    // every 0.1 ms; the rest allows for a descheduled thread on a loaded
    // 2-core machine).
    assert!(
        e.detail > TIMEOUT_US && e.detail <= TIMEOUT_US + 100_000,
        "{e:?}"
    );
    let safe = bridge.step(&x);
    assert_eq!(safe.torque, nalgebra::Vector2::zeros());
    bridge.disarm().expect("disarm");
    drop(bridge);
    server.stop().expect("device thread");
}
