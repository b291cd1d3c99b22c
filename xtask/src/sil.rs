//! `cargo xtask sil`: run a scenario for each controller on the host and
//! write the logs, metrics, report and figures (through
//! [`repro::pipeline::run_and_report`]).

use controller_core::real::Q32;
use plant_sim::{run, ArmModel, Log, Puma560, RunId, Scenario};

pub use repro::pipeline::run_and_report;
pub use repro::runs::{resolve, workspace_root, Options, Runner};
use repro::Scalar;

/// The controllers run directly on the host: `cargo xtask sil`.
pub struct Direct;

impl Runner for Direct {
    fn simulate(
        &mut self,
        sc: &Scenario,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log, Option<String>), String> {
        simulate(sc, id, scalar)
    }

    fn check_puma560(&self, _sc: &Scenario<6, Puma560>) -> Result<(), String> {
        Ok(())
    }

    fn simulate_puma560(
        &mut self,
        sc: &Scenario<6, Puma560>,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log<6>, Option<String>), String> {
        simulate(sc, id, scalar)
    }

    fn command(&self, scenario: &str, ids: &str, scalar: Scalar) -> String {
        format!(
            "cargo xtask sil --scenario {scenario} --controllers {ids} --scalar {}",
            scalar.as_str()
        )
    }
}

/// Runs `id` directly on the host, on an arm of any joint count.
pub fn simulate<const N: usize, A: ArmModel<N>>(
    sc: &Scenario<N, A>,
    id: RunId,
    scalar: Scalar,
) -> Result<(Log<N>, Option<String>), String> {
    let setup = sc.plant_setup();
    let param_err = |e: plant_sim::ScenarioError| e.to_string();
    let result = match scalar {
        Scalar::F64 => run(
            &setup,
            &mut sc.controller::<f64>(id).map_err(param_err)?,
            id.as_str(),
        ),
        Scalar::F32 => run(
            &setup,
            &mut sc.controller::<f32>(id).map_err(param_err)?,
            id.as_str(),
        ),
        Scalar::Fixed => run(
            &setup,
            &mut sc.controller::<Q32>(id).map_err(param_err)?,
            id.as_str(),
        ),
    };
    Ok(match result {
        Ok(log) => (log, None),
        Err((log, e)) => (log, Some(e.to_string())),
    })
}

/// `cargo xtask sil`: the controllers run directly on the host.
pub fn main(opts: &Options) -> Result<(), String> {
    run_and_report(opts, &mut Direct)
}
