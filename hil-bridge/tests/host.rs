//! The host half over the in-memory loopback: `plant_sim::run` drives the
//! device through the link bit for bit like the direct `f32` run, survives
//! corrupted and dropped frames with every corrupt frame counted, and the
//! device reaches the latched safe state when the host goes silent.

use controller_core::{Controller, StepInput};
use hil_bridge::host::{
    link_status, BridgeConfig, BridgeController, FaultConfig, Loopback, MemoryPipe, Transport,
};
use hil_bridge::{ControllerId, DeviceConfig, DeviceState, ErrorCode, Frame, Message};
use nalgebra::Vector2;
use plant_sim::{Log, RunController, RunId, Scenario};

type Bridge = BridgeController<Loopback<RunController<f32>>>;

fn bridge(sc: &Scenario, id: RunId, to_device: FaultConfig, to_host: FaultConfig) -> Bridge {
    let cid = ControllerId::of(id);
    let device = Loopback::new(
        sc.controller::<f32>(id).expect("valid parameters"),
        DeviceConfig::new(cid, 0),
        to_device,
        to_host,
    );
    let ts_us = (sc.plant_setup().timing.ts * 1e6).round() as u32;
    BridgeController::connect(device, BridgeConfig::new(cid, 0, ts_us)).expect("handshake")
}

fn direct(sc: &Scenario, id: RunId) -> Log {
    let mut c = sc.controller::<f32>(id).expect("valid parameters");
    plant_sim::run(&sc.plant_setup(), &mut c, id.as_str()).expect("direct run")
}

#[test]
fn fault_free_bridge_run_is_bit_identical_to_the_direct_f32_run() {
    let sc = Scenario::default();
    for id in [
        RunId::OFASTSMC_DIGITAL,
        RunId::OFASTSMC_PAPER,
        RunId::AGITSMC,
    ] {
        let want = direct(&sc, id);
        let mut b = bridge(&sc, id, FaultConfig::NONE, FaultConfig::NONE);
        let got = plant_sim::run(&sc.plant_setup(), &mut b, id.as_str()).expect("bridge run");
        assert_eq!(got.rows.len(), want.rows.len(), "{id}");
        for (k, (g, w)) in got.rows.iter().zip(&want.rows).enumerate() {
            let bits = |v: [f64; 2]| v.map(f64::to_bits);
            assert_eq!(bits(g.q), bits(w.q), "{id}: q at sample {k}");
            assert_eq!(bits(g.dq), bits(w.dq), "{id}: dq at sample {k}");
            assert_eq!(bits(g.u), bits(w.u), "{id}: u at sample {k}");
            assert_eq!(bits(g.s), bits(w.s), "{id}: s at sample {k}");
            assert_eq!(g.status, w.status, "{id}: status at sample {k}");
        }
        let s = b.stats();
        let n = want.rows.len() as u64;
        assert_eq!(s.commands, n, "{id}");
        assert_eq!(s.replies_missing + s.late + s.duplicates, 0, "{id}");
        assert_eq!(s.corrupt.total(), 0, "{id}");
        let lat = s.latency.expect("round trips measured");
        assert_eq!(lat.count, n);
        assert!(lat.min <= lat.median && lat.median <= lat.p99 && lat.p99 <= lat.max);
    }
}

#[test]
fn corrupt_and_dropped_frames_are_counted_and_never_acted_upon() {
    let sc = Scenario::default();
    let id = RunId::OFASTSMC_DIGITAL;
    let faults = |seed| FaultConfig {
        drop: 0.01,
        corrupt: 0.01,
        seed,
        ..FaultConfig::NONE
    };
    let mut b = bridge(&sc, id, faults(1), faults(2));
    let log = plant_sim::run(&sc.plant_setup(), &mut b, id.as_str()).expect("bridge run");

    let e_max = log
        .rows
        .iter()
        .filter(|r| r.t >= 1.0)
        .flat_map(|r| r.e)
        .fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(e_max < 0.1, "max |e1| after 1 s = {e_max}");

    let to_device = b.transport().host_pipe().tx_faults();
    let to_host = b.transport().device_pipe().tx_faults();
    for f in [to_device, to_host] {
        assert!(f.corrupted > 50 && f.dropped > 50, "{f:?}");
        assert_eq!(f.truncated + f.duplicated + f.cut, 0);
    }
    // The device: every damaged frame dropped and counted, every intact one
    // handled.
    let dev = b.transport().device().status_report();
    assert_eq!(
        u64::from(dev.dropped.total()),
        to_device.delivered_damaged,
        "{dev:?}"
    );
    // A bit flip shows as a bad CRC, or as a bad COBS code byte.
    assert_eq!(
        dev.dropped.bad_crc + dev.dropped.bad_cobs,
        dev.dropped.total()
    );
    assert_eq!(u64::from(dev.frames_ok), to_device.delivered_intact);
    assert_eq!(dev.state, DeviceState::Armed);
    assert_eq!(dev.watchdog_trips, 0);

    // The host: the same from the other side.
    let s = b.stats();
    assert_eq!(s.frames_sent, to_device.frames - 1, "lone 0x00 not counted");
    assert_eq!(
        s.corrupt.total() as u64,
        to_host.delivered_damaged,
        "{s:?} {to_host:?}"
    );
    assert_eq!(s.frames_received, to_host.delivered_intact);
    let n = log.rows.len() as u64;
    assert_eq!(s.commands + s.replies_missing, n);
    assert_eq!(s.held + s.zeroed, s.replies_missing);
    assert!(s.replies_missing > 0);
    assert_eq!(s.late + s.duplicates, 0);

    // Every step without its reply is flagged; every other one is not.
    let flagged = log
        .rows
        .iter()
        .filter(|r| {
            r.status & (link_status::REPLY_HELD.bits() | link_status::REPLY_LOST.bits()) != 0
        })
        .count() as u64;
    assert_eq!(flagged, s.replies_missing);
}

#[test]
fn duplicated_replies_are_counted_and_applied_once() {
    let sc = Scenario::default();
    let id = RunId::OFASTSMC_DIGITAL;
    let want = direct(&sc, id);
    let to_host = FaultConfig {
        duplicate: 0.05,
        seed: 3,
        ..FaultConfig::NONE
    };
    let mut b = bridge(&sc, id, FaultConfig::NONE, to_host);
    let got = plant_sim::run(&sc.plant_setup(), &mut b, id.as_str()).expect("bridge run");
    for (k, (g, w)) in got.rows.iter().zip(&want.rows).enumerate() {
        assert_eq!(g.u.map(f64::to_bits), w.u.map(f64::to_bits), "u at {k}");
    }
    let f = b.transport().device_pipe().tx_faults();
    let s = b.stats();
    // The first 3 device frames answer the handshake (`Status`), the rest
    // are `Command` frames.
    assert!(f.duplicated > 100, "{f:?}");
    assert!(s.duplicates <= f.duplicated && s.duplicates + 3 >= f.duplicated);
    assert_eq!(s.commands, want.rows.len() as u64);
    assert_eq!(s.replies_missing + s.late, 0);
}

#[test]
fn link_loss_trips_the_watchdog_within_its_timeout_until_arm() {
    let sc = Scenario::default();
    let mut b = bridge(
        &sc,
        RunId::OFASTSMC_DIGITAL,
        FaultConfig::NONE,
        FaultConfig::NONE,
    );
    let z = Vector2::zeros();
    let input = |k: u32| StepInput {
        t: f64::from(k) * 1e-3,
        q: Vector2::new(0.1, -0.1),
        dq: z,
        qd: z,
        dqd: z,
        ddqd: z,
        tau_applied: None,
    };
    let mut k = 0;
    let mut last = b.step(&input(k));
    for _ in 0..20 {
        k += 1;
        last = b.step(&input(k));
        assert_eq!(b.transport().device().state(), DeviceState::Armed);
    }
    assert!(last.torque.iter().any(|&u| u != 0.0));
    let state = |b: &Bridge| b.transport().device().state();

    // The host goes silent (its frames are lost): two lost samples are
    // ridden through, the third expires the watchdog (N = 3 periods).
    b.transport().host_pipe().set_down(true);
    let mut tripped_after = None;
    for lost in 1..=10u32 {
        k += 1;
        let out = b.step(&input(k));
        if lost <= 2 {
            assert_eq!(out.status, link_status::REPLY_HELD, "lost {lost}");
            assert_eq!(out.torque, last.torque, "held torque");
        } else {
            assert_eq!(out.status, link_status::REPLY_LOST, "lost {lost}");
            assert_eq!(out.torque, z);
        }
        if tripped_after.is_none() && state(&b) == DeviceState::Tripped {
            tripped_after = Some(lost);
        }
        if tripped_after.is_some() {
            assert_eq!(state(&b), DeviceState::Tripped);
            assert_eq!(b.transport().device().torque(), [0.0; 2]);
        }
    }
    assert_eq!(tripped_after, Some(3), "tripped after the 3rd lost sample");
    // The device's unasked WATCHDOG_TIMEOUT: 3 periods + 1 poll (0.1
    // period) after the last valid sample.
    let err = b.last_error().expect("watchdog error reported");
    assert_eq!(err.code, ErrorCode::WATCHDOG_TIMEOUT);
    assert_eq!(err.detail, 3100, "ticks since the last sample");
    assert_eq!(b.transport().device().status_report().watchdog_trips, 1);

    // The link comes back: on-time samples do not re-arm it.
    b.transport().host_pipe().set_down(false);
    for _ in 0..50 {
        k += 1;
        let out = b.step(&input(k));
        assert_eq!(state(&b), DeviceState::Tripped);
        assert_eq!(out.status, link_status::DEVICE_SAFE);
        assert_eq!(out.torque, z);
    }
    // Only Arm does.
    let report = b.arm().expect("arm");
    assert_eq!(report.state, DeviceState::Armed);
    k += 1;
    let out = b.step(&input(k));
    assert_eq!(state(&b), DeviceState::Armed);
    assert!(!out.status.contains(link_status::DEVICE_SAFE));
    assert!(out.torque.iter().any(|&u| u != 0.0));
}

#[test]
fn fault_injection_is_deterministic_per_seed() {
    let run = |seed| {
        let cfg = FaultConfig {
            drop: 0.1,
            corrupt: 0.1,
            truncate: 0.1,
            duplicate: 0.1,
            seed,
        };
        let (mut a, mut b) = MemoryPipe::pair(cfg, FaultConfig::NONE);
        let mut received = Vec::new();
        let mut buf = [0u8; 64];
        for seq in 0..1000 {
            a.send(&Frame::<2>::new(seq, Message::Ping).to_vec())
                .expect("in memory");
            let n = b
                .recv(&mut buf, std::time::Duration::ZERO)
                .expect("in memory");
            received.extend_from_slice(&buf[..n]);
        }
        (a.tx_faults(), received)
    };
    let (c1, r1) = run(7);
    let (c2, r2) = run(7);
    let (c3, r3) = run(8);
    assert_eq!((c1, &r1), (c2, &r2));
    assert_ne!(r1, r3);
    assert_eq!(c1.frames, 1000);
    assert_eq!(c3.frames, 1000);
    // Every fault happened, and a receiver counts each damaged copy once.
    assert!(c1.dropped > 0 && c1.corrupted > 0 && c1.truncated > 0 && c1.duplicated > 0);
    let mut acc = hil_bridge::Accumulator::<2>::new();
    let good = acc.feed_all(&r1).iter().filter(|f| f.is_ok()).count() as u64;
    assert_eq!(good, c1.delivered_intact);
    assert_eq!(u64::from(acc.stats().dropped.total()), c1.delivered_damaged);
}

/// Telemetry over the link: with it the log's observer estimate and gains
/// are the direct f32 run's bit for bit (without it they were 0, and
/// `obs_nrmse` and the gain figures meaningless).
#[test]
fn telemetry_brings_the_observer_and_gains_into_the_log_bit_for_bit() {
    let sc = Scenario::default();
    for id in [RunId::OFASTSMC_DIGITAL, RunId::AGITSMC] {
        let want = direct(&sc, id);
        let cid = ControllerId::of(id);
        let device = Loopback::new(
            sc.controller::<f32>(id).expect("valid parameters"),
            DeviceConfig::new(cid, 0),
            FaultConfig::NONE,
            FaultConfig::NONE,
        );
        let config = BridgeConfig {
            telemetry: true,
            ..BridgeConfig::new(cid, 0, 1000)
        };
        let mut b = BridgeController::connect(device, config).expect("handshake");
        assert!(b.telemetry());
        let got = plant_sim::run(&sc.plant_setup(), &mut b, id.as_str()).expect("bridge run");
        let bits = |v: [f64; 2]| v.map(f64::to_bits);
        let mut nonzero = false;
        for (k, (g, w)) in got.rows.iter().zip(&want.rows).enumerate() {
            assert_eq!(bits(g.tau_hat), bits(w.tau_hat), "{id}: tau_hat at {k}");
            assert_eq!(bits(g.k1), bits(w.k1), "{id}: k1 at {k}");
            assert_eq!(bits(g.k2), bits(w.k2), "{id}: k2 at {k}");
            nonzero |= g.k1 != [0.0; 2];
        }
        assert!(nonzero, "{id}: the gains were carried");
    }
}

/// The registry's protocol ids are docs/protocol.md's (section 7.3, read
/// from the file) and the named `ControllerId`s: they are on the wire and
/// never change.
#[test]
fn registry_protocol_ids_are_those_of_docs_protocol_md() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/protocol.md"))
        .expect("docs/protocol.md");
    let section = doc
        .split("### 7.3 ")
        .nth(1)
        .expect("section 7.3")
        .split("\n\n")
        .nth(1)
        .expect("the table of section 7.3");
    let rows: Vec<(u8, String)> = section
        .lines()
        .skip(2)
        .map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let id = cells[1].parse().expect("an id");
            (id, cells[2].trim_matches('`').to_string())
        })
        .collect();
    let registry: Vec<(u8, String)> = RunId::ALL
        .iter()
        .map(|id| (ControllerId::of(*id).0, id.as_str().to_string()))
        .collect();
    assert_eq!(registry, rows);
    let named = [
        ControllerId::OFASTSMC_PAPER,
        ControllerId::OFASTSMC_CORRECTED,
        ControllerId::OFASTSMC_ESO,
        ControllerId::OFASTSMC_DIGITAL,
        ControllerId::AGITSMC,
        ControllerId::PID,
        ControllerId::COMPUTED_TORQUE,
        ControllerId::SMC,
        ControllerId::STA,
    ];
    assert_eq!(
        named.map(|c| c.0).to_vec(),
        rows.iter().map(|r| r.0).collect::<Vec<_>>()
    );
}
