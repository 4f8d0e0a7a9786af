//! numpy arrays in and out, checked.
//!
//! Every array a method takes goes through [`float_array`], which accepts a numpy array of a
//! floating dtype (float16/32/64) or a list or scalar of numbers, checks its shape and that
//! every value is finite, and says what was wrong naming the argument: `command: expected shape (3,),
//! got (2,)`. Arrays come out as float32 (the simulation's precision) in C order.

use crate::errors::value_error;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// One dimension of an expected shape: a given size, or any size (a batch axis).
#[derive(Clone, Copy, Debug)]
pub enum Dim {
    /// Exactly this many.
    Is(usize),
    /// Any number.
    Any,
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn expected_text(shape: &[Dim]) -> String {
    let dims: Vec<String> = shape
        .iter()
        .map(|d| match d {
            Dim::Is(n) => n.to_string(),
            Dim::Any => "N".into(),
        })
        .collect();
    match dims.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", dims.join(", ")),
    }
}

/// An array argument read as float32 values in C order, with its shape.
///
/// # Errors
/// `ValueError` naming `name` when `value` is not an array of floats, has another shape than
/// `shape`, or holds a NaN or an infinity.
pub fn float_array(
    value: &Bound<'_, PyAny>,
    name: &str,
    shape: &[Dim],
) -> PyResult<(Vec<f32>, Vec<usize>)> {
    // The common case, a float32 array, is read without a conversion.
    if let Ok(array) = value.cast::<PyArrayDyn<f32>>() {
        let array = array.try_readonly()?;
        return checked(
            array.as_array().iter().copied().collect(),
            array.shape(),
            name,
            shape,
        );
    }
    let py = value.py();
    let numpy = py.import("numpy")?;
    // An ndarray keeps its dtype, which must be floating; lists and scalars are read as floats.
    let is_array = value.is_instance(&numpy.getattr("ndarray")?)?;
    let array = if is_array {
        value.clone()
    } else {
        numpy
            .call_method1("asarray", (value, "float64"))
            .map_err(|e| value_error(format!("{name}: not an array of numbers ({e})")))?
    };
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "f" {
        let dtype = array.getattr("dtype")?.str()?.to_string();
        return Err(value_error(format!(
            "{name}: expected a floating-point array (float32 or float64), got dtype {dtype}"
        )));
    }
    let array = array.call_method1("astype", ("float32",))?;
    let array: PyReadonlyArrayDyn<'_, f32> = array.extract()?;
    checked(
        array.as_array().iter().copied().collect(),
        array.shape(),
        name,
        shape,
    )
}

/// `values` of shape `got` if that fits `shape` and every value is finite.
fn checked(
    values: Vec<f32>,
    got: &[usize],
    name: &str,
    shape: &[Dim],
) -> PyResult<(Vec<f32>, Vec<usize>)> {
    let fits = got.len() == shape.len()
        && got.iter().zip(shape).all(|(g, d)| match d {
            Dim::Is(n) => g == n,
            Dim::Any => true,
        });
    if !fits {
        return Err(value_error(format!(
            "{name}: expected shape {}, got {}",
            expected_text(shape),
            shape_text(got)
        )));
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(value_error(format!(
            "{name}: value {} at flat index {k} is not finite",
            values[k]
        )));
    }
    Ok((values, got.to_vec()))
}

/// `values` as a float32 numpy array of `shape`.
pub fn to_array<'py>(
    py: Python<'py>,
    values: Vec<f32>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let array = ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| value_error(format!("internal shape error: {e}")))?;
    Ok(array.into_pyarray(py).into_any())
}

/// A matrix as a float32 (rows, columns) array.
pub fn matrix_array<'py>(
    py: Python<'py>,
    j: &nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (rows, cols) = j.shape();
    let values: Vec<f32> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| j[(r, c)] as f32))
        .collect();
    to_array(py, values, &[rows, cols])
}
