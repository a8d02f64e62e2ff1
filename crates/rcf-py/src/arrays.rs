//! NumPy in and out: shape checks with clear errors, and the conversions of the Rust crates'
//! errors to Python exceptions.

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::borrow::Cow;

/// A 1-D float64 array-like argument (a NumPy array, a list, …).
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// The values of the 1-D argument `name`, which must have `len` entries: borrowed when the array
/// is contiguous, copied once otherwise.
pub fn values<'a>(x: &'a Vector<'_>, name: &str, len: usize) -> PyResult<Cow<'a, [f64]>> {
    if x.len() != len {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an array of shape ({len},), found shape ({},)",
            x.len()
        )));
    }
    Ok(match x.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(x.as_array().to_vec()),
    })
}

/// [`values`] into a fixed-size array.
pub fn fixed<const N: usize>(x: &Vector<'_>, name: &str) -> PyResult<[f64; N]> {
    let v = values(x, name, N)?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

/// A new 1-D NumPy array holding `v`.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new `rows × cols` NumPy array from a column-major slice (nalgebra's storage).
pub fn array2_col_major<'py>(py: Python<'py>, rows: usize, cols: usize, v: &[f64]) -> Bound<'py, PyArray2<f64>> {
    let a = PyArray2::<f64>::zeros(py, [rows, cols], false);
    {
        // A new C-ordered array: written through its slice in row-major order.
        let mut w = a.readwrite();
        let s = w.as_slice_mut().expect("a new array is contiguous");
        for r in 0..rows {
            for c in 0..cols {
                s[r * cols + c] = v[c * rows + r];
            }
        }
    }
    a
}

/// Bad input: a `ValueError` with the error's message.
pub fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A failed step: a `RuntimeError` with the error's message.
pub fn runtime_err(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}
