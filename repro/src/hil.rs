//! The link sections of `cargo xtask hil`'s report and `metrics.json`:
//! what the link was, what it counted per run, and how much each metric
//! moved against the direct `f32` run.

use std::fmt::Write as _;
use std::num::NonZeroU32;
use std::time::Duration;

use hil_bridge::host::{FaultCounts, LinkStats};
use hil_bridge::StatusReport;
use plant_sim::metrics::JointMetrics;
use plant_sim::RunId;
use serde_json::json;

/// One run over the link.
pub struct LinkRecord {
    /// The run id.
    pub id: RunId,
    /// The sample time (s).
    pub ts: f64,
    /// The device's watchdog in sample periods (in-process devices).
    pub watchdog_periods: Option<NonZeroU32>,
    /// Why the link failed, if it did.
    pub failure: Option<String>,
    /// The host's link statistics.
    pub stats: LinkStats,
    /// The faults injected into the frames to the device (an in-process device).
    pub to_device: Option<FaultCounts>,
    /// The faults injected into the frames to the host (an in-process device).
    pub to_host: Option<FaultCounts>,
    /// The device's last status report, if it gave one.
    pub device: Option<StatusReport>,
    /// The metrics of the same controller run directly in `f32`.
    pub direct: Vec<JointMetrics>,
    /// The metrics of the run over the link.
    pub bridged: Vec<JointMetrics>,
}

/// Where the device runs, as the report describes the link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceKind {
    /// In this process, on simulated time (`--transport mem`).
    InMemory,
    /// In this process, in real time (`tcp`, `pty`).
    InProcessRealTime,
    /// Elsewhere (`tcp:ADDR`, `serial:PATH@BAUD`): its own watchdog, only
    /// the host's frames faulted.
    External,
}

/// The link of a run set, as the report states it.
#[derive(Debug, Clone)]
pub struct LinkSetup {
    /// The transport as given on the command line.
    pub transport: String,
    /// Where the device runs.
    pub device: DeviceKind,
    /// `--watchdog-periods`, `None` for the transport's default.
    pub watchdog_periods: Option<NonZeroU32>,
    /// Probability per frame of a drop, and of a corruption.
    pub fault_rate: f64,
    /// Seed of the fault injector.
    pub seed: u64,
    /// The default watchdog of a real-time in-process device.
    pub realtime_watchdog: Duration,
    /// The reply timeout of a real-time in-process device.
    pub realtime_reply_timeout: Duration,
}

impl LinkSetup {
    /// Whether the device runs in this process (both directions faulted,
    /// its watchdog set by the host).
    pub fn in_process_device(&self) -> bool {
        self.device != DeviceKind::External
    }
}

/// The report's sections of a run set over the link: the link's setup,
/// per run the link statistics, and every run's metrics against the same
/// controller run directly in `f32`.
pub fn report_sections(setup: &LinkSetup, records: &[LinkRecord]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "\n## The link\n");
    let _ = writeln!(
        md,
        "Transport `{}`; controllers in `f32` on the device side{}; watchdog: {}. \
         Faults: {}. \
         Missing replies (none within {}, or refused): the host holds the last torque for \
         2 samples, then applies zero (docs/protocol.md 8.5). Round-trip time: send of a \
         `Sample` to receipt of its `Command`, wall clock{}.\n",
        setup.transport,
        if setup.device == DeviceKind::InMemory {
            " (in-process, on simulated time)"
        } else {
            ", samples sent in real time, one per period"
        },
        if setup.in_process_device() {
            match setup.watchdog_periods {
                Some(n) => format!("{n} sample periods (`--watchdog-periods`)"),
                None if setup.device == DeviceKind::InMemory => "3 sample periods".to_string(),
                None => format!(
                    "{} ms or 3 sample periods, whichever is longer (the default for a \
                     host that is not real-time; per run below)",
                    setup.realtime_watchdog.as_millis()
                ),
            }
        } else {
            "the device's own".to_string()
        },
        if setup.fault_rate > 0.0 {
            format!(
                "each frame, {dir}, dropped with probability {r}, else \
                 corrupted (1-3 bits) with probability {r}; seed {s}",
                dir = if setup.in_process_device() {
                    "in each direction"
                } else {
                    "from the host to the device (the device's own frames are not faulted)"
                },
                r = setup.fault_rate,
                s = setup.seed
            )
        } else {
            "none injected".to_string()
        },
        match setup.device {
            DeviceKind::InMemory => "the step (the device answers at once or never)".to_string(),
            DeviceKind::InProcessRealTime => format!(
                "{} ms (this host is not real-time; the plant is simulated)",
                setup.realtime_reply_timeout.as_millis()
            ),
            DeviceKind::External => "one sample period".to_string(),
        },
        if setup.device == DeviceKind::InMemory {
            " (the device runs in the host's thread: this is codec and controller time)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        md,
        "| run | Ts (ms) | sent | received | corrupt (host) | dropped (device) | \
         injected damaged / dropped | replies missing | held | zeroed | refused | late | \
         duplicates | device safe | watchdog (periods) | watchdog trips | \
         RTT min / median / p99 / max (us) | send gap median / p99 / max (us) |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in records {
        let s = &r.stats;
        let injected = match (r.to_device, r.to_host) {
            (Some(a), Some(b)) => format!(
                "{} / {}",
                a.delivered_damaged + b.delivered_damaged,
                a.dropped + b.dropped
            ),
            _ => "-".to_string(),
        };
        let us = |d: Duration| format!("{:.1}", d.as_secs_f64() * 1e6);
        let rtt = s.latency.map_or("-".to_string(), |l| {
            format!(
                "{} / {} / {} / {}",
                us(l.min),
                us(l.median),
                us(l.p99),
                us(l.max)
            )
        });
        let gap = s.send_gap.map_or("-".to_string(), |l| {
            format!("{} / {} / {}", us(l.median), us(l.p99), us(l.max))
        });
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.id,
            r.ts * 1e3,
            s.frames_sent,
            s.frames_received,
            s.corrupt.total(),
            r.device
                .map_or("-".to_string(), |d| d.dropped.total().to_string()),
            injected,
            s.replies_missing,
            s.held,
            s.zeroed,
            s.refused.total(),
            s.late,
            s.duplicates,
            s.device_safe,
            r.watchdog_periods
                .map_or("own".to_string(), |n| n.to_string()),
            r.device
                .map_or("-".to_string(), |d| d.watchdog_trips.to_string()),
            rtt,
            gap
        );
    }
    let tripped: Vec<String> = records
        .iter()
        .filter(|r| r.stats.device_safe > 0)
        .map(|r| {
            format!(
                "{} at Ts = {} ms ({} samples)",
                r.id,
                r.ts * 1e3,
                r.stats.device_safe
            )
        })
        .collect();
    if !tripped.is_empty() {
        let _ = writeln!(
            md,
            "\n**The device's watchdog tripped** in {}: no valid `Sample` for its timeout \
             (frames lost in a row, or, over a real-time link, the host stalled); \
             the device then holds zero torque until an \
             explicit `Arm`, which this runner never sends on its own, so the arm is \
             unactuated from then on and the metrics below show it.",
            tripped.join(", "),
        );
    }
    let joints = match records.first().map_or(2, |r| r.direct.len()) {
        2 => "joint 1 / joint 2".to_string(),
        n => format!("joint 1 / ... / joint {n}"),
    };
    let _ = writeln!(
        md,
        "\n### Against the direct run\n\nEach metric over the link against the same \
         controller run directly in `f32` (`cargo xtask sil --scalar f32`), {joints}; \
         change in % of the direct value.\n"
    );
    let _ = writeln!(
        md,
        "| run | Ts (ms) | metric | direct f32 | over the link | change % |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    type Get = fn(&JointMetrics) -> f64;
    let metrics: [(&str, Get); 5] = [
        ("e_max_1s", |m| m.e_max_1s),
        ("e_max_fault", |m| m.e_max_fault),
        ("t_settle", |m| m.t_settle),
        ("tv", |m| m.tv),
        ("u_rms", |m| m.u_rms),
    ];
    for r in records {
        for (name, get) in metrics {
            let joints = |m: &[JointMetrics]| {
                m.iter()
                    .map(|m| format!("{:.3e}", get(m)))
                    .collect::<Vec<_>>()
                    .join(" / ")
            };
            let change = |j: usize| {
                let d = get(&r.direct[j]);
                let b = get(&r.bridged[j]);
                if d == 0.0 {
                    if b == 0.0 {
                        "0".into()
                    } else {
                        "inf".into()
                    }
                } else {
                    format!("{:+.2}", 100.0 * (b - d) / d)
                }
            };
            let _ = writeln!(
                md,
                "| {} | {} | {name} | {} | {} | {} |",
                r.id,
                r.ts * 1e3,
                joints(&r.direct),
                joints(&r.bridged),
                (0..r.direct.len().min(r.bridged.len()))
                    .map(change)
                    .collect::<Vec<String>>()
                    .join(" / ")
            );
        }
    }
    md
}

/// The link's entries of `metrics.json` (under `runner`).
pub fn json(setup: &LinkSetup, records: &[LinkRecord]) -> serde_json::Value {
    let runs: Vec<_> = records
        .iter()
        .map(|r| {
            let s = &r.stats;
            let us = |d: Duration| d.as_secs_f64() * 1e6;
            json!({
                "controller": r.id.as_str(),
                "ts": r.ts,
                "frames_sent": s.frames_sent,
                "frames_received": s.frames_received,
                "corrupt_host": s.corrupt.total(),
                "dropped_device": r.device.map(|d| d.dropped.total()),
                "injected_damaged": r.to_device.zip(r.to_host)
                    .map(|(a, b)| a.delivered_damaged + b.delivered_damaged),
                "injected_dropped": r.to_device.zip(r.to_host).map(|(a, b)| a.dropped + b.dropped),
                "commands": s.commands,
                "replies_missing": s.replies_missing,
                "held": s.held,
                "zeroed": s.zeroed,
                "late": s.late,
                "duplicates": s.duplicates,
                "device_safe": s.device_safe,
                "refused": s.refused.total(),
                "steps": s.steps,
                "link_failure": r.failure,
                "watchdog_periods": r.watchdog_periods.map(NonZeroU32::get),
                "send_gap_us": s.send_gap.map(|l| json!({
                    "median": us(l.median), "p99": us(l.p99), "max": us(l.max),
                })),
                "rtt_us": s.latency.map(|l| json!({
                    "min": us(l.min), "median": us(l.median), "p99": us(l.p99), "max": us(l.max),
                })),
            })
        })
        .collect();
    json!({
        "transport": setup.transport,
        "fault_rate": setup.fault_rate,
        "seed": setup.seed,
        "links": runs,
    })
}

/// The failed links of `records`, one line each (`run @ Ts: reason`).
pub fn failures(records: &[LinkRecord]) -> Vec<String> {
    records
        .iter()
        .filter_map(|r| {
            let f = r.failure.as_ref()?;
            Some(format!("{} @ {} ms: {f}", r.id, r.ts * 1e3))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(x: f64) -> JointMetrics {
        JointMetrics {
            e_max: x,
            e_max_1s: x,
            e_max_fault: x,
            e_rms: x,
            t_settle: x,
            t_reach: x,
            u_max: x,
            u_rms: x,
            tv: x,
            tv_1s: x,
            obs_nrmse_total: None,
            obs_nrmse: None,
        }
    }

    fn record(id: RunId, direct: f64, bridged: f64, failure: Option<&str>) -> LinkRecord {
        LinkRecord {
            id,
            ts: 1e-3,
            watchdog_periods: NonZeroU32::new(3),
            failure: failure.map(Into::into),
            stats: LinkStats::default(),
            to_device: None,
            to_host: None,
            device: None,
            direct: vec![joint(direct), joint(0.0)],
            bridged: vec![joint(bridged), joint(0.0)],
        }
    }

    fn setup() -> LinkSetup {
        LinkSetup {
            transport: "mem".into(),
            device: DeviceKind::InMemory,
            watchdog_periods: None,
            fault_rate: 0.0,
            seed: 1,
            realtime_watchdog: Duration::from_secs(2),
            realtime_reply_timeout: Duration::from_millis(50),
        }
    }

    #[test]
    fn failures_name_the_run_its_sample_time_and_the_reason() {
        let records = [
            record(RunId::AGITSMC, 1.0, 1.0, None),
            record(RunId::PID, 1.0, 1.0, Some("no reply")),
        ];
        assert_eq!(failures(&records), ["pid @ 1 ms: no reply"]);
    }

    #[test]
    fn the_change_against_the_direct_run_is_in_percent_of_the_direct_value() {
        let md = report_sections(
            &setup(),
            &[record(RunId::OFASTSMC_DIGITAL, 0.5, 0.55, None)],
        );
        // +10 % on joint 1; joint 2 is 0 in both runs (no change, not NaN).
        assert!(
            md.contains("| ofastsmc-digital | 1 | e_max_1s | 5.000e-1 / 0.000e0 | 5.500e-1 / 0.000e0 | +10.00 / 0 |"),
            "{md}"
        );
        assert!(md.contains("Transport `mem`"));
        assert!(md.contains("(in-process, on simulated time)"));
        assert!(!md.contains("watchdog tripped"));
        // From zero to non-zero is an infinite change, said so.
        let md = report_sections(&setup(), &[record(RunId::PID, 0.0, 0.1, None)]);
        assert!(md.contains("| inf / 0 |"), "{md}");
    }
}
