//! `[arm] model` in scenario files: the allowed names, the joint count it
//! fixes for every per-joint array, and the keys only the planar arm has.

use plant_sim::{AnyScenario, ArmKind, Scenario, ScenarioError};

/// The smallest valid PUMA file: the paper's reference (40) is for 2
/// joints, so a 6-joint scenario names its own.
const PUMA: &str = "[arm]\nmodel = \"puma560\"\n\n[trajectory]\nkind = \"sinusoid\"\n\
offset = [0.0, 0.5, -1.0, 0.0, 0.5, 0.0]\namplitude = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n\
omega = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\nphase = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";

fn any_error(text: &str) -> ScenarioError {
    AnyScenario::parse(text).expect_err("an invalid scenario")
}

#[test]
fn no_arm_section_is_the_planar_arm_and_its_defaults() {
    let sc = AnyScenario::parse("").unwrap();
    assert_eq!(sc, AnyScenario::Planar2(Box::default()));
    assert_eq!(sc.arm(), ArmKind::Planar2);
    let named = AnyScenario::parse("[arm]\nmodel = \"planar2\"\n").unwrap();
    assert_eq!(named, sc);
}

#[test]
fn an_unknown_arm_is_refused_naming_the_key_and_the_allowed_values() {
    let e = any_error("name = \"x\"\n[arm]\nmodel = \"scara\"\n");
    assert_eq!(e.key.as_deref(), Some("arm.model"));
    assert_eq!(e.line, Some(3));
    assert!(
        e.message.contains("\"planar2\", \"puma560\""),
        "{}",
        e.message
    );
    // The 2-link loader refuses it the same way.
    let e = Scenario::parse("[arm]\nmodel = \"scara\"\n").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("arm.model"));
}

#[test]
fn the_puma_file_is_six_joints_with_the_paper_pattern_by_default() {
    let AnyScenario::Puma560(sc) = AnyScenario::parse(PUMA).unwrap() else {
        panic!("expected the PUMA 560");
    };
    assert_eq!(sc.name, "puma560");
    // The paper's pattern per joint: 6 disturbance terms, 40 % / 30 %.
    assert_eq!(sc.disturbance.len(), 6);
    assert_eq!(
        sc.fault,
        vec![plant_sim::ActuatorFault::LossOfEffectiveness {
            onset: 3.0,
            end: None,
            factor: [0.4, 0.3, 0.4, 0.3, 0.4, 0.3],
        }]
    );
}

#[test]
fn a_per_joint_array_of_the_wrong_length_names_the_key_and_the_joint_count() {
    let text = format!("{PUMA}\n[initial]\nq = [0.0, 0.0]\n");
    let e = any_error(&text);
    assert_eq!(e.key.as_deref(), Some("initial.q"));
    assert!(
        e.message.contains("has 2 elements: must have 6") && e.message.contains("puma560"),
        "{}",
        e.message
    );
    // And a 6-element array in a 2-link file.
    let e = any_error("[initial]\nq = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n");
    assert_eq!(e.key.as_deref(), Some("initial.q"));
    assert!(e.message.contains("must have 2"), "{}", e.message);
}

#[test]
fn the_puma_refuses_the_planar_reference_parameters_and_payload() {
    // No trajectory: the default (40) is for 2 joints.
    let e = any_error("[arm]\nmodel = \"puma560\"\n");
    assert_eq!(e.key.as_deref(), Some("trajectory.kind"));
    assert!(e.message.contains("the arm has 6"), "{}", e.message);
    // A fixed table: no [plant] or [controller_model].
    for section in ["plant", "controller_model"] {
        let e = any_error(&format!("{PUMA}\n[{section}]\nm1 = 1.0\n"));
        assert_eq!(e.key.as_deref(), Some(section), "{e}");
        assert!(e.message.contains("fixed table"), "{e}");
    }
    // The payload is the planar arm's link-2 tip mass.
    let e = any_error(&format!("{PUMA}\n[payload]\nonset = 1.0\nmass = 1.0\n"));
    assert_eq!(e.key.as_deref(), Some("payload"));
}

#[test]
fn the_two_link_loader_refuses_a_puma_file_at_its_arm_key() {
    let e = Scenario::parse(PUMA).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("arm.model"));
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("AnyScenario"), "{}", e.message);
}

#[test]
fn a_disturbance_term_on_a_joint_the_arm_lacks_is_refused() {
    let text = format!("{PUMA}\n[[disturbance]]\nkind = \"constant\"\njoint = 7\nvalue = 1.0\n");
    let e = any_error(&text);
    assert_eq!(e.key.as_deref(), Some("disturbance[0].joint"));
    assert!(e.message.contains("[1, 6]"), "{}", e.message);
}
