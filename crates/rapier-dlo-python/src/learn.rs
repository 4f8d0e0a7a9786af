//! Data sets, open-loop collection, training and models, from numpy.

use crate::arrays::{Dim, float_array, to_array};
use crate::errors::{
    collect_error, dataset_error, feature_number, model_error, train_error, value_error,
};
use crate::json::{from_json, merge, to_json, to_python};
use crate::scene::PyScene;
use numpy::PyArray1;
use pyo3::prelude::*;
use rapier_dlo::learn::dataset::{Dataset, DatasetMeta};
use rapier_dlo::learn::eval::evaluate;
use rapier_dlo::learn::{GripperKind, Layout, Rbfn, train};
use rapier_dlo::scene::TrainSpec;
use rapier_dlo::sim::RunOptions;
use std::path::PathBuf;

/// Samples of a rope: per row a time, an episode, the grippers' poses and command, and the
/// features' positions and velocities.
///
/// Arrays (float32, rows first): `t` (N,), `episode` (N,) int, `poses` (N, p), `commands`
/// (N, n), `features` (N, m, 3), `feature_velocities` (N, m, 3). `meta` is the sidecar's
/// metadata as a dict. Files are the crate's CSV with its `.meta.ron` sidecar.
#[pyclass(
    name = "Dataset",
    module = "rapier_dlo._native",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyDataset {
    pub(crate) inner: Dataset,
}

fn gripper_kinds(names: &[String]) -> PyResult<Vec<GripperKind>> {
    names
        .iter()
        .map(|name| match name.as_str() {
            "Translating" => Ok(GripperKind::Translating),
            "SixDof" => Ok(GripperKind::SixDof),
            other => Err(value_error(format!(
                "grippers: unknown gripper kind {other:?} (known: \"Translating\", \"SixDof\")"
            ))),
        })
        .collect()
}

#[pymethods]
impl PyDataset {
    /// Reads a data set's CSV and its `.meta.ron` sidecar; every field is checked.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PyDataset> {
        Dataset::load(&path)
            .map(|inner| PyDataset { inner })
            .map_err(dataset_error)
    }

    /// Writes the CSV and its sidecar atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(dataset_error)
    }

    /// A data set from arrays recorded anywhere (another simulator, a robot): `features` and
    /// `feature_velocities` (N, m, 3), `commands` (N, n), `poses` (N, p) for the `grippers`
    /// (names of kinds, default one translating gripper), sampled every `sample_period` s.
    /// `t` and `episode` default to one episode sampled evenly.
    #[staticmethod]
    #[pyo3(signature = (features, feature_velocities, commands, poses, sample_period, grippers = None, t = None, episode = None, description = "external data"))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        features: &Bound<'_, PyAny>,
        feature_velocities: &Bound<'_, PyAny>,
        commands: &Bound<'_, PyAny>,
        poses: &Bound<'_, PyAny>,
        sample_period: f32,
        grippers: Option<Vec<String>>,
        t: Option<&Bound<'_, PyAny>>,
        episode: Option<Vec<u32>>,
        description: &str,
    ) -> PyResult<PyDataset> {
        let kinds = gripper_kinds(&grippers.unwrap_or_else(|| vec!["Translating".into()]))?;
        if !(sample_period.is_finite() && sample_period > 0.0) {
            return Err(value_error(
                "sample_period: must be a positive number of seconds",
            ));
        }
        let (x, shape) = float_array(features, "features", &[Dim::Any, Dim::Any, Dim::Is(3)])?;
        let (rows, m) = (shape[0], shape[1]);
        if rows == 0 || m == 0 {
            return Err(value_error(
                "features: need at least one row and one feature",
            ));
        }
        let layout = Layout::new(m, kinds);
        let (xdot, _) = float_array(
            feature_velocities,
            "feature_velocities",
            &[Dim::Is(rows), Dim::Is(m), Dim::Is(3)],
        )?;
        let (rdot, _) = float_array(commands, "commands", &[Dim::Is(rows), Dim::Is(layout.n())])?;
        let (r, _) = float_array(poses, "poses", &[Dim::Is(rows), Dim::Is(layout.pose_dim())])?;
        let t = match t {
            Some(t) => float_array(t, "t", &[Dim::Is(rows)])?.0,
            None => (0..rows).map(|k| k as f32 * sample_period).collect(),
        };
        let episode = episode.unwrap_or_else(|| vec![0; rows]);
        if episode.len() != rows {
            return Err(value_error(format!(
                "episode: expected {rows} values, got {}",
                episode.len()
            )));
        }
        let mut meta = DatasetMeta::external(&layout, sample_period, description);
        meta.episodes = episode.iter().max().map_or(1, |e| *e as usize + 1);
        Ok(PyDataset {
            inner: Dataset {
                meta,
                t,
                episode,
                r,
                rdot,
                x,
                xdot,
            },
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Times within the episodes, (N,), s.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(py, self.inner.t.clone(), &[self.inner.len()])
    }

    /// The episode of each row, (N,).
    #[getter]
    fn episode<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        PyArray1::from_vec(py, self.inner.episode.clone()).into_any()
    }

    /// Gripper poses, (N, p).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = self.inner.pose_dim();
        to_array(py, self.inner.r.clone(), &[self.inner.len(), p])
    }

    /// Gripper commands, (N, n).
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.rdot.clone(),
            &[self.inner.len(), self.inner.meta.n],
        )
    }

    /// Feature positions, (N, m, 3).
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.x.clone(),
            &[self.inner.len(), self.inner.meta.m, 3],
        )
    }

    /// Feature velocities, (N, m, 3).
    #[getter]
    fn feature_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(
            py,
            self.inner.xdot.clone(),
            &[self.inner.len(), self.inner.meta.m, 3],
        )
    }

    /// The metadata (m, n, grippers, sample period, episodes, source) as a dict.
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.meta)
    }

    fn __repr__(&self) -> String {
        format!(
            "Dataset({} samples, {:.1} s, m={}, n={})",
            self.inner.len(),
            self.inner.seconds(),
            self.inner.meta.m,
            self.inner.meta.n
        )
    }
}

/// Collects `minutes` of open-loop data from `scene` with its `collect` settings (the gripper
/// moves to random targets in its workspace), in parallel episodes, the GIL released. `seed`
/// replaces the scene's `collect.seed`. Episodes whose physics failed are left out and listed in
/// `meta["dropped_episodes"]`.
#[pyfunction]
#[pyo3(signature = (scene, minutes, seed = None))]
pub fn collect(
    py: Python<'_>,
    scene: &PyScene,
    minutes: f64,
    seed: Option<u64>,
) -> PyResult<PyDataset> {
    let mut scene = scene.inner.clone();
    if let Some(seed) = seed {
        scene.collect.seed = seed;
    }
    py.detach(|| rapier_dlo::collect::collect(&scene, minutes, &RunOptions::default()))
        .map(|inner| PyDataset { inner })
        .map_err(collect_error)
}

/// A radial-basis-function network mapping a rope's shape to the Jacobians of all features.
///
/// `jacobians(features, poses)` takes features (..., m, 3) and poses (..., p) with any leading
/// batch axes and returns (..., m, 3, n): `J[..., i, j, c]` is d(feature i's coordinate j) /
/// d(command component c).
#[pyclass(name = "Model", module = "rapier_dlo._native", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyModel {
    pub(crate) inner: Rbfn,
}

#[pymethods]
impl PyModel {
    /// Reads a model file (RON, as `save` writes it); its format and dimensions are checked.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<PyModel> {
        Rbfn::load(&path)
            .map(|inner| PyModel { inner })
            .map_err(model_error)
    }

    /// Writes the model atomically: RON, which `load` reads back; JSON when the name ends in
    /// `.json`, the same fields for tools without a RON parser (not read back).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let json = path.extension().is_some_and(|e| e == "json");
        if json {
            self.inner.save_json(&path)
        } else {
            self.inner.save(&path)
        }
        .map_err(model_error)
    }

    /// Number of features m.
    #[getter]
    fn m(&self) -> usize {
        self.inner.m
    }

    /// Command components n.
    #[getter]
    fn n(&self) -> usize {
        self.inner.n
    }

    /// Neurons q.
    #[getter]
    fn neurons(&self) -> usize {
        self.inner.q
    }

    /// Pose components p the model reads.
    #[getter]
    fn pose_dim(&self) -> usize {
        self.inner.layout().pose_dim()
    }

    /// The grippers, in command order (names of kinds).
    #[getter]
    fn grippers(&self) -> Vec<String> {
        self.inner
            .grippers
            .iter()
            .map(|g| format!("{g:?}"))
            .collect()
    }

    /// The input representation (`"WorldPositions"` or `"Relative"`).
    #[getter]
    fn input(&self) -> String {
        format!("{:?}", self.inner.input)
    }

    /// The prior the network's output is added to (`"None"`, `"Constant"` or
    /// `"DiminishingRigidity"`; trained with `settings={"prior": ...}`).
    #[getter]
    fn prior(&self) -> String {
        format!("{:?}", self.inner.prior.kind())
    }

    /// The Jacobians of every feature, batched over leading axes: features (..., m, 3), poses
    /// (..., p) (optional for a model whose input does not read them; zeros then), result
    /// (..., m, 3, n), float32.
    #[pyo3(signature = (features, poses = None))]
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        features: &Bound<'py, PyAny>,
        poses: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (m, n, p) = (self.inner.m, self.inner.n, self.inner.layout().pose_dim());
        let numpy = py.import("numpy")?;
        let given = numpy.call_method1("asarray", (features,))?;
        let shape: Vec<usize> = given.getattr("shape")?.extract()?;
        if shape.len() < 2 || shape[shape.len() - 2..] != [m, 3] {
            return Err(value_error(format!(
                "features: expected shape (..., {m}, 3) for this model's {m} features, got {shape:?}"
            )));
        }
        let batch_shape = shape[..shape.len() - 2].to_vec();
        let batch: usize = batch_shape.iter().product();
        let flat = given.call_method1("reshape", ((batch, m, 3),))?;
        let (x, _) = float_array(&flat, "features", &[Dim::Is(batch), Dim::Is(m), Dim::Is(3)])?;
        let r = match poses {
            Some(poses) => {
                let given = numpy.call_method1("asarray", (poses,))?;
                let pshape: Vec<usize> = given.getattr("shape")?.extract()?;
                let mut expected = batch_shape.clone();
                expected.push(p);
                if pshape != expected {
                    return Err(value_error(format!(
                        "poses: expected shape {expected:?} (the features' batch axes, then the \
                         model's {p} pose components), got {pshape:?}"
                    )));
                }
                let flat = given.call_method1("reshape", ((batch, p),))?;
                float_array(&flat, "poses", &[Dim::Is(batch), Dim::Is(p)])?.0
            }
            None => vec![0.0; batch * p],
        };
        let model = &self.inner;
        let out = py.detach(|| {
            let mut out = vec![0.0f32; batch * m * 3 * n];
            let mut one = vec![0.0f32; m * 3 * n];
            for b in 0..batch {
                model.jacobians(
                    &x[b * 3 * m..(b + 1) * 3 * m],
                    &r[b * p..(b + 1) * p],
                    &mut one,
                );
                // The model writes per feature column-major 3 x n; numpy wants row-major.
                let dst = &mut out[b * m * 3 * n..(b + 1) * m * 3 * n];
                for i in 0..m {
                    for c in 0..n {
                        for j in 0..3 {
                            dst[i * 3 * n + j * n + c] = one[i * 3 * n + c * 3 + j];
                        }
                    }
                }
            }
            out
        });
        let mut out_shape = batch_shape;
        out_shape.extend([m, 3, n]);
        to_array(py, out, &out_shape)
    }

    /// Errors of the model on a data set with feature `target` (from 1) as the target: a dict
    /// of `ydot_rel_rms_target`, `ydot_rel_rms_all`, `rdot_rel_rms_target`, `samples`.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        data: &PyDataset,
        target: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let feature = feature_number(target, "target")?;
        let (metrics, _) = evaluate(&self.inner, &data.inner, feature).map_err(model_error)?;
        to_python(py, &metrics)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(m={}, n={}, neurons={}, grippers={:?}, input={:?})",
            self.inner.m, self.inner.n, self.inner.q, self.inner.grippers, self.inner.input
        )
    }
}

/// Trains a model on one data set or a list of them: normalisation, k-means initialisation,
/// then Adam on the smooth-L1 loss. Settings are the `training` section of `scene` (the default
/// scene's without one) with the keys of `settings` replacing theirs (e.g. `{"epochs": 50,
/// "neurons": 64}`). Returns the model and a report dict (loss per epoch, timings). The GIL is
/// released while it trains.
#[pyfunction]
#[pyo3(name = "train", signature = (data, scene = None, settings = None))]
pub fn train_model<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    scene: Option<&PyScene>,
    settings: Option<&Bound<'py, PyAny>>,
) -> PyResult<(PyModel, Bound<'py, PyAny>)> {
    let sets: Vec<PyDataset> = match data.extract::<PyDataset>() {
        Ok(one) => vec![one],
        Err(_) => data
            .extract()
            .map_err(|_| value_error("data: expected a Dataset or a list of Datasets"))?,
    };
    if sets.is_empty() {
        return Err(value_error("data: no data set given"));
    }
    let base = scene.map_or_else(
        || rapier_dlo::Scene::default().training,
        |s| s.inner.training.clone(),
    );
    let mut spec_json = serde_json::to_value(&base).map_err(value_error)?;
    if let Some(settings) = settings {
        merge(&mut spec_json, to_json(settings, "settings")?);
    }
    let spec: TrainSpec = from_json(spec_json, "training settings")?;
    let refs: Vec<&Dataset> = sets.iter().map(|s| &s.inner).collect();
    let (model, report) = py
        .detach(|| train(&refs, &spec, &()))
        .map_err(train_error)?;
    Ok((PyModel { inner: model }, to_python(py, &report)?))
}
