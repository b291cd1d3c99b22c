//! A run set end to end: every requested controller run on a scenario
//! through a [`Runner`], and everything written from the runs: `<id>.csv`,
//! `metrics.json`, `report.md` and the figures, plus the sample-time study
//! (`ts_<ms>ms/`) when both `ofastsmc-digital` and `agitsmc` run.
//!
//! The metrics are computed from the CSV files as written, so the reported
//! numbers are those of the files.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use controller_core::real::Q32;
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{Log, RunId, Scenario};
use serde::Serialize;

use crate::output::Staging;
use crate::runs::{Options, RunResult, Runner, SampleTimeRuns};
use crate::{figures, report, Scalar};

#[derive(Serialize)]
struct MetricsFile<'a> {
    scenario: &'a str,
    scalar: &'a str,
    windows: Windows,
    controllers: BTreeMap<&'a str, ControllerMetrics<'a>>,
    /// The sample-time study: per Ts (s), per controller.
    sample_times: Vec<SampleTimeMetrics<'a>>,
    /// What the runner adds (link statistics, target timing).
    #[serde(skip_serializing_if = "Option::is_none")]
    runner: Option<serde_json::Value>,
}

#[derive(Serialize)]
struct SampleTimeMetrics<'a> {
    ts: f64,
    controllers: BTreeMap<&'a str, ControllerMetrics<'a>>,
}

#[derive(Serialize)]
struct ControllerMetrics<'a> {
    reconstruction: bool,
    diverged: Option<&'a str>,
    joint_1: &'a JointMetrics,
    joint_2: &'a JointMetrics,
}

fn controller_metrics(r: &RunResult) -> ControllerMetrics<'_> {
    ControllerMetrics {
        reconstruction: r.id == RunId::AGITSMC,
        diverged: r.diverged.as_deref(),
        joint_1: &r.metrics[0],
        joint_2: &r.metrics[1],
    }
}

/// Runs `id` on `sc`, writes `dir/<id>.csv`, and computes the metrics from
/// the CSV as written, so that reported numbers are those of the files.
fn run_to_csv(
    runner: &mut dyn Runner,
    sc: &Scenario,
    id: RunId,
    scalar: Scalar,
    dir: &Path,
    windows: &Windows,
) -> Result<RunResult, String> {
    let (log, diverged) = runner.simulate(sc, id, scalar)?;
    let csv_path = dir.join(format!("{id}.csv"));
    let io = |e: std::io::Error| format!("{}: {e}", csv_path.display());
    fs::write(&csv_path, log.to_csv()).map_err(io)?;
    let text = fs::read_to_string(&csv_path).map_err(io)?;
    let log =
        Log::from_csv(id.as_str(), &text).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let metrics = log_metrics(&log, phi_of(sc, id), windows, id.has_observer());
    Ok(RunResult {
        id,
        log,
        metrics,
        diverged,
    })
}

/// The sample times of the sampled-loop study (s).
pub const STUDY_SAMPLE_TIMES: [f64; 3] = [0.5e-3, 2e-3, 5e-3];

/// The controllers of the sample-time study.
const STUDY_PAIR: [RunId; 2] = [RunId::OFASTSMC_DIGITAL, RunId::AGITSMC];

/// When both `ofastsmc-digital` and `agitsmc` are requested: the scenario
/// at each of [`STUDY_SAMPLE_TIMES`] other than its own, its timing checked
/// against the limits.
fn study_variants(sc: &Scenario, ids: &[RunId]) -> Result<Vec<Scenario>, String> {
    if !STUDY_PAIR.iter().all(|id| ids.contains(id)) {
        return Ok(Vec::new());
    }
    STUDY_SAMPLE_TIMES
        .into_iter()
        .filter(|ts| (ts - sc.timing.ts).abs() >= 1e-12)
        .map(|ts| sc.at_sample_time(ts).map_err(|e| e.to_string()))
        .collect()
}

/// The sample-time study: both controllers on each variant, logs in
/// `DIR/ts_<ms>ms/`.
fn sample_time_study(
    runner: &mut dyn Runner,
    variants: &[Scenario],
    scalar: Scalar,
    dir: &Path,
    windows: &Windows,
) -> Result<Vec<SampleTimeRuns>, String> {
    let mut out = Vec::new();
    for variant in variants {
        let ts = variant.timing.ts;
        let dir = dir.join(format!("ts_{}ms", ts * 1e3));
        fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let runs = STUDY_PAIR
            .iter()
            .map(|&id| run_to_csv(runner, variant, id, scalar, &dir, windows))
            .collect::<Result<Vec<_>, _>>()?;
        out.push(SampleTimeRuns { ts, runs });
    }
    Ok(out)
}

/// Builds every controller a command will run, in `scalar`, so that a
/// parameter error stops it before anything runs or is written.
fn check_controllers(sc: &Scenario, ids: &[RunId], scalar: Scalar) -> Result<(), String> {
    for &id in ids {
        match scalar {
            Scalar::F64 => sc.controller::<f64>(id).map(drop),
            Scalar::F32 => sc.controller::<f32>(id).map(drop),
            Scalar::Fixed => sc.controller::<Q32>(id).map(drop),
        }
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Runs the scenario for every requested controller through `runner` and
/// writes all outputs: `<id>.csv`, `metrics.json`, `report.md`, figures.
/// Everything is checked first (run ids, the scenario and its limits, the
/// runner's needs, every controller); the outputs are staged and replace
/// `opts.out` only when all are written ([`crate::output`]).
pub fn run_and_report(opts: &Options, runner: &mut dyn Runner) -> Result<(), String> {
    let ids = plant_sim::check_distinct(&opts.controllers)?;
    let sc = Scenario::load(&opts.scenario).map_err(|e| e.to_string())?;
    let variants = study_variants(&sc, &ids)?;
    runner.check(&sc)?;
    check_controllers(&sc, &ids, opts.scalar)?;
    for v in &variants {
        runner.check(v)?;
        check_controllers(v, &STUDY_PAIR, opts.scalar)?;
    }
    let staging = Staging::new(&opts.out)?;
    let dir = staging.dir();
    runner.set_output_dir(dir);

    let windows = windows_of(&sc);
    let results = ids
        .iter()
        .map(|&id| run_to_csv(runner, &sc, id, opts.scalar, dir, &windows))
        .collect::<Result<Vec<_>, _>>()?;

    let sample_times = sample_time_study(runner, &variants, opts.scalar, dir, &windows)?;

    let file = MetricsFile {
        scenario: &sc.name,
        scalar: opts.scalar.as_str(),
        windows,
        controllers: results
            .iter()
            .map(|r| (r.id.as_str(), controller_metrics(r)))
            .collect(),
        sample_times: sample_times
            .iter()
            .map(|st| SampleTimeMetrics {
                ts: st.ts,
                controllers: st
                    .runs
                    .iter()
                    .map(|r| (r.id.as_str(), controller_metrics(r)))
                    .collect(),
            })
            .collect(),
        runner: runner.json(),
    };
    let json = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    let json_path = dir.join("metrics.json");
    fs::write(&json_path, json + "\n").map_err(|e| format!("{}: {e}", json_path.display()))?;

    let logs: Vec<Log> = results.iter().map(|r| r.log.clone()).collect();
    let figs = figures::write_figures(dir, &logs).map_err(|e| format!("figures: {e}"))?;

    let mut md = report::markdown(&sc, opts, &*runner, &results, &sample_times, &figs);
    md.push_str(&runner.report_sections());
    let report_path = dir.join("report.md");
    fs::write(&report_path, md).map_err(|e| format!("{}: {e}", report_path.display()))?;
    staging.commit()?;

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

/// The metric windows of `sc`: the paper's, with the fault window from the
/// first fault's onset.
pub fn windows_of(sc: &Scenario) -> Windows {
    Windows::of_scenario(sc)
}

/// The boundary layer of run `id`, the band of `t_reach`.
pub fn phi_of(sc: &Scenario, id: RunId) -> f64 {
    sc.phi(id)
}
