//! The controllers in Q32.32 fixed point (`controller_core::real::Q32`,
//! integer arithmetic only) against the same controllers in `f64`, the
//! plant in `f64` (issue 15's tracking targets).

use controller_core::real::Q32;
use e2e_tests::{assert_reaches_before, metrics_in, run_in, scenario, shipped_scenarios};
use plant_sim::{RunId, Scenario};

/// Issue 15's target: e_max_1s and e_max_fault of the fixed-point run
/// within 2 times the f64 run's (the format's resolution, 2.3e-10 rad, and
/// the kernels' errors, about 1e-9 relative, are far below the errors
/// themselves, 1e-5 rad and up, so the factor 2 is a wide margin, not a
/// tuned one), and t_reach below 2 s.
fn assert_tracks_like_f64(name: &str, sc: &Scenario, id: RunId) {
    let fx = metrics_in::<Q32>(sc, id);
    let fl = metrics_in::<f64>(sc, id);
    for j in 0..2 {
        let (a, b) = (&fx[j], &fl[j]);
        let at = format!("{name}, {id}, joint {}", j + 1);
        assert!(
            a.e_max_1s <= 2.0 * b.e_max_1s,
            "{at}: e_max_1s {} vs f64 {}",
            a.e_max_1s,
            b.e_max_1s
        );
        assert!(
            a.e_max_fault <= 2.0 * b.e_max_fault,
            "{at}: e_max_fault {} vs f64 {}",
            a.e_max_fault,
            b.e_max_fault
        );
    }
}

#[test]
fn fixed_point_digital_law_tracks_within_2x_of_f64_in_the_paper_scenario() {
    let sc = scenario("paper");
    assert_tracks_like_f64("paper", &sc, RunId::OFASTSMC_DIGITAL);
    let m = metrics_in::<Q32>(&sc, RunId::OFASTSMC_DIGITAL);
    assert_reaches_before(&m, 2.0, "paper, Q32");
}

#[test]
fn fixed_point_digital_law_tracks_within_2x_of_f64_in_every_scenario() {
    for (name, sc) in shipped_scenarios() {
        assert_tracks_like_f64(&name, &sc, RunId::OFASTSMC_DIGITAL);
    }
}

#[test]
fn fixed_point_controllers_do_not_diverge_in_any_scenario() {
    let scenarios = shipped_scenarios();
    assert!(
        scenarios.len() >= 10,
        "scenarios/ has {} files",
        scenarios.len()
    );
    for (name, sc) in scenarios {
        for id in RunId::ALL {
            // run_in panics, naming the run, if the plant diverges; and the
            // largest error stays within twice the f64 run's (plus 1 mrad
            // for the baselines whose errors are chaotic in the last digits).
            let e_max = |log: &plant_sim::Log| {
                log.rows
                    .iter()
                    .flat_map(|s| s.e)
                    .fold(0.0_f64, |m, e| m.max(e.abs()))
            };
            let fx = e_max(&run_in::<Q32>(&sc, id));
            let fl = e_max(&run_in::<f64>(&sc, id));
            assert!(
                fx <= 2.0 * fl + 1e-3,
                "{name}, {id}: max |e| {fx} rad vs f64 {fl}"
            );
        }
    }
}
