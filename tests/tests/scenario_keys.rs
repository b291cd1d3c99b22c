//! The scenario keys of the baselines and of the plant-only effects: the
//! defaults, and bad values rejected naming the key, its line and the range.

use controller_core::{BoundarySmcParams, ComputedTorqueParams, PidParams, SuperTwistingParams};
use plant_sim::{Scenario, ScenarioError, Trajectory};

fn reject(text: &str) -> ScenarioError {
    match Scenario::parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn absent_sections_are_the_defaults_and_no_effect() {
    let sc = Scenario::parse("").unwrap();
    assert_eq!(sc.pid, PidParams::default());
    assert_eq!(sc.computed_torque, ComputedTorqueParams::default());
    assert_eq!(sc.smc, BoundarySmcParams::default());
    assert_eq!(sc.sta, SuperTwistingParams::default());
    let setup = sc.plant_setup();
    assert!(setup.friction.is_none() && setup.payload.is_none());
    assert!(setup.actuator.is_none() && setup.sensor.is_none());
}

#[test]
fn effect_sections_are_read() {
    let sc = Scenario::parse(
        "[trajectory]\nkind = \"paper_scaled\"\nspeed = 2.0\n\
         [friction]\ncoulomb = [0.5, 0.25]\n\
         [payload]\nonset = 5.0\nmass = 1.0\n\
         [actuator]\ntorque_limit = [50.0, 20.0]\n\
         [sensor]\ndelay = 1\n\
         [sta]\nk1 = 3.0\n",
    )
    .unwrap();
    assert_eq!(sc.trajectory, Trajectory::PaperScaled { speed: 2.0 });
    // The friction's smoothing has a default; the payload adds to m2.
    assert_eq!(sc.friction.map(|f| f.smoothing), Some(0.01));
    let (onset, loaded) = sc.plant_setup().payload.unwrap();
    assert_eq!((onset, loaded.m2), (5.0, 2.5));
    assert_eq!(sc.sensor.map(|s| s.delay), Some(1));
    assert_eq!(sc.sta.k1, 3.0);
    // The scaled reference: qd(2 t), 2 qd'(2 t), 4 qd''(2 t).
    let (a, b) = (sc.trajectory.at(0.75), Trajectory::Paper.at(1.5));
    assert_eq!((a.q, a.dq, a.ddq), (b.q, b.dq * 2.0, b.ddq * 4.0));
}

#[test]
fn bad_values_name_key_line_and_range() {
    let cases = [
        ("[pid]\nkp = 1.0\nki = -2.0\n", "pid.ki", 3, "[0, inf)"),
        ("[sta]\nk2 = 0.0\n", "sta.k2", 2, "(0, inf)"),
        ("[smc]\nphi = -1.0\n", "smc.phi", 2, "(0, inf)"),
        (
            "[computed_torque]\nkd = 0.0\n",
            "computed_torque.kd",
            2,
            "(0, inf)",
        ),
        ("[sensor]\ndelay = 5000\n", "sensor.delay", 2, "[0, 1000]"),
        (
            "[sensor]\nq_resolution = [1e-4, -1.0]\n",
            "sensor.q_resolution",
            2,
            "[0, inf)",
        ),
        (
            "[actuator]\ntorque_limit = [0.0, 1.0]\n",
            "actuator.torque_limit",
            2,
            "(0, inf)",
        ),
        (
            "[friction]\ncoulomb = [0.1, 0.1]\nsmoothing = 0.0\n",
            "friction.smoothing",
            3,
            "(0, inf)",
        ),
        (
            "[payload]\nonset = 1.0\nmass = -1.0\n",
            "payload.mass",
            3,
            "[0, inf)",
        ),
        (
            "[trajectory]\nkind = \"paper_scaled\"\nspeed = -1.0\n",
            "trajectory.speed",
            3,
            "(0, inf)",
        ),
    ];
    for (text, key, line, range) in cases {
        let e = reject(text);
        assert_eq!(e.key.as_deref(), Some(key), "{text}: {e}");
        assert_eq!(e.line, Some(line), "{text}: {e}");
        assert!(e.message.contains(range), "{text}: {e}");
    }
}

#[test]
fn sample_time_and_unknown_keys_are_refused_in_baseline_sections() {
    for section in ["pid", "computed_torque", "smc", "sta"] {
        let e = reject(&format!("[{section}]\nts = 0.002\n"));
        assert_eq!(
            e.key.as_deref(),
            Some(format!("{section}.ts").as_str()),
            "{e}"
        );
        assert!(e.message.contains("[timing].ts"), "{e}");
        let e = reject(&format!("[{section}]\ngain = 1.0\n"));
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.message.contains("gain"), "{e}");
    }
    let e = reject("[sensor]\nlatency = 1\n");
    assert!(e.message.contains("latency"), "{e}");
}
