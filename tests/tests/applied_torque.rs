//! A measured applied torque (`[sensor] applied_torque = true`, the board's
//! current sensing; `StepInput::tau_applied`): the observers of OFASTSMC
//! use it instead of the torque they commanded. Where the actuator delivers
//! something else than the command (a failure, a saturation the controller
//! was not told of) the difference is then not taken for a disturbance.
//! Each test compares the same scenario with and without current sensing.

use e2e_tests::scenario;
use plant_sim::effects::SensorModel;
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, RunId, Scenario};

/// The scenario with current sensing added (everything else unchanged).
fn with_current_sensing(mut sc: Scenario) -> Scenario {
    let s = sc.sensor.unwrap_or_default();
    sc.sensor = Some(SensorModel {
        applied_torque: true,
        ..s
    });
    sc
}

/// Metrics of both joints, `None` if the plant diverged.
fn metrics(sc: &Scenario, id: RunId) -> Option<[JointMetrics; 2]> {
    let mut c = sc.controller::<f64>(id).unwrap_or_else(|e| panic!("{e}"));
    let log = run(&sc.plant_setup(), &mut c, id.as_str()).ok()?;
    Some(log_metrics(
        &log,
        sc.phi(id),
        &Windows::of_scenario(sc),
        id.has_observer(),
    ))
}

fn worse(m: &[JointMetrics; 2], f: fn(&JointMetrics) -> f64) -> f64 {
    f(&m[0]).max(f(&m[1]))
}

/// The divergence bound of the report and the sweep (rad, `max |e1|` over
/// `[1 s, T]`).
const BOUND: f64 = 1.0;

/// The unbounded ESO of `ofastsmc-eso` winds up under a saturation it is
/// not told of (the arm is lost: 28 rad measured); fed the torque the
/// actuators delivered it has nothing to wind up on (0.084 rad measured).
#[test]
fn current_sensing_keeps_the_unbounded_eso_from_winding_up_under_unknown_saturation() {
    let sc = scenario("saturation");
    let e = |m: Option<[JointMetrics; 2]>| m.map_or(f64::INFINITY, |m| worse(&m, |j| j.e_max_1s));
    let without = e(metrics(&sc, RunId::OFASTSMC_ESO));
    let with = e(metrics(&with_current_sensing(sc), RunId::OFASTSMC_ESO));
    assert!(without > BOUND, "without current sensing: {without} rad");
    assert!(with <= BOUND, "with current sensing: {with} rad");
}

/// `ofastsmc-digital` measures the actuator's deficit instead of estimating
/// it: after the loss of effectiveness (39) its fault-window error falls on
/// the paper scenario (measured 5.8e-5 -> 2.0e-5 rad), with a 60 N m limit
/// known to it (5.9e-5 -> 2.1e-5) and on the board (9.4e-4 -> 6.1e-4). The
/// factor asserted, 0.8, leaves room below the smallest measured gain (0.65
/// on the board).
#[test]
fn current_sensing_lowers_the_digital_law_s_error_after_a_loss_of_effectiveness() {
    for name in ["paper", "saturation_known", "board"] {
        let sc = scenario(name);
        let f = |m: Option<[JointMetrics; 2]>| worse(&m.unwrap(), |j| j.e_max_fault);
        let without = f(metrics(&sc, RunId::OFASTSMC_DIGITAL));
        let with = f(metrics(&with_current_sensing(sc), RunId::OFASTSMC_DIGITAL));
        assert!(
            with < 0.8 * without,
            "{name}: e_max_fault {with} vs {without} rad"
        );
    }
}

/// Where it does not help, said as measured: a joint that delivers nothing
/// (actuator_failure) cannot be compensated with any torque, and the peak
/// error after the first second stays within 2 % (measured 0.3092 ->
/// 0.3108 rad).
#[test]
fn current_sensing_does_not_help_a_dead_joint() {
    let sc = scenario("actuator_failure");
    let (without, with) = (e_max_1s(&sc), e_max_1s(&with_current_sensing(sc)));
    assert!(
        (with / without - 1.0).abs() < 0.02,
        "actuator_failure: {with} vs {without} rad"
    );
}

/// Under a saturation the controller was not told of, the measured deficit
/// is compensated within `observer_bound`. Before the bounded reaching term
/// of docs/math.md 4d item 6 this raised `e_max_1s` (7.2e-5 -> 1.6e-4 rad:
/// the deficit held the compensation at its bound while saturated); with
/// it the reaching ends before the saturated stretch matters and current
/// sensing lowers it, measured 5.51e-5 -> 4.00e-5 rad (0.73) with the
/// term's constant 5 N m bound, 5.50e-5 -> 3.31e-5 (0.60) with its room
/// from `reach_bound` = 30 N m. The factor asserted, 0.9, leaves room above
/// the measured ratio.
#[test]
fn current_sensing_lowers_the_error_under_an_unknown_saturation() {
    let sc = scenario("saturation");
    let (without, with) = (e_max_1s(&sc), e_max_1s(&with_current_sensing(sc)));
    assert!(with < 0.9 * without, "saturation: {with} vs {without} rad");
}

/// `e_max_1s` of `ofastsmc-digital`'s worse joint.
fn e_max_1s(sc: &Scenario) -> f64 {
    worse(&metrics(sc, RunId::OFASTSMC_DIGITAL).unwrap(), |j| {
        j.e_max_1s
    })
}
