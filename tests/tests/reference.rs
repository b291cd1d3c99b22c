//! The paper scenario against `tests/reference/spec_reference.py`, an
//! independent implementation of SPEC written from SPEC.md alone (plain
//! Python, its own RK4, 2x2 solve and libm). Its fixtures hold t, q, dq and u
//! at every sample; regenerate them with
//! `python3 tests/reference/spec_reference.py --all tests/reference`.

use e2e_tests::{run_f64, scenario, workspace_root};
use plant_sim::{Log, RunId};

/// Rows `(t, q1, q2)` of a reference fixture.
fn reference(id: RunId) -> Vec<[f64; 3]> {
    let path = workspace_root()
        .join("tests/reference")
        .join(format!("{}.csv", id.as_str()));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    assert!(lines.next().is_some_and(|h| h.starts_with("t,q_1,q_2")));
    lines
        .map(|l| {
            let mut f = l.split(',').map(|x| x.parse::<f64>().expect("number"));
            [f.next().unwrap(), f.next().unwrap(), f.next().unwrap()]
        })
        .collect()
}

/// Largest |q - q_ref| over the samples with t <= `until`, and where.
fn max_deviation(log: &Log, reference: &[[f64; 3]], until: f64) -> (f64, f64) {
    assert_eq!(log.rows.len(), reference.len(), "row count");
    let mut worst = (0.0_f64, 0.0);
    for (row, r) in log.rows.iter().zip(reference) {
        assert_eq!(row.t, r[0], "sample times must be the same products k Ts");
        if row.t > until {
            break;
        }
        for j in 0..2 {
            let d = (row.q[j] - r[1 + j]).abs();
            assert!(d.is_finite(), "non-finite q at t = {}", row.t);
            if d > worst.0 {
                worst = (d, row.t);
            }
        }
    }
    worst
}

// Tolerance: the acceptance bound, 1e-6 rad at every sample. The two
// implementations differ only in rounding (libm vs. CPython's math, operation
// order, Cholesky vs. closed-form 2x2 solve), ~1e-16 per step; in the smooth
// closed loops that stays far below 1e-6 over 10 s.
const TOL: f64 = 1e-6;

#[test]
fn corrected_law_matches_independent_implementation_at_every_sample() {
    let log = run_f64(&scenario("paper"), RunId::OFASTSMC_CORRECTED);
    let (d, t) = max_deviation(&log, &reference(RunId::OFASTSMC_CORRECTED), f64::INFINITY);
    println!("max |q - q_ref| = {d:e} rad at t = {t} s");
    assert!(d <= TOL, "max |q - q_ref| = {d:e} rad at t = {t} s");
}

#[test]
fn agitsmc_matches_independent_implementation_at_every_sample() {
    let log = run_f64(&scenario("paper"), RunId::AGITSMC);
    let (d, t) = max_deviation(&log, &reference(RunId::AGITSMC), f64::INFINITY);
    println!("max |q - q_ref| = {d:e} rad at t = {t} s");
    assert!(d <= TOL, "max |q - q_ref| = {d:e} rad at t = {t} s");
}

#[test]
fn paper_law_matches_independent_implementation_over_first_second() {
    // SPEC section 4: after ~1.4 s the printed law's sampled limit cycle turns
    // chaotic and amplifies rounding differences, so only [0, 1 s] is compared.
    let log = run_f64(&scenario("paper"), RunId::OFASTSMC_PAPER);
    let (d, t) = max_deviation(&log, &reference(RunId::OFASTSMC_PAPER), 1.0);
    println!("max |q - q_ref| = {d:e} rad at t = {t} s");
    assert!(d <= TOL, "max |q - q_ref| = {d:e} rad at t = {t} s");
}
