//! The robustness scenarios of `scenarios/` (one test or more each): every
//! controller stays stable where it should, and each plant-only effect moves
//! the metrics in the direction physics says it must. Numbers are in the
//! failure messages; `cargo xtask report` tabulates them all.
//!
//! "Stable" is the rule of `cargo xtask report` and the sweep: the plant
//! state stays finite, every metric is finite, and `max |e1| <= 1 rad` over
//! `[1 s, T]` (the reference spans about 1 rad per joint, so a larger error
//! after the transient means tracking is lost). Direction checks compare a
//! scenario with the same scenario without the effect (or with the paper
//! scenario) and assert a strict inequality only: no magnitude is claimed
//! unless its reason is stated beside it.
//!
//! All runs are the full 10 s of the scenarios (about 20 ms each in release
//! mode); nothing here is shortened.

use e2e_tests::scenario;
use plant_sim::metrics::{log_metrics, max_abs, JointMetrics, Windows};
use plant_sim::{run, Log, RunId, Scenario};

/// The divergence bound on `max |e1|` over `[1 s, T]` (rad), see the module docs.
const BOUND: f64 = 1.0;

struct Run {
    log: Log,
    m: [JointMetrics; 2],
    /// Why the run is not stable, if it is not.
    unstable: Option<String>,
}

fn simulate(sc: &Scenario, id: RunId) -> Run {
    let mut c = sc
        .controller::<f64>(id)
        .unwrap_or_else(|e| panic!("{id}: {e}"));
    let (log, plant) = match run(&sc.plant_setup(), &mut c, id.as_str()) {
        Ok(log) => (log, None),
        Err((log, e)) => (log, Some(e.to_string())),
    };
    let windows = Windows {
        fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0),
        ..Windows::paper(sc.timing.duration)
    };
    let m = log_metrics(&log, sc.phi(id), &windows, id.has_observer());
    let finite = m.iter().all(|j| {
        [j.e_max, j.e_max_1s, j.e_rms, j.u_max, j.tv, j.tv_1s]
            .iter()
            .all(|x| x.is_finite())
    });
    let e = m[0].e_max_1s.max(m[1].e_max_1s);
    let unstable = plant.or_else(|| {
        if !finite {
            Some("a metric is not finite".into())
        } else if e > BOUND {
            Some(format!("max |e1| over [1 s, T] = {e} rad"))
        } else {
            None
        }
    });
    Run { log, m, unstable }
}

/// `max |e1_j|` over `[from, to]`.
fn e_max_between(log: &Log, j: usize, from: f64, to: f64) -> f64 {
    let t = log.series("t", 0);
    let e = log.series("e", j);
    let n = t.partition_point(|&tk| tk <= to);
    max_abs(&t[..n], &e[..n], from)
}

fn assert_all_stable(name: &str) {
    let sc = scenario(name);
    let bad: Vec<String> = RunId::ALL
        .iter()
        .filter_map(|&id| simulate(&sc, id).unstable.map(|why| format!("{id}: {why}")))
        .collect();
    assert!(bad.is_empty(), "{name}: {bad:?}");
}

#[test]
fn every_controller_is_stable_at_every_sample_time() {
    for name in ["ts_0.5ms", "ts_2ms", "ts_5ms"] {
        assert_all_stable(name);
    }
}

/// The sampled loop limits the precision of the controllers whose gains sit
/// near the discrete-time bound (the digital OFASTSMC, the STA): their error
/// after the transient grows with `Ts` (0.5, 1, 2, 5 ms). For the digital
/// law it does so while its design keeps the same terms: at 5 ms the gain
/// cap falls below `K1(0)` and the reaching term of docs/math.md 4d item 6
/// comes in, which ends the reaching before 1 s (5.7e-4 rad against 7.8e-4
/// at 2 ms, whose e_max_1s is still the reaching's tail); 5 ms stays above
/// 1 ms.
#[test]
fn precision_degrades_with_the_sample_time() {
    let names = ["ts_0.5ms", "paper", "ts_2ms", "ts_5ms"];
    for id in [RunId::OFASTSMC_DIGITAL, RunId::STA] {
        let e: Vec<f64> = names
            .iter()
            .map(|n| {
                let r = simulate(&scenario(n), id);
                r.m[0].e_max_1s.max(r.m[1].e_max_1s)
            })
            .collect();
        let same_design = if id == RunId::OFASTSMC_DIGITAL { 3 } else { 4 };
        assert!(
            e[..same_design].windows(2).all(|w| w[0] < w[1]) && e[3] > e[1],
            "{id}: {e:?}"
        );
    }
}

#[test]
fn every_controller_is_stable_at_every_trajectory_speed() {
    for name in ["speed_0.5x", "speed_2x", "speed_4x"] {
        assert_all_stable(name);
    }
}

/// A faster reference needs a faster-changing torque: `tv_1s` rises with the
/// speed from 1 to 2 to 4 on both joints for every controller whose torque
/// does not chatter (the printed laws' and the STA's chattering swamps the
/// trend, so they are left out). Half speed is not in the chain: there the
/// reference's share of `tv_1s` is small and the slow controllers' own
/// error transients dominate (joint 1, half vs full speed: PID 5.07 vs
/// 4.96, AGITSMC 13.6 vs 12.4 N m/s, found when this test first ran with
/// it); speed_0.5x is checked for stability above.
#[test]
fn torque_activity_rises_with_trajectory_speed() {
    let names = ["paper", "speed_2x", "speed_4x"];
    let smooth = [
        RunId::OFASTSMC_DIGITAL,
        RunId::AGITSMC,
        RunId::PID,
        RunId::COMPUTED_TORQUE,
        RunId::SMC,
    ];
    for id in smooth {
        let runs: Vec<Run> = names.iter().map(|n| simulate(&scenario(n), id)).collect();
        for j in 0..2 {
            let tv: Vec<f64> = runs.iter().map(|r| r.m[j].tv_1s).collect();
            assert!(
                tv.windows(2).all(|w| w[0] < w[1]),
                "{id} joint {}: {tv:?}",
                j + 1
            );
        }
    }
}

/// Total loss of joint 1's torque on (3.0, 3.3] s: every controller's joint 1
/// error grows during the failure (above its largest error over [2, 3] s),
/// and recovers: 3 s after the end its error is back below 10 % of the
/// failure's peak (a loop with a closed-loop pole at -10 rad/s or faster
/// decays by e^-30 in 3 s, so 10 % leaves room for the integrators'
/// wind-up, which is the point of the check).
#[test]
fn actuator_failure_hurts_and_every_controller_recovers() {
    assert_all_stable("actuator_failure");
    let sc = scenario("actuator_failure");
    for id in RunId::ALL {
        let r = simulate(&sc, id);
        let before = e_max_between(&r.log, 0, 2.0, 3.0);
        let peak = e_max_between(&r.log, 0, 3.0, 4.0);
        let after = e_max_between(&r.log, 0, 6.3, 10.0);
        assert!(peak > before, "{id}: peak {peak} vs before {before}");
        assert!(after < 0.1 * peak, "{id}: after {after} vs peak {peak}");
    }
}

/// A payload on link 2 from t > 5 s and Coulomb friction, in the plant only.
/// Each effect, against the same scenario without it, raises the error of
/// the controllers that have neither an observer nor an integral action
/// (computed torque, boundary-layer SMC): the payload their error over
/// [5 s, T] on some joint, friction their RMS error on some joint.
#[test]
fn payload_and_friction_raise_the_error_of_controllers_without_observer() {
    assert_all_stable("payload_friction");
    let full = scenario("payload_friction");
    let no_payload = Scenario {
        payload: None,
        ..full.clone()
    };
    let no_friction = Scenario {
        friction: None,
        ..no_payload.clone()
    };
    for id in [RunId::COMPUTED_TORQUE, RunId::SMC] {
        let (with, without) = (simulate(&full, id), simulate(&no_payload, id));
        let e = |r: &Run, j| e_max_between(&r.log, j, 5.0, 10.0);
        assert!(
            (0..2).any(|j| e(&with, j) > e(&without, j)),
            "{id}: payload [{}, {}] vs none [{}, {}]",
            e(&with, 0),
            e(&with, 1),
            e(&without, 0),
            e(&without, 1)
        );
        let bare = simulate(&no_friction, id);
        assert!(
            (0..2).any(|j| without.m[j].e_rms > bare.m[j].e_rms),
            "{id}: friction e_rms {:?} vs none {:?}",
            [without.m[0].e_rms, without.m[1].e_rms],
            [bare.m[0].e_rms, bare.m[1].e_rms]
        );
    }
}

/// Seeded noise and 16-bit encoders: every controller stays stable, every
/// controller's torque becomes busier (tv_1s above the noise-free paper run
/// on both joints), and the same seed gives the same run.
#[test]
fn sensor_noise_keeps_stability_and_makes_every_torque_busier() {
    assert_all_stable("sensor_noise");
    let (noisy, clean) = (scenario("sensor_noise"), scenario("paper"));
    for id in RunId::ALL {
        let (n, c) = (simulate(&noisy, id), simulate(&clean, id));
        for j in 0..2 {
            assert!(
                n.m[j].tv_1s > c.m[j].tv_1s,
                "{id} joint {}: {} vs {}",
                j + 1,
                n.m[j].tv_1s,
                c.m[j].tv_1s
            );
        }
    }
    let a = simulate(&noisy, RunId::OFASTSMC_DIGITAL).log;
    let b = simulate(&noisy, RunId::OFASTSMC_DIGITAL).log;
    assert_eq!(a, b);
}

/// The controllers' masses and lengths 20 % off: every controller stays
/// stable, and the ESO of the digital OFASTSMC estimates the whole
/// uncertainty its model sees (disturbance, fault and model error) rather
/// than `tau_d + tau_f` alone: its error against the total is the smaller.
#[test]
fn model_mismatch_is_absorbed_by_the_observer() {
    assert_all_stable("model_mismatch");
    let r = simulate(&scenario("model_mismatch"), RunId::OFASTSMC_DIGITAL);
    for j in 0..2 {
        let (total, lumped) = (r.m[j].obs_nrmse_total, r.m[j].obs_nrmse);
        assert!(
            total.zip(lumped).is_some_and(|(t, l)| t < l),
            "joint {}: obs_nrmse_total {total:?} vs obs_nrmse {lumped:?}",
            j + 1
        );
    }
}

/// Actuators that saturate at [50, 20] N m without the controllers knowing.
/// The controllers with no state fed by the command (computed torque, SMC,
/// AGITSMC, and OFASTSMC with the printed observer (7), a difference of
/// `s`) stay stable, and so does the digital OFASTSMC, whose disturbance
/// estimate is bounded (`observer_bound`) and so cannot wind up; the printed
/// law with the unbounded ESO (`ofastsmc-eso`) loses the arm (max |e1| above
/// twice the bound): the ESO reads the torque the actuator does not deliver
/// as a disturbance to cancel, and winds up. PID and STA, whose integrals do
/// not see the clamp either, exceed the bound by less (1.06 and 1.27 rad
/// when this test was written) and are not asserted either way.
#[test]
fn unknown_saturation_winds_up_the_unbounded_eso_only() {
    let sc = scenario("saturation");
    let stable = [
        RunId::COMPUTED_TORQUE,
        RunId::SMC,
        RunId::AGITSMC,
        RunId::OFASTSMC_PAPER,
        RunId::OFASTSMC_CORRECTED,
        RunId::OFASTSMC_DIGITAL,
    ];
    for id in stable {
        let r = simulate(&sc, id);
        assert!(r.unstable.is_none(), "{id}: {:?}", r.unstable);
    }
    let r = simulate(&sc, RunId::OFASTSMC_ESO);
    let e = r.m[0].e_max_1s.max(r.m[1].e_max_1s);
    assert!(
        e > 2.0 * BOUND,
        "ofastsmc-eso: max |e1| after 1 s = {e} rad"
    );
    // The plant's clamp is what changes the run: computed torque's error
    // over the reaching transient rises against the unsaturated paper run.
    let (sat, free) = (
        simulate(&sc, RunId::COMPUTED_TORQUE),
        simulate(&scenario("paper"), RunId::COMPUTED_TORQUE),
    );
    assert!(
        (0..2).any(|j| sat.m[j].e_rms > free.m[j].e_rms),
        "e_rms {:?} vs {:?}",
        [sat.m[0].e_rms, sat.m[1].e_rms],
        [free.m[0].e_rms, free.m[1].e_rms]
    );
}

/// A 60 N m limit that every controller knows (clipping and anti-windup) and
/// actuators with the same limit: every controller stays stable, and no
/// command exceeds the limit.
#[test]
fn known_saturation_keeps_every_controller_stable() {
    assert_all_stable("saturation_known");
    let sc = scenario("saturation_known");
    for id in RunId::ALL {
        let r = simulate(&sc, id);
        for j in 0..2 {
            assert!(r.m[j].u_max <= 60.0, "{id}: u_max {}", r.m[j].u_max);
        }
    }
}

/// One sample of measurement delay: every controller stays stable; the two
/// whose gains sit nearest the discrete-time bound (digital OFASTSMC, STA)
/// lose phase margin and their torque chatters more (tv_1s above the paper
/// run's on both joints).
#[test]
fn one_sample_delay_keeps_stability_and_costs_the_stiff_loops() {
    assert_all_stable("delay");
    let (late, now) = (scenario("delay"), scenario("paper"));
    for id in [RunId::OFASTSMC_DIGITAL, RunId::STA] {
        let (l, n) = (simulate(&late, id), simulate(&now, id));
        for j in 0..2 {
            assert!(
                l.m[j].tv_1s > n.m[j].tv_1s,
                "{id} joint {}: {} vs {}",
                j + 1,
                l.m[j].tv_1s,
                n.m[j].tv_1s
            );
        }
    }
}

/// 16-bit encoders and a velocity differenced from them: every controller
/// stays stable, and every torque is busier than in the paper run (the
/// differenced velocity moves by one count per sample, 0.096 rad/s).
#[test]
fn differenced_velocity_keeps_stability_and_makes_every_torque_busier() {
    assert_all_stable("encoder_differenced");
    let (coarse, clean) = (scenario("encoder_differenced"), scenario("paper"));
    for id in RunId::ALL {
        let (c, p) = (simulate(&coarse, id), simulate(&clean, id));
        assert!(
            (0..2).all(|j| c.m[j].tv_1s > p.m[j].tv_1s),
            "{id}: {:?} vs {:?}",
            [c.m[0].tv_1s, c.m[1].tv_1s],
            [p.m[0].tv_1s, p.m[1].tv_1s]
        );
    }
}

/// The whole board at once (encoders, differenced velocity, one sample of
/// delay, known 80 N m limits, 15 % mismatch, Coulomb friction): every
/// controller but the classic SMC stays stable and within the limit. The
/// SMC, whose layer gain `Ts k / phi` sits at 0.5 and whose `sat(s/phi)`
/// acts on the differenced velocity, exceeds the 1 rad bound (1.19 rad on
/// joint 2 when this test was written); asserted, so that the report is
/// revisited if that changes.
#[test]
fn the_board_scenario_keeps_all_but_the_smc_stable_within_the_limit() {
    let sc = scenario("board");
    for id in RunId::ALL {
        let r = simulate(&sc, id);
        if id == RunId::SMC {
            assert!(r.unstable.is_some(), "smc is stable now: revisit the docs");
            continue;
        }
        assert!(r.unstable.is_none(), "{id}: {:?}", r.unstable);
        for j in 0..2 {
            // The limit is clipped in the controllers (80 N m exactly).
            assert!(r.m[j].u_max <= 80.0, "{id}: u_max {}", r.m[j].u_max);
        }
    }
}
