//! The targets of issue 12 for `ofastsmc-digital` (thresholds are the
//! targets, per scenario, on the worse joint, as `cargo xtask report`
//! computes them):
//!
//! - it never diverges in any scenario of `scenarios/`;
//! - its `e_max_1s` is at most 1.5 times the best other controller's, and
//!   its `tv_1s` at most 2 times the smoothest other controller's ("other":
//!   AGITSMC and the four baselines, those that did not diverge);
//! - it has the best `e_max_1s` in at least 12 scenarios ([`BEST_IN_12_MET`]).
//!
//! The two per-scenario targets are asserted for the scenarios where they
//! hold; where they do not (listed in `E_MAX_NOT_MET`, `TV_NOT_MET`, with
//! the numbers in docs/baselines.md), the test asserts that they still do
//! not, so that a change that meets them is noticed and the lists shrink.

use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, RunId, Scenario};

const BOUND: f64 = 1.0;
const OTHERS: [RunId; 5] = [
    RunId::AGITSMC,
    RunId::PID,
    RunId::COMPUTED_TORQUE,
    RunId::SMC,
    RunId::STA,
];
/// Scenarios where the e_max_1s target is not met (see docs/baselines.md):
/// none since the reaching term of docs/math.md 4d item 6 (ts_5ms) and its
/// always-on push filling (9)'s reaching torque up to `reach_bound` = 30 N m
/// (model_mismatch: ratio 0.79, see there).
const E_MAX_NOT_MET: [&str; 0] = [];
/// Scenarios where the tv_1s target is not met (see docs/baselines.md;
/// actuator_failure: where its variation is and the variants measured,
/// none at 45 N m/s without a trade, in docs/math.md 4d item 7;
/// sensor_noise at 615 N m/s with the velocity filter of docs/math.md 4d
/// item 8, limit 148.6: no scaling of its three bandwidths meets both
/// targets there, tests/tests/noise_frontier.rs).
const TV_NOT_MET: [&str; 2] = ["actuator_failure", "sensor_noise"];
/// Whether the "best e_max_1s in at least 12 scenarios" target is met: it
/// is, in 14 (all but actuator_failure and model_mismatch; ts_2ms and
/// sensor_noise joined with the bounded always-on reaching term of
/// docs/math.md 4d item 6).
const BEST_IN_12_MET: bool = true;

/// `(e_max_1s, tv_1s)` of the worse joint, `None` if diverged.
fn headline(sc: &Scenario, id: RunId) -> Option<(f64, f64)> {
    let mut c = sc
        .controller::<f64>(id)
        .unwrap_or_else(|e| panic!("{id}: {e}"));
    let log = run(&sc.plant_setup(), &mut c, id.as_str()).ok()?;
    let windows = Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    };
    let m: [JointMetrics; 2] = log_metrics(&log, sc.phi(id), &windows, id.has_observer());
    let e = m[0].e_max_1s.max(m[1].e_max_1s);
    let tv = m[0].tv_1s.max(m[1].tv_1s);
    (e.is_finite() && tv.is_finite() && e <= BOUND).then_some((e, tv))
}

fn scenarios() -> Vec<(String, Scenario)> {
    let dir = e2e_tests::workspace_root().join("scenarios");
    let mut v: Vec<(String, Scenario)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, Scenario::load(&p).unwrap_or_else(|e| panic!("{e}")))
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

#[test]
fn digital_meets_the_board_targets_where_stated() {
    let mut best = Vec::new();
    let mut failures = Vec::new();
    for (name, sc) in scenarios() {
        let (e, tv) = headline(&sc, RunId::OFASTSMC_DIGITAL)
            .unwrap_or_else(|| panic!("{name}: ofastsmc-digital diverged"));
        let others: Vec<(f64, f64)> = OTHERS.iter().filter_map(|&id| headline(&sc, id)).collect();
        let e_best = others.iter().map(|o| o.0).fold(f64::INFINITY, f64::min);
        let tv_best = others.iter().map(|o| o.1).fold(f64::INFINITY, f64::min);
        if e < e_best {
            best.push(name.clone());
        }
        // The row of docs/baselines.md (shown with --nocapture).
        println!(
            "{name:20} e {e:.3e} best {e_best:.3e} ratio {:.3}  tv {tv:.4} smoothest {tv_best:.4} ratio {:.3}",
            e_best / e,
            tv_best / tv
        );
        let e_ok = e <= 1.5 * e_best;
        let tv_ok = tv <= 2.0 * tv_best;
        if e_ok == E_MAX_NOT_MET.contains(&name.as_str()) {
            failures.push(format!(
                "{name}: e_max_1s {e:.3e} vs 1.5 x best {e_best:.3e} (met: {e_ok})"
            ));
        }
        if tv_ok == TV_NOT_MET.contains(&name.as_str()) {
            failures.push(format!(
                "{name}: tv_1s {tv:.4} vs 2 x smoothest {tv_best:.4} (met: {tv_ok})"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert_eq!(
        best.len() >= 12,
        BEST_IN_12_MET,
        "best e_max_1s in {} scenarios: {best:?}",
        best.len()
    );
}
