//! The plant integration is accurate far below the 1e-6 rad at which runs are
//! compared with an independent implementation: the same closed loop
//! integrated with 10x finer RK4 steps (100 sub-steps per sample instead of
//! 10) gives the same joint angles at every sample.
//!
//! RK4's global error scales as h^4, so the 100-sub-step run is ~10^4 times
//! more accurate than the 10-sub-step one, and their difference measures the
//! 10-sub-step run's own integration error.

use e2e_tests::{run_f64, scenario};
use plant_sim::{Log, RunId};

// Tolerance: two orders of magnitude below the 1e-6 rad cross-implementation
// bound of the acceptance criteria, so that the integration error of the
// simulator cannot account for a disagreement at that level.
const TOL: f64 = 1e-8;

fn max_diff(a: &Log, b: &Log, until: f64) -> (f64, f64) {
    assert_eq!(a.rows.len(), b.rows.len());
    let mut worst = (0.0_f64, 0.0);
    for (x, y) in a.rows.iter().zip(&b.rows).take_while(|(x, _)| x.t <= until) {
        for j in 0..2 {
            let d = (x.q[j] - y.q[j]).abs();
            assert!(d.is_finite(), "non-finite q at t = {}", x.t);
            if d > worst.0 {
                worst = (d, x.t);
            }
        }
    }
    worst
}

fn check(id: RunId, until: f64) {
    let coarse_sc = scenario("paper");
    let mut fine_sc = coarse_sc.clone();
    fine_sc.timing.substeps = 10 * coarse_sc.timing.substeps;
    let coarse = run_f64(&coarse_sc, id);
    let fine = run_f64(&fine_sc, id);
    let (d, t) = max_diff(&coarse, &fine, until);
    println!("{id}: max |q(10 sub-steps) - q(100 sub-steps)| = {d:e} rad at t = {t} s");
    assert!(d <= TOL, "{id}: {d:e} rad at t = {t} s");
}

#[test]
fn corrected_law_run_is_converged_in_the_step_size() {
    check(RunId::OFASTSMC_CORRECTED, f64::INFINITY);
}

#[test]
fn agitsmc_run_is_converged_in_the_step_size() {
    check(RunId::AGITSMC, f64::INFINITY);
}

#[test]
fn paper_law_run_is_converged_in_the_step_size_over_first_second() {
    // After ~1.4 s the printed law's sampled limit cycle is chaotic (SPEC
    // section 4): any perturbation, rounding included, grows, so only the
    // first second can be compared sample by sample.
    check(RunId::OFASTSMC_PAPER, 1.0);
}
