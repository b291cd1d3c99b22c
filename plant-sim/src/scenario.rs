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

use std::fmt;
use std::ops::Range;
use std::path::Path;

use controller_core::{
    Agitsmc, AgitsmcParams, BoundarySmc, BoundarySmcParams, ComputedTorque, ComputedTorqueParams,
    ControlLaw, Controller, Manipulator, ObserverKind, Ofastsmc, OfastsmcParams, ParamError, Pid,
    PidParams, Planar2Dof, Real, StepInput, StepOutput, SuperTwisting, SuperTwistingParams,
};
use nalgebra::Vector2;
use serde::Deserialize;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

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

/// The runs a scenario can be simulated with, by their report ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RunId {
    /// OFASTSMC, printed law (9), paper observer (7).
    OfastsmcPaper,
    /// OFASTSMC, corrected equivalent control, paper observer (7).
    OfastsmcCorrected,
    /// OFASTSMC, printed law (9), with the finite-time ESO instead of (7).
    OfastsmcEso,
    /// OFASTSMC designed for the sampled loop, with the ESO.
    OfastsmcDigital,
    /// AGITSMC (reconstruction).
    Agitsmc,
    /// PID with gravity compensation (baseline).
    Pid,
    /// Computed-torque control (baseline).
    ComputedTorque,
    /// Classic boundary-layer sliding mode control (baseline).
    Smc,
    /// Super-twisting algorithm (baseline).
    Sta,
}

impl RunId {
    /// Every run id, in report order.
    pub const ALL: [RunId; 9] = [
        RunId::OfastsmcPaper,
        RunId::OfastsmcCorrected,
        RunId::OfastsmcEso,
        RunId::OfastsmcDigital,
        RunId::Agitsmc,
        RunId::Pid,
        RunId::ComputedTorque,
        RunId::Smc,
        RunId::Sta,
    ];

    /// The textbook baselines (not of the paper).
    pub const BASELINES: [RunId; 4] = [RunId::Pid, RunId::ComputedTorque, RunId::Smc, RunId::Sta];

    /// The id as written on the command line and in file names.
    pub fn as_str(self) -> &'static str {
        match self {
            RunId::OfastsmcPaper => "ofastsmc-paper",
            RunId::OfastsmcCorrected => "ofastsmc-corrected",
            RunId::OfastsmcEso => "ofastsmc-eso",
            RunId::OfastsmcDigital => "ofastsmc-digital",
            RunId::Agitsmc => "agitsmc",
            RunId::Pid => "pid",
            RunId::ComputedTorque => "computed-torque",
            RunId::Smc => "smc",
            RunId::Sta => "sta",
        }
    }

    /// The OFASTSMC law and observer of this run (`None` for the others).
    pub fn ofastsmc_variant(self) -> Option<(ControlLaw, ObserverKind)> {
        match self {
            RunId::OfastsmcPaper => Some((ControlLaw::Paper, ObserverKind::Paper)),
            RunId::OfastsmcCorrected => Some((ControlLaw::Corrected, ObserverKind::Paper)),
            RunId::OfastsmcEso => Some((ControlLaw::Paper, ObserverKind::Eso)),
            RunId::OfastsmcDigital => Some((ControlLaw::Digital, ObserverKind::Eso)),
            _ => None,
        }
    }

    /// `true` for the OFASTSMC variants.
    pub fn is_ofastsmc(self) -> bool {
        self.ofastsmc_variant().is_some()
    }

    /// `true` when the controller reports a disturbance estimate: the
    /// OFASTSMC variants, and the STA (its integral term, `-H z`).
    pub fn has_observer(self) -> bool {
        self.is_ofastsmc() || self == RunId::Sta
    }

    /// The band of `t_reach` for this run: the boundary layer `phi` of the
    /// sliding mode controllers; for PID, CTC and STA (which have none), the
    /// OFASTSMC `phi` of the scenario, so that `t_reach` compares alike.
    pub fn phi(self, sc: &Scenario) -> f64 {
        match self {
            RunId::Agitsmc => sc.agitsmc.phi,
            RunId::Smc => sc.smc.phi,
            _ => sc.ofastsmc.phi,
        }
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for RunId {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        RunId::ALL
            .into_iter()
            .find(|id| id.as_str() == s)
            .ok_or_else(|| {
                let known: Vec<_> = RunId::ALL.iter().map(|id| id.as_str()).collect();
                format!("unknown controller `{s}`; known: {}", known.join(", "))
            })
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

/// One step of a path into the TOML document.
enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

/// The span of the value at `path`, if the document has it.
fn span_of(root: &Spanned<DeTable<'_>>, path: &[Seg<'_>]) -> Option<Range<usize>> {
    let mut span = root.span();
    let mut table = Some(root.get_ref());
    let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
    for seg in path {
        let value = match seg {
            Seg::Key(k) => table?.get(*k)?,
            Seg::Index(i) => array?.get(*i)?,
        };
        span = value.span();
        table = None;
        array = None;
        match value.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(a.as_ref()),
            _ => {}
        }
    }
    Some(span)
}

/// The dotted key of the innermost value whose span contains byte `offset`.
///
/// Every child is searched, since a table opened by a `[header]` has a span
/// that covers the header only, not its keys.
fn key_at(table: &DeTable<'_>, offset: usize) -> Option<String> {
    fn search(value: &Spanned<DeValue<'_>>, offset: usize, path: String) -> Option<String> {
        let inner = match value.get_ref() {
            DeValue::Table(t) => t
                .iter()
                .find_map(|(k, v)| search(v, offset, format!("{path}.{}", k.get_ref()))),
            DeValue::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, v)| search(v, offset, format!("{path}[{i}]"))),
            _ => None,
        };
        inner.or_else(|| value.span().contains(&offset).then_some(path))
    }
    table
        .iter()
        .find_map(|(k, v)| search(v, offset, k.get_ref().to_string()))
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: Some(file.clone()),
            line: None,
            key: None,
            message: format!("cannot read: {e}"),
        })?;
        Scenario::parse(&text).map_err(|e| ScenarioError {
            file: Some(file),
            ..e
        })
    }

    /// Parses and validates scenario text.
    pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        let doc = DeTable::parse(text).map_err(|e| ScenarioError {
            file: None,
            line: e.span().map(|s| line_of(text, s.start)),
            key: None,
            message: e.message().to_string(),
        })?;
        let at = |path: &[Seg<'_>], key: String, message: String| ScenarioError {
            file: None,
            line: span_of(&doc, path).map(|s| line_of(text, s.start)),
            key: Some(key),
            message,
        };
        for (section, key) in RESERVED {
            if span_of(&doc, &[Seg::Key(section), Seg::Key(key)]).is_some() {
                let why = if key == "ts" {
                    "the sample time is set once, in `[timing].ts`"
                } else {
                    "the law and observer are chosen by the run id (e.g. `ofastsmc-corrected`)"
                };
                return Err(at(
                    &[Seg::Key(section), Seg::Key(key)],
                    format!("{section}.{key}"),
                    format!("not allowed here: {why}"),
                ));
            }
        }
        let sc: Scenario = toml::from_str(text).map_err(|e| {
            let offset = e.span().map(|s| s.start);
            ScenarioError {
                file: None,
                line: offset.map(|o| line_of(text, o)),
                key: offset.and_then(|o| key_at(doc.get_ref(), o)),
                message: e.message().to_string(),
            }
        })?;
        sc.validate().map_err(|(path, key, message)| {
            let segs: Vec<Seg<'_>> = path
                .iter()
                .map(|p| match p.parse::<usize>() {
                    Ok(i) => Seg::Index(i),
                    Err(_) => Seg::Key(p.as_str()),
                })
                .collect();
            at(&segs, key, message)
        })?;
        Ok(sc)
    }

    /// Checks every value; on error returns the key path (segments, for
    /// locating the line), the dotted key, and the message.
    fn validate(&self) -> Result<(), (Vec<String>, String, String)> {
        let err = |path: &[&str], message: String| {
            let key = path.iter().enumerate().fold(String::new(), |acc, (i, p)| {
                if p.parse::<usize>().is_ok() {
                    format!("{acc}[{p}]")
                } else if i == 0 {
                    p.to_string()
                } else {
                    format!("{acc}.{p}")
                }
            });
            (path.iter().map(|s| s.to_string()).collect(), key, message)
        };
        let t = &self.timing;
        if !(t.ts.is_finite() && t.ts > 0.0) {
            return Err(err(
                &["timing", "ts"],
                format!("= {} is not allowed: must be in (0, inf)", t.ts),
            ));
        }
        if !(t.duration.is_finite() && t.duration > 0.0) {
            return Err(err(
                &["timing", "duration"],
                format!("= {} is not allowed: must be in (0, inf)", t.duration),
            ));
        }
        let n = (t.duration / t.ts).round();
        if (n * t.ts - t.duration).abs() > 1e-9 * t.duration {
            return Err(err(
                &["timing", "duration"],
                format!(
                    "= {} is not a whole number of samples of ts = {}",
                    t.duration, t.ts
                ),
            ));
        }
        if t.substeps == 0 {
            return Err(err(
                &["timing", "substeps"],
                "= 0 is not allowed: must be in [1, 2^32)".into(),
            ));
        }
        for (name, v) in [("q", &self.initial.q), ("dq", &self.initial.dq)] {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(err(&["initial", name], "must be finite".into()));
            }
        }
        let model_err = |section: &str, e: ParamError| {
            let field = e.field().trim_start_matches("model.");
            let field = field.split('[').next().unwrap_or(field);
            err(&[section, field], strip_field(&e))
        };
        self.plant.validate().map_err(|e| model_err("plant", e))?;
        if let Some(m) = &self.controller_model {
            m.validate().map_err(|e| model_err("controller_model", e))?;
        }
        for (i, d) in self.disturbance.iter().enumerate() {
            d.validate()
                .map_err(|(key, m)| err(&["disturbance", &i.to_string(), key], m))?;
        }
        if let Some(n) = &self.noise {
            n.validate().map_err(|(key, m)| err(&["noise", key], m))?;
        }
        for (i, f) in self.fault.iter().enumerate() {
            f.validate()
                .map_err(|(key, m)| err(&["fault", &i.to_string(), key], m))?;
        }
        let o = self.ofastsmc_params(ControlLaw::Paper, ObserverKind::Paper);
        o.validate()
            .map_err(|e| err(&["ofastsmc", e.field()], strip_field(&e)))?;
        let a = self.agitsmc_params();
        a.validate()
            .map_err(|e| err(&["agitsmc", e.field()], strip_field(&e)))?;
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
            r.map_err(|e| err(&[section, e.field()], strip_field(&e)))?;
        }
        self.trajectory
            .validate()
            .map_err(|(key, m)| err(&["trajectory", key], m))?;
        if let Some(f) = &self.friction {
            f.validate()
                .map_err(|(key, m)| err(&["friction", key], m))?;
        }
        if let Some(p) = &self.payload {
            p.validate().map_err(|(key, m)| err(&["payload", key], m))?;
        }
        if let Some(a) = &self.actuator {
            a.validate()
                .map_err(|(key, m)| err(&["actuator", key], m))?;
        }
        if let Some(s) = &self.sensor {
            s.validate().map_err(|(key, m)| err(&["sensor", key], m))?;
        }
        self.board
            .validate()
            .map_err(|(key, m)| err(&["board", key], m))?;
        Ok(())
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

/// The message of a [`ParamError`] without its leading "`field` " (the
/// scenario error names the key itself).
fn strip_field(e: &ParamError) -> String {
    let full = e.to_string();
    let prefix = format!("`{}` ", e.field());
    full.strip_prefix(&prefix).unwrap_or(&full).to_string()
}

/// Any controller a [`RunId`] names, for the 2-DOF arm, by enum dispatch
/// (no allocation, no trait object).
#[derive(Debug, Clone)]
pub enum RunController<T: Real> {
    /// OFASTSMC (either law).
    Ofastsmc(Ofastsmc<T, Planar2Dof<T>, 2>),
    /// AGITSMC (reconstruction).
    Agitsmc(Agitsmc<T, Planar2Dof<T>, 2>),
    /// PID with gravity compensation.
    Pid(Pid<T, Planar2Dof<T>, 2>),
    /// Computed-torque control.
    ComputedTorque(ComputedTorque<T, Planar2Dof<T>, 2>),
    /// Boundary-layer SMC.
    Smc(BoundarySmc<T, Planar2Dof<T>, 2>),
    /// Super-twisting algorithm.
    Sta(SuperTwisting<T, Planar2Dof<T>, 2>),
}

/// Evaluates `$e` with `$c` bound to the controller inside a [`RunController`].
macro_rules! dispatch {
    ($self:expr, $c:ident => $e:expr) => {
        match $self {
            RunController::Ofastsmc($c) => $e,
            RunController::Agitsmc($c) => $e,
            RunController::Pid($c) => $e,
            RunController::ComputedTorque($c) => $e,
            RunController::Smc($c) => $e,
            RunController::Sta($c) => $e,
        }
    };
}

impl<T: Real> Controller<T, 2> for RunController<T> {
    fn step(&mut self, input: &StepInput<T, 2>) -> StepOutput<T, 2> {
        dispatch!(self, c => c.step(input))
    }
    fn reset(&mut self) {
        dispatch!(self, c => c.reset())
    }
    fn sample_time(&self) -> T {
        dispatch!(self, c => c.sample_time())
    }
}

impl Scenario {
    /// Builds the controller of run `id` in scalar type `T`, with this
    /// scenario's parameters and nominal model.
    pub fn controller<T: Real>(&self, id: RunId) -> Result<RunController<T>, ParamError> {
        let model = self.nominal_model().cast::<T>();
        let ts = self.timing.ts;
        if let Some((law, observer)) = id.ofastsmc_variant() {
            return Ok(RunController::Ofastsmc(
                Ofastsmc::new(self.ofastsmc_params(law, observer).cast(), model)?
                    .with_board(self.board.board())?,
            ));
        }
        Ok(match id {
            RunId::Pid => RunController::Pid(Pid::new(PidParams { ts, ..self.pid }.cast(), model)?),
            RunId::ComputedTorque => RunController::ComputedTorque(ComputedTorque::new(
                ComputedTorqueParams {
                    ts,
                    ..self.computed_torque
                }
                .cast(),
                model,
            )?),
            RunId::Smc => RunController::Smc(BoundarySmc::new(
                BoundarySmcParams { ts, ..self.smc }.cast(),
                model,
            )?),
            RunId::Sta => RunController::Sta(SuperTwisting::new(
                SuperTwistingParams { ts, ..self.sta }.cast(),
                model,
            )?),
            _ => RunController::Agitsmc(Agitsmc::new(self.agitsmc_params().cast(), model)?),
        })
    }
}
