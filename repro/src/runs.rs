//! The runs of a scenario as every task executes them (`sil`, `hil`,
//! `pil`): the options, the [`Runner`] that executes a controller, the
//! results the report is written from, and where files are.

use std::path::{Path, PathBuf};

use controller_core::Planar2Dof;
use plant_sim::metrics::JointMetrics;
use plant_sim::{Log, Puma560, RunId, Scenario};

use crate::Scalar;

/// Options of a run set (`cargo xtask sil`, `hil`, `pil`).
pub struct Options {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The run ids, in report order.
    pub controllers: Vec<RunId>,
    /// The scalar type of the controllers.
    pub scalar: Scalar,
    /// The output directory (replaced whole, see [`crate::output`]).
    pub out: PathBuf,
}

/// The workspace root (this crate lives in `<root>/repro`): paths in the
/// reports are shown relative to it.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// A user-given path relative to the current directory, or the default
/// relative to the workspace root (so the defaults work from any directory).
pub fn resolve(given: Option<PathBuf>, default: &str) -> PathBuf {
    match given {
        Some(p) if p.is_absolute() => p,
        Some(p) => std::env::current_dir().unwrap_or_default().join(p),
        None => workspace_root().join(default),
    }
}

/// One controller's run of an arm of `N` joints, as read back from its CSV.
pub struct RunResult<const N: usize = 2> {
    /// The run id.
    pub id: RunId,
    /// The log as read back from the CSV.
    pub log: Log<N>,
    /// The metrics of each joint (SPEC section 6), from `log`.
    pub metrics: [JointMetrics; N],
    /// Set when the plant diverged before `T`: the time and the reason.
    pub diverged: Option<String>,
}

/// How the controllers of a run are executed: directly on the host (`sil`),
/// over the bridge (`hil`), on the emulated target (`pil`). The logs,
/// metrics, report and figures are written the same way for all of them
/// by [`crate::pipeline::run_and_report`].
pub trait Runner {
    /// Runs controller `id` (in `scalar`) on scenario `sc` (which may be a
    /// sample-time variant of the one given): the log, and the reason if
    /// the plant diverged before `T`.
    fn simulate(
        &mut self,
        sc: &Scenario,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log, Option<String>), String>;

    /// Runs controller `id` (in `scalar`) on a scenario of the 6-joint
    /// PUMA 560, as [`Runner::simulate`] does on the 2-link arm; a runner
    /// that cannot keeps this default, an error saying so.
    fn simulate_puma560(
        &mut self,
        _sc: &Scenario<6, Puma560>,
        id: RunId,
        _scalar: Scalar,
    ) -> Result<(Log<6>, Option<String>), String> {
        Err(format!(
            "{id}: this command runs the 2-link arm only, not the 6-joint PUMA 560"
        ))
    }

    /// [`Runner::check`] for a scenario of the PUMA 560; the default (of a
    /// runner that keeps the default [`Runner::simulate_puma560`]) refuses
    /// it, so that the command stops before anything runs.
    fn check_puma560(&self, _sc: &Scenario<6, Puma560>) -> Result<(), String> {
        Err("this command runs the 2-link arm only, not the 6-joint PUMA 560".into())
    }

    /// The command that reproduces the report, given the scenario path (as
    /// shown), the run ids and the scalar type.
    fn command(&self, scenario: &str, ids: &str, scalar: Scalar) -> String;

    /// Extra Markdown sections appended to `report.md` (link statistics,
    /// target timing), written after every run.
    fn report_sections(&self) -> String {
        String::new()
    }

    /// Extra entries of `metrics.json` (under the key `runner`).
    fn json(&self) -> Option<serde_json::Value> {
        None
    }

    /// Checks what this runner needs of a scenario (and of each variant of
    /// the sample-time study) before anything runs or is written.
    fn check(&self, _sc: &Scenario) -> Result<(), String> {
        Ok(())
    }

    /// The directory the outputs are staged in (see [`crate::output`]),
    /// for a runner that writes files of its own; called before any run.
    fn set_output_dir(&mut self, _dir: &Path) {}
}

/// The runs of one sample time of the study.
pub struct SampleTimeRuns<const N: usize = 2> {
    /// The sample time (s).
    pub ts: f64,
    /// The runs at it, in the study's order.
    pub runs: Vec<RunResult<N>>,
}

/// A [`Runner`] seen as the runner of one arm (`N` joints, model `A`):
/// what the pipeline, generic over the arm, calls.
pub trait ArmRunner<const N: usize, A> {
    /// [`Runner::simulate`] on this arm.
    fn simulate_arm(
        &mut self,
        sc: &Scenario<N, A>,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log<N>, Option<String>), String>;

    /// [`Runner::check`] on this arm.
    fn check_arm(&self, sc: &Scenario<N, A>) -> Result<(), String>;
}

impl ArmRunner<2, Planar2Dof<f64>> for dyn Runner + '_ {
    fn simulate_arm(
        &mut self,
        sc: &Scenario,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log, Option<String>), String> {
        self.simulate(sc, id, scalar)
    }

    fn check_arm(&self, sc: &Scenario) -> Result<(), String> {
        self.check(sc)
    }
}

impl ArmRunner<6, Puma560> for dyn Runner + '_ {
    fn simulate_arm(
        &mut self,
        sc: &Scenario<6, Puma560>,
        id: RunId,
        scalar: Scalar,
    ) -> Result<(Log<6>, Option<String>), String> {
        self.simulate_puma560(sc, id, scalar)
    }

    fn check_arm(&self, sc: &Scenario<6, Puma560>) -> Result<(), String> {
        self.check_puma560(sc)
    }
}
