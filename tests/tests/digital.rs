//! The targets of `ofastsmc-digital` (the OFASTSMC law designed for the
//! sampled loop, with the finite-time ESO) against the AGITSMC
//! reconstruction in the paper scenario. The thresholds are the targets of
//! the digital design that `cargo xtask sil`'s report.md checks too (its
//! table "Targets of the digital design", written by `repro/src/report.rs`);
//! docs/math.md section 4c argues for the design but states no thresholds.

use e2e_tests::{assert_reaches_before, metrics_in, scenario};
use plant_sim::metrics::JointMetrics;
use plant_sim::{RunId, Scenario};

fn metrics(sc: &Scenario, id: RunId) -> [JointMetrics; 2] {
    metrics_in::<f64>(sc, id)
}

fn paper_pair() -> ([JointMetrics; 2], [JointMetrics; 2]) {
    let sc = scenario("paper");
    (
        metrics(&sc, RunId::OFASTSMC_DIGITAL),
        metrics(&sc, RunId::AGITSMC),
    )
}

#[test]
fn digital_law_meets_its_targets_at_1_ms() {
    let (d, a) = paper_pair();
    assert_reaches_before(&d, 2.0, "paper, f64");
    for j in 0..2 {
        let (d, a) = (&d[j], &a[j]);
        let joint = j + 1;
        assert!(
            d.tv <= 3.0 * a.tv,
            "joint {joint}: tv {} vs agitsmc {}",
            d.tv,
            a.tv
        );
        assert!(
            d.tv_1s <= a.tv_1s,
            "joint {joint}: tv_1s {} vs {}",
            d.tv_1s,
            a.tv_1s
        );
        assert!(
            d.e_max_1s <= 0.6 * a.e_max_1s,
            "joint {joint}: e_max_1s {} vs {}",
            d.e_max_1s,
            a.e_max_1s
        );
        assert!(
            d.e_max_fault <= 0.6 * a.e_max_fault,
            "joint {joint}: e_max_fault {} vs {}",
            d.e_max_fault,
            a.e_max_fault
        );
        assert!(
            d.t_settle <= 0.75 * a.t_settle,
            "joint {joint}: t_settle {} vs {}",
            d.t_settle,
            a.t_settle
        );
    }
}

#[test]
fn eso_estimates_the_lumped_disturbance_in_the_paper_scenario() {
    // Target of the observer issue: obs_nrmse <= 0.10 over [0.5 s, T].
    let (d, _) = paper_pair();
    for (j, m) in d.iter().enumerate() {
        let nrmse = m.obs_nrmse.expect("the ESO is an observer");
        assert!(nrmse <= 0.10, "joint {}: obs_nrmse {nrmse}", j + 1);
    }
}

#[test]
fn digital_law_is_stable_and_smooth_at_other_sample_times() {
    // Target: stable, and tv <= 3 x AGITSMC's at the same sample time.
    for ts in [0.5e-3, 2e-3, 5e-3] {
        let mut sc = scenario("paper");
        sc.timing.ts = ts;
        let (d, a) = (
            metrics(&sc, RunId::OFASTSMC_DIGITAL),
            metrics(&sc, RunId::AGITSMC),
        );
        for j in 0..2 {
            assert!(
                d[j].e_max.is_finite() && d[j].tv.is_finite(),
                "Ts = {ts}: not finite"
            );
            // Stable: the tracking error after the transient stays far below
            // the reference's own range (1 rad); a diverging run leaves it.
            assert!(
                d[j].e_max_1s < 0.1,
                "Ts = {ts}, joint {}: e_max_1s {}",
                j + 1,
                d[j].e_max_1s
            );
            assert!(
                d[j].tv <= 3.0 * a[j].tv,
                "Ts = {ts}, joint {}: tv {} vs agitsmc {}",
                j + 1,
                d[j].tv,
                a[j].tv
            );
        }
    }
}

#[test]
fn readme_headline_claims_of_the_digital_law_hold() {
    // The README's paragraph on `ofastsmc-digital` in the paper scenario,
    // each claim at a stated margin of the value measured on 2026-12-16
    // (`cargo xtask sil`, f64):
    // - "|s| inside the boundary layer for good within 1 s": t_reach 0.912 /
    //   0.841 s, asserted < 1 s (the claim itself; 9 % margin);
    // - "errors after the first second more than 3 000 times smaller than
    //   AGITSMC's": e_max_1s ratio 4 036 / 7 493, asserted > 3 000 (25 %
    //   below the smaller);
    // - "the disturbance plus fault estimated within 2 % (RMS)": obs_nrmse
    //   0.0164 / 0.0034, asserted <= 0.02 (the claim; 18 % margin).
    let (d, a) = paper_pair();
    for j in 0..2 {
        let joint = j + 1;
        assert!(
            d[j].t_reach < 1.0,
            "joint {joint}: t_reach {}",
            d[j].t_reach
        );
        let ratio = a[j].e_max_1s / d[j].e_max_1s;
        assert!(ratio > 3000.0, "joint {joint}: e_max_1s ratio {ratio}");
        let nrmse = d[j].obs_nrmse.expect("the ESO is an observer");
        assert!(nrmse <= 0.02, "joint {joint}: obs_nrmse {nrmse}");
    }
}
