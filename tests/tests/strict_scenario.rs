//! The strict scenario schema and the limits, at the library level: every
//! error names the key and its own line, errors found when a controller is
//! built are mapped back to the scenario keys (and the scalar type), and
//! the limits hold for the variants a command derives.

use controller_core::Real;
use plant_sim::limits::MAX_SAMPLES_PER_RUN;
use plant_sim::{RunId, Scenario, ScenarioError};

fn reject(text: &str) -> ScenarioError {
    match Scenario::parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

fn controller_error<T: Real>(text: &str, id: RunId) -> ScenarioError {
    let sc = Scenario::parse(text).unwrap();
    match sc.controller::<T>(id) {
        Ok(_) => panic!("{id} built from:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn arrays_must_have_one_number_per_joint() {
    let e = reject("[initial]\nq = [0.25, 0.5, 99.0]\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("initial.q"), Some(2)));
    assert!(e.message.contains("has 3 elements: must have 2"), "{e}");
    let e = reject("[plant]\nm1 = 1.0\nfv = [0.5, 0.5, \"junk\", true]\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("plant.fv"), Some(3)));
    let e = reject("[plant]\nfv = [\n  0.5,\n  true,\n]\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("plant.fv[1]"), Some(4)));
    assert!(e.message.contains("is a boolean: must be a number"), "{e}");
    // An empty per-joint array gets serde's length error; an empty list of
    // terms is no terms.
    let e = reject("[plant]\nfv = []\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("plant.fv"), Some(2)));
    assert!(e.message.contains("invalid length 0"), "{e}");
    assert!(Scenario::parse("disturbance = []\nfault = []\n")
        .unwrap()
        .disturbance
        .is_empty());
    // Integers are numbers.
    assert_eq!(
        Scenario::parse("[plant]\nfv = [1, 0.5]\n")
            .unwrap()
            .plant
            .fv,
        [1.0, 0.5]
    );
}

#[test]
fn duplicate_keys_are_named_at_their_second_line() {
    let e = reject("[timing]\nts = 0.001\nduration = 10.0\nts = 0.002\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("timing.ts"), Some(4)));
    assert!(e.message.contains("defined twice"), "{e}");
}

#[test]
fn errors_inside_tagged_tables_point_at_the_key() {
    let e = reject("[[disturbance]]\nkind = \"sine\"\njoint = 1\namplitude = \"x\"\nomega = 1.0\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("disturbance[0].amplitude"), Some(4))
    );
    let e = reject("[timing]\nts = 0.001\n\nbogus = 1\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("timing.bogus"), Some(4)));
}

#[test]
fn timing_limits_name_the_key_and_the_memory_needed() {
    let e = reject("[timing]\nts = 1e-300\n");
    assert_eq!((e.key.as_deref(), e.line), (Some("timing.ts"), Some(2)));
    assert!(e.message.contains("would need 1.4e304 B of memory"), "{e}");
    let e = reject("[timing]\nts = 1e300\n");
    assert_eq!(e.key.as_deref(), Some("timing.ts"));
    // Short numbers, not 301 digits.
    assert!(e.to_string().len() < 200, "{e}");
    let e = reject("[timing]\nsubsteps = 4294967295\n");
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("timing.substeps"), Some(2))
    );
    // The last accepted run at 1 ms and the first refused one.
    let at = |samples: u64| format!("[timing]\nduration = {}\n", (samples - 1) as f64 * 1e-3);
    assert!(Scenario::parse(&at(MAX_SAMPLES_PER_RUN)).is_ok());
    let e = reject(&at(MAX_SAMPLES_PER_RUN + 1));
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("timing.duration"), Some(2))
    );
}

#[test]
fn too_many_disturbance_terms_are_refused() {
    let term = "[[disturbance]]\nkind = \"constant\"\njoint = 1\nvalue = 0.1\n";
    assert!(Scenario::parse(&term.repeat(64)).is_ok());
    let e = reject(&term.repeat(65));
    assert_eq!((e.key.as_deref(), e.line), (Some("disturbance"), Some(1)));
    assert!(
        e.message.contains("65 terms: more than the limit of 64"),
        "{e}"
    );
}

#[test]
fn the_sample_time_study_checks_its_own_timing() {
    // 600 s fits at 1 ms (600 001 samples) but not at 0.5 ms (1 200 001).
    let sc = Scenario::parse("[timing]\nduration = 600.0\n").unwrap();
    assert!(sc.at_sample_time(2e-3).is_ok());
    let e = sc.at_sample_time(0.5e-3).unwrap_err();
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("timing.duration"), Some(2))
    );
    assert!(e.message.contains("the sample-time study"), "{e}");
}

#[test]
fn a_bound_through_the_sample_time_names_both_keys() {
    let e = controller_error::<f64>("[timing]\nts = 0.01\n", RunId::OFASTSMC_DIGITAL);
    assert_eq!(e.key.as_deref(), Some("ofastsmc.lambda"));
    // `lambda` is a default: the line is that of `timing.ts`.
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("`timing.ts` = 0.01 (line 2)"), "{e}");
    let e = controller_error::<f64>(
        "[timing]\nts = 0.01\n[ofastsmc]\nlambda = 10.0\n",
        RunId::OFASTSMC_DIGITAL,
    );
    assert_eq!(
        (e.key.as_deref(), e.line),
        (Some("ofastsmc.lambda"), Some(4))
    );
}

#[test]
fn values_that_do_not_survive_f32_name_the_key_and_the_type() {
    let text = "[ofastsmc]\neps = 1e-50\n";
    // Fine in f64.
    let sc = Scenario::parse(text).unwrap();
    assert!(sc.controller::<f64>(RunId::OFASTSMC_PAPER).is_ok());
    let e = controller_error::<f32>(text, RunId::OFASTSMC_PAPER);
    assert_eq!((e.key.as_deref(), e.line), (Some("ofastsmc.eps"), Some(2)));
    assert!(
        e.message
            .starts_with("= 1e-50 underflows to 0 in f32; smallest allowed 1.1754944e-38"),
        "{e}"
    );
    let e = controller_error::<f32>("[pid]\nkp = 1e39\n", RunId::PID);
    assert_eq!((e.key.as_deref(), e.line), (Some("pid.kp"), Some(2)));
    assert!(
        e.message
            .starts_with("= 1e39 overflows f32; largest allowed 3.4028235e38"),
        "{e}"
    );
    let e = controller_error::<f32>("[controller_model]\nm2 = 1e-40\n", RunId::AGITSMC);
    assert_eq!(e.key.as_deref(), Some("controller_model.m2"));
    assert!(e.message.contains("is subnormal in f32"), "{e}");
}

#[test]
fn values_that_do_not_survive_q32_name_the_key_and_the_type() {
    use controller_core::real::Q32;
    let e = controller_error::<Q32>("[ofastsmc]\neps = 1e-12\n", RunId::OFASTSMC_PAPER);
    assert_eq!(e.key.as_deref(), Some("ofastsmc.eps"));
    assert!(e.message.contains("underflows to 0 in Q32.32"), "{e}");
    let e = controller_error::<Q32>("[pid]\nkp = 3e9\n", RunId::PID);
    assert_eq!(e.key.as_deref(), Some("pid.kp"));
    assert!(
        e.message
            .contains("overflows Q32.32; largest allowed 2.147483647e9"),
        "{e}"
    );
}

#[test]
fn controller_lists_refuse_duplicates() {
    assert_eq!(
        plant_sim::parse_run_ids(controller_core::Registry::STANDARD, "pid, sta").unwrap(),
        vec![RunId::PID, RunId::STA]
    );
    let e =
        plant_sim::parse_run_ids(controller_core::Registry::STANDARD, "pid,sta,pid").unwrap_err();
    assert!(e.contains("`pid` is given twice"), "{e}");
    assert!(plant_sim::parse_run_ids(controller_core::Registry::STANDARD, "").is_err());
}
