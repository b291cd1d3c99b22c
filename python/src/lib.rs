//! `ofastsmc._ofastsmc`: the Python extension module of the `ofastsmc`
//! package (PyO3). It wraps, and never re-implements, the Rust crates:
//! the controllers of `controller-core` as plant-sim's registry
//! ([`plant_sim::RunId`], [`plant_sim::RunController`]) builds them, and
//! plant-sim's scenario loading, closed loop and metrics.
//!
//! - The [`controller`] module: `Controller` (keyword parameters, `step`,
//!   `reset`, `set_params`) and its `StepOutput`.
//! - The [`config`] module: keyword parameters into a controller's
//!   configuration.
//! - The [`simulate`] module: `simulate` (the whole closed loop in Rust, GIL
//!   released) and `Scenario` (reference, disturbance and faults for the
//!   caller's own simulator).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod config;
mod controller;
mod simulate;

/// The controller's scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    /// `f32`, as on a microcontroller's FPU.
    F32,
    /// `f64`.
    F64,
}

impl Scalar {
    /// Parses `"f32"` or `"f64"`.
    pub fn parse(s: &str) -> PyResult<Scalar> {
        match s {
            "f32" => Ok(Scalar::F32),
            "f64" => Ok(Scalar::F64),
            other => Err(PyValueError::new_err(format!(
                "scalar = {other:?} is not allowed: must be \"f32\" or \"f64\""
            ))),
        }
    }

    /// `"f32"` or `"f64"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Scalar::F32 => "f32",
            Scalar::F64 => "f64",
        }
    }
}

#[pymodule]
fn _ofastsmc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::StepOutput>()?;
    m.add_class::<simulate::Scenario>()?;
    m.add_class::<simulate::FaultModel>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(controller::controllers, m)?)?;
    m.add(
        "NONFINITE_INPUT",
        controller_core::Status::NONFINITE_INPUT.bits(),
    )?;
    m.add(
        "NONFINITE_OUTPUT",
        controller_core::Status::NONFINITE_OUTPUT.bits(),
    )?;
    m.add("SATURATED", controller_core::Status::SATURATED.bits())?;
    m.add("GAIN_LIMIT", controller_core::Status::GAIN_LIMIT.bits())?;
    Ok(())
}
