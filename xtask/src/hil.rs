//! `cargo xtask hil`: the scenario with each controller's steps run over
//! the `hil-bridge` link (in memory, TCP, a serial port or a pty), the same
//! outputs as `cargo xtask sil`, plus link statistics and, with faults, how
//! much each metric degrades against the direct `f32` run.

use std::fmt::Write as _;
use std::net::TcpListener;
use std::num::NonZeroU32;
use std::str::FromStr;
use std::time::Duration;

use hil_bridge::host::{
    BridgeConfig, BridgeController, DeviceServer, FaultConfig, FaultCounts, Faulty, LinkStats,
    Loopback, SerialTransport, TcpTransport, Transport,
};
use hil_bridge::{ControllerId, DeviceConfig, StatusReport};
use plant_sim::metrics::log_metrics;
use plant_sim::{ArmModel, Log, Puma560, RunId, Scenario};
use repro::hil::{self, DeviceKind, LinkRecord, LinkSetup};

use crate::sil::{self, Runner};
use crate::Scalar;

/// Where the device is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TransportSpec {
    /// `mem`: in-process device on simulated time behind an in-memory pipe
    /// (deterministic; unpaced).
    Mem,
    /// `tcp`: in-process device thread in real time behind a loopback TCP
    /// connection; `tcp:ADDR`: a device (an emulator's UART, say)
    /// listening at `ADDR`. Paced.
    Tcp(Option<String>),
    /// `serial:PATH@BAUD`: a device on a serial port. Paced.
    Serial {
        /// Device path.
        path: String,
        /// Baud rate.
        baud: u32,
    },
    /// `pty`: in-process device thread in real time on the other end of a
    /// pseudo-terminal pair (the serial path without hardware). Paced.
    Pty,
}

/// The baud rates `serial:PATH@BAUD` accepts: from 1200 (a 56-byte
/// `Sample` frame, 560 bits on the wire, then takes 0.47 s) to 4 000 000,
/// the highest standard rate of Linux's termios (`B4000000`).
pub const BAUD_RATES: std::ops::RangeInclusive<u32> = 1200..=4_000_000;

/// The protocol's `sample_time_us` of a scenario's `[timing].ts`: a whole
/// number of microseconds in `[1, u32::MAX]` (docs/protocol.md section
/// 6.2), or an error naming the key and its line.
pub fn sample_time_us<const N: usize, A>(sc: &Scenario<N, A>) -> Result<u32, String> {
    let ts = sc.timing.ts;
    let us = (ts * 1e6).round();
    let whole = (us * 1e-6 - ts).abs() <= 1e-9 * ts;
    if whole && (1.0..=f64::from(u32::MAX)).contains(&us) {
        return Ok(us as u32);
    }
    Err(sc
        .origin
        .error(
            "timing.ts",
            format!(
                "= {} s is not allowed over the hil link: the sample time must be a whole \
                 number of microseconds in [1, {}] (the protocol's Configure carries it as \
                 u32 microseconds)",
                plant_sim::limits::shown(ts),
                u32::MAX
            ),
        )
        .to_string())
}

impl FromStr for TransportSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("unknown transport `{s}`: expected mem, tcp, tcp:ADDR, serial:PATH@BAUD or pty")
        };
        Ok(match s {
            "mem" => Self::Mem,
            "tcp" => Self::Tcp(None),
            "pty" => Self::Pty,
            _ => {
                if let Some(addr) = s.strip_prefix("tcp:") {
                    Self::Tcp(Some(addr.to_string()))
                } else if let Some(rest) = s.strip_prefix("serial:") {
                    let (path, baud) = rest.rsplit_once('@').ok_or_else(bad)?;
                    let baud: u32 = baud.parse().map_err(|_| {
                        format!("transport `{s}`: baud rate `{baud}` is not a number")
                    })?;
                    if !BAUD_RATES.contains(&baud) {
                        return Err(format!(
                            "transport `{s}`: baud rate {baud} is not allowed: must be in [{}, {}] \
                             (below, a 56-byte Sample frame alone takes over half a second; \
                             above, no standard Linux serial rate)",
                            BAUD_RATES.start(),
                            BAUD_RATES.end()
                        ));
                    }
                    Self::Serial {
                        path: path.to_string(),
                        baud,
                    }
                } else {
                    return Err(bad());
                }
            }
        })
    }
}

impl std::fmt::Display for TransportSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Mem => write!(f, "mem"),
            Self::Tcp(None) => write!(f, "tcp"),
            Self::Tcp(Some(a)) => write!(f, "tcp:{a}"),
            Self::Serial { path, baud } => write!(f, "serial:{path}@{baud}"),
            Self::Pty => write!(f, "pty"),
        }
    }
}

/// The largest torque magnitude the host applies (N m per joint); a
/// `Command` beyond it is refused (docs/protocol.md 8.5). 28 times the
/// paper's peak of 352 N m (docs/protocol.md 6.1): a guard against garbage,
/// not a rating; a refusal shows in the link table.
pub const HOST_TORQUE_LIMIT: f32 = 10_000.0;

/// The in-process device's watchdog over a real-time link (`tcp`, `pty`),
/// unless `--watchdog-periods` says otherwise: at least this long (and at
/// least the protocol's default of 3 sample periods). This host is not
/// real-time: on this 2-core machine shared with other jobs the gaps
/// between paced samples reached 794 ms (p99 8-28 ms; docs/performance.md,
/// "The link"), so 3 periods (3 ms) tripped within seconds and 250 ms
/// tripped 3 times in 11 runs; 2 s rides through the longest stall
/// measured with a margin of 2.5 and still latches the safe state within
/// 2 s + 0.1 ms (the server's poll) of the last sample when the host
/// stalls or the link dies. The `mem` device runs on
/// simulated time and keeps 3 periods.
pub const REALTIME_WATCHDOG: Duration = Duration::from_secs(2);

/// How long the host waits for a reply from the in-process device over a
/// real-time link (`tcp`, `pty`), instead of one sample period: the plant
/// is simulated, so waiting costs wall time, not physics, and on this
/// non-real-time host a one-period timeout counted the host's own
/// scheduling delays as lost replies (round trips p99 8 ms at 1 ms: 10-17 %
/// of the replies held over `pty` on the loaded machine,
/// docs/performance.md, "The link"). 50 ms, a fortieth of the watchdog: a
/// reply later than that is still held, then zeroed.
pub const REALTIME_REPLY_TIMEOUT: Duration = Duration::from_millis(50);

/// The default share of steps that may go without an applicable reply
/// (missing or refused) before the link counts as failed: 10 %, above the
/// about 4 % that `--fault-rate 0.01` loses (1 % dropped and 1 % corrupted
/// per direction).
pub const DEFAULT_MAX_MISSING: f64 = 0.10;

/// What a run's link ends counted.
#[derive(Default)]
struct LinkEnd {
    failure: Option<String>,
    stats: LinkStats,
    to_device: Option<FaultCounts>,
    to_host: Option<FaultCounts>,
    device: Option<StatusReport>,
}

/// Runs each controller over the bridge.
pub struct Bridge {
    transport: TransportSpec,
    fault_rate: f64,
    seed: u64,
    /// `--watchdog-periods`, `None` for the default of the transport.
    watchdog_periods: Option<NonZeroU32>,
    max_missing: f64,
    records: Vec<LinkRecord>,
}

impl Bridge {
    /// A runner over `transport` with frames dropped and (independently)
    /// corrupted at `fault_rate` each, per direction, seeded with `seed`.
    /// An in-process device (`mem`, `tcp`, `pty`) trips its watchdog after
    /// `watchdog_periods` sample periods without a valid `Sample` (`None`:
    /// 3 for `mem`, [`REALTIME_WATCHDOG`] for `tcp` and `pty`). A run with
    /// more than `max_missing` (0..1) of its replies missing or refused
    /// counts as a failed link.
    pub fn new(
        transport: TransportSpec,
        fault_rate: f64,
        seed: u64,
        watchdog_periods: Option<u32>,
        max_missing: f64,
    ) -> Result<Self, String> {
        let watchdog_periods = watchdog_periods
            .map(|n| NonZeroU32::new(n).ok_or("--watchdog-periods 0: must be at least 1"))
            .transpose()?;
        if !(0.0..=1.0).contains(&fault_rate) {
            return Err(format!("--fault-rate {fault_rate}: must be in [0, 1]"));
        }
        if !(0.0..=1.0).contains(&max_missing) {
            return Err(format!("--max-missing {max_missing}: must be in [0, 1]"));
        }
        Ok(Self {
            transport,
            fault_rate,
            seed,
            watchdog_periods,
            max_missing,
            records: Vec::new(),
        })
    }

    /// The in-process device's watchdog at sample time `ts` (s).
    fn watchdog_at(&self, ts: f64) -> NonZeroU32 {
        let realtime = matches!(
            self.transport,
            TransportSpec::Tcp(None) | TransportSpec::Pty
        );
        self.watchdog_periods.unwrap_or_else(|| {
            let periods = (REALTIME_WATCHDOG.as_secs_f64() / ts).ceil() as u32;
            match NonZeroU32::new(periods) {
                Some(n) if realtime => n.max(DeviceConfig::DEFAULT_WATCHDOG_PERIODS),
                _ => DeviceConfig::DEFAULT_WATCHDOG_PERIODS,
            }
        })
    }

    /// Whether the device runs in this process (`mem`, `tcp`, `pty`), so
    /// that both directions can be faulted and its watchdog set.
    fn in_process_device(&self) -> bool {
        matches!(
            self.transport,
            TransportSpec::Mem | TransportSpec::Tcp(None) | TransportSpec::Pty
        )
    }

    /// The link as the report states it.
    fn setup(&self) -> LinkSetup {
        LinkSetup {
            transport: self.transport.to_string(),
            device: match self.transport {
                TransportSpec::Mem => DeviceKind::InMemory,
                TransportSpec::Tcp(None) | TransportSpec::Pty => DeviceKind::InProcessRealTime,
                TransportSpec::Tcp(Some(_)) | TransportSpec::Serial { .. } => DeviceKind::External,
            },
            watchdog_periods: self.watchdog_periods,
            fault_rate: self.fault_rate,
            seed: self.seed,
            realtime_watchdog: REALTIME_WATCHDOG,
            realtime_reply_timeout: REALTIME_REPLY_TIMEOUT,
        }
    }

    /// The faults of one direction (`stream` 0: host to device, 1: back),
    /// with a seed per run and direction so that runs are independent.
    fn faults(&self, stream: u64) -> FaultConfig {
        FaultConfig {
            drop: self.fault_rate,
            corrupt: self.fault_rate,
            seed: self
                .seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(self.records.len() as u64 * 2 + stream),
            ..FaultConfig::NONE
        }
    }
}

/// Disarms the device at the end of a run (docs/protocol.md 8.4), so that
/// its watchdog does not trip while the next run is set up (a failure
/// counts as a failed link), and returns why the link failed, if it did.
fn end_session<T: Transport, const N: usize>(
    bridge: &mut BridgeController<T, N>,
    max_missing: f64,
) -> Option<String> {
    if let Err(e) = bridge.disarm() {
        bridge.count_io_error(&format_args!("disarm at the end: {e}"));
    }
    bridge.link_failure(max_missing)
}

/// The faulted host end, or the plain one.
fn host_end<T: Transport + 'static>(t: T, faults: FaultConfig) -> Box<dyn Transport> {
    if faults == FaultConfig::NONE || (faults.drop == 0.0 && faults.corrupt == 0.0) {
        Box::new(t)
    } else {
        Box::new(Faulty::new(t, faults))
    }
}

impl Bridge {
    /// Runs `id` over the link on an arm of `N` joints: the device holds
    /// an `N`-joint controller in f32 (protocol v2 frames of `N` joints).
    fn simulate_over_link<const N: usize, A: ArmModel<N>>(
        &mut self,
        sc: &Scenario<N, A>,
        id: RunId,
    ) -> Result<(Log<N>, Option<String>), String>
    where
        plant_sim::RunController<f32, N, A>: Send + 'static,
    {
        let setup = sc.plant_setup();
        let controller = sc.controller::<f32>(id).map_err(|e| format!("{id}: {e}"))?;
        let cid = ControllerId::of(id);
        let ts_us = sample_time_us(sc)?;
        let watchdog_periods = self.watchdog_at(sc.timing.ts);
        let device_config = DeviceConfig {
            watchdog_periods,
            ..DeviceConfig::new(cid, 0)
        };
        let (to_device, to_host) = (self.faults(0), self.faults(1));
        let link = |e: &dyn std::fmt::Display| format!("{id} over {}: {e}", self.transport);

        let unpaced = BridgeConfig {
            torque_limit: HOST_TORQUE_LIMIT,
            // The observer estimate and the gains for the CSV (SPEC
            // section 7); a device without the extension runs without.
            telemetry: true,
            ..BridgeConfig::new(cid, 0, ts_us)
        };
        let paced = BridgeConfig {
            pace: true,
            ..unpaced
        };
        let max_missing = self.max_missing;
        let mut link_end = LinkEnd::default();
        let record = &mut link_end;
        let result = match &self.transport {
            TransportSpec::Mem => {
                let device = Loopback::new(controller, device_config, to_device, to_host);
                let mut bridge =
                    BridgeController::connect(device, unpaced).map_err(|e| link(&e))?;
                let r = plant_sim::run(&setup, &mut bridge, id.as_str());
                record.failure = bridge.link_failure(max_missing);
                record.stats = bridge.stats();
                let lb = bridge.transport();
                record.to_device = Some(lb.host_pipe().tx_faults());
                record.to_host = Some(lb.device_pipe().tx_faults());
                record.device = Some(lb.device().status_report());
                r
            }
            TransportSpec::Tcp(None) | TransportSpec::Pty => {
                let (host, device): (Box<dyn Transport>, Box<dyn Transport + Send>) =
                    if self.transport == TransportSpec::Pty {
                        let (h, d) = SerialTransport::pty_pair().map_err(|e| link(&e))?;
                        (Box::new(h), Box::new(d))
                    } else {
                        let listener = TcpListener::bind("127.0.0.1:0").map_err(|e| link(&e))?;
                        let addr = listener.local_addr().map_err(|e| link(&e))?;
                        let h = TcpTransport::connect(addr).map_err(|e| link(&e))?;
                        let (stream, _) = listener.accept().map_err(|e| link(&e))?;
                        (
                            Box::new(h),
                            Box::new(TcpTransport::new(stream).map_err(|e| link(&e))?),
                        )
                    };
                let device: Box<dyn Transport + Send> = if self.fault_rate > 0.0 {
                    Box::new(Faulty::new(device, to_host))
                } else {
                    device
                };
                let server = DeviceServer::spawn(controller, device_config, device);
                let config = BridgeConfig {
                    reply_timeout: REALTIME_REPLY_TIMEOUT,
                    ..paced
                };
                let mut bridge = BridgeController::connect(host_end(host, to_device), config)
                    .map_err(|e| link(&e))?;
                let r = plant_sim::run(&setup, &mut bridge, id.as_str());
                record.failure = end_session(&mut bridge, max_missing);
                record.stats = bridge.stats();
                // Stop the device before the host end closes: a device
                // still answering into a closed pty fails its send ("flush
                // failed"), which is the teardown, not the link.
                let stopped = server.stop();
                drop(bridge);
                match stopped {
                    Ok(report) => record.device = Some(report.status),
                    Err(e) => {
                        record.failure.get_or_insert(format!("device server: {e}"));
                    }
                }
                r
            }
            TransportSpec::Tcp(Some(_)) | TransportSpec::Serial { .. } => {
                // An external device: its own watchdog, only the host's
                // frames faulted.
                let host: Box<dyn Transport> = match &self.transport {
                    TransportSpec::Serial { path, baud } => {
                        Box::new(SerialTransport::open(path, *baud).map_err(|e| link(&e))?)
                    }
                    TransportSpec::Tcp(Some(addr)) => {
                        Box::new(TcpTransport::connect(addr.as_str()).map_err(|e| link(&e))?)
                    }
                    _ => return Err(link(&"not an external device")),
                };
                let mut bridge = BridgeController::connect(host_end(host, to_device), paced)
                    .map_err(|e| link(&e))?;
                let r = plant_sim::run(&setup, &mut bridge, id.as_str());
                record.failure = end_session(&mut bridge, max_missing);
                record.stats = bridge.stats();
                record.device = bridge.last_status();
                r
            }
        };
        let (log, diverged) = match result {
            Ok(log) => (log, None),
            Err((log, e)) => (log, Some(e.to_string())),
        };
        // The direct f32 run of the same scenario, the reference of the
        // degradation table.
        let (direct, _) = sil::simulate(sc, id, Scalar::F32)?;
        let windows = plant_sim::metrics::Windows::of_scenario(sc);
        let phi = sc.phi(id);
        self.records.push(LinkRecord {
            id,
            ts: sc.timing.ts,
            watchdog_periods: self.in_process_device().then_some(watchdog_periods),
            failure: link_end.failure,
            stats: link_end.stats,
            to_device: link_end.to_device,
            to_host: link_end.to_host,
            device: link_end.device,
            direct: log_metrics(&direct, phi, &windows, id.has_observer()).to_vec(),
            bridged: log_metrics(&log, phi, &windows, id.has_observer()).to_vec(),
        });
        Ok((log, diverged))
    }
}

impl Runner for Bridge {
    fn check(&self, sc: &Scenario) -> Result<(), String> {
        sample_time_us(sc).map(drop)
    }

    fn check_puma560(&self, sc: &Scenario<6, Puma560>) -> Result<(), String> {
        sample_time_us(sc).map(drop)
    }

    fn simulate(
        &mut self,
        sc: &Scenario,
        id: RunId,
        _scalar: Scalar,
    ) -> Result<(Log, Option<String>), String> {
        self.simulate_over_link(sc, id)
    }

    fn simulate_puma560(
        &mut self,
        sc: &Scenario<6, Puma560>,
        id: RunId,
        _scalar: Scalar,
    ) -> Result<(Log<6>, Option<String>), String> {
        self.simulate_over_link(sc, id)
    }

    fn command(&self, scenario: &str, ids: &str, _scalar: Scalar) -> String {
        let mut c = format!(
            "cargo xtask hil --scenario {scenario} --controllers {ids} --transport {}",
            self.transport
        );
        if let Some(n) = self.watchdog_periods {
            let _ = write!(c, " --watchdog-periods {n}");
        }
        if self.max_missing != DEFAULT_MAX_MISSING {
            let _ = write!(c, " --max-missing {}", self.max_missing);
        }
        if self.fault_rate > 0.0 {
            let _ = write!(c, " --fault-rate {} --seed {}", self.fault_rate, self.seed);
        }
        c
    }

    fn report_sections(&self) -> String {
        hil::report_sections(&self.setup(), &self.records)
    }

    fn json(&self) -> Option<serde_json::Value> {
        Some(hil::json(&self.setup(), &self.records))
    }
}

/// `cargo xtask hil`: the runs and their report; `Err` with a one-line
/// reason, and the report saying so at its top, when a link failed.
pub fn main(opts: &sil::Options, runner: &mut Bridge) -> Result<(), String> {
    sil::run_and_report(opts, runner)?;
    for r in &runner.records {
        let s = &r.stats;
        println!(
            "link {} @ {} ms: sent {}, received {}, corrupt {}, missing {}, refused {}, late {}, \
             rtt median {}",
            r.id,
            r.ts * 1e3,
            s.frames_sent,
            s.frames_received,
            s.corrupt.total(),
            s.replies_missing,
            s.refused.total(),
            s.late,
            s.latency.map_or("-".into(), |l| format!(
                "{:.1} us",
                l.median.as_secs_f64() * 1e6
            ))
        );
    }
    let failed = hil::failures(&runner.records);
    let Some(first) = failed.first() else {
        return Ok(());
    };
    let path = opts.out.join("report.md");
    let body = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut top = String::from("**The link failed: these results are not a valid run.**\n\n");
    for f in &failed {
        let _ = writeln!(top, "- {f}");
    }
    top.push('\n');
    std::fs::write(&path, top + &body).map_err(|e| format!("{}: {e}", path.display()))?;
    Err(format!(
        "the link failed in {} of {} runs; first: {first} (see {})",
        failed.len(),
        runner.records.len(),
        path.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transport_specs_parse_and_print_back() {
        for s in [
            "mem",
            "tcp",
            "tcp:127.0.0.1:4000",
            "serial:/dev/ttyUSB0@921600",
            "pty",
        ] {
            let spec: TransportSpec = s.parse().expect(s);
            assert_eq!(spec.to_string(), s);
        }
        assert_eq!(
            "serial:/dev/ttyACM0@115200".parse(),
            Ok(TransportSpec::Serial {
                path: "/dev/ttyACM0".into(),
                baud: 115_200
            })
        );
        for bad in [
            "",
            "udp:1",
            "serial:/dev/ttyUSB0",
            "serial:/dev/x@fast",
            "memory",
        ] {
            assert!(bad.parse::<TransportSpec>().is_err(), "{bad}");
        }
    }

    /// A scenario file: the paper's, `duration` s long.
    fn short_scenario(dir: &std::path::Path, duration: f64) -> std::path::PathBuf {
        let paper = sil::workspace_root().join("scenarios/paper.toml");
        let text = std::fs::read_to_string(&paper).expect("paper.toml");
        let text = text.replace("duration = 10.0", &format!("duration = {duration}"));
        assert!(text.contains(&format!("duration = {duration}")));
        let path = dir.join("short.toml");
        std::fs::write(&path, text).expect("write scenario");
        path
    }

    /// Defect 4 of issue 10: a device that hangs up mid-run gave exit code
    /// 0 and a normal-looking report. Now `main` fails with the reason and
    /// the report says so at its top.
    #[test]
    fn a_device_that_hangs_up_mid_run_fails_the_run_and_the_report_says_so() {
        use hil_bridge::host::WallClock;
        use hil_bridge::{Device, MAX_FRAME_LEN};
        let out = sil::workspace_root().join("target/xtask-test-hil-hangup");
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).expect("out dir");
        let scenario = short_scenario(&out, 0.5);
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = listener.local_addr().expect("addr");
        // The device: answers the handshake and 100 samples, then closes.
        let device = std::thread::spawn(move || {
            let sc = Scenario::load(&scenario).expect("scenario");
            let id = RunId::OFASTSMC_DIGITAL;
            let c = sc.controller::<f32>(id).expect("controller");
            let mut d = Device::new(
                c,
                WallClock::new(),
                DeviceConfig::new(ControllerId::of(id), 0),
            );
            let (stream, _) = listener.accept().expect("accept");
            let mut t = TcpTransport::new(stream).expect("transport");
            let (mut buf, mut out, mut commands) = ([0u8; 256], [0u8; MAX_FRAME_LEN], 0);
            while commands < 100 {
                let n = t.recv(&mut buf, Duration::from_millis(10)).unwrap_or(0);
                let mut rest = &buf[..n];
                while !rest.is_empty() {
                    let r = d.receive(rest, &mut out);
                    if r.written > 0 {
                        let _ = t.send(&out[..r.written]);
                        let answer = hil_bridge::Frame::<2>::decode(&out[..r.written - 1]);
                        commands += usize::from(matches!(
                            answer.map(|f| f.message),
                            Ok(hil_bridge::Message::Command(_))
                        ));
                    }
                    rest = r.remaining;
                }
            }
        });
        let mut runner = Bridge::new(
            TransportSpec::Tcp(Some(addr.to_string())),
            0.0,
            1,
            None,
            DEFAULT_MAX_MISSING,
        )
        .expect("runner");
        let opts = sil::Options {
            scenario: out.join("short.toml"),
            controllers: vec![RunId::OFASTSMC_DIGITAL],
            scalar: Scalar::F32,
            out: out.clone(),
        };
        let result = main(&opts, &mut runner);
        device.join().expect("device thread");
        let err = result.expect_err("a failed link must fail the run");
        assert!(err.contains("ofastsmc-digital"), "{err}");
        assert!(!err.contains('\n'), "one line: {err}");
        let report = std::fs::read_to_string(out.join("report.md")).expect("report");
        assert!(
            report.starts_with("**The link failed"),
            "{}",
            &report[..200.min(report.len())]
        );
    }

    #[test]
    fn fault_rates_outside_0_1_are_refused() {
        let new = |rate, periods, missing| {
            Bridge::new(TransportSpec::Mem, rate, 0, periods, missing).is_ok()
        };
        assert!(!new(1.5, Some(3), 0.1));
        assert!(!new(-0.1, Some(3), 0.1));
        assert!(!new(0.01, Some(0), 0.1));
        assert!(!new(0.01, None, 1.5));
        assert!(new(0.01, Some(3), 0.1));
        assert!(new(0.01, None, 0.0));
    }
}
