//! Keyword arguments as scenario sections: `Controller(push_recovery=True, kp_stance=750)` is the
//! scenario file's `[controller]` table, `Sim(terrain={"kind": "rough"})` its `[terrain]`, so the
//! Python names, units, defaults and checks are the scenario files' (`rcf_lab::scenario::schema`)
//! and a bad value gets the same error, naming the key.

use crate::arrays::value_err;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rcf_lab::scenario::Scenario;

/// Where the errors say the keys came from.
const ORIGIN: &str = "<python arguments>";

/// A Python value as a TOML value (`bool`, `int`, `float`, `str`, lists/tuples and dicts of them).
fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract().map_err(|_| {
            PyValueError::new_err(format!("{key}: expected an integer that fits in 64 bits, found {v}"))
        })?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        let arr = items.iter().map(|x| toml_value(key, x)).collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(arr));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(table(key, d)?));
    }
    // NumPy scalars and anything else float-like.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: expected a bool, int, float, str, list or dict, found {}",
        v.get_type().name()?
    )))
}

/// A dict with string keys as a TOML table (`prefix` names it in errors).
pub fn table(prefix: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k.extract().map_err(|_| PyTypeError::new_err(format!("{prefix}: keys must be str")))?;
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        if v.is_none() {
            continue;
        }
        t.insert(k, toml_value(&path, &v)?);
    }
    Ok(t)
}

/// A scenario made of `sections` (top-level keys and tables), parsed and checked as a file
/// would be.
pub fn scenario(sections: toml::Table) -> PyResult<Scenario> {
    let text = toml::to_string(&sections).map_err(value_err)?;
    Scenario::parse(&text, ORIGIN).map_err(value_err)
}

/// The `[robot]` table for a shipped robot's name (`"hyq"`, `"a1"`, …), a robot file (`*.toml`)
/// or a URDF (`*.urdf`).
pub fn robot_table(robot: &str) -> toml::Table {
    let key = if robot.ends_with(".urdf") { "urdf" } else { "name" };
    let mut t = toml::Table::new();
    t.insert(key.into(), toml::Value::String(robot.into()));
    t
}
