//! A scenario of any arm: the file's `[arm] model` decides the joint count
//! at run time, so [`AnyScenario`] holds one [`Scenario`] per arm and
//! dispatches; [`AnyScenario::run`] runs controllers on it and returns,
//! per run, the log and the metrics of every joint ([`AnyRuns`]).

use std::path::Path;

use controller_core::{Planar2Dof, Real, RunId};

use super::{arm_of, check_text_size, read_scenario, Document, Scenario, ScenarioError};
use crate::arm::{ArmKind, ArmModel, Puma560};
use crate::closed_loop::run;
use crate::log::Log;
use crate::metrics::{log_metrics, JointMetrics, Windows};
use crate::plant::SingularInertia;

/// A scenario of any arm (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScenario {
    /// `[arm] model = "planar2"` (or no `[arm]`): the paper's 2-link arm.
    /// (Both variants are boxed: a scenario is 1-2 kB.)
    Planar2(Box<Scenario<2, Planar2Dof<f64>>>),
    /// `[arm] model = "puma560"`: the 6-joint PUMA 560.
    Puma560(Box<Scenario<6, Puma560>>),
}

/// One controller's run of a scenario of `N` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRun<const N: usize> {
    /// The run id.
    pub id: RunId,
    /// Every sample (up to the divergence, if the plant diverged).
    pub log: Log<N>,
    /// The metrics of each joint (SPEC section 6), with the scenario's
    /// windows ([`Windows::of_scenario`]) and `t_reach` band
    /// ([`Scenario::phi`]).
    pub metrics: [JointMetrics; N],
    /// Why the run ended early, if the plant diverged.
    pub diverged: Option<SingularInertia>,
}

/// The runs of an [`AnyScenario`], in the order of the ids asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyRuns {
    /// Runs on the 2-link arm.
    Planar2(Vec<ScenarioRun<2>>),
    /// Runs on the PUMA 560.
    Puma560(Vec<ScenarioRun<6>>),
}

impl AnyRuns {
    /// For each run: its id, its log as CSV text ([`Log::to_csv`]) and the
    /// metrics of each of its joints, whatever the arm.
    pub fn summaries(&self) -> Vec<(RunId, String, Vec<JointMetrics>)> {
        fn each<const N: usize>(
            runs: &[ScenarioRun<N>],
        ) -> Vec<(RunId, String, Vec<JointMetrics>)> {
            runs.iter()
                .map(|r| (r.id, r.log.to_csv(), r.metrics.to_vec()))
                .collect()
        }
        match self {
            AnyRuns::Planar2(r) => each(r),
            AnyRuns::Puma560(r) => each(r),
        }
    }
}

impl AnyScenario {
    /// Reads and validates a scenario file of any arm: a regular file of
    /// at most [`crate::limits::MAX_SCENARIO_BYTES`].
    pub fn load(path: &Path) -> Result<AnyScenario, ScenarioError> {
        let file = path.display().to_string();
        let text = read_scenario(path)?;
        let mut sc = Self::parse(&text).map_err(|e| ScenarioError {
            file: Some(file.clone()),
            ..e
        })?;
        match &mut sc {
            AnyScenario::Planar2(s) => s.origin.file = Some(file),
            AnyScenario::Puma560(s) => s.origin.file = Some(file),
        }
        Ok(sc)
    }

    /// Parses and validates scenario text of any arm.
    pub fn parse(text: &str) -> Result<AnyScenario, ScenarioError> {
        check_text_size(text)?;
        let doc = Document::parse(text)?;
        Ok(match arm_of(&doc)? {
            ArmKind::Planar2 => AnyScenario::Planar2(Box::new(Scenario::from_document(&doc)?)),
            ArmKind::Puma560 => AnyScenario::Puma560(Box::new(Scenario::from_document(&doc)?)),
        })
    }

    /// The scenario's arm.
    pub fn arm(&self) -> ArmKind {
        match self {
            AnyScenario::Planar2(_) => ArmKind::Planar2,
            AnyScenario::Puma560(_) => ArmKind::Puma560,
        }
    }

    /// The scenario's `name`.
    pub fn name(&self) -> &str {
        match self {
            AnyScenario::Planar2(s) => &s.name,
            AnyScenario::Puma560(s) => &s.name,
        }
    }

    /// Runs each of `ids` with its controller in `T` (the plant in f64);
    /// every controller is built before the first run, so a parameter
    /// error costs no simulation.
    pub fn run<T: Real>(&self, ids: &[RunId]) -> Result<AnyRuns, ScenarioError> {
        Ok(match self {
            AnyScenario::Planar2(s) => AnyRuns::Planar2(s.run_all::<T>(ids)?),
            AnyScenario::Puma560(s) => AnyRuns::Puma560(s.run_all::<T>(ids)?),
        })
    }
}

impl<const N: usize, A: ArmModel<N>> Scenario<N, A> {
    /// Runs controller `id` in `T` (the plant in f64) and computes the
    /// metrics of every joint.
    pub fn run_controller<T: Real>(&self, id: RunId) -> Result<ScenarioRun<N>, ScenarioError> {
        let mut c = self.controller::<T>(id)?;
        let (log, diverged) = match run(&self.plant_setup(), &mut c, id.as_str()) {
            Ok(log) => (log, None),
            Err((log, e)) => (log, Some(e)),
        };
        let metrics = log_metrics(
            &log,
            self.phi(id),
            &Windows::of_scenario(self),
            id.has_observer(),
        );
        Ok(ScenarioRun {
            id,
            log,
            metrics,
            diverged,
        })
    }

    /// [`Scenario::run_controller`] for each of `ids`, every controller
    /// built (its parameters checked) before the first run.
    pub fn run_all<T: Real>(&self, ids: &[RunId]) -> Result<Vec<ScenarioRun<N>>, ScenarioError> {
        for &id in ids {
            self.controller::<T>(id)?;
        }
        ids.iter().map(|&id| self.run_controller::<T>(id)).collect()
    }
}
