//! Shared helpers of the end-to-end tests.

use std::path::PathBuf;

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
    let mut c = sc.controller::<f64>(id).unwrap_or_else(|e| panic!("{e}"));
    run(&sc.plant_setup(), &mut c, id.as_str()).unwrap_or_else(|(_, e)| panic!("{id}: {e}"))
}
