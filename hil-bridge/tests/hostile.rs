//! Hostile peers (issue 10, defects 2-4): a device that answers with a
//! non-finite torque, a torque beyond the host's limit, a safe flag with a
//! torque, or the wrong sequence number gets nothing applied; a peer that
//! stops reading does not block a send or `DeviceServer::stop`; a peer that
//! hangs up or answers nothing fails the link with a reason.

use std::io;
use std::net::{TcpListener, TcpStream};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use controller_core::{Controller, StepInput};
use hil_bridge::host::{
    BridgeConfig, BridgeController, DeviceServer, FaultConfig, Loopback, TcpTransport, Transport,
    WRITE_TIMEOUT,
};
use hil_bridge::{
    Accumulator, Command, ControllerId, DeviceConfig, Frame, LinkFlags, Message, MAX_FRAME_LEN,
};
use nalgebra::Vector2;
use plant_sim::{RunController, RunId, Scenario};

const ID: ControllerId = ControllerId::OFASTSMC_DIGITAL;

fn loopback() -> Loopback<RunController<f32>> {
    let sc = Scenario::default();
    Loopback::new(
        sc.controller::<f32>(RunId::OfastsmcDigital)
            .expect("valid parameters"),
        DeviceConfig::new(ID, 0),
        FaultConfig::NONE,
        FaultConfig::NONE,
    )
}

fn ts_us() -> u32 {
    (Scenario::default().plant_setup().timing.ts * 1e6).round() as u32
}

/// A real device whose `Command` frames are rewritten by `tamper` before
/// the host sees them (from the `from`-th `Command` on).
struct Tampering {
    inner: Loopback<RunController<f32>>,
    rx: Accumulator,
    from: usize,
    commands: usize,
    tamper: fn(&mut Command),
}

impl Transport for Tampering {
    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.inner.send(bytes)
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        let mut raw = [0u8; 256];
        let n = self.inner.recv(&mut raw, timeout)?;
        let mut out = Vec::new();
        for mut f in self.rx.frames(&raw[..n]).collect::<Vec<_>>() {
            if let Message::Command(c) = &mut f.message {
                self.commands += 1;
                if self.commands > self.from {
                    (self.tamper)(c);
                }
            }
            out.extend(f.to_vec());
        }
        buf[..out.len()].copy_from_slice(&out);
        Ok(out.len())
    }

    fn advance(&mut self, dt: Duration) {
        self.inner.advance(dt);
    }
}

fn input(k: u32) -> StepInput<f64, 2> {
    let t = f64::from(k) * 1e-3;
    StepInput {
        t,
        q: Vector2::new(0.1 * t, 0.0),
        dq: Vector2::new(0.1, 0.0),
        qd: Vector2::new(0.5 * t.sin(), 0.2),
        dqd: Vector2::new(0.5 * t.cos(), 0.0),
        ddqd: Vector2::new(-0.5 * t.sin(), 0.0),
    }
}

/// Steps 20 samples through a device whose replies are tampered with from
/// the 11th on; returns the bridge and the torques applied.
fn run_tampered(
    tamper: fn(&mut Command),
    limit: f32,
) -> (BridgeController<Tampering>, Vec<[f64; 2]>) {
    let t = Tampering {
        inner: loopback(),
        rx: Accumulator::new(),
        from: 10,
        commands: 0,
        tamper,
    };
    let config = BridgeConfig {
        torque_limit: limit,
        ..BridgeConfig::new(ID, 0, ts_us())
    };
    let mut b = BridgeController::connect(t, config).expect("handshake");
    let torques = (0..20)
        .map(|k| {
            let out = b.step(&input(k));
            [out.torque.x, out.torque.y]
        })
        .collect();
    (b, torques)
}

/// A rewrite of a `Command`.
type Tamper = fn(&mut Command);

/// Defect 2: what comes back is checked before it is applied. After 10
/// good replies every reply is bad: the host holds the last good torque
/// for 2 steps, then applies zero; it never applies the bad torque.
#[test]
fn bad_replies_are_refused_counted_and_treated_as_missing() {
    let cases: [(&str, Tamper, f32); 5] = [
        ("NaN torque", |c| c.torque[0] = f32::NAN, f32::MAX),
        ("infinite s", |c| c.s[1] = f32::INFINITY, f32::MAX),
        ("beyond the limit", |c| c.torque = [6000.0, -1.0], 5000.0),
        (
            "DISARMED with 50 N m",
            |c| {
                c.flags.insert(LinkFlags::DISARMED);
                c.torque = [50.0, 50.0];
            },
            f32::MAX,
        ),
        (
            "WATCHDOG with torque",
            |c| c.flags.insert(LinkFlags::WATCHDOG),
            f32::MAX,
        ),
    ];
    for (name, tamper, limit) in cases {
        let (b, torques) = run_tampered(tamper, limit);
        let good = torques[9];
        assert!(good.iter().any(|&t| t != 0.0), "{name}: {good:?}");
        assert_eq!(torques[10], good, "{name}: held");
        assert_eq!(torques[11], good, "{name}: held");
        for (k, t) in torques.iter().enumerate().skip(12) {
            assert_eq!(*t, [0.0; 2], "{name}: zero at {k}");
        }
        let s = b.stats();
        assert_eq!(s.refused.total(), 10, "{name}: {s:?}");
        assert_eq!((s.commands, s.replies_missing), (10, 10), "{name}");
        let why = b.link_failure(0.1).expect("half the replies refused");
        assert!(why.contains("10 refused"), "{name}: {why}");
        assert!(b.link_failure(0.6).is_none(), "{name}: 50 % allowed");
    }
}

/// Defect 4 (wrong sequence numbers): a `Command` for a `Sample` the host
/// did not send is refused, never applied.
#[test]
fn a_command_for_a_sample_not_sent_is_refused() {
    for shift in [1u32, 2, 1000, u32::MAX] {
        let (b, torques) = run_tampered(
            match shift {
                1 => |c: &mut Command| c.sample_seq = c.sample_seq.wrapping_add(1),
                2 => |c: &mut Command| c.sample_seq = c.sample_seq.wrapping_add(2),
                1000 => |c: &mut Command| c.sample_seq = c.sample_seq.wrapping_add(1000),
                _ => |c: &mut Command| c.sample_seq = c.sample_seq.wrapping_sub(1),
            },
            f32::MAX,
        );
        let s = b.stats();
        assert_eq!(s.commands, 10, "shift {shift}: {s:?}");
        assert_eq!(s.replies_missing, 10, "shift {shift}: {s:?}");
        assert!(
            torques[12..].iter().all(|t| *t == [0.0; 2]),
            "shift {shift}"
        );
        assert!(b.link_failure(0.1).is_some(), "shift {shift}");
    }
}

/// Runs `f` on a thread; `None` when it does not finish within `limit`.
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> Option<T> {
    let (tx, rx) = mpsc::channel();
    thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit).ok()
}

fn tcp_pair() -> (TcpStream, TcpStream) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let a = TcpStream::connect(listener.local_addr().expect("addr")).expect("connect");
    let (b, _) = listener.accept().expect("accept");
    (a, b)
}

/// Defect 3: a peer that stops reading. Sends fail within the write
/// timeout once the kernel's buffers are full, instead of blocking for
/// ever. (Before: a 10 s run blocked for 53 s.)
#[test]
fn a_send_to_a_peer_that_stops_reading_times_out() {
    let (a, peer) = tcp_pair();
    let mut host = TcpTransport::new(a).expect("transport");
    let frame = Frame::new(0, Message::Ping).to_vec();
    let result = within(Duration::from_secs(20), move || {
        // The loopback socket buffers hold at most a few MB: this is far
        // more frames than they take.
        for _ in 0..10_000_000u32 {
            let started = Instant::now();
            if let Err(e) = host.send(&frame) {
                return Some((e.kind(), started.elapsed()));
            }
        }
        None
    });
    drop(peer);
    let (kind, blocked) = result.expect("the sends returned").expect("a send failed");
    assert!(
        matches!(kind, io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock),
        "{kind:?}"
    );
    // One send blocks for the write timeout; 4 times it for a loaded
    // machine's scheduling.
    assert!(blocked < 4 * WRITE_TIMEOUT, "{blocked:?}");
}

/// Defect 3: `DeviceServer::stop` returns within its bound while the peer
/// floods it with requests and never reads an answer.
#[test]
fn device_server_stops_within_its_bound_whatever_the_peer_does() {
    let (host, device) = tcp_pair();
    let server = DeviceServer::spawn(
        loopback_controller(),
        DeviceConfig::new(ID, 0),
        TcpTransport::new(device).expect("transport"),
    );
    // The peer sends Pings (each answered with a 58-byte Status) and never
    // reads: the server's sends fill the buffers and block.
    let mut writer = host.try_clone().expect("clone");
    writer
        .set_write_timeout(Some(Duration::from_millis(50)))
        .expect("timeout");
    let ping = Frame::new(0, Message::Ping).to_vec();
    let flood = thread::spawn(move || {
        use std::io::Write;
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(3) {
            let _ = writer.write_all(&ping);
        }
    });
    thread::sleep(Duration::from_secs(1));
    let started = Instant::now();
    let stopped = within(Duration::from_secs(10), move || server.stop().is_ok());
    let took = started.elapsed();
    assert!(stopped.is_some(), "stop() did not return within 10 s");
    assert!(
        took <= DeviceServer::STOP_TIMEOUT + Duration::from_millis(500),
        "{took:?}"
    );
    flood.join().expect("flood thread");
    drop(host);
}

fn loopback_controller() -> RunController<f32> {
    Scenario::default()
        .controller::<f32>(RunId::OfastsmcDigital)
        .expect("valid parameters")
}

/// Defect 4: a device that hangs up mid-run fails the link with the
/// reason, and the bridge stops touching the dead link.
#[test]
fn a_device_that_hangs_up_mid_run_fails_the_link() {
    let (host, device) = tcp_pair();
    // A device that answers the handshake and 50 samples, then closes.
    let dev = thread::spawn(move || {
        let mut d = hil_bridge::Device::new(
            loopback_controller(),
            hil_bridge::host::WallClock::new(),
            DeviceConfig::new(ID, 0),
        );
        let mut t = TcpTransport::new(device).expect("transport");
        let mut samples = 0;
        let mut buf = [0u8; 256];
        let mut out = [0u8; MAX_FRAME_LEN];
        while samples < 50 {
            let n = t.recv(&mut buf, Duration::from_millis(10)).unwrap_or(0);
            let mut rest = &buf[..n];
            while !rest.is_empty() {
                let r = d.receive(rest, &mut out);
                if r.written > 0 {
                    let _ = t.send(&out[..r.written]);
                    if out[..r.written].len() == 38 {
                        samples += 1;
                    }
                }
                rest = r.remaining;
            }
        }
    });
    let mut b = BridgeController::connect(
        TcpTransport::new(host).expect("transport"),
        BridgeConfig {
            reply_timeout: Duration::from_millis(200),
            ..BridgeConfig::new(ID, 0, ts_us())
        },
    )
    .expect("handshake");
    for k in 0..50 {
        let _ = b.step(&input(k));
    }
    dev.join().expect("device thread");
    let started = Instant::now();
    for k in 50..200 {
        let _ = b.step(&input(k));
    }
    let why = b.link_failure(1.0).expect("a failed link");
    assert!(why.contains("closed") || why.contains("reset"), "{why}");
    assert!(
        started.elapsed() < Duration::from_secs(2),
        "steps on a dead link return at once"
    );
    assert_eq!(b.stats().commands, 50);
}

/// Lockstep: a device that answers only every third copy of a `Sample`
/// (the others lost) still gives the same torques as a perfect link, with
/// no reply missing: the host re-sends the same `Sample` and the device
/// does not step twice.
#[test]
fn lockstep_rides_through_lost_frames_with_the_same_torques() {
    let perfect = {
        let mut b =
            BridgeController::connect(loopback(), BridgeConfig::new(ID, 0, ts_us())).expect("ok");
        (0..300)
            .map(|k| b.step(&input(k)).torque)
            .collect::<Vec<_>>()
    };
    // Two thirds of the host's frames and a third of the device's lost.
    let lossy = Loopback::new(
        loopback_controller(),
        DeviceConfig {
            watchdog_periods: std::num::NonZeroU32::MAX,
            ..DeviceConfig::new(ID, 0)
        },
        FaultConfig {
            drop: 0.66,
            seed: 5,
            ..FaultConfig::NONE
        },
        FaultConfig {
            drop: 0.33,
            seed: 6,
            ..FaultConfig::NONE
        },
    );
    let config = BridgeConfig {
        lockstep: Some(Duration::from_secs(5)),
        request_attempts: 50,
        ..BridgeConfig::new(ID, 0, ts_us())
    };
    let mut b = BridgeController::connect(lossy, config).expect("handshake");
    let got: Vec<_> = (0..300).map(|k| b.step(&input(k)).torque).collect();
    let s = b.stats();
    assert_eq!(s.replies_missing, 0, "{s:?}");
    assert!(s.resent > 300, "{s:?}");
    assert_eq!(got, perfect);
}
