//! `Controller`: any controller of the registry, stepped from Python.
//!
//! The step is [`controller_core::Controller::step`] of the
//! [`RunController`] that [`Scenario::controller`] builds, in `f64` or
//! `f32`. In `f32` the inputs are rounded to `f32` exactly as the closed
//! loop rounds its measurements (`plant_sim::run`); the outputs are
//! widened to `f64` (exact).

use controller_core::{Controller as _, StepInput};
use nalgebra::Vector2;
use numpy::{PyArray1, PyArrayMethods};
use plant_sim::{RunController, RunId, Scenario};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::{self, Keywords};
use crate::Scalar;

/// The controller in its scalar type.
// One per `Controller` (already on the heap, as a Python object): boxing
// the larger variant would only add an indirection to every step.
#[allow(clippy::large_enum_variant)]
#[derive(Clone)]
pub enum Inner {
    /// `f32`.
    F32(RunController<f32>),
    /// `f64`.
    F64(RunController<f64>),
}

impl Inner {
    /// Builds the controller of `id` with the parameters of `sc`.
    pub fn build(sc: &Scenario, id: RunId, scalar: Scalar) -> PyResult<Self> {
        let err = |e| param_error(id, e);
        Ok(match scalar {
            Scalar::F32 => Inner::F32(sc.controller::<f32>(id).map_err(err)?),
            Scalar::F64 => Inner::F64(sc.controller::<f64>(id).map_err(err)?),
        })
    }
}

/// A parameter error as a `ValueError` in the words of the keyword
/// arguments: the field is the keyword, the scenario key without its
/// section (`ofastsmc.rho` -> `rho`; the nominal model, `[controller_model]`
/// or `[plant]`, is the `model` keyword: `controller_model.m2` ->
/// `model.m2`), with the range. A scenario read from a file keeps its file,
/// line and whole key.
fn param_error(id: RunId, e: plant_sim::ScenarioError) -> PyErr {
    let from_keywords = e.file.is_none() && e.line.is_none();
    let field = e.key.as_deref().map(|k| match k.split_once('.') {
        Some(("controller_model" | "plant", rest)) => format!("model.{rest}"),
        Some((_, rest)) => rest.to_string(),
        None => k.to_string(),
    });
    let msg = match field {
        Some(field) if from_keywords && e.message.starts_with('=') => {
            format!("`{field}` {}", e.message)
        }
        Some(field) if from_keywords => format!("`{field}`: {}", e.message),
        _ => e.to_string(),
    };
    PyValueError::new_err(format!("{id}: {msg}"))
}

/// Parses a run id, as a `ValueError` listing the known ones.
pub fn run_id(name: &str) -> PyResult<RunId> {
    controller_core::Registry::STANDARD
        .find(name)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A 2-vector argument: a float64 numpy array (fast path) or any sequence
/// of two numbers.
fn vec2(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vector2<f64>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        // SAFETY: the two elements are copied out at once, with the GIL
        // held, and this module never borrows a caller's array mutably, so
        // nothing writes to it meanwhile (numpy's borrow tracking, which
        // guards against such Rust-side aliasing, costs a third of a step).
        return match unsafe { a.as_slice() } {
            Ok(&[x, y]) => Ok(Vector2::new(x, y)),
            Ok(s) => Err(PyValueError::new_err(format!(
                "`{name}` has {} elements: must have 2 (one per joint)",
                s.len()
            ))),
            // Not contiguous (a strided view): element by element.
            Err(_) => {
                let r = a
                    .try_readonly()
                    .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
                let v = r.as_array();
                if v.len() == 2 {
                    Ok(Vector2::new(v[0], v[1]))
                } else {
                    Err(PyValueError::new_err(format!(
                        "`{name}` has {} elements: must have 2 (one per joint)",
                        v.len()
                    )))
                }
            }
        };
    }
    let v: [f64; 2] = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "`{name}` must be a float64 array or a sequence of 2 numbers (one per joint)"
        ))
    })?;
    Ok(Vector2::from(v))
}

/// One of the controllers of the registry, stepped from Python.
///
/// `Controller(controller, *, scalar="f64", ts=..., model=None, **params)`
/// builds the controller named `controller` (a run id: see
/// `ofastsmc.controllers()`) with its Rust defaults (the paper's values,
/// SPEC) overridden by the keyword parameters, which are the fields of its
/// Rust parameter struct (`lambda` is spelled `lambda_`). `model` is a
/// dict of the nominal arm's fields (`m1`, `m2`, `l1`, `l2`, `g`, `fv`).
/// Invalid values raise `ValueError` with the Rust error's text (field and
/// range); unknown keywords and wrong types raise `TypeError`.
#[pyclass(module = "ofastsmc")]
pub struct Controller {
    id: RunId,
    scalar: Scalar,
    config: Scenario,
    inner: Inner,
}

impl Controller {
    /// The run id.
    pub fn id(&self) -> RunId {
        self.id
    }
    /// The scalar type.
    pub fn scalar(&self) -> Scalar {
        self.scalar
    }
    /// The configuration (a scenario holding the parameters).
    pub fn config(&self) -> &Scenario {
        &self.config
    }
    /// A copy of the controller, reset to its initial state.
    pub fn fresh(&self) -> Inner {
        let mut c = self.inner.clone();
        match &mut c {
            Inner::F32(c) => c.reset(),
            Inner::F64(c) => c.reset(),
        }
        c
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (controller, *, scalar = "f64", **params))]
    fn new(
        py: Python<'_>,
        controller: &str,
        scalar: &str,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let id = run_id(controller)?;
        let scalar = Scalar::parse(scalar)?;
        let config = config::apply(py, &Scenario::default(), id, &Keywords::split(params)?)?;
        let inner = Inner::build(&config, id, scalar)?;
        Ok(Self {
            id,
            scalar,
            config,
            inner,
        })
    }

    /// One control step at sample time `t` (s): measured joint positions
    /// `q` and velocities `dq`, reference `qd`, `dqd`, `ddqd` (float64
    /// arrays of 2, or sequences). Returns a `StepOutput`. A non-finite
    /// input gives zero torque and the `NONFINITE_INPUT` flag, with the
    /// state untouched.
    #[pyo3(signature = (t, q, dq, qd, dqd, ddqd))]
    fn step(
        &mut self,
        t: f64,
        q: &Bound<'_, PyAny>,
        dq: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        dqd: &Bound<'_, PyAny>,
        ddqd: &Bound<'_, PyAny>,
    ) -> PyResult<StepOutput> {
        let input = StepInput {
            t,
            q: vec2("q", q)?,
            dq: vec2("dq", dq)?,
            qd: vec2("qd", qd)?,
            dqd: vec2("dqd", dqd)?,
            ddqd: vec2("ddqd", ddqd)?,
            tau_applied: None,
        };
        Ok(StepOutput(match &mut self.inner {
            Inner::F64(c) => c.step(&input),
            Inner::F32(c) => c
                .step(&input.map_scalar(|x| x as f32))
                .map_scalar(f64::from),
        }))
    }

    /// Returns the controller to its initial state (as constructed).
    fn reset(&mut self) {
        match &mut self.inner {
            Inner::F32(c) => c.reset(),
            Inner::F64(c) => c.reset(),
        }
    }

    /// Changes parameters (the same keywords as the constructor).
    ///
    /// The new set is validated whole and the controller rebuilt from it,
    /// so its state starts over as after `reset()`; on an invalid value
    /// the controller is left unchanged and `ValueError` is raised.
    #[pyo3(signature = (**params))]
    fn set_params(&mut self, py: Python<'_>, params: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let config = config::apply(py, &self.config, self.id, &Keywords::split(params)?)?;
        self.inner = Inner::build(&config, self.id, self.scalar)?;
        self.config = config;
        Ok(())
    }

    /// The parameters in use, as a dict (the keywords' names; `ts`,
    /// OFASTSMC's `law` and `observer`, and `model` included).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config::params(py, &self.config, self.id)
    }

    /// The run id, e.g. `"ofastsmc-digital"`.
    #[getter]
    fn name(&self) -> &'static str {
        self.id.as_str()
    }

    /// `"f32"` or `"f64"`.
    #[getter(scalar)]
    fn scalar_name(&self) -> &'static str {
        self.scalar.as_str()
    }

    /// The sample time `Ts` (s) the controller was designed for.
    #[getter]
    fn sample_time(&self) -> f64 {
        match &self.inner {
            Inner::F32(c) => f64::from(c.sample_time()),
            Inner::F64(c) => c.sample_time(),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({:?}, scalar={:?}, ts={})",
            self.id.as_str(),
            self.scalar.as_str(),
            self.config.timing.ts
        )
    }
}

/// The result of one step; each attribute is a new float64 array of 2
/// (one per joint) unless said otherwise. Fields a controller does not
/// have are zero.
#[pyclass(module = "ofastsmc", frozen)]
pub struct StepOutput(controller_core::StepOutput<f64, 2>);

fn arr<'py>(py: Python<'py>, v: &Vector2<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

#[pymethods]
impl StepOutput {
    /// Commanded joint torque `u_k` (N m), after the optional torque limit.
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.torque)
    }
    /// Sliding variable `s`.
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.s)
    }
    /// The adaptive gains used at this step, shape (2, 2): row 0 the first
    /// gain (OFASTSMC `K1`, AGITSMC `K_hat`), row 1 the second (`K2`).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let g = [
            self.0.gain1.x,
            self.0.gain1.y,
            self.0.gain2.x,
            self.0.gain2.y,
        ];
        PyArray1::from_slice(py, &g).reshape([2, 2])
    }
    /// First adaptive gain (OFASTSMC `K1`, AGITSMC `K_hat`).
    #[getter]
    fn gain1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.gain1)
    }
    /// Second adaptive gain (OFASTSMC `K2`; 0 for the others).
    #[getter]
    fn gain2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.gain2)
    }
    /// Observer estimate `tau_hat` of the lumped disturbance (N m).
    #[getter]
    fn tau_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.tau_hat)
    }
    /// Position error `e1 = q - qd`.
    #[getter]
    fn e1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.e1)
    }
    /// Velocity error `e2 = q' - qd'`.
    #[getter]
    fn e2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.e2)
    }
    /// Surface exponents, shape (2, 2): row 0 `p1`, row 1 `p2` (OFASTSMC).
    #[getter]
    fn exponents<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let p = [self.0.p1.x, self.0.p1.y, self.0.p2.x, self.0.p2.y];
        PyArray1::from_slice(py, &p).reshape([2, 2])
    }
    /// The torque's terms before the limit, shape (4, 2): rows equivalent,
    /// linear, switching, observer (their sum is the unsaturated torque).
    #[getter]
    fn terms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let t = &self.0.terms;
        let v: Vec<f64> = [t.equivalent, t.linear, t.switching, t.observer]
            .iter()
            .flat_map(|v| [v.x, v.y])
            .collect();
        PyArray1::from_vec(py, v).reshape([4, 2])
    }
    /// Status flags (an int): `NONFINITE_INPUT`, `NONFINITE_OUTPUT`,
    /// `SATURATED`, `GAIN_LIMIT`.
    #[getter]
    fn status(&self) -> u8 {
        self.0.status.bits()
    }
    /// `True` when the step returned the safe zero torque (bad input or
    /// output).
    #[getter]
    fn fault(&self) -> bool {
        self.0.status.is_fault()
    }

    fn __repr__(&self) -> String {
        let o = &self.0;
        format!(
            "StepOutput(torque=[{}, {}], s=[{}, {}], status={})",
            o.torque.x,
            o.torque.y,
            o.s.x,
            o.s.y,
            o.status.bits()
        )
    }
}

/// The ids of every controller of the registry, in report order.
#[pyfunction]
pub fn controllers() -> Vec<&'static str> {
    RunId::ALL.iter().map(|id| id.as_str()).collect()
}
