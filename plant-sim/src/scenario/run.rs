//! The controllers of a scenario's runs ([`RunController`], one per
//! [`RunId`] of `controller_core`'s registry), built with every parameter
//! error mapped back to the scenario's key and line.

use controller_core::{
    Agitsmc, BoundarySmc, BoundarySmcParams, ComputedTorque, ComputedTorqueParams, Controller,
    Kind, Ofastsmc, ParamError, Pid, PidParams, Planar2Dof, Real, Registry, RunId, StepInput,
    StepOutput, SuperTwisting, SuperTwistingParams, Telemetry,
};

use super::{Scenario, ScenarioError};
use crate::arm::ArmModel;

/// A comma-separated list of run ids of `registry` (`--controllers`): at
/// least one, each known, none twice.
pub fn parse_run_ids(registry: Registry, s: &str) -> Result<Vec<RunId>, String> {
    let ids = s
        .split(',')
        .map(|part| registry.find(part.trim()).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    check_distinct(&ids)
}

/// `ids` if there is at least one and none twice.
pub fn check_distinct(ids: &[RunId]) -> Result<Vec<RunId>, String> {
    if ids.is_empty() {
        return Err("no controller given: at least one run id is needed".into());
    }
    for (i, id) in ids.iter().enumerate() {
        if ids[..i].contains(id) {
            return Err(format!(
                "controller `{id}` is given twice: each run id may appear once"
            ));
        }
    }
    Ok(ids.to_vec())
}

impl<const N: usize, A> Scenario<N, A> {
    /// The band of `t_reach` for run `id`: the boundary layer `phi` of the
    /// sliding mode controllers; for PID, CTC and STA (which have none), the
    /// OFASTSMC `phi` of the scenario, so that `t_reach` compares alike.
    pub fn phi(&self, id: RunId) -> f64 {
        match id.kind() {
            Kind::Agitsmc => self.agitsmc.phi,
            Kind::Smc => self.smc.phi,
            _ => self.ofastsmc.phi,
        }
    }
}

/// The scenario section of a run's parameters.
pub fn section(id: RunId) -> &'static str {
    match id.kind() {
        Kind::Ofastsmc { .. } => "ofastsmc",
        Kind::Agitsmc => "agitsmc",
        Kind::Pid => "pid",
        Kind::ComputedTorque => "computed_torque",
        Kind::Smc => "smc",
        Kind::Sta => "sta",
    }
}

/// The message of a [`ParamError`] without its leading "`field` " (the
/// scenario error names the key itself).
pub(super) fn strip_field(e: &ParamError) -> String {
    let full = e.to_string();
    let prefix = format!("`{}` ", e.field());
    full.strip_prefix(&prefix).unwrap_or(&full).to_string()
}

/// Any controller a [`RunId`] names, for the arm `A` of `N` joints (by
/// default the 2-link arm) with its nominal model in `T`, by enum
/// dispatch (no allocation, no trait object).
#[derive(Debug, Clone)]
pub enum RunController<T: Real, const N: usize = 2, A: ArmModel<N> = Planar2Dof<f64>> {
    /// OFASTSMC (either law).
    Ofastsmc(Ofastsmc<T, A::In<T>, N>),
    /// AGITSMC (reconstruction).
    Agitsmc(Agitsmc<T, A::In<T>, N>),
    /// PID with gravity compensation.
    Pid(Pid<T, A::In<T>, N>),
    /// Computed-torque control.
    ComputedTorque(ComputedTorque<T, A::In<T>, N>),
    /// Boundary-layer SMC.
    Smc(BoundarySmc<T, A::In<T>, N>),
    /// Super-twisting algorithm.
    Sta(SuperTwisting<T, A::In<T>, N>),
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

impl<T: Real, const N: usize, A: ArmModel<N>> Controller<T, N> for RunController<T, N, A> {
    fn step(&mut self, input: &StepInput<T, N>) -> StepOutput<T, N> {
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

impl<const N: usize, A: ArmModel<N>> Scenario<N, A> {
    /// Builds the controller of run `id` in scalar type `T`, with this
    /// scenario's parameters and nominal model. An error names the
    /// scenario key(s) and line(s) that cause it: the parameter, the
    /// sample time `timing.ts` when the bound involves it, the nominal
    /// model's section for a model field, and the scalar type when the
    /// value does not survive the conversion to it (`eps = 1e-50`
    /// underflows to 0 in f32).
    pub fn controller<T: Real>(&self, id: RunId) -> Result<RunController<T, N, A>, ScenarioError> {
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
            None => format!("{}.{field}", section(id)),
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
        let params = match id.kind() {
            Kind::Ofastsmc { law, observer } => {
                toml::Value::try_from(self.ofastsmc_params(law, observer))
            }
            Kind::Agitsmc => toml::Value::try_from(self.agitsmc_params()),
            Kind::Pid => toml::Value::try_from(self.pid),
            Kind::ComputedTorque => toml::Value::try_from(self.computed_torque),
            Kind::Smc => toml::Value::try_from(self.smc),
            Kind::Sta => toml::Value::try_from(self.sta),
        };
        let model = self.nominal_model().parameters().ok_or(());
        let params = params.map_err(|_| ());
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

    fn build<T: Real>(&self, id: RunId) -> Result<RunController<T, N, A>, ParamError> {
        let model = self.nominal_model().cast::<T>();
        let ts = self.timing.ts;
        let board = self.board.board();
        Ok(match id.kind() {
            Kind::Ofastsmc { law, observer } => RunController::Ofastsmc(
                Ofastsmc::new(self.ofastsmc_params(law, observer).cast(), model)?
                    .with_board(board)?,
            ),
            Kind::Agitsmc => RunController::Agitsmc(
                Agitsmc::new(self.agitsmc_params().cast(), model)?.with_board(board)?,
            ),
            Kind::Pid => RunController::Pid(
                Pid::new(PidParams { ts, ..self.pid }.cast(), model)?.with_board(board)?,
            ),
            Kind::ComputedTorque => RunController::ComputedTorque(
                ComputedTorque::new(
                    ComputedTorqueParams {
                        ts,
                        ..self.computed_torque
                    }
                    .cast(),
                    model,
                )?
                .with_board(board)?,
            ),
            Kind::Smc => RunController::Smc(
                BoundarySmc::new(BoundarySmcParams { ts, ..self.smc }.cast(), model)?
                    .with_board(board)?,
            ),
            Kind::Sta => RunController::Sta(
                SuperTwisting::new(SuperTwistingParams { ts, ..self.sta }.cast(), model)?
                    .with_board(board)?,
            ),
        })
    }
}
