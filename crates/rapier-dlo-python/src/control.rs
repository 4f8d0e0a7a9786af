//! Controllers from numpy: the paper's adaptive controller and every estimator of the
//! benchmark, with a `command(observation, goal)` step and their state.

use crate::arrays::{Dim, float_array, matrix_array, to_array};
use crate::errors::{control_error, feature_number, value_error};
use crate::learn::PyModel;
use crate::scene::PyScene;
use crate::world::PyWorld;
use glam::Vec3;
use nalgebra::DMatrix;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rapier_dlo::common::Feature;
use rapier_dlo::control::{
    AdaptiveController, AdaptiveParams, Controller, Goal, Observation, ServoGains, ShapeGoal,
    UpdateLaw,
};
use rapier_dlo::experiments::benchmark::{BenchmarkController, ControllerKind};

/// A controller: `command(observation, goal)` returns the gripper command (n,) for this step.
///
/// `observation` is a dict with `features` (m, 3), `feature_velocities` (m, 3),
/// `last_command` (n,), `gripper_poses` (p,), `period` (s), and optionally `time` (s) and
/// `locked` (n bools): `World.observation()` makes one. `goal` is a dict: `feature` (from 1),
/// `position` (3,) and optionally `velocity` (3,); or, for a desired shape, `features` (a list,
/// from 1) and `positions` (k, 3).
///
/// Make one with `Controller.adaptive(model, ...)` (the paper's), `Controller.named(kind,
/// world, ...)` (any of the benchmark's: "adaptive", "adaptive-network-units",
/// "adaptive-raw-si", "offline-rbfn", "adaptive-relative-input", "adaptive-relative-prior",
/// "offline-relative-prior", "adaptive-world-prior", "offline-world-prior", "broyden",
/// "least-squares", "diminishing-rigidity", "oracle") or `Controller.given()` (a Jacobian you set).
#[pyclass(name = "Controller", module = "rapier_dlo._native")]
pub struct PyController {
    inner: BenchmarkController,
    m: Option<usize>,
}

fn update_law(name: &str) -> PyResult<UpdateLaw> {
    match name {
        "EnergyNormalised" => Ok(UpdateLaw::EnergyNormalised),
        "Raw" => Ok(UpdateLaw::Raw),
        "NetworkUnits" => Ok(UpdateLaw::NetworkUnits),
        other => Err(value_error(format!(
            "update_law: unknown law {other:?} (known: \"EnergyNormalised\", \"Raw\", \"NetworkUnits\")"
        ))),
    }
}

fn item<'py>(dict: &Bound<'py, PyDict>, key: &str, what: &str) -> PyResult<Bound<'py, PyAny>> {
    dict.get_item(key)?
        .ok_or_else(|| value_error(format!("{what}: missing key {key:?}")))
}

/// The arrays of an observation dict, checked against each other.
struct ObservationArrays {
    features: Vec<f32>,
    feature_velocities: Vec<f32>,
    last_command: Vec<f32>,
    gripper_poses: Vec<f32>,
    locked: Vec<bool>,
    gripper_wrenches: Vec<f32>,
    time: f64,
    period: f64,
}

impl ObservationArrays {
    fn read(obs: &Bound<'_, PyAny>) -> PyResult<ObservationArrays> {
        let obs = obs
            .cast::<PyDict>()
            .map_err(|_| value_error("observation: expected a dict (see World.observation())"))?;
        let what = "observation";
        let (features, shape) = float_array(
            &item(obs, "features", what)?,
            "observation[\"features\"]",
            &[Dim::Any, Dim::Is(3)],
        )?;
        let m = shape[0];
        let (feature_velocities, _) = float_array(
            &item(obs, "feature_velocities", what)?,
            "observation[\"feature_velocities\"]",
            &[Dim::Is(m), Dim::Is(3)],
        )?;
        let (last_command, _) = float_array(
            &item(obs, "last_command", what)?,
            "observation[\"last_command\"]",
            &[Dim::Any],
        )?;
        let (gripper_poses, _) = float_array(
            &item(obs, "gripper_poses", what)?,
            "observation[\"gripper_poses\"]",
            &[Dim::Any],
        )?;
        let n = last_command.len();
        let locked: Vec<bool> = match obs.get_item("locked")? {
            Some(l) => l
                .extract()
                .map_err(|_| value_error("observation[\"locked\"]: expected a list of booleans"))?,
            None => vec![false; n],
        };
        let period: f64 = item(obs, "period", what)?
            .extract()
            .map_err(|_| value_error("observation[\"period\"]: expected seconds as a float"))?;
        if !(period.is_finite() && period > 0.0) {
            return Err(value_error(
                "observation[\"period\"]: must be positive seconds",
            ));
        }
        // Optional: six values per gripper (force, torque), as World.observation() gives.
        let gripper_wrenches = match obs.get_item("gripper_wrenches")? {
            Some(w) => {
                float_array(
                    &w,
                    "observation[\"gripper_wrenches\"]",
                    &[Dim::Any, Dim::Is(6)],
                )?
                .0
            }
            None => Vec::new(),
        };
        let time: f64 = match obs.get_item("time")? {
            Some(t) => t
                .extract()
                .map_err(|_| value_error("observation[\"time\"]: expected seconds as a float"))?,
            None => 0.0,
        };
        Ok(ObservationArrays {
            features,
            feature_velocities,
            last_command,
            gripper_poses,
            locked,
            gripper_wrenches,
            time,
            period,
        })
    }

    fn view(&self) -> Observation<'_> {
        Observation {
            time: self.time,
            period: self.period,
            features: &self.features,
            feature_velocities: &self.feature_velocities,
            last_command: &self.last_command,
            gripper_poses: &self.gripper_poses,
            locked: &self.locked,
            gripper_wrenches: &self.gripper_wrenches,
        }
    }
}

fn feature(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Feature> {
    let number: usize = value
        .extract()
        .map_err(|_| value_error(format!("{what}: expected a feature number (from 1)")))?;
    feature_number(number, what)
}

fn vec3(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    let (v, _) = float_array(value, what, &[Dim::Is(3)])?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

enum AnyGoal {
    Point(Goal),
    Shape(ShapeGoal),
}

fn read_goal(goal: &Bound<'_, PyAny>) -> PyResult<AnyGoal> {
    let goal = goal.cast::<PyDict>().map_err(|_| {
        value_error("goal: expected a dict {\"feature\", \"position\"[, \"velocity\"]} or {\"features\", \"positions\"}")
    })?;
    if let Some(features) = goal.get_item("features")? {
        let features: Vec<usize> = features
            .extract()
            .map_err(|_| value_error("goal[\"features\"]: expected a list of feature numbers"))?;
        let k = features.len();
        let (positions, _) = float_array(
            &item(goal, "positions", "goal")?,
            "goal[\"positions\"]",
            &[Dim::Is(k), Dim::Is(3)],
        )?;
        let features = features
            .into_iter()
            .map(|f| feature_number(f, "goal[\"features\"]"))
            .collect::<PyResult<Vec<_>>>()?;
        let positions = positions.chunks_exact(3).map(Vec3::from_slice).collect();
        return ShapeGoal::new(features, positions)
            .map(AnyGoal::Shape)
            .map_err(control_error);
    }
    let velocity = match goal.get_item("velocity")? {
        Some(v) => vec3(&v, "goal[\"velocity\"]")?,
        None => Vec3::ZERO,
    };
    Ok(AnyGoal::Point(Goal {
        feature: feature(&item(goal, "feature", "goal")?, "goal[\"feature\"]")?,
        position: vec3(&item(goal, "position", "goal")?, "goal[\"position\"]")?,
        velocity,
    }))
}

impl PyController {
    /// The controller, to step in a task run.
    pub(crate) fn controller_mut(&mut self) -> &mut dyn Controller {
        self.inner.controller_mut()
    }
}

#[pymethods]
impl PyController {
    /// The paper's adaptive controller on `model`: u = J^+ (y_dot_d - K_p dy) with the online
    /// update of eq. 12. Gains come from `scene`'s `task.controller` when given (the defaults
    /// otherwise: K_p 0.2, L 20, lambda 10, truncation 0.01), then from the keyword arguments.
    #[staticmethod]
    #[pyo3(signature = (model, scene = None, online_update = true, kp = None, l_gain = None, lambda_ = None, truncation = None, max_feature_speed = None, update_law = None))]
    #[allow(clippy::too_many_arguments)]
    fn adaptive(
        model: &PyModel,
        scene: Option<&PyScene>,
        online_update: bool,
        kp: Option<f64>,
        l_gain: Option<f64>,
        lambda_: Option<f64>,
        truncation: Option<f64>,
        max_feature_speed: Option<f64>,
        update_law: Option<&str>,
    ) -> PyResult<PyController> {
        let mut params = match scene.and_then(|s| s.inner.task.as_ref()) {
            Some(task) => AdaptiveParams::from_spec(&task.controller, online_update),
            None => AdaptiveParams {
                online_update,
                ..AdaptiveParams::default()
            },
        };
        for (name, value, slot) in [
            ("kp", kp, &mut params.kp),
            ("l_gain", l_gain, &mut params.l_gain),
            ("lambda_", lambda_, &mut params.lambda),
            (
                "max_feature_speed",
                max_feature_speed,
                &mut params.max_feature_speed,
            ),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0) {
                    return Err(value_error(format!("{name}: must be positive, got {v}")));
                }
                *slot = v;
            }
        }
        if let Some(t) = truncation {
            if !(t.is_finite() && (0.0..1.0).contains(&t)) {
                return Err(value_error(format!(
                    "truncation: must be in [0, 1), got {t}"
                )));
            }
            params.truncation = t;
        }
        if let Some(law) = update_law {
            params.update_law = self::update_law(law)?;
        }
        Ok(PyController {
            inner: BenchmarkController::Adaptive(Box::new(AdaptiveController::new(
                model.inner.clone(),
                params,
            ))),
            m: Some(model.inner.m),
        })
    }

    /// The benchmark's controller `kind` for `world`'s rope (its features' arc lengths and
    /// length), with gains `kp` and `truncation`; `model` for the kinds that use one. The
    /// "oracle" needs its Jacobian set each step (`set_jacobian(world.oracle_jacobian(f))`).
    #[staticmethod]
    #[pyo3(signature = (kind, world, model = None, kp = 0.2, truncation = 0.01))]
    fn named(
        kind: &str,
        world: &PyWorld,
        model: Option<&PyModel>,
        kp: f64,
        truncation: f64,
    ) -> PyResult<PyController> {
        let kind = ControllerKind::named(kind).map_err(value_error)?;
        if !(kp.is_finite() && kp > 0.0) {
            return Err(value_error(format!("kp: must be positive, got {kp}")));
        }
        let gains = ServoGains { kp, truncation };
        let scene = world.current_scene();
        let arc = world.world.feature_arc_lengths().to_vec();
        let inner = BenchmarkController::new(
            kind,
            model.map(|m| &m.inner),
            gains,
            &arc,
            scene.dlo.length.get(),
            &scene.gripper_kinds(),
        )
        .map_err(value_error)?;
        Ok(PyController {
            inner,
            m: Some(arc.len()),
        })
    }

    /// A servo on a Jacobian you set with `set_jacobian` (3 k, n) each step: k targets (1 for a
    /// point goal), n command components.
    #[staticmethod]
    #[pyo3(signature = (kp = 0.2, truncation = 0.01))]
    fn given(kp: f64, truncation: f64) -> PyController {
        PyController {
            inner: BenchmarkController::Oracle(rapier_dlo::control::GivenJacobian::new(
                ServoGains { kp, truncation },
                "given Jacobian",
            )),
            m: None,
        }
    }

    /// This step's command, shape (n,).
    fn command<'py>(
        &mut self,
        py: Python<'py>,
        observation: &Bound<'py, PyAny>,
        goal: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let obs = ObservationArrays::read(observation)?;
        if let Some(m) = self.m
            && obs.features.len() != 3 * m
        {
            return Err(value_error(format!(
                "observation[\"features\"]: {} features, the controller is for {m}",
                obs.features.len() / 3
            )));
        }
        let goal = read_goal(goal)?;
        let mut command = vec![0.0f32; obs.last_command.len()];
        let controller = self.inner.controller_mut();
        let view = obs.view();
        let result = match &goal {
            AnyGoal::Point(g) => controller.command(&view, g, &mut command),
            AnyGoal::Shape(g) => controller.command_shape(&view, g, &mut command),
        };
        result.map_err(control_error)?;
        let n = command.len();
        to_array(py, command, &[n])
    }

    /// Sets the Jacobian (3 k, n) of a `given()` controller (or the oracle): the stacked
    /// Jacobian of the goal's k targets over the n command components.
    fn set_jacobian(&mut self, jacobian: &Bound<'_, PyAny>) -> PyResult<()> {
        let (j, shape) = float_array(jacobian, "jacobian", &[Dim::Any, Dim::Any])?;
        let (rows, cols) = (shape[0], shape[1]);
        if rows == 0 || rows % 3 != 0 || cols == 0 {
            return Err(value_error(format!(
                "jacobian: shape ({rows}, {cols}), expected (3 k, n) with k, n >= 1"
            )));
        }
        match &mut self.inner {
            BenchmarkController::Oracle(c) => {
                c.set_jacobian(DMatrix::from_fn(rows, cols, |r, col| {
                    j[cols * r + col] as f64
                }));
                Ok(())
            }
            _ => Err(value_error(format!(
                "set_jacobian: the {} controller estimates its own Jacobian",
                self.inner.controller().name()
            ))),
        }
    }

    /// The controller's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.controller().name().to_string()
    }

    /// The norm of the last model error e_w = y_dot - J_hat r_dot (eq. 8), m/s; None for a
    /// controller without a model.
    #[getter]
    fn model_error(&self) -> Option<f64> {
        self.inner.controller().model_error()
    }

    /// Online updates made so far (adaptive, Broyden); None for the others.
    #[getter]
    fn updates(&self) -> Option<u64> {
        match &self.inner {
            BenchmarkController::Adaptive(c) => Some(c.updates()),
            BenchmarkController::Broyden(c) => Some(c.updates()),
            _ => None,
        }
    }

    /// Whether the online update is on (adaptive controllers); None for the others.
    #[getter]
    fn online_update(&self) -> Option<bool> {
        match &self.inner {
            BenchmarkController::Adaptive(c) => Some(c.params().online_update),
            _ => None,
        }
    }

    /// Switches the online update on or off (adaptive controllers).
    fn set_online_update(&mut self, on: bool) -> PyResult<()> {
        match &mut self.inner {
            BenchmarkController::Adaptive(c) => {
                c.set_online_update(on);
                Ok(())
            }
            _ => Err(value_error(
                "set_online_update: only adaptive controllers update online",
            )),
        }
    }

    /// The controller's current Jacobian estimate of feature `feature` (from 1) at the shape in
    /// `features` (m, 3) and `gripper_poses` (p,): the adaptive controller's model with its
    /// online weights (3, n); diminishing rigidity's (3, n; the shape and poses are needed for
    /// rotating grippers); the model-free estimators' local Jacobian of their last goal's k
    /// targets (3 k, n; None before their first step).
    #[pyo3(signature = (feature, features = None, gripper_poses = None))]
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        feature: usize,
        features: Option<&Bound<'py, PyAny>>,
        gripper_poses: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let f = feature_number(feature, "feature")?;
        let m = self.m.unwrap_or(0);
        if matches!(
            self.inner,
            BenchmarkController::Adaptive(_) | BenchmarkController::DiminishingRigidity(_)
        ) && f.index() >= m
        {
            return Err(value_error(format!("feature: {feature} of {m} features")));
        }
        let x = features
            .map(|x| float_array(x, "features", &[Dim::Is(m), Dim::Is(3)]))
            .transpose()?
            .map(|(x, _)| x);
        let poses = match gripper_poses {
            Some(p) => float_array(p, "gripper_poses", &[Dim::Any])?.0,
            None => Vec::new(),
        };
        match &mut self.inner {
            BenchmarkController::Adaptive(c) => {
                let x = x.ok_or_else(|| {
                    value_error("features: the adaptive controller's Jacobian depends on the shape")
                })?;
                Ok(Some(matrix_array(py, &c.estimate(&x, &poses, f))?))
            }
            BenchmarkController::Broyden(c) => {
                c.jacobian().map(|j| matrix_array(py, j)).transpose()
            }
            BenchmarkController::LeastSquares(c) => {
                c.jacobian().map(|j| matrix_array(py, &j)).transpose()
            }
            BenchmarkController::DiminishingRigidity(c) => {
                let j = c
                    .jacobian(&[f], x.as_deref().unwrap_or(&[]), &poses)
                    .ok_or_else(|| {
                        value_error(
                            "features, gripper_poses: diminishing rigidity's Jacobian for a \
                             rotating gripper depends on the shape and the gripper poses",
                        )
                    })?;
                Ok(Some(matrix_array(py, &j)?))
            }
            BenchmarkController::Oracle(_) => Ok(None),
        }
    }

    fn __repr__(&self) -> String {
        format!("Controller({:?})", self.inner.controller().name())
    }
}
