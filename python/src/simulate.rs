//! `simulate`: a scenario's whole closed loop in Rust (`plant_sim::run`),
//! with the GIL released, and its metrics (`plant_sim::metrics`), as
//! `cargo xtask sil` computes them; and `Scenario`, the scenario's
//! reference, disturbance and faults for a simulator of the caller's own.

use std::path::PathBuf;

use nalgebra::Vector2;
use numpy::PyArray1;
use plant_sim::metrics::{log_metrics, Windows};
use plant_sim::{run, FaultSet, Log};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use pythonize::pythonize;

use crate::controller::{run_id, Controller, Inner};
use crate::Scalar;

/// Loads a scenario from a path (`str` or `os.PathLike`) or from TOML text
/// (a `str` with a newline or an `=`).
fn load(obj: &Bound<'_, PyAny>) -> PyResult<plant_sim::Scenario> {
    if let Ok(s) = obj.cast::<Scenario>() {
        return Ok(s.get().0.clone());
    }
    let err = |e: plant_sim::ScenarioError| PyValueError::new_err(e.to_string());
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.contains('\n') || s.contains('=') {
            return plant_sim::Scenario::parse(&s).map_err(err);
        }
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        PyTypeError::new_err("scenario must be a path, TOML text or an ofastsmc.Scenario")
    })?;
    plant_sim::Scenario::load(&path).map_err(err)
}

/// Float64 array of `v`.
fn arr<'py>(py: Python<'py>, v: &Vector2<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// `[timing].ts` and the controller's own must agree.
fn check_ts(sc: &plant_sim::Scenario, c: &Controller) -> PyResult<()> {
    let ts = c.config().timing.ts;
    if ts == sc.timing.ts {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "the controller's `ts` = {ts} differs from the scenario's `[timing].ts` = {}",
            sc.timing.ts
        )))
    }
}

/// The log's columns (the CSV header's names, in its order) as numpy
/// arrays, gathered in one pass over the rows.
fn columns<'py>(py: Python<'py>, log: &Log) -> PyResult<Bound<'py, PyDict>> {
    let header: Vec<&str> = plant_sim::log::CSV_HEADER.split(',').collect();
    let n = log.rows.len();
    let mut floats: Vec<Vec<f64>> = (0..header.len() - 1)
        .map(|_| Vec::with_capacity(n))
        .collect();
    let mut status = Vec::with_capacity(n);
    for r in &log.rows {
        let pairs = [
            r.q,
            r.dq,
            r.qd,
            r.dqd,
            r.e,
            r.s,
            r.u,
            r.tau_d,
            r.tau_f,
            r.tau_hat,
            r.k1,
            r.k2,
            r.tau_total,
        ];
        let values = std::iter::once(r.t).chain(pairs.iter().flatten().copied());
        for (column, v) in floats.iter_mut().zip(values) {
            column.push(v);
        }
        status.push(r.status);
    }
    // `floats` holds t, the 12 pairs of the header, then tau_total; the
    // header has status between them.
    let mut floats = floats.into_iter();
    let d = PyDict::new(py);
    for name in header {
        if name == "status" {
            d.set_item(name, PyArray1::from_vec(py, std::mem::take(&mut status)))?;
        } else if let Some(column) = floats.next() {
            d.set_item(name, PyArray1::from_vec(py, column))?;
        }
    }
    Ok(d)
}

/// Runs `scenario`'s closed loop with `controller` and returns the log and
/// the metrics.
///
/// `scenario`: a path, TOML text, or a `Scenario`. `controller`: a run id
/// (then built with the scenario's parameters, as `cargo xtask sil` does)
/// or a `Controller` (a fresh copy of it runs; its `ts` must equal the
/// scenario's and its scalar type is used, `scalar` then must match or be
/// left at its default). Returns a dict: `log` (column name -> numpy array,
/// the CSV's columns), `metrics` (`joint_1`, `joint_2`: SPEC section 6),
/// `windows`, `diverged` (None, or why the plant diverged before `T`),
/// `controller`, `scenario`, `scalar`.
#[pyfunction]
#[pyo3(signature = (scenario, controller, scalar = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    scalar: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = load(scenario)?;
    let scalar = scalar.map(Scalar::parse).transpose()?;
    let (id, phi_source, inner) = if let Ok(c) = controller.cast::<Controller>() {
        let c = c.borrow();
        if scalar.is_some_and(|s| s != c.scalar()) {
            return Err(PyValueError::new_err(format!(
                "scalar = {:?} differs from the controller's {:?}",
                scalar.map_or("", Scalar::as_str),
                c.scalar().as_str()
            )));
        }
        check_ts(&sc, &c)?;
        (c.id(), c.config().clone(), c.fresh())
    } else {
        let name: String = controller.extract().map_err(|_| {
            PyTypeError::new_err("controller must be a run id (str) or an ofastsmc.Controller")
        })?;
        let id = run_id(&name)?;
        let inner = Inner::build(&sc, id, scalar.unwrap_or(Scalar::F64))?;
        (id, sc.clone(), inner)
    };
    let scalar = match inner {
        Inner::F32(_) => Scalar::F32,
        Inner::F64(_) => Scalar::F64,
    };
    let windows = Windows::of_scenario(&sc);
    let name = sc.name.clone();
    let phi = phi_source.phi(id);
    let (log, diverged, metrics) = py.detach(move || {
        let setup = sc.plant_setup();
        let result = match inner {
            Inner::F32(mut c) => run(&setup, &mut c, id.as_str()),
            Inner::F64(mut c) => run(&setup, &mut c, id.as_str()),
        };
        let (log, diverged) = match result {
            Ok(log) => (log, None),
            Err((log, e)) => (log, Some(e.to_string())),
        };
        let metrics = log_metrics(&log, phi, &windows, id.has_observer());
        (log, diverged, metrics)
    });
    let ser = |e: pythonize::PythonizeError| PyValueError::new_err(e.to_string());
    let m = PyDict::new(py);
    m.set_item("joint_1", pythonize(py, &metrics[0]).map_err(ser)?)?;
    m.set_item("joint_2", pythonize(py, &metrics[1]).map_err(ser)?)?;
    let out = PyDict::new(py);
    out.set_item("controller", id.as_str())?;
    out.set_item("scenario", name)?;
    out.set_item("scalar", scalar.as_str())?;
    out.set_item("log", columns(py, &log)?)?;
    out.set_item("metrics", m)?;
    out.set_item("windows", pythonize(py, &windows).map_err(ser)?)?;
    out.set_item("diverged", diverged)?;
    Ok(out)
}

/// A scenario file, for a simulator of your own: the reference, the
/// disturbance and the faults exactly as the project's closed loop
/// evaluates them.
///
/// `Scenario(scenario)`: a path (`str` or `os.PathLike`) or TOML text.
/// Invalid scenarios raise `ValueError` naming the key, its line and range.
#[pyclass(module = "ofastsmc", frozen)]
pub struct Scenario(plant_sim::Scenario);

#[pymethods]
impl Scenario {
    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        load(scenario).map(Scenario)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.0.name
    }
    /// Controller sample time `Ts` (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.0.timing.ts
    }
    /// Duration `T` (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.0.timing.duration
    }
    /// RK4 sub-steps per sample of the project's plant.
    #[getter]
    fn substeps(&self) -> u32 {
        self.0.timing.substeps
    }
    /// The number of sample intervals, `round(T / Ts)`; samples are
    /// `t_k = k Ts`, `k = 0..=intervals`.
    #[getter]
    fn intervals(&self) -> u64 {
        self.0.plant_setup().timing.intervals()
    }
    /// The plant's true arm (`m1`, `m2`, `l1`, `l2`, `g`, `fv`) as a dict.
    #[getter]
    fn plant<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize(py, &self.0.plant).map_err(|e| PyValueError::new_err(e.to_string()))
    }
    /// Initial state `(q, dq)`.
    #[getter]
    fn initial<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let i = &self.0.initial;
        (
            PyArray1::from_slice(py, &i.q),
            PyArray1::from_slice(py, &i.dq),
        )
    }

    /// The reference `(qd, dqd, ddqd)` at time `t` (s).
    #[allow(clippy::type_complexity)]
    fn reference<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let r = self.0.trajectory.at(t);
        (arr(py, &r.q), arr(py, &r.dq), arr(py, &r.ddq))
    }

    /// The external disturbance `tau_d(t)` (N m), a continuous plant input.
    fn disturbance<'py>(&self, py: Python<'py>, t: f64) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.plant_setup().disturbance.at(t))
    }

    /// A fresh instance of the scenario's actuator faults (stateful: a
    /// stuck actuator remembers its first faulty command).
    fn faults(&self) -> FaultModel {
        FaultModel(FaultSet::new(self.0.fault.clone()))
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.0.name)
    }
}

/// The actuator faults of a scenario (from `Scenario.faults()`).
#[pyclass(module = "ofastsmc")]
pub struct FaultModel(FaultSet);

#[pymethods]
impl FaultModel {
    /// The fault torque `tau_f` (N m) over the sample interval starting at
    /// `t_k`, for the command `u` held over it (the plant gets `u + tau_f`).
    fn torque<'py>(&mut self, py: Python<'py>, t_k: f64, u: [f64; 2]) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.0.torque(t_k, &Vector2::from(u)))
    }
}
