//! The PUMA 560 scenario (`scenarios/arms/puma560.toml`, 6 joints, gravity
//! on, the paper's disturbance and loss-of-effectiveness pattern per joint)
//! and issue 16's promises for `ofastsmc-digital` on it:
//!
//! - every controller of the registry (`Registry::STANDARD`) runs it to
//!   `T` without diverging, with finite metrics on every joint;
//! - `ofastsmc-digital`: `t_reach < 2 s`, and `e_max_1s` and `e_max_fault`
//!   at least 40 % below AGITSMC's (on the worse joint, as the report
//!   compares controllers). All three are met (see [`PROMISES_MET`]);
//! - the baselines' perturbation bound `D = 25 rad/s^2` (the rule of
//!   docs/baselines.md, applied to this scenario's data, not to runs)
//!   covers this reference: the rule's bound is computed from the model
//!   along the reference and asserted below `D`.
//!
//! `-- --nocapture` prints the numbers. Slow in a debug build (9 runs of a 6-joint arm); `cargo xtask test` runs
//! it with `--release` (about 12 s on the reference machine).

use std::sync::OnceLock;

use controller_core::{Manipulator, Registry, RunId};
use nalgebra::SVector;
use plant_sim::metrics::JointMetrics;
use plant_sim::{AnyScenario, ArmKind, Disturbance, FaultSet, Puma560, Scenario, ScenarioRun};

/// Whether each promise holds, in the order of the module docs (`t_reach`,
/// `e_max_1s`, `e_max_fault`); a `false` would be asserted as still unmet.
const PROMISES_MET: [bool; 3] = [true, true, true];

/// The baselines' perturbation bound (rad/s^2), `scenarios/paper.toml`.
const D: f64 = 25.0;

fn scenario() -> &'static Scenario<6, Puma560> {
    static SC: OnceLock<Scenario<6, Puma560>> = OnceLock::new();
    SC.get_or_init(|| {
        let path = e2e_tests::workspace_root().join("scenarios/arms/puma560.toml");
        match AnyScenario::load(&path).unwrap_or_else(|e| panic!("{e}")) {
            AnyScenario::Puma560(sc) => *sc,
            other => panic!("expected the PUMA 560, got `{}`", other.arm().name()),
        }
    })
}

/// Every registry controller's run, in registry order (computed once).
fn runs() -> &'static [ScenarioRun<6>] {
    static RUNS: OnceLock<Vec<ScenarioRun<6>>> = OnceLock::new();
    RUNS.get_or_init(|| {
        scenario()
            .run_all::<f64>(Registry::STANDARD.ids())
            .unwrap_or_else(|e| panic!("{e}"))
    })
}

fn of(id: RunId) -> &'static ScenarioRun<6> {
    runs().iter().find(|r| r.id == id).expect("a registry id")
}

/// The worse joint's value of a metric.
fn worst(r: &ScenarioRun<6>, get: fn(&JointMetrics) -> f64) -> f64 {
    r.metrics.iter().map(get).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn the_file_is_the_six_joint_puma() {
    let sc = scenario();
    assert_eq!(sc.arm.model, ArmKind::Puma560);
    assert_eq!(sc.plant, Puma560::default());
    assert_eq!(sc.fault.len(), 1);
    assert_eq!(sc.disturbance.len(), 6);
    // Gravity is on: the zero pose has a gravity torque on joint 2.
    let g = sc.plant.dynamics(&SVector::zeros(), &SVector::zeros()).g;
    assert!(g[1].abs() > 1.0, "G(0) = {g}");
}

#[test]
fn every_registry_controller_runs_the_puma_to_the_end() {
    let samples = scenario().plant_setup().timing.intervals() as usize + 1;
    for r in runs() {
        assert!(r.diverged.is_none(), "{}: {:?}", r.id, r.diverged);
        assert_eq!(r.log.rows.len(), samples, "{}", r.id);
        for (j, m) in r.metrics.iter().enumerate() {
            for (name, v) in [
                ("e_max", m.e_max),
                ("e_max_1s", m.e_max_1s),
                ("e_max_fault", m.e_max_fault),
                ("t_reach", m.t_reach),
                ("u_max", m.u_max),
                ("tv_1s", m.tv_1s),
            ] {
                assert!(v.is_finite(), "{} joint {}: {name} = {v}", r.id, j + 1);
            }
        }
    }
}

#[test]
fn ofastsmc_digital_keeps_the_issue_promises_on_the_puma() {
    let o = of(RunId::OFASTSMC_DIGITAL);
    let a = of(RunId::AGITSMC);
    let t_reach = worst(o, |m| m.t_reach);
    let e_1s = (worst(o, |m| m.e_max_1s), worst(a, |m| m.e_max_1s));
    let e_fault = (worst(o, |m| m.e_max_fault), worst(a, |m| m.e_max_fault));
    let holds = [
        t_reach < 2.0,
        e_1s.0 <= 0.6 * e_1s.1,
        e_fault.0 <= 0.6 * e_fault.1,
    ];
    let numbers = format!(
        "t_reach {t_reach} s; e_max_1s {} vs AGITSMC {}; e_max_fault {} vs AGITSMC {}",
        e_1s.0, e_1s.1, e_fault.0, e_fault.1
    );
    eprintln!("ofastsmc-digital on the PUMA 560: {numbers}");
    assert_eq!(holds, PROMISES_MET, "{numbers}");
}

#[test]
fn the_baselines_perturbation_bound_covers_the_puma_reference() {
    // The rule of docs/baselines.md: the lumped d = tau_d + tau_f in
    // acceleration units, |H^-1 d|, along the reference, with tau_f the
    // loss of effectiveness of the torque the reference needs
    // (H qd'' + C qd' + G + Fv qd', the exact model's inverse dynamics).
    let sc = scenario();
    let setup = sc.plant_setup();
    let disturbance = Disturbance {
        terms: sc.disturbance.clone(),
    };
    let mut faults = FaultSet::new(sc.fault.clone());
    let mut bound: f64 = 0.0;
    for k in 0..=setup.timing.intervals() {
        let t = k as f64 * sc.timing.ts;
        let r = setup.trajectory.at(t);
        let d = sc.plant.dynamics(&r.q, &r.dq);
        let tau_ref = d.h * r.ddq + d.bias(&r.dq);
        let lumped: SVector<f64, 6> = disturbance.at(t) + faults.torque(t, &tau_ref);
        let a = d.h.cholesky().expect("H positive definite").solve(&lumped);
        bound = bound.max(a.amax());
    }
    eprintln!("PUMA 560 reference: max |H^-1 d| = {bound} rad/s^2 (D = {D})");
    // Above zero (the terms act), and below the stated D.
    assert!(bound > 1.0 && bound < D, "max |H^-1 d| = {bound} rad/s^2");
}
