//! Arrays from Python, checked before any work: any array-like of numbers (converted to
//! float64), of the expected shape, with finite values. Every error is a `ValueError` that
//! names the argument.

use nalgebra::Matrix4;
use numpy::ndarray::{Array2, ArrayD, Dimension, Ix2};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `value` as a float64 array, refused when its numbers are not real numbers (strings,
/// objects, complex numbers) or not finite.
fn floats(value: &Bound<'_, PyAny>, name: &str) -> PyResult<ArrayD<f64>> {
    let np = value.py().import("numpy")?;
    let array = np
        .call_method1("asarray", (value,))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        let dtype = array.getattr("dtype")?.str()?.to_string();
        return Err(PyValueError::new_err(format!(
            "{name}: an array of {dtype} values; give real numbers (an int or float dtype)"
        )));
    }
    let array = array.call_method1("astype", ("float64",))?;
    let array = array.cast::<PyArrayDyn<f64>>()?;
    let owned = array.readonly().as_array().to_owned();
    if let Some((at, v)) = owned.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: the value at {:?} is {v}, not a finite number",
            at.slice()
        )));
    }
    Ok(owned)
}

/// `value` as an (n, c) array, with `c` one of `columns`.
pub fn rows(value: &Bound<'_, PyAny>, name: &str, columns: &[usize]) -> PyResult<Array2<f64>> {
    let a = floats(value, name)?;
    let shape = a.shape().to_vec();
    let wanted = columns
        .iter()
        .map(|c| format!("(n, {c})"))
        .collect::<Vec<_>>()
        .join(" or ");
    if shape.len() != 2 || !columns.contains(&shape[1]) {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {shape:?}; expected {wanted}"
        )));
    }
    Ok(a.into_dimensionality::<Ix2>().expect("two axes"))
}

/// `value` as a vector of `N` numbers.
pub fn vector<const N: usize>(value: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let a = floats(value, name)?;
    if a.shape() != [N] {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {:?}; expected ({N},)",
            a.shape()
        )));
    }
    Ok(std::array::from_fn(|i| a[[i]]))
}

/// `value` as a 4x4 matrix.
pub fn matrix4(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix4<f64>> {
    let a = floats(value, name)?;
    if a.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {:?}; expected (4, 4)",
            a.shape()
        )));
    }
    Ok(Matrix4::from_fn(|i, j| a[[i, j]]))
}

/// `value` as `n` whole numbers (stroke labels): an integer array of shape (n,).
pub fn labels(value: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<i64>> {
    let np = value.py().import("numpy")?;
    let array = np.call_method1("asarray", (value,))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") {
        return Err(PyValueError::new_err(format!(
            "{name}: stroke labels are whole numbers (an int dtype), not {}",
            array.getattr("dtype")?.str()?
        )));
    }
    if shape != [n] {
        return Err(PyValueError::new_err(format!(
            "{name}: shape {shape:?}; expected ({n},), one label per point"
        )));
    }
    let ints = array.call_method1("astype", ("int64",))?;
    let ints = ints.cast::<numpy::PyArray1<i64>>()?;
    Ok(ints.readonly().as_array().to_vec())
}
