//! `rcf.run_scenario`: a scenario file's run as NumPy arrays.

use crate::arrays::{runtime_err, value_err};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rcf_lab::run_log::status_name;
use rcf_lab::scenario::Scenario;
use std::path::PathBuf;

/// Runs the scenario file at `path` (as `rcf run` does, without writing files) and returns its
/// run log: a dict of one NumPy array per CSV column (`time`, `base_x`, …, one row per log
/// interval), `status` (a list of names), and the summary (`fell_at`: the time of a fall or
/// `None`; `distance` \[m\]). `duration` overrides the file's.
#[pyfunction]
#[pyo3(signature = (path, duration = None))]
pub fn run_scenario<'py>(py: Python<'py>, path: PathBuf, duration: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
    let mut s = Scenario::from_file(&path).map_err(value_err)?;
    if let Some(d) = duration {
        s.duration = d;
    }
    let mut run = s.build().map_err(value_err)?;
    let summary = py.detach(|| run.run()).map_err(runtime_err)?;
    let log = run.log();
    let d = PyDict::new(py);
    for name in log.header() {
        if let Some(col) = log.column(name) {
            d.set_item(name, PyArray1::from_vec(py, col))?;
        }
    }
    let statuses: Vec<&str> = log.statuses().iter().map(|s| status_name(*s)).collect();
    d.set_item("status", statuses)?;
    d.set_item("fell_at", run.fell_at())?;
    d.set_item("distance", summary.distance())?;
    Ok(d)
}
