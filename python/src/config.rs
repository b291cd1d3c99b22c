//! A controller's configuration from Python keyword parameters.
//!
//! The configuration is a [`Scenario`] whose controller section, sample
//! time (`[timing].ts`) and nominal model (`[controller_model]`) hold the
//! parameters, so that [`Scenario::controller`] (the registry) builds the
//! controller exactly as `cargo xtask sil` does. Keywords are merged into
//! the section through serde (pythonize): unknown names and wrong types
//! are the section's own deserialisation errors (`TypeError`), values out
//! of range are the constructor's [`controller_core::ParamError`]
//! (`ValueError`, naming the field and its range).

use controller_core::Kind;
use plant_sim::{RunId, Scenario};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use pythonize::{depythonize, pythonize};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Python spells the keyword `lambda` as `lambda_` (a reserved word).
fn field_name(key: &str) -> &str {
    key.strip_suffix('_').unwrap_or(key)
}

/// `value` with the entries of `updates` written over its fields.
fn merged<'py, P: Serialize + DeserializeOwned>(
    py: Python<'py>,
    value: &P,
    updates: &[(String, Bound<'py, PyAny>)],
    what: &str,
) -> PyResult<P> {
    let dict = pythonize(py, value).map_err(|e| PyTypeError::new_err(e.to_string()))?;
    let dict = dict.cast_into::<PyDict>()?;
    for (k, v) in updates {
        dict.set_item(k, v)?;
    }
    depythonize(dict.as_any()).map_err(|e| PyTypeError::new_err(format!("{what}: {e}")))
}

/// The keyword `ts` and `model`, and those of the controller's section.
pub struct Keywords<'py> {
    /// `ts`, when given.
    pub ts: Option<f64>,
    /// `model`, when given (a dict of `Planar2Dof` fields).
    pub model: Option<Bound<'py, PyAny>>,
    /// Everything else, by field name.
    pub section: Vec<(String, Bound<'py, PyAny>)>,
}

impl<'py> Keywords<'py> {
    /// Splits the keyword arguments; `law` and `observer` are refused (the
    /// run id chooses them).
    pub fn split(kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let mut out = Keywords {
            ts: None,
            model: None,
            section: Vec::new(),
        };
        for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
            let key = k.cast::<PyString>()?.to_cow()?.into_owned();
            match field_name(&key) {
                "ts" => {
                    out.ts = Some(v.extract::<f64>().map_err(|_| {
                        PyTypeError::new_err("`ts` must be a number (the sample time, s)")
                    })?)
                }
                "model" => out.model = (!v.is_none()).then_some(v),
                f @ ("law" | "observer") => {
                    return Err(PyTypeError::new_err(format!(
                        "`{f}` is chosen by the controller id (e.g. \"ofastsmc-corrected\"), not a keyword"
                    )))
                }
                f => out.section.push((f.to_string(), v)),
            }
        }
        Ok(out)
    }
}

/// `base` with the keywords applied to the section of `id`.
pub fn apply(py: Python<'_>, base: &Scenario, id: RunId, kw: &Keywords<'_>) -> PyResult<Scenario> {
    let mut sc = base.clone();
    if let Some(ts) = kw.ts {
        sc.timing.ts = ts;
    }
    if let Some(model) = &kw.model {
        let fields: Vec<(String, Bound<'_, PyAny>)> = model
            .cast::<PyDict>()
            .map_err(|_| PyTypeError::new_err("`model` must be a dict of the arm's parameters"))?
            .iter()
            .map(|(k, v)| Ok((k.extract::<String>()?, v)))
            .collect::<PyResult<_>>()?;
        sc.controller_model = Some(merged(py, &sc.nominal_model(), &fields, "model")?);
    }
    let s = &kw.section;
    if id.is_ofastsmc() {
        sc.ofastsmc = merged(py, &sc.ofastsmc, s, id.as_str())?;
    } else {
        match id.kind() {
            Kind::Pid => sc.pid = merged(py, &sc.pid, s, "pid")?,
            Kind::ComputedTorque => {
                sc.computed_torque = merged(py, &sc.computed_torque, s, "computed-torque")?
            }
            Kind::Smc => sc.smc = merged(py, &sc.smc, s, "smc")?,
            Kind::Sta => sc.sta = merged(py, &sc.sta, s, "sta")?,
            _ => sc.agitsmc = merged(py, &sc.agitsmc, s, "agitsmc")?,
        }
    }
    Ok(sc)
}

/// The parameters of `id` in `sc` as a dict: the section's fields (with the
/// run's law and observer for OFASTSMC), `ts` and `model`.
pub fn params<'py>(py: Python<'py>, sc: &Scenario, id: RunId) -> PyResult<Bound<'py, PyDict>> {
    let ser = |e: pythonize::PythonizeError| PyValueError::new_err(e.to_string());
    let section = if let Some((law, observer)) = id.ofastsmc_variant() {
        pythonize(py, &sc.ofastsmc_params(law, observer))
    } else {
        let ts = sc.timing.ts;
        match id.kind() {
            Kind::Pid => pythonize(py, &controller_core::PidParams { ts, ..sc.pid }),
            Kind::ComputedTorque => pythonize(
                py,
                &controller_core::ComputedTorqueParams {
                    ts,
                    ..sc.computed_torque
                },
            ),
            Kind::Smc => pythonize(py, &controller_core::BoundarySmcParams { ts, ..sc.smc }),
            Kind::Sta => pythonize(py, &controller_core::SuperTwistingParams { ts, ..sc.sta }),
            _ => pythonize(py, &sc.agitsmc_params()),
        }
    }
    .map_err(ser)?;
    let dict = section.cast_into::<PyDict>()?;
    dict.set_item("model", pythonize(py, &sc.nominal_model()).map_err(ser)?)?;
    Ok(dict)
}
