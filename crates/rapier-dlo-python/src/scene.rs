//! `Scene`: a scene file, RON text or dict, validated as the crate validates files.

use crate::errors::{scene_error, value_error};
use crate::json::{from_json, to_json, to_python};
use pyo3::prelude::*;
use rapier_dlo::scene::{Scene, SceneError};
use std::path::PathBuf;

/// A scene: the rope, its grippers, obstacles, features, collection, training and task.
///
/// Load one with `Scene.load(path)` or `Scene.from_ron(text)`, or build one from a dict
/// (`Scene.from_dict`) to vary a rope's parameters per episode; `to_dict` gives the dict of any
/// scene, defaults filled in. Every way in validates the same and raises `ValueError` naming
/// the field (`dlo.radius`, ...).
#[pyclass(name = "Scene", module = "rapier_dlo._native", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyScene {
    pub(crate) inner: Scene,
}

impl PyScene {
    pub(crate) fn new(inner: Scene) -> PyScene {
        PyScene { inner }
    }
}

/// Refuses a list where the scene has a struct (serde would read it by position, so
/// `{"dlo": [12, 0.4]}` would mean 12 links of 0.4 m): the error names the field.
fn refuse_positional_structs(
    value: &serde_json::Value,
    reference: &serde_json::Value,
    path: &str,
) -> PyResult<()> {
    use serde_json::Value;
    let (Value::Object(given), Value::Object(known)) = (value, reference) else {
        return Ok(());
    };
    for (key, v) in given {
        let field = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        match (v, known.get(key)) {
            (Value::Array(_), Some(Value::Object(_))) => {
                return Err(value_error(format!(
                    "scene dict: field `{field}`: expected a dict of named fields, got a list"
                )));
            }
            (v, Some(k)) => refuse_positional_structs(v, k, &field)?,
            _ => {}
        }
    }
    Ok(())
}

/// A scene from a JSON value, with its cross-field checks; errors name the field.
pub(crate) fn scene_from_json(value: serde_json::Value) -> PyResult<Scene> {
    let reference = serde_json::to_value(Scene::default()).map_err(value_error)?;
    refuse_positional_structs(&value, &reference, "")?;
    let scene: Scene = from_json(value, "scene dict")?;
    scene.validate().map_err(|e| match e {
        SceneError::Invalid { field, message, .. } => {
            value_error(format!("scene dict: field `{field}`: {message}"))
        }
        e => scene_error(e),
    })?;
    Ok(scene)
}

#[pymethods]
impl PyScene {
    /// The default scene: a 0.5 m, 20-link rope clamped at one end and held by a translating
    /// gripper at the other, 10 features.
    #[new]
    fn py_new() -> PyScene {
        PyScene::new(Scene::default())
    }

    /// Reads a RON scene file. Relative model paths in its task are resolved against the
    /// file's folder.
    ///
    /// Raises `OSError` when the file cannot be read, `ValueError` naming the line, column and
    /// field when it is malformed or invalid.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PyScene> {
        Scene::load(&path).map(PyScene::new).map_err(scene_error)
    }

    /// Parses RON text; `name` is the file name errors report.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_ron(text: &str, name: &str) -> PyResult<PyScene> {
        let scene = Scene::from_ron_str(name, text).map_err(scene_error)?;
        Ok(PyScene::new(scene))
    }

    /// A scene from a dict in the layout of `to_dict` (missing keys take their defaults, as in
    /// a file). Raises `ValueError` naming the field that does not fit.
    #[staticmethod]
    fn from_dict(value: &Bound<'_, PyAny>) -> PyResult<PyScene> {
        let json = to_json(value, "scene dict")?;
        Ok(PyScene::new(scene_from_json(json)?))
    }

    /// The scene as a dict of plain Python values, every default filled in. Enum values are
    /// dicts of one key (`{"Total": 0.047}` for `mass: Total(0.047)`) or strings.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner)
    }

    /// The scene as RON text that `Scene.from_ron` reads back.
    fn to_ron(&self) -> PyResult<String> {
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        options
            .to_string_pretty(&self.inner, ron::ser::PrettyConfig::default())
            .map_err(value_error)
    }

    /// Number of links of the rope.
    #[getter]
    fn links(&self) -> usize {
        self.inner.dlo.links.get()
    }

    /// Number of features m.
    #[getter]
    fn feature_count(&self) -> usize {
        self.inner.features.count.get()
    }

    /// Number of command components n (3 per translating gripper, 6 per six-DoF one).
    #[getter]
    fn command_dim(&self) -> usize {
        rapier_dlo::common::gripper_kinds::command_dim(&self.inner.gripper_kinds())
    }

    /// The control period, s.
    #[getter]
    fn control_period(&self) -> f32 {
        self.inner.control_period()
    }

    /// The task's name, or None for a scene without a task.
    #[getter]
    fn task_name(&self) -> Option<String> {
        self.inner.task.as_ref().map(|t| t.name.clone())
    }

    /// The offline model file of the scene's task (the cache's base name), or None.
    #[getter]
    fn task_model(&self) -> Option<PathBuf> {
        self.inner.task.as_ref().map(|t| PathBuf::from(&t.model))
    }

    /// Control steps in the task's duration (where a task run ends and an environment
    /// truncates its episode), or None for a scene without a task.
    #[getter]
    fn task_control_steps(&self) -> Option<usize> {
        self.inner.task_control_steps()
    }

    /// Pickles as its RON text (`Scene.from_ron` reads it back, equal to this one).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_ron = py.get_type::<PyScene>().getattr("from_ron")?;
        Ok((from_ron, (self.to_ron()?,)))
    }

    fn __eq__(&self, other: &PyScene) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(links={}, length={} m, features={}, grippers={:?}, task={:?})",
            self.inner.dlo.links.get(),
            self.inner.dlo.length.get(),
            self.inner.features.count.get(),
            self.inner.gripper_kinds(),
            self.inner.task.as_ref().map(|t| t.name.as_str()),
        )
    }
}
