//! `cargo xtask sil`: run a scenario for each controller, write the logs,
//! metrics, report and figures.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, Log, RunId, Scenario};
use serde::Serialize;

use crate::{figures, report, Scalar};

/// Options of `cargo xtask sil`.
pub struct Options {
    pub scenario: PathBuf,
    pub controllers: Vec<String>,
    pub scalar: Scalar,
    pub out: PathBuf,
}

/// The workspace root (xtask lives in `<root>/xtask`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// A user-given path relative to the current directory, or the default
/// relative to the workspace root (so the defaults work from any directory).
pub fn resolve(given: Option<PathBuf>, default: &str) -> PathBuf {
    match given {
        Some(p) if p.is_absolute() => p,
        Some(p) => std::env::current_dir().unwrap_or_default().join(p),
        None => workspace_root().join(default),
    }
}

/// One controller's run, as read back from its CSV.
pub struct RunResult {
    pub id: RunId,
    pub log: Log,
    pub metrics: [JointMetrics; 2],
    /// Set when the plant diverged before `T`: the time and the reason.
    pub diverged: Option<String>,
}

#[derive(Serialize)]
struct MetricsFile<'a> {
    scenario: &'a str,
    scalar: &'a str,
    windows: Windows,
    controllers: BTreeMap<&'a str, ControllerMetrics<'a>>,
}

#[derive(Serialize)]
struct ControllerMetrics<'a> {
    reconstruction: bool,
    diverged: Option<&'a str>,
    joint_1: &'a JointMetrics,
    joint_2: &'a JointMetrics,
}

fn simulate(sc: &Scenario, id: RunId, scalar: Scalar) -> Result<(Log, Option<String>), String> {
    let setup = sc.plant_setup();
    let param_err = |e: controller_core::ParamError| format!("{id}: {e}");
    let result = match scalar {
        Scalar::F64 => run(
            &setup,
            &mut sc.controller::<f64>(id).map_err(param_err)?,
            id.as_str(),
        ),
        Scalar::F32 => run(
            &setup,
            &mut sc.controller::<f32>(id).map_err(param_err)?,
            id.as_str(),
        ),
    };
    Ok(match result {
        Ok(log) => (log, None),
        Err((log, e)) => (log, Some(e.to_string())),
    })
}

/// Runs the scenario for every requested controller and writes all outputs.
pub fn main(opts: &Options) -> Result<(), String> {
    let ids = opts
        .controllers
        .iter()
        .map(|s| s.trim().parse::<RunId>())
        .collect::<Result<Vec<_>, _>>()?;
    if ids.is_empty() {
        return Err("--controllers is empty".into());
    }
    let sc = Scenario::load(&opts.scenario).map_err(|e| e.to_string())?;
    fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;

    let windows = Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    };
    let mut results = Vec::new();
    for &id in &ids {
        let (log, diverged) = simulate(&sc, id, opts.scalar)?;
        let csv_path = opts.out.join(format!("{id}.csv"));
        fs::write(&csv_path, log.to_csv()).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        // The metrics are computed from the CSV as written, so the report's
        // numbers are those of the files beside it.
        let text =
            fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let log = Log::from_csv(id.as_str(), &text)
            .map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let metrics = log_metrics(&log, phi_of(&sc, id), &windows, id.has_observer());
        results.push(RunResult {
            id,
            log,
            metrics,
            diverged,
        });
    }

    let file = MetricsFile {
        scenario: &sc.name,
        scalar: opts.scalar.as_str(),
        windows,
        controllers: results
            .iter()
            .map(|r| {
                (
                    r.id.as_str(),
                    ControllerMetrics {
                        reconstruction: r.id == RunId::Agitsmc,
                        diverged: r.diverged.as_deref(),
                        joint_1: &r.metrics[0],
                        joint_2: &r.metrics[1],
                    },
                )
            })
            .collect(),
    };
    let json = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    let json_path = opts.out.join("metrics.json");
    fs::write(&json_path, json + "\n").map_err(|e| format!("{}: {e}", json_path.display()))?;

    let logs: Vec<Log> = results.iter().map(|r| r.log.clone()).collect();
    let figs = figures::write_figures(&opts.out, &logs).map_err(|e| format!("figures: {e}"))?;

    let md = report::markdown(&sc, opts, &results, &figs);
    let report_path = opts.out.join("report.md");
    fs::write(&report_path, md).map_err(|e| format!("{}: {e}", report_path.display()))?;

    println!("{}", report::summary(&sc, &results));
    println!("wrote to {}:", opts.out.display());
    for id in &ids {
        println!("  {id}.csv");
    }
    println!("  metrics.json\n  report.md");
    for f in &figs {
        println!(
            "  {}",
            f.file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default()
        );
    }
    Ok(())
}

/// The boundary layer of run `id`, the band of `t_reach`.
pub fn phi_of(sc: &Scenario, id: RunId) -> f64 {
    match id {
        RunId::Agitsmc => sc.agitsmc.phi,
        _ => sc.ofastsmc.phi,
    }
}
