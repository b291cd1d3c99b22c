//! The runs of a scenario ([`RunId`]) and their controllers
//! ([`RunController`]), built with every parameter error mapped back to
//! the scenario's key and line.

use std::fmt;

use controller_core::{
    Agitsmc, BoundarySmc, BoundarySmcParams, ComputedTorque, ComputedTorqueParams, ControlLaw,
    Controller, ObserverKind, Ofastsmc, ParamError, Pid, PidParams, Planar2Dof, Real, StepInput,
    StepOutput, SuperTwisting, SuperTwistingParams, Telemetry,
};

use super::{Scenario, ScenarioError};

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

impl RunId {
    /// A comma-separated list of run ids (`--controllers`): at least one,
    /// each known, none twice.
    pub fn parse_list(s: &str) -> Result<Vec<RunId>, String> {
        let mut ids: Vec<RunId> = Vec::new();
        for part in s.split(',') {
            let id: RunId = part.trim().parse()?;
            if ids.contains(&id) {
                return Err(format!(
                    "controller `{id}` is given twice: each run id may appear once"
                ));
            }
            ids.push(id);
        }
        Ok(ids)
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

/// The message of a [`ParamError`] without its leading "`field` " (the
/// scenario error names the key itself).
pub(super) fn strip_field(e: &ParamError) -> String {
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
    fn telemetry(&self) -> Telemetry {
        dispatch!(self, c => c.telemetry())
    }
}

/// The range of a scalar type's parameters: its smallest positive normal
/// and its largest finite value, and its name.
fn scalar_range<T: Real>() -> (&'static str, f64, f64) {
    (T::NAME, T::SMALLEST, T::LARGEST)
}

/// A limit of `T` as `T` prints it (`1.1754944e-38`, not its f64 digits).
fn shown_in<T: Real>(x: f64) -> String {
    if scalar_range::<T>().0 == "f32" {
        format!("{:e}", x as f32)
    } else {
        format!("{x:e}")
    }
}

/// `true` if a parameter message's bound involves the sample time (`ts`
/// or `Ts` as a word).
fn mentions_ts(message: &str) -> bool {
    message
        .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .any(|w| w == "ts" || w == "Ts")
}

impl RunId {
    /// The scenario section of this run's parameters.
    pub fn section(self) -> &'static str {
        match self {
            RunId::Agitsmc => "agitsmc",
            RunId::Pid => "pid",
            RunId::ComputedTorque => "computed_torque",
            RunId::Smc => "smc",
            RunId::Sta => "sta",
            _ => "ofastsmc",
        }
    }
}

impl Scenario {
    /// Builds the controller of run `id` in scalar type `T`, with this
    /// scenario's parameters and nominal model. An error names the
    /// scenario key(s) and line(s) that cause it: the parameter, the
    /// sample time `timing.ts` when the bound involves it, the nominal
    /// model's section for a model field, and the scalar type when the
    /// value does not survive the conversion to it (`eps = 1e-50`
    /// underflows to 0 in f32).
    pub fn controller<T: Real>(&self, id: RunId) -> Result<RunController<T>, ScenarioError> {
        self.check_scalar::<T>(id)?;
        self.build::<T>(id)
            .map_err(|e| self.param_error::<T>(id, e))
    }

    /// The scenario key of a controller's parameter field.
    fn param_key(&self, id: RunId, field: &str) -> String {
        if field == "ts" {
            return "timing.ts".into();
        }
        if let Some(f) = field.strip_prefix("board.") {
            return format!("board.{}", f.split('[').next().unwrap_or(f));
        }
        match field.strip_prefix("model.") {
            Some(f) => {
                let f = f.split('[').next().unwrap_or(f);
                let section = if self.controller_model.is_some() {
                    "controller_model"
                } else {
                    "plant"
                };
                format!("{section}.{f}")
            }
            None => format!("{}.{field}", id.section()),
        }
    }

    fn param_error<T: Real>(&self, id: RunId, e: ParamError) -> ScenarioError {
        let key = self.param_key(id, e.field());
        let mut message = strip_field(&e);
        let via_ts = key != "timing.ts" && mentions_ts(&message);
        if via_ts {
            message.push_str(&format!(
                "; the bound depends on the sample time {}",
                self.origin.cite("timing.ts", self.timing.ts)
            ));
        }
        if message
            .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .any(|w| w == "mu")
        {
            let section = if self.controller_model.is_some() {
                "controller_model"
            } else {
                "plant"
            };
            message.push_str(&format!(
                "; `mu` is the inertia lower bound of the nominal model `[{section}]`"
            ));
        }
        let (scalar, _, _) = scalar_range::<T>();
        message.push_str(&format!(" (building `{id}` in {scalar})"));
        let mut error = self.origin.error(&key, message);
        if error.line.is_none() && via_ts {
            // The parameter is a default: the sample time's line is the place.
            error.line = self.origin.line("timing.ts");
        }
        error
    }

    /// Checks that every parameter of `id` and of the nominal model keeps
    /// its meaning in `T`: no finite value overflows, no non-zero value
    /// underflows to zero or to a subnormal.
    fn check_scalar<T: Real>(&self, id: RunId) -> Result<(), ScenarioError> {
        let (scalar, min, max) = scalar_range::<T>();
        if scalar == "f64" {
            return Ok(());
        }
        let params = match id.ofastsmc_variant() {
            Some((law, observer)) => toml::Value::try_from(self.ofastsmc_params(law, observer)),
            None => match id {
                RunId::Agitsmc => toml::Value::try_from(self.agitsmc_params()),
                RunId::Pid => toml::Value::try_from(self.pid),
                RunId::ComputedTorque => toml::Value::try_from(self.computed_torque),
                RunId::Smc => toml::Value::try_from(self.smc),
                _ => toml::Value::try_from(self.sta),
            },
        };
        let model = toml::Value::try_from(self.nominal_model());
        let mut values = Vec::new();
        for (prefix, v) in [("", params), ("model.", model)] {
            // The parameter types are plain structs of numbers: they always
            // serialise; a failure would only skip this check.
            let Ok(toml::Value::Table(t)) = v else {
                continue;
            };
            for (k, v) in t {
                let field = format!("{prefix}{k}");
                match v {
                    toml::Value::Float(x) => values.push((field, x)),
                    toml::Value::Array(a) => values.extend(
                        a.iter()
                            .filter_map(|x| x.as_float())
                            .map(|x| (field.clone(), x)),
                    ),
                    _ => {}
                }
            }
        }
        for (field, x) in values {
            let key = self.param_key(id, &field);
            let value = crate::limits::shown(x);
            if x.is_finite() && x.abs() > max {
                return Err(self.origin.error(
                    &key,
                    format!(
                        "= {value} overflows {scalar}; largest allowed {} (for `{id}` in {scalar})",
                        shown_in::<T>(max)
                    ),
                ));
            }
            if x != 0.0 && x.abs() < min {
                let becomes = if T::c(x).to_f64() == 0.0 {
                    "underflows to 0"
                } else {
                    "is subnormal"
                };
                return Err(self.origin.error(
                    &key,
                    format!(
                        "= {value} {becomes} in {scalar}; smallest allowed {} (for `{id}` in {scalar})",
                        shown_in::<T>(min)
                    ),
                ));
            }
        }
        Ok(())
    }

    fn build<T: Real>(&self, id: RunId) -> Result<RunController<T>, ParamError> {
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
