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
    Accumulator, Command, ControllerId, DeviceConfig, Frame, FrameError, LinkFlags, Message,
    MAX_FRAME_LEN,
};
use nalgebra::Vector2;
use plant_sim::{RunController, RunId, Scenario};

const ID: ControllerId = ControllerId::OFASTSMC_DIGITAL;

fn loopback() -> Loopback<RunController<f32>> {
    let sc = Scenario::default();
    Loopback::new(
        sc.controller::<f32>(RunId::OFASTSMC_DIGITAL)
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
        tau_applied: None,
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
    let frame = Frame::<2>::new(0, Message::Ping).to_vec();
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
    // The peer sends Pings (each answered with a 62-byte Status) and never
    // reads: the server's sends fill the buffers and block.
    let mut writer = host.try_clone().expect("clone");
    writer
        .set_write_timeout(Some(Duration::from_millis(50)))
        .expect("timeout");
    let ping = Frame::<2>::new(0, Message::Ping).to_vec();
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
        .controller::<f32>(RunId::OFASTSMC_DIGITAL)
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
                    let answer = hil_bridge::Frame::<2>::decode(&out[..r.written - 1]);
                    if matches!(answer, Ok(f) if matches!(f.message, Message::Command(_))) {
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

/// The frame on the wire of `header_and_body` with its CRC appended
/// (COBS by the `cobs` crate): a well-formed frame of any content.
fn framed(header_and_body: &[u8]) -> Vec<u8> {
    let mut payload = header_and_body.to_vec();
    payload.extend_from_slice(&hil_bridge::crc32(header_and_body).to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(payload.len())];
    let n = cobs::encode(&payload, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

/// A `Sample`, a `Command` and a `Command` with telemetry of `K` joints.
fn per_joint_frames<const K: usize>() -> Vec<Vec<u8>> {
    let command = Command::<K> {
        sample_seq: 1,
        torque: [1.5; K],
        s: [-0.5; K],
        step_cycles: 7,
        status: controller_core::Status::OK,
        flags: LinkFlags::NONE,
        telemetry: None,
    };
    let telemetry = hil_bridge::Telemetry {
        tau_hat: [0.25; K],
        k1: [2.0; K],
        k2: [3.0; K],
    };
    vec![
        Frame::<K>::new(
            1,
            Message::Sample(hil_bridge::Sample {
                t: 0.5,
                q: [0.1; K],
                dq: [0.2; K],
                qd: [0.3; K],
                dqd: [0.4; K],
                ddqd: [0.5; K],
            }),
        )
        .to_vec(),
        Frame::<K>::new(2, Message::Command(command)).to_vec(),
        Frame::<K>::new(
            3,
            Message::Command(Command {
                telemetry: Some(telemetry),
                ..command
            }),
        )
        .to_vec(),
    ]
}

/// `bad` then a good `Ping`, to a receiver of `N` joints: `bad` is dropped
/// as `error` (counted once, under that reason) and the `Ping` comes out.
fn dropped_then_resync<const N: usize>(bad: &[u8], error: FrameError) {
    let mut rx = Accumulator::<N>::new();
    let mut stream = bad.to_vec();
    stream.extend(Frame::<N>::new(9, Message::Ping).to_vec());
    assert_eq!(
        rx.feed_all(&stream),
        vec![Err(error), Ok(Frame::new(9, Message::Ping))],
        "N = {N}, {} bytes",
        bad.len()
    );
    assert_eq!(rx.stats().dropped.total(), 1);
}

/// Every per-joint frame of every other joint count the protocol allows
/// (1 to 8), to a 2-joint and to a 6-joint receiver: dropped as bad
/// joints, whatever its length (the 5-joint `Command`, 51 body bytes, has
/// the length of a 2-joint `Command` with telemetry), never decoded.
#[test]
fn a_frame_of_the_wrong_joint_count_is_dropped_as_bad_joints() {
    let by_count: Vec<(usize, Vec<Vec<u8>>)> = vec![
        (1, per_joint_frames::<1>()),
        (2, per_joint_frames::<2>()),
        (3, per_joint_frames::<3>()),
        (4, per_joint_frames::<4>()),
        (5, per_joint_frames::<5>()),
        (6, per_joint_frames::<6>()),
        (7, per_joint_frames::<7>()),
        (8, per_joint_frames::<8>()),
    ];
    let mut checked = 0;
    for (k, frames) in &by_count {
        for f in frames {
            if *k != 2 {
                dropped_then_resync::<2>(f, FrameError::JointCount);
                checked += 1;
            }
            if *k != 6 {
                dropped_then_resync::<6>(f, FrameError::JointCount);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * 7 * 3);
    // The 5-joint Command is 51 body bytes, a 2-joint Command with
    // telemetry's length: only the count tells them apart.
    assert_eq!(by_count[4].1[1].len(), by_count[1].1[2].len());
}

/// Oversize frames for a 6-joint receiver: beyond `MAX_RECEIVED_LEN`
/// (182 encoded bytes) dropped as oversized at once; up to it, a frame
/// longer than any 6-joint frame is read up to its length check (bad
/// length); the longest 6-joint frame (143 bytes) is accepted.
#[test]
fn oversize_frames_for_six_joints_are_dropped_and_the_next_frame_kept() {
    for n in [hil_bridge::MAX_RECEIVED_LEN + 1, 400, 4096] {
        let mut bad = vec![0x11; n];
        bad.push(0);
        dropped_then_resync::<6>(&bad, FrameError::Oversized);
    }
    // A 6-joint Sample with 1 to 46 extra body bytes (well-formed, CRC
    // good; 46 makes the encoding exactly MAX_RECEIVED_LEN): a bad length,
    // never read as a Sample.
    let sample = &per_joint_frames::<6>()[0];
    let mut payload = vec![0u8; sample.len()];
    let n = cobs::decode(&sample[..sample.len() - 1], &mut payload).expect("valid");
    let header_and_body = &payload[..n.frame_size() - 4];
    for extra in 1..=46 {
        let mut long = header_and_body.to_vec();
        long.extend(std::iter::repeat_n(0x42, extra));
        let bad = framed(&long);
        assert!(bad.len() - 1 <= hil_bridge::MAX_RECEIVED_LEN);
        dropped_then_resync::<6>(&bad, FrameError::BadLength);
    }
    let longest = &per_joint_frames::<6>()[2];
    assert_eq!(longest.len(), hil_bridge::max_frame_len(6));
    let mut rx = Accumulator::<6>::new();
    assert!(matches!(rx.feed_all(longest)[..], [Ok(_)]));
}

/// Truncated bodies of 6-joint frames, re-framed with a good CRC: every
/// shorter body is dropped as bad length (an empty one too), except the
/// one cut exactly at the plain `Command` length, which is that plain
/// `Command` (the same fields, no telemetry): never a misread. Cut on the
/// wire instead (no new CRC), every prefix is dropped.
#[test]
fn truncated_bodies_are_dropped_never_misread() {
    let frames = per_joint_frames::<6>();
    let plain: Frame<6> = Frame::decode(&frames[1][..frames[1].len() - 1]).expect("valid");
    for f in &frames {
        let mut payload = vec![0u8; f.len()];
        let n = cobs::decode(&f[..f.len() - 1], &mut payload).expect("valid");
        let header_and_body = &payload[..n.frame_size() - 4];
        let body_len = header_and_body.len() - 6;
        for cut in 0..body_len {
            let bad = framed(&header_and_body[..6 + cut]);
            let decoded = Frame::<6>::decode(&bad[..bad.len() - 1]);
            if header_and_body[1] == 0x81 && cut == Command::<6>::BODY_LEN {
                let Ok(Frame {
                    message: Message::Command(c),
                    ..
                }) = decoded
                else {
                    panic!("cut at the plain length: {decoded:?}");
                };
                let Message::Command(p) = plain.message else {
                    unreachable!()
                };
                assert_eq!(c, p);
            } else {
                assert_eq!(
                    decoded,
                    Err(FrameError::BadLength),
                    "cut at {cut} of {body_len}"
                );
            }
        }
        // On the wire: every prefix of the encoded frame, then a delimiter.
        for cut in 1..f.len() - 1 {
            let mut bad = f[..cut].to_vec();
            bad.push(0);
            let mut rx = Accumulator::<6>::new();
            let out = rx.feed_all(&bad);
            assert!(matches!(out[..], [Err(_)]), "prefix {cut}: {out:?}");
        }
    }
}
