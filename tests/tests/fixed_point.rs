//! The controllers in Q32.32 fixed point (`controller_core::real::Q32`,
//! integer arithmetic only) against the same controllers in `f64`, the
//! plant in `f64`: issue 15's tracking targets, with the issue's
//! thresholds, over every shipped scenario (`scenarios/*.toml`, 2 joints,
//! and `scenarios/arms/*.toml`, the 6-joint PUMA 560):
//!
//! - e_max_1s and e_max_fault of `ofastsmc-digital` within 2 times the
//!   `f64` run's, on every joint (the issue names the paper scenario; the
//!   same bound is asserted in every scenario);
//! - t_reach < 2 s in the paper scenario (the target there; other
//!   scenarios reach later in `f64` too, e.g. 3.0 s on `board`);
//! - no divergence of any of the nine controllers in any scenario.
//!
//! The metrics are [`Scenario::run_controller`]'s, the windows and
//! boundary layer `cargo xtask sil` uses, so docs/fixed-point.md's table
//! (`cargo xtask sil --scalar f64|fixed --scenario <each>`) shows the
//! numbers these tests compare.

use std::path::Path;

use controller_core::real::Q32;
use e2e_tests::{assert_reaches_before, scenario, workspace_root};
use plant_sim::{AnyScenario, ArmModel, RunId, Scenario, ScenarioRun};

/// Issue 15's factor: e_max_1s and e_max_fault of the fixed-point run at
/// most this many times the f64 run's. Measured: at most 1.017 (every
/// scenario, docs/fixed-point.md); the format's resolution (2.3e-10 rad)
/// and the kernels' errors (about 1e-9 relative) are far below the errors
/// themselves (1e-6 rad and up), so the factor is the issue's, not tuned.
const FACTOR: f64 = 2.0;

/// Issue 15's reaching time bound in the paper scenario (s).
const T_REACH_PAPER: f64 = 2.0;

/// Every shipped scenario file, `scenarios/*.toml` then
/// `scenarios/arms/*.toml`, each with its file stem, loaded for its arm.
fn every_scenario() -> Vec<(String, AnyScenario)> {
    let root = workspace_root().join("scenarios");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("arms")] {
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|entry| entry.expect("directory entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        out.extend(paths.iter().map(|p| (stem(p), load(p))));
    }
    out
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .expect("a file name")
        .to_string_lossy()
        .into_owned()
}

fn load(p: &Path) -> AnyScenario {
    AnyScenario::load(p).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `id` on `sc` with the controller in `T`; panics if it diverged or
/// stopped before the end.
fn run_to_end<T: controller_core::Real, const N: usize, A: ArmModel<N>>(
    name: &str,
    sc: &Scenario<N, A>,
    id: RunId,
) -> ScenarioRun<N> {
    let r = sc
        .run_controller::<T>(id)
        .unwrap_or_else(|e| panic!("{name}, {id}: {e}"));
    assert!(
        r.diverged.is_none(),
        "{name}, {id} in {}: diverged: {:?}",
        T::NAME,
        r.diverged
    );
    let samples = sc.plant_setup().timing.intervals() as usize + 1;
    assert_eq!(r.log.rows.len(), samples, "{name}, {id} in {}", T::NAME);
    r
}

/// e_max_1s and e_max_fault of `ofastsmc-digital` in Q32 within
/// [`FACTOR`] times the f64 run's, on every joint; returns the Q32 run.
fn assert_digital_tracks_like_f64<const N: usize, A: ArmModel<N>>(
    name: &str,
    sc: &Scenario<N, A>,
) -> ScenarioRun<N> {
    let id = RunId::OFASTSMC_DIGITAL;
    let fx = run_to_end::<Q32, N, A>(name, sc, id);
    let fl = run_to_end::<f64, N, A>(name, sc, id);
    for (j, (a, b)) in fx.metrics.iter().zip(&fl.metrics).enumerate() {
        let at = format!("{name}, {id}, joint {}", j + 1);
        assert!(
            a.e_max_1s <= FACTOR * b.e_max_1s,
            "{at}: e_max_1s {} vs f64 {}",
            a.e_max_1s,
            b.e_max_1s
        );
        assert!(
            a.e_max_fault <= FACTOR * b.e_max_fault,
            "{at}: e_max_fault {} vs f64 {}",
            a.e_max_fault,
            b.e_max_fault
        );
    }
    fx
}

#[test]
fn fixed_point_digital_law_tracks_within_2x_of_f64_and_reaches_before_2_s_in_the_paper_scenario() {
    let sc = scenario("paper");
    let fx = assert_digital_tracks_like_f64("paper", &sc);
    assert_reaches_before(&fx.metrics, T_REACH_PAPER, "paper, Q32");
}

#[test]
fn fixed_point_digital_law_tracks_within_2x_of_f64_in_every_scenario() {
    let scenarios = every_scenario();
    assert!(scenarios.len() >= 17, "{} scenario files", scenarios.len());
    for (name, sc) in &scenarios {
        match sc {
            AnyScenario::Planar2(s) => drop(assert_digital_tracks_like_f64(name, s.as_ref())),
            AnyScenario::Puma560(s) => drop(assert_digital_tracks_like_f64(name, s.as_ref())),
        }
    }
}

#[test]
fn no_fixed_point_controller_diverges_in_any_scenario() {
    let scenarios = every_scenario();
    assert!(
        scenarios
            .iter()
            .any(|(_, s)| s.arm() != plant_sim::ArmKind::Planar2),
        "scenarios/arms/ has a 6-joint scenario"
    );
    for (name, sc) in &scenarios {
        for id in RunId::ALL {
            // run_to_end asserts no divergence and every sample logged.
            match sc {
                AnyScenario::Planar2(s) => drop(run_to_end::<Q32, 2, _>(name, s.as_ref(), id)),
                AnyScenario::Puma560(s) => drop(run_to_end::<Q32, 6, _>(name, s.as_ref(), id)),
            }
        }
    }
}
