//! Scenario files: `scenarios/paper.toml` is SPEC's scenario, and every kind of
//! bad file is rejected with a message naming the key, its line and the
//! allowed range.

use e2e_tests::scenario;
use plant_sim::{RunId, Scenario, ScenarioError};

fn reject(text: &str) -> ScenarioError {
    match Scenario::parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn paper_file_is_the_spec_scenario() {
    // The file spells out every default; the defaults are SPEC's values.
    let file = scenario("paper");
    let defaults = Scenario {
        description: file.description.clone(),
        ..Scenario::default()
    };
    assert_eq!(file, defaults);
}

#[test]
fn every_shipped_scenario_loads_and_builds_every_controller() {
    let dir = e2e_tests::workspace_root().join("scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            for id in RunId::ALL {
                sc.controller::<f64>(id).unwrap();
                sc.controller::<f32>(id).unwrap();
            }
            n += 1;
        }
    }
    assert!(n >= 1);
}

#[test]
fn empty_file_is_the_paper_scenario() {
    assert_eq!(Scenario::parse("").unwrap(), Scenario::default());
}

#[test]
fn unknown_key_names_key_and_line() {
    let e = reject("name = \"x\"\n\n[ofastsmc]\nlamda = 3.0\n");
    assert_eq!(e.line, Some(4), "{e}");
    assert!(e.message.contains("lamda"), "{e}");
    let e = reject("colour = \"red\"\n");
    assert_eq!(e.line, Some(1), "{e}");
    assert!(e.to_string().contains("colour"), "{e}");
}

#[test]
fn out_of_range_value_names_key_line_and_range() {
    let e = reject("[ofastsmc]\nlambda = 10.0\nrho = 1.5\n");
    assert_eq!(e.key.as_deref(), Some("ofastsmc.rho"), "{e}");
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.message.contains("(0, 1)"), "{e}");

    let e = reject("[agitsmc]\ngamma3 = 0.5\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("agitsmc.gamma3"), Some(2)),
        "{e}"
    );
    assert!(e.message.contains("(1, inf)"), "{e}");

    let e = reject("[ofastsmc]\nk_max = 10.0\nk1_0 = 20.0\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("ofastsmc.k1_0"), Some(3)),
        "{e}"
    );
    assert!(e.message.contains("(0, k_max]"), "{e}");

    let e = reject("[plant]\nm1 = 0.0\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("plant.m1"), Some(2)),
        "{e}"
    );

    let e = reject("[timing]\nts = -0.001\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("timing.ts"), Some(2)),
        "{e}"
    );

    let e = reject("[timing]\nts = 0.003\nduration = 10.0\n");
    assert_eq!(e.key.as_deref(), Some("timing.duration"), "{e}");
}

#[test]
fn bad_fault_and_disturbance_name_their_entry() {
    let text = "[[fault]]\nkind = \"loss_of_effectiveness\"\nonset = 3.0\nfactor = [0.4, 1.3]\n";
    let e = reject(text);
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("fault[0].factor"), Some(4)),
        "{e}"
    );
    assert!(e.message.contains("[0, 1]"), "{e}");

    let text = "[[disturbance]]\nkind = \"sine\"\njoint = 1\namplitude = 1.0\nomega = 1.0\n\n\
                [[disturbance]]\nkind = \"constant\"\njoint = 3\nvalue = 1.0\n";
    let e = reject(text);
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("disturbance[1].joint"), Some(9)),
        "{e}"
    );
    assert!(e.message.contains("[1, 2]"), "{e}");

    let e = reject("[[fault]]\nkind = \"meltdown\"\nonset = 1.0\n");
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.message.contains("meltdown"), "{e}");
}

#[test]
fn wrong_type_names_key_and_line() {
    let e = reject("[ofastsmc]\nphi = \"small\"\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("ofastsmc.phi"), Some(2)),
        "{e}"
    );
}

#[test]
fn reserved_keys_are_refused_with_the_reason() {
    let e = reject("[ofastsmc]\nts = 0.002\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("ofastsmc.ts"), Some(2)),
        "{e}"
    );
    assert!(e.message.contains("[timing].ts"), "{e}");
    let e = reject("[ofastsmc]\nlaw = \"corrected\"\n");
    assert!(e.message.contains("run id"), "{e}");
}

#[test]
fn syntax_error_gives_line() {
    let e = reject("[ofastsmc]\nlambda = = 3\n");
    assert_eq!(e.line, Some(2), "{e}");
}

#[test]
fn file_errors_name_the_file() {
    let e = Scenario::load(std::path::Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(e.to_string().starts_with("/nonexistent/x.toml: "), "{e}");
}
