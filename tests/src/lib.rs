//! Shared helpers of the end-to-end tests.

use std::path::PathBuf;

use controller_core::Real;
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, Log, RunId, Scenario};

/// The workspace root (this crate lives in `<root>/tests`).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Loads `scenarios/<name>.toml`.
pub fn scenario(name: &str) -> Scenario {
    let path = workspace_root()
        .join("scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `id` on `sc` in f64 and returns its log; panics if the plant diverged.
pub fn run_f64(sc: &Scenario, id: RunId) -> Log {
    run_in::<f64>(sc, id)
}

/// Runs `id` on `sc` with the controller in `T` (the plant in f64) and
/// returns its log; panics if the plant diverged.
pub fn run_in<T: Real>(sc: &Scenario, id: RunId) -> Log {
    let mut c = sc.controller::<T>(id).unwrap_or_else(|e| panic!("{e}"));
    run(&sc.plant_setup(), &mut c, id.as_str())
        .unwrap_or_else(|(_, e)| panic!("{id} in {}: {e}", T::NAME))
}

/// The metrics of `id` on `sc` with the controller in `T` (the plant in
/// f64), over the paper's windows, per joint.
pub fn metrics_in<T: Real>(sc: &Scenario, id: RunId) -> [JointMetrics; 2] {
    log_metrics(
        &run_in::<T>(sc, id),
        sc.phi(id),
        &Windows::paper(sc.timing.duration),
        id.has_observer(),
    )
}

/// Asserts that `|s|` reaches the boundary layer for good before `limit_s`
/// on every joint (`t_reach < limit_s`); `at` names the run in the message.
pub fn assert_reaches_before(m: &[JointMetrics; 2], limit_s: f64, at: &str) {
    for (j, m) in m.iter().enumerate() {
        assert!(
            m.t_reach < limit_s,
            "{at}, joint {}: t_reach {} s, not below {limit_s} s",
            j + 1,
            m.t_reach
        );
    }
}

/// Every shipped scenario (`scenarios/*.toml`), with its file stem.
pub fn shipped_scenarios() -> Vec<(String, Scenario)> {
    let dir = workspace_root().join("scenarios");
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let name = p
                .file_stem()
                .expect("a file name")
                .to_string_lossy()
                .into_owned();
            (name, Scenario::load(&p).unwrap_or_else(|e| panic!("{e}")))
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}
