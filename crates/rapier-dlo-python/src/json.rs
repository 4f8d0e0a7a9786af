//! Rust values to Python objects and back through JSON: scenes as dicts, summaries and reports
//! as dicts, with the field named when a dict does not fit.

use crate::errors::value_error;
use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// `value` as plain Python objects (dicts, lists, floats, strings).
pub fn to_python<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(value_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (a dict of lists and numbers; numpy scalars and arrays allowed) as JSON.
pub fn to_json(value: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    let py = value.py();
    let tolist = py
        .import("operator")?
        .call_method1("methodcaller", ("tolist",))?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("default", tolist)?;
    kwargs.set_item("allow_nan", false)?;
    let text: String = py
        .import("json")?
        .call_method("dumps", (value,), Some(&kwargs))
        .map_err(|e| {
            value_error(format!(
                "{what}: not made of dicts, lists and numbers ({e})"
            ))
        })?
        .extract()?;
    serde_json::from_str(&text).map_err(value_error)
}

/// A value of `T` from JSON; the error names the dotted path of the field that does not fit,
/// after `what` ("scene dict: dlo.links: ...").
pub fn from_json<T: DeserializeOwned>(value: serde_json::Value, what: &str) -> PyResult<T> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        if path == "." {
            value_error(format!("{what}: {}", e.inner()))
        } else {
            value_error(format!("{what}: field `{path}`: {}", e.inner()))
        }
    })
}

/// `base` with the keys of `overrides` replaced, recursively into nested dicts.
pub fn merge(base: &mut serde_json::Value, overrides: serde_json::Value) {
    match (base, overrides) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}
