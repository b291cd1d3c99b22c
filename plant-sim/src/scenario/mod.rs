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
//! Every error names the key and its own line, also those found later: a
//! [`Scenario`] keeps the line of each key ([`Origin`]), so that building
//! a controller ([`Scenario::controller`]) maps a parameter error back to
//! the key(s) and line(s), with the scalar type when the value does not
//! survive the conversion to it.

mod document;
mod run;

use std::fmt;
use std::path::Path;

use controller_core::{
    AgitsmcParams, BoundarySmcParams, ComputedTorqueParams, ControlLaw, Manipulator, ObserverKind,
    OfastsmcParams, ParamError, PidParams, Planar2Dof, SuperTwistingParams,
};
use nalgebra::Vector2;
use serde::Deserialize;

pub use controller_core::RunId;
pub use document::{Document, KeyLines};
pub use run::{check_distinct, parse_run_ids, section, RunController};

use crate::limits::{self, shown};
use run::strip_field;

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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSection {
    /// Joint positions (rad).
    pub q: [f64; 2],
    /// Joint velocities (rad/s).
    pub dq: [f64; 2],
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Short name, used in reports.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Timing of the sampled loop.
    pub timing: TimingSection,
    /// Initial state.
    pub initial: InitialSection,
    /// The plant's true arm.
    pub plant: Planar2Dof<f64>,
    /// The controllers' nominal model; the plant's when absent.
    pub controller_model: Option<Planar2Dof<f64>>,
    /// Reference trajectory.
    pub trajectory: Trajectory,
    /// Disturbance terms (`[[disturbance]]`).
    pub disturbance: Vec<DisturbanceTerm>,
    /// Actuator faults (`[[fault]]`).
    pub fault: Vec<ActuatorFault>,
    /// OFASTSMC parameters (`ts`, `law`, `observer` excluded).
    pub ofastsmc: OfastsmcParams<f64>,
    /// AGITSMC parameters (`ts` excluded).
    pub agitsmc: AgitsmcParams<f64>,
    /// Measurement noise (`[noise]`); none when absent.
    pub noise: Option<MeasurementNoise>,
    /// PID with gravity compensation (`ts` excluded).
    pub pid: PidParams<f64>,
    /// Computed-torque control (`ts` excluded).
    pub computed_torque: ComputedTorqueParams<f64>,
    /// Boundary-layer SMC (`ts` excluded).
    pub smc: BoundarySmcParams<f64>,
    /// Super-twisting algorithm (`ts` excluded).
    pub sta: SuperTwistingParams<f64>,
    /// Coulomb friction in the plant (`[friction]`); none when absent.
    pub friction: Option<CoulombFriction>,
    /// Payload step on link 2 (`[payload]`); none when absent.
    pub payload: Option<Payload>,
    /// Actuator saturation (`[actuator]`); none when absent.
    pub actuator: Option<ActuatorSaturation>,
    /// Encoder quantisation and measurement delay (`[sensor]`); none when absent.
    pub sensor: Option<SensorModel>,
    /// What the controllers are told about their hardware (`[board]`).
    pub board: BoardSection,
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

/// A scenario that could not be loaded: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file, when loaded from one.
    pub file: Option<String>,
    /// 1-based line of the offending key, when known.
    pub line: Option<usize>,
    /// Dotted key, e.g. `ofastsmc.rho` or `fault[0].factor`, when known.
    pub key: Option<String>,
    /// What is wrong, with the allowed range.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{file}:{line}: ")?,
            (Some(file), None) => write!(f, "{file}: ")?,
            (None, Some(line)) => write!(f, "line {line}: ")?,
            (None, None) => {}
        }
        match &self.key {
            // "key `a.b` = 2 is not allowed: ..." reads as one sentence.
            Some(key) if self.message.starts_with('=') => write!(f, "key `{key}` {}", self.message),
            Some(key) => write!(f, "key `{key}`: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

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

/// Where a scenario came from: its file and the line of each of its keys,
/// so that an error found after parsing (building a controller, a limit
/// of a command) still names the line. It is not part of the scenario's
/// value: two scenarios that differ only in their origin are equal.
#[derive(Debug, Clone, Default)]
pub struct Origin {
    /// The file, when loaded from one.
    pub file: Option<String>,
    /// The line of every key present in the file.
    pub lines: KeyLines,
}

impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Origin {
    /// The line of the dotted `key`, or of the nearest enclosing key the
    /// file has (a section header when the key itself is a default).
    pub fn line(&self, key: &str) -> Option<usize> {
        let mut k = key;
        loop {
            if let Some(&line) = self.lines.get(k) {
                return Some(line);
            }
            k = &k[..k.rfind(['.', '['])?];
        }
    }

    /// An error at the dotted `key`, with its file and line.
    pub fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            line: self.line(key),
            key: Some(key.to_string()),
            message: message.into(),
        }
    }

    /// `` `key` = value (line N)``, to cite a second key in a message.
    pub fn cite(&self, key: &str, value: f64) -> String {
        match self.lines.get(key) {
            Some(line) => format!("`{key}` = {} (line {line})", shown(value)),
            None => format!("`{key}` = {} (the default)", shown(value)),
        }
    }
}

/// The number of joints of the scenario's arm: every per-joint array has
/// this many elements.
const JOINTS: usize = crate::log::JOINTS;

impl Scenario {
    /// Reads and validates a scenario file: a regular file of at most
    /// [`limits::MAX_SCENARIO_BYTES`].
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = limits::read_bounded(path, limits::MAX_SCENARIO_BYTES).map_err(|message| {
            ScenarioError {
                file: Some(file.clone()),
                line: None,
                key: None,
                message,
            }
        })?;
        let mut sc = Scenario::parse(&text).map_err(|e| ScenarioError {
            file: Some(file.clone()),
            ..e
        })?;
        sc.origin.file = Some(file);
        Ok(sc)
    }

    /// Parses and validates scenario text.
    pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        if text.len() as u64 > limits::MAX_SCENARIO_BYTES {
            return Err(ScenarioError {
                file: None,
                line: None,
                key: None,
                message: format!(
                    "the text has {} bytes: more than the limit of {}",
                    text.len(),
                    limits::MAX_SCENARIO_BYTES
                ),
            });
        }
        let doc = Document::parse(text)?;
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
        doc.check_arrays(JOINTS, "one per joint")?;
        let mut sc: Scenario = doc.deserialize()?;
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
            d.validate()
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
    pub fn at_sample_time(&self, ts: f64) -> Result<Scenario, ScenarioError> {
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
    pub fn nominal_model(&self) -> Planar2Dof<f64> {
        self.controller_model.unwrap_or(self.plant)
    }

    /// The plant side of a run.
    pub fn plant_setup(&self) -> PlantSetup<Planar2Dof<f64>> {
        PlantSetup {
            model: self.plant,
            disturbance: Disturbance {
                terms: self.disturbance.clone(),
            },
            faults: self.fault.clone(),
            trajectory: self.trajectory,
            initial: JointState {
                q: Vector2::from(self.initial.q),
                dq: Vector2::from(self.initial.dq),
            },
            timing: Timing {
                ts: self.timing.ts,
                duration: self.timing.duration,
                substeps: self.timing.substeps,
            },
            noise: self.noise,
            nominal: self.controller_model,
            friction: self.friction,
            payload: self.payload.map(|p| {
                (
                    p.onset,
                    Planar2Dof {
                        m2: self.plant.m2 + p.mass,
                        ..self.plant
                    },
                )
            }),
            actuator: self.actuator,
            sensor: self.sensor,
        }
    }
}
