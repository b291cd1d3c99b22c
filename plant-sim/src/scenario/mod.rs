//! Scenario files (TOML): the plant, its disturbance and faults, the
//! reference, the timing, and the controllers' parameters.
//!
//! Every key is optional and defaults to the paper scenario (SPEC), so
//! `scenarios/paper.toml` spells the defaults out and other scenarios state
//! only what they change. Unknown keys, values of the wrong type and values
//! out of range are rejected with a [`ScenarioError`] naming the key, its line
//! and the allowed range. The controllers' sample time is `[timing].ts`; the
//! control law and observer are chosen by the run id ([`RunId`]), so
//! `ts`, `law` and `observer` are not accepted in `[ofastsmc]`/`[agitsmc]`,
//! nor `ts` in the baselines' sections `[pid]`, `[computed_torque]`,
//! `[smc]`, `[sta]`. The plant-only effects have their own sections:
//! `[friction]`, `[payload]`, `[actuator]`, `[sensor]` (see
//! [`crate::effects`]).
//!
//! The schema is strict: one struct per section, each with
//! `deny_unknown_fields` (a new section is a new struct and a field of
//! [`Scenario`]); a duplicate key is named; every array of values is a
//! per-joint array of exactly [`crate::JOINTS`] numbers ([`Document`]
//! checks it, since serde would drop extra elements); a file is read only
//! if it is a regular file within [`limits::MAX_SCENARIO_BYTES`]; the
//! timing and the counts of terms are checked against [`crate::limits`].
//!
//! A file names its arm in `[arm] model` ([`crate::arm`]), which fixes the
//! joint count `N` of every per-joint array. The dispatch is an enum:
//! [`AnyScenario`] is `Planar2(Box<Scenario<2, Planar2Dof<f64>>>)` or
//! `Puma560(Box<Scenario<6, Puma560>>)`, read with [`AnyScenario::load`];
//! [`AnyScenario::run`] runs controllers of any arm and returns each run's
//! log and per-joint metrics. [`Scenario`] without parameters is the
//! 2-link scenario; [`Scenario::parse`] and [`Scenario::load`] read only
//! 2-link files (a `puma560` file is refused naming `arm.model`), and
//! [`Scenario::parse_arm`] reads a file of any one arm.
//!
//! Every error names the key and its own line, also those found later: a
//! [`Scenario`] keeps the line of each key ([`Origin`]), so that building
//! a controller ([`Scenario::controller`]) maps a parameter error back to
//! the key(s) and line(s), with the scalar type when the value does not
//! survive the conversion to it.

mod any;
mod document;
mod origin;
mod run;

use std::path::Path;

use controller_core::{
    AgitsmcParams, BoundarySmcParams, ComputedTorqueParams, ControlLaw, ObserverKind,
    OfastsmcParams, ParamError, PidParams, Planar2Dof, SuperTwistingParams,
};
use nalgebra::SVector;
use serde::Deserialize;

pub use any::{AnyRuns, AnyScenario, ScenarioRun};
pub use controller_core::RunId;
pub use document::{Document, KeyLines};
pub use origin::{Origin, ScenarioError};
pub use run::{check_distinct, parse_run_ids, section, RunController};

use crate::limits::{self, shown};
use run::strip_field;

use crate::arm::{ArmKind, ArmModel, ArmSection};
use crate::board::BoardSection;
use crate::closed_loop::{MeasurementNoise, PlantSetup, Timing};
use crate::disturbance::{Disturbance, DisturbanceTerm};
use crate::effects::{ActuatorSaturation, CoulombFriction, Payload, SensorModel};
use crate::fault::ActuatorFault;
use crate::plant::JointState;
use crate::trajectory::Trajectory;

/// `[timing]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingSection {
    /// Sample time (s), > 0.
    pub ts: f64,
    /// Duration (s), > 0 and a whole number of samples.
    pub duration: f64,
    /// RK4 sub-steps per sample, >= 1.
    pub substeps: u32,
}

impl Default for TimingSection {
    fn default() -> Self {
        let t = Timing::paper();
        Self {
            ts: t.ts,
            duration: t.duration,
            substeps: t.substeps,
        }
    }
}

/// `[initial]`: the plant's initial state.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection<const N: usize = 2> {
    /// Joint positions (rad).
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub q: [f64; N],
    /// Joint velocities (rad/s).
    #[serde(
        default = "crate::per_joint::zeros",
        deserialize_with = "crate::per_joint::array"
    )]
    pub dq: [f64; N],
}

impl<const N: usize> Default for InitialSection<N> {
    /// At rest at `q = 0`.
    fn default() -> Self {
        Self {
            q: [0.0; N],
            dq: [0.0; N],
        }
    }
}

/// The default `name` of a scenario of the arm `A`.
fn default_name<const N: usize, A: ArmModel<N>>() -> String {
    match A::KIND {
        ArmKind::Planar2 => "paper".into(),
        other => other.name().into(),
    }
}

/// The default `description` of a scenario of the arm `A`.
fn default_description<const N: usize, A: ArmModel<N>>() -> String {
    match A::KIND {
        ArmKind::Planar2 => {
            "SPEC: 2-DOF arm, disturbance (38), loss of effectiveness (39) at 3 s, reference (40)"
                .into()
        }
        other => format!(
            "{}: the paper's disturbance (38) and loss of effectiveness (39) pattern per joint",
            other.name()
        ),
    }
}

/// The default `[[disturbance]]`: the paper's pattern on every joint
/// ([`Disturbance::paper_pattern`]; (38) itself for 2 joints).
fn default_disturbance<const N: usize>() -> Vec<DisturbanceTerm> {
    Disturbance::paper_pattern(N).terms
}

/// The default `[[fault]]`: the paper's pattern on every joint
/// ([`ActuatorFault::paper_pattern`]; (39) itself for 2 joints).
fn default_faults<const N: usize>() -> Vec<ActuatorFault<N>> {
    vec![ActuatorFault::paper_pattern()]
}

/// A whole scenario file for an arm `A` of `N` joints (by default the
/// paper's 2-link arm). Every key is optional (the defaults of the paper
/// scenario, the disturbance and fault as the paper's pattern per joint).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, bound(deserialize = "A: ArmModel<N>"))]
pub struct Scenario<const N: usize = 2, A = Planar2Dof<f64>> {
    /// Short name, used in reports.
    #[serde(default = "default_name::<N, A>")]
    pub name: String,
    /// One-line description.
    #[serde(default = "default_description::<N, A>")]
    pub description: String,
    /// The arm (`[arm] model`).
    #[serde(default)]
    pub arm: ArmSection,
    /// Timing of the sampled loop.
    #[serde(default)]
    pub timing: TimingSection,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialSection<N>,
    /// The plant's true arm.
    #[serde(default = "A::default_model")]
    pub plant: A,
    /// The controllers' nominal model; the plant's when absent.
    #[serde(default)]
    pub controller_model: Option<A>,
    /// Reference trajectory.
    #[serde(default)]
    pub trajectory: Trajectory<N>,
    /// Disturbance terms (`[[disturbance]]`).
    #[serde(default = "default_disturbance::<N>")]
    pub disturbance: Vec<DisturbanceTerm>,
    /// Actuator faults (`[[fault]]`).
    #[serde(default = "default_faults::<N>")]
    pub fault: Vec<ActuatorFault<N>>,
    /// OFASTSMC parameters (`ts`, `law`, `observer` excluded).
    #[serde(default)]
    pub ofastsmc: OfastsmcParams<f64>,
    /// AGITSMC parameters (`ts` excluded).
    #[serde(default)]
    pub agitsmc: AgitsmcParams<f64>,
    /// Measurement noise (`[noise]`); none when absent.
    #[serde(default)]
    pub noise: Option<MeasurementNoise<N>>,
    /// PID with gravity compensation (`ts` excluded).
    #[serde(default)]
    pub pid: PidParams<f64>,
    /// Computed-torque control (`ts` excluded).
    #[serde(default)]
    pub computed_torque: ComputedTorqueParams<f64>,
    /// Boundary-layer SMC (`ts` excluded).
    #[serde(default)]
    pub smc: BoundarySmcParams<f64>,
    /// Super-twisting algorithm (`ts` excluded).
    #[serde(default)]
    pub sta: SuperTwistingParams<f64>,
    /// Coulomb friction in the plant (`[friction]`); none when absent.
    #[serde(default)]
    pub friction: Option<CoulombFriction<N>>,
    /// Payload step (`[payload]`, on link 2 of the planar arm); none when absent.
    #[serde(default)]
    pub payload: Option<Payload>,
    /// Actuator saturation (`[actuator]`); none when absent.
    #[serde(default)]
    pub actuator: Option<ActuatorSaturation<N>>,
    /// Encoder quantisation and measurement delay (`[sensor]`); none when absent.
    #[serde(default)]
    pub sensor: Option<SensorModel<N>>,
    /// What the controllers are told about their hardware (`[board]`).
    #[serde(default)]
    pub board: BoardSection<N>,
    /// Where the scenario came from (not a key of the file).
    #[serde(skip)]
    pub origin: Origin,
}

impl Default for Scenario {
    /// The paper scenario of SPEC.
    fn default() -> Self {
        Self {
            name: "paper".into(),
            description: "SPEC: 2-DOF arm, disturbance (38), loss of effectiveness (39) at 3 s, reference (40)".into(),
            arm: ArmSection::default(),
            timing: TimingSection::default(),
            initial: InitialSection::default(),
            plant: Planar2Dof::default(),
            controller_model: None,
            trajectory: Trajectory::Paper,
            disturbance: Disturbance::paper().terms,
            fault: vec![ActuatorFault::paper()],
            ofastsmc: OfastsmcParams::default(),
            agitsmc: AgitsmcParams::default(),
            noise: None,
            pid: PidParams::default(),
            computed_torque: ComputedTorqueParams::default(),
            smc: BoundarySmcParams::default(),
            sta: SuperTwistingParams::default(),
            friction: None,
            payload: None,
            actuator: None,
            sensor: None,
            board: BoardSection::default(),
            origin: Origin::default(),
        }
    }
}

/// Keys that the run id or `[timing]` decide, refused in controller sections.
const RESERVED: [(&str, &str); 8] = [
    ("ofastsmc", "ts"),
    ("ofastsmc", "law"),
    ("ofastsmc", "observer"),
    ("agitsmc", "ts"),
    ("pid", "ts"),
    ("computed_torque", "ts"),
    ("smc", "ts"),
    ("sta", "ts"),
];

impl Scenario {
    /// Reads and validates a 2-link scenario file ([`Scenario::load_arm`]).
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_arm(path)
    }

    /// Parses and validates 2-link scenario text ([`Scenario::parse_arm`]).
    pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Self::parse_arm(text)
    }
}

/// An error without a file, line or key.
fn plain_error(message: String) -> ScenarioError {
    ScenarioError {
        file: None,
        line: None,
        key: None,
        message,
    }
}

/// Reads a scenario file's text: a regular file of at most
/// [`limits::MAX_SCENARIO_BYTES`]; the error names the file.
fn read_scenario(path: &Path) -> Result<String, ScenarioError> {
    limits::read_bounded(path, limits::MAX_SCENARIO_BYTES).map_err(|message| ScenarioError {
        file: Some(path.display().to_string()),
        ..plain_error(message)
    })
}

/// Checks the length of the text against [`limits::MAX_SCENARIO_BYTES`].
fn check_text_size(text: &str) -> Result<(), ScenarioError> {
    if text.len() as u64 > limits::MAX_SCENARIO_BYTES {
        return Err(plain_error(format!(
            "the text has {} bytes: more than the limit of {}",
            text.len(),
            limits::MAX_SCENARIO_BYTES
        )));
    }
    Ok(())
}

/// The arm a parsed document names in `[arm] model` (`planar2` when
/// absent); an unknown name is an error at `arm.model` listing the
/// allowed ones. A value of the wrong type is left to serde.
fn arm_of(doc: &Document<'_>) -> Result<ArmKind, ScenarioError> {
    match doc.string("arm", "model") {
        None => Ok(ArmKind::default()),
        Some(name) => ArmKind::from_name(&name).map_err(|message| ScenarioError {
            line: doc.lines().get("arm.model").copied(),
            key: Some("arm.model".into()),
            ..plain_error(message)
        }),
    }
}

impl<const N: usize, A: ArmModel<N>> Scenario<N, A> {
    /// Reads and validates a scenario file of the arm `A`: a regular file
    /// of at most [`limits::MAX_SCENARIO_BYTES`].
    pub fn load_arm(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let text = read_scenario(path)?;
        let mut sc = Self::parse_arm(&text).map_err(|e| ScenarioError {
            file: Some(file.clone()),
            ..e
        })?;
        sc.origin.file = Some(file);
        Ok(sc)
    }

    /// Parses and validates scenario text of the arm `A`; a file naming
    /// another arm in `[arm] model` is refused at that key.
    pub fn parse_arm(text: &str) -> Result<Self, ScenarioError> {
        check_text_size(text)?;
        let doc = Document::parse(text)?;
        Self::from_document(&doc)
    }

    /// Validates a parsed document as a scenario of the arm `A`.
    pub(super) fn from_document(doc: &Document<'_>) -> Result<Self, ScenarioError> {
        let arm = arm_of(doc)?;
        let origin = Origin {
            file: None,
            lines: doc.lines(),
        };
        for (section, key) in RESERVED {
            if doc.has(section, key) {
                let why = if key == "ts" {
                    "the sample time is set once, in `[timing].ts`"
                } else {
                    "the law and observer are chosen by the run id (e.g. `ofastsmc-corrected`)"
                };
                return Err(origin.error(
                    &format!("{section}.{key}"),
                    format!("not allowed here: {why}"),
                ));
            }
        }
        if arm != A::KIND {
            return Err(origin.error(
                "arm.model",
                format!(
                    "= \"{}\" is a {}-joint arm: this reads `{}` scenarios ({N} joints); \
                     read it with `plant_sim::AnyScenario`",
                    arm.name(),
                    arm.joints(),
                    A::KIND.name()
                ),
            ));
        }
        let what = if A::KIND == ArmKind::Planar2 {
            "one per joint".to_string()
        } else {
            format!("one per joint of the arm `{}`", A::KIND.name())
        };
        doc.check_arrays(N, &what)?;
        let mut sc: Self = doc.deserialize()?;
        sc.origin = origin;
        sc.validate()
            .map_err(|(key, message)| sc.origin.error(&key, message))?;
        Ok(sc)
    }

    /// Checks every value; on error returns the dotted key and the message.
    fn validate(&self) -> Result<(), (String, String)> {
        let err = |key: String, message: String| (key, message);
        let t = &self.timing;
        limits::check_timing(t.ts, t.duration, t.substeps).map_err(|(key, e)| {
            // Too many samples: blame the duration where the file sets it,
            // else the sample time.
            let key = match key {
                "duration" if !self.origin.lines.contains_key("timing.duration") => {
                    if self.origin.lines.contains_key("timing.ts") && e.0.starts_with('`') {
                        "ts"
                    } else {
                        key
                    }
                }
                _ => key,
            };
            err(format!("timing.{key}"), e.0)
        })?;
        for (name, v) in [("q", &self.initial.q), ("dq", &self.initial.dq)] {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(err(format!("initial.{name}"), "must be finite".into()));
            }
        }
        let model_err = |section: &str, e: ParamError| {
            let field = e.field().trim_start_matches("model.");
            let field = field.split('[').next().unwrap_or(field);
            err(format!("{section}.{field}"), strip_field(&e))
        };
        self.plant.validate().map_err(|e| model_err("plant", e))?;
        if let Some(m) = &self.controller_model {
            m.validate().map_err(|e| model_err("controller_model", e))?;
        }
        limits::check_count(
            "terms",
            self.disturbance.len(),
            limits::MAX_DISTURBANCE_TERMS,
            "each is evaluated at every RK4 stage",
        )
        .map_err(|e| err("disturbance".into(), e.0))?;
        for (i, d) in self.disturbance.iter().enumerate() {
            d.validate(N)
                .map_err(|(key, m)| err(format!("disturbance[{i}].{key}"), m))?;
        }
        if let Some(n) = &self.noise {
            n.validate()
                .map_err(|(key, m)| err(format!("noise.{key}"), m))?;
        }
        limits::check_count(
            "faults",
            self.fault.len(),
            limits::MAX_FAULTS,
            "each is checked at every sample",
        )
        .map_err(|e| err("fault".into(), e.0))?;
        for (i, f) in self.fault.iter().enumerate() {
            f.validate()
                .map_err(|(key, m)| err(format!("fault[{i}].{key}"), m))?;
        }
        let o = self.ofastsmc_params(ControlLaw::Paper, ObserverKind::Paper);
        o.validate()
            .map_err(|e| err(format!("ofastsmc.{}", e.field()), strip_field(&e)))?;
        let a = self.agitsmc_params();
        a.validate()
            .map_err(|e| err(format!("agitsmc.{}", e.field()), strip_field(&e)))?;
        let ts = self.timing.ts;
        let baselines: [(&str, Result<(), ParamError>); 4] = [
            ("pid", PidParams { ts, ..self.pid }.validate()),
            (
                "computed_torque",
                ComputedTorqueParams {
                    ts,
                    ..self.computed_torque
                }
                .validate(),
            ),
            ("smc", BoundarySmcParams { ts, ..self.smc }.validate()),
            ("sta", SuperTwistingParams { ts, ..self.sta }.validate()),
        ];
        for (section, r) in baselines {
            r.map_err(|e| err(format!("{section}.{}", e.field()), strip_field(&e)))?;
        }
        self.trajectory
            .validate()
            .map_err(|(key, m)| err(format!("trajectory.{key}"), m))?;
        if let Some(f) = &self.friction {
            f.validate()
                .map_err(|(key, m)| err(format!("friction.{key}"), m))?;
        }
        if let Some(p) = &self.payload {
            p.validate()
                .map_err(|(key, m)| err(format!("payload.{key}"), m))?;
            if self.plant.with_payload(p.mass).is_none() {
                return Err(err(
                    "payload".into(),
                    format!(
                        "is not allowed for `[arm] model = \"{}\"`: only the planar arm models a payload",
                        A::KIND.name()
                    ),
                ));
            }
        }
        if let Some(a) = &self.actuator {
            a.validate()
                .map_err(|(key, m)| err(format!("actuator.{key}"), m))?;
        }
        if let Some(s) = &self.sensor {
            s.validate()
                .map_err(|(key, m)| err(format!("sensor.{key}"), m))?;
        }
        self.board
            .validate()
            .map_err(|(key, m)| err(format!("board.{key}"), m))?;
        Ok(())
    }

    /// This scenario at another sample time (the sample-time study), its
    /// timing checked again: the error names `timing.duration` or
    /// `timing.ts` and says which sample time asked for it.
    pub fn at_sample_time(&self, ts: f64) -> Result<Self, ScenarioError> {
        let mut variant = self.clone();
        variant.timing.ts = ts;
        let t = &variant.timing;
        limits::check_timing(t.ts, t.duration, t.substeps).map_err(|(key, e)| {
            self.origin.error(
                &format!("timing.{key}"),
                format!(
                    "{} (the sample-time study runs this scenario at ts = {} s)",
                    e.0,
                    shown(ts)
                ),
            )
        })?;
        Ok(variant)
    }

    /// The OFASTSMC parameters of this scenario with `law`, `observer` and
    /// `[timing].ts`.
    pub fn ofastsmc_params(&self, law: ControlLaw, observer: ObserverKind) -> OfastsmcParams<f64> {
        OfastsmcParams {
            ts: self.timing.ts,
            law,
            observer,
            ..self.ofastsmc
        }
    }

    /// The AGITSMC parameters of this scenario with `[timing].ts`.
    pub fn agitsmc_params(&self) -> AgitsmcParams<f64> {
        AgitsmcParams {
            ts: self.timing.ts,
            ..self.agitsmc
        }
    }

    /// The controllers' nominal model.
    pub fn nominal_model(&self) -> A {
        self.controller_model.clone().unwrap_or(self.plant.clone())
    }

    /// The plant side of a run.
    pub fn plant_setup(&self) -> PlantSetup<A, N> {
        PlantSetup {
            model: self.plant.clone(),
            disturbance: Disturbance {
                terms: self.disturbance.clone(),
            },
            faults: self.fault.clone(),
            trajectory: self.trajectory,
            initial: JointState {
                q: SVector::from(self.initial.q),
                dq: SVector::from(self.initial.dq),
            },
            timing: Timing {
                ts: self.timing.ts,
                duration: self.timing.duration,
                substeps: self.timing.substeps,
            },
            noise: self.noise,
            nominal: self.controller_model.clone(),
            friction: self.friction,
            // `validate` refused a payload on an arm without one.
            payload: self
                .payload
                .and_then(|p| Some((p.onset, self.plant.with_payload(p.mass)?))),
            actuator: self.actuator,
            sensor: self.sensor,
        }
    }
}
