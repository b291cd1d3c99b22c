//! A run set end to end: every requested controller run on a scenario
//! through a [`Runner`], and everything written from the runs: `<id>.csv`,
//! `metrics.json`, `report.md` and the figures, plus the sample-time study
//! (`ts_<ms>ms/`) when both `ofastsmc-digital` and `agitsmc` run on the
//! paper's 2-link arm. The arm may have any joint count ([`AnyScenario`]).
//!
//! The metrics are computed from the CSV files as written, so the reported
//! numbers are those of the files.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use controller_core::real::Q32;
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{AnyScenario, ArmModel, Log, RunId, Scenario};
use serde::Serialize;

use crate::output::Staging;
use crate::runs::{ArmRunner, Options, RunResult, Runner, SampleTimeRuns};
use crate::{arm_report, figures, report, Scalar};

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
    /// `joint_1` ... `joint_N` (in that order up to 9 joints, the most an
    /// arm here has).
    #[serde(flatten)]
    joints: BTreeMap<String, &'a JointMetrics>,
}

fn controller_metrics<const N: usize>(r: &RunResult<N>) -> ControllerMetrics<'_> {
    ControllerMetrics {
        reconstruction: r.id == RunId::AGITSMC,
        diverged: r.diverged.as_deref(),
        joints: r
            .metrics
            .iter()
            .enumerate()
            .map(|(j, m)| (format!("joint_{}", j + 1), m))
            .collect(),
    }
}

/// Runs `id` on `sc`, writes `dir/<id>.csv`, and computes the metrics from
/// the CSV as written, so that reported numbers are those of the files.
fn run_to_csv<const N: usize, A>(
    runner: &mut dyn Runner,
    sc: &Scenario<N, A>,
    id: RunId,
    scalar: Scalar,
    dir: &Path,
    windows: &Windows,
) -> Result<RunResult<N>, String>
where
    for<'r> dyn Runner + 'r: ArmRunner<N, A>,
{
    let (log, diverged) = runner.simulate_arm(sc, id, scalar)?;
    let csv_path = dir.join(format!("{id}.csv"));
    let io = |e: std::io::Error| format!("{}: {e}", csv_path.display());
    fs::write(&csv_path, log.to_csv()).map_err(io)?;
    let text = fs::read_to_string(&csv_path).map_err(io)?;
    let log = Log::<N>::from_csv(id.as_str(), &text)
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let metrics = log_metrics(&log, sc.phi(id), windows, id.has_observer());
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
fn sample_time_study<const N: usize, A>(
    runner: &mut dyn Runner,
    variants: &[Scenario<N, A>],
    scalar: Scalar,
    dir: &Path,
    windows: &Windows,
) -> Result<Vec<SampleTimeRuns<N>>, String>
where
    for<'r> dyn Runner + 'r: ArmRunner<N, A>,
{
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
fn check_controllers<const N: usize, A: ArmModel<N>>(
    sc: &Scenario<N, A>,
    ids: &[RunId],
    scalar: Scalar,
) -> Result<(), String> {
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

/// What the report of a run set says beyond the shared parts, per arm:
/// on the paper's 2-link arm the paper's claims and the sample-time study
/// ([`report::markdown`]); on another arm the promises of issue 16
/// ([`arm_report::arm_markdown`]).
struct ArmReport<const N: usize, A> {
    markdown: Markdown<N, A>,
    summary: fn(&Scenario<N, A>, &[RunResult<N>]) -> String,
}

/// `report.md` of a run set from its scenario, options, runner, runs,
/// sample-time study and figures.
type Markdown<const N: usize, A> = fn(
    &Scenario<N, A>,
    &Options,
    &dyn Runner,
    &[RunResult<N>],
    &[SampleTimeRuns<N>],
    &[PathBuf],
) -> String;

/// Runs the scenario for every requested controller through `runner` and
/// writes all outputs: `<id>.csv`, `metrics.json`, `report.md`, figures.
/// The scenario may be of any arm ([`AnyScenario`]); the sample-time study
/// runs on the paper's 2-link arm only.
/// Everything is checked first (run ids, the scenario and its limits, the
/// runner's needs, every controller); the outputs are staged and replace
/// `opts.out` only when all are written ([`crate::output`]).
pub fn run_and_report(opts: &Options, runner: &mut dyn Runner) -> Result<(), String> {
    let ids = plant_sim::check_distinct(&opts.controllers)?;
    match AnyScenario::load(&opts.scenario).map_err(|e| e.to_string())? {
        AnyScenario::Planar2(sc) => {
            let variants = study_variants(&sc, &ids)?;
            let paper = ArmReport {
                markdown: report::markdown,
                summary: report::summary,
            };
            run_set(opts, runner, &sc, &ids, &variants, &paper)
        }
        AnyScenario::Puma560(sc) => {
            let arm = ArmReport {
                markdown: arm_report::arm_markdown,
                summary: arm_report::arm_summary,
            };
            run_set(opts, runner, &sc, &ids, &[], &arm)
        }
    }
}

/// [`run_and_report`] on a scenario of `N` joints, with the sample-time
/// `variants` (empty: no study).
fn run_set<const N: usize, A: ArmModel<N>>(
    opts: &Options,
    runner: &mut dyn Runner,
    sc: &Scenario<N, A>,
    ids: &[RunId],
    variants: &[Scenario<N, A>],
    arm: &ArmReport<N, A>,
) -> Result<(), String>
where
    for<'r> dyn Runner + 'r: ArmRunner<N, A>,
{
    runner.check_arm(sc)?;
    check_controllers(sc, ids, opts.scalar)?;
    for v in variants {
        runner.check_arm(v)?;
        check_controllers(v, &STUDY_PAIR, opts.scalar)?;
    }
    let staging = Staging::new(&opts.out)?;
    let dir = staging.dir();
    runner.set_output_dir(dir);

    let windows = Windows::of_scenario(sc);
    let results = ids
        .iter()
        .map(|&id| run_to_csv(runner, sc, id, opts.scalar, dir, &windows))
        .collect::<Result<Vec<_>, _>>()?;

    let sample_times = sample_time_study(runner, variants, opts.scalar, dir, &windows)?;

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

    let logs: Vec<Log<N>> = results.iter().map(|r| r.log.clone()).collect();
    let figs = figures::write_figures(dir, &logs).map_err(|e| format!("figures: {e}"))?;

    let mut md = (arm.markdown)(sc, opts, &*runner, &results, &sample_times, &figs);
    md.push_str(&runner.report_sections());
    let report_path = dir.join("report.md");
    fs::write(&report_path, md).map_err(|e| format!("{}: {e}", report_path.display()))?;
    staging.commit()?;

    println!("{}", (arm.summary)(sc, &results));
    println!("wrote to {}:", opts.out.display());
    for id in ids {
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
