//! The gymnasium environments' Rust side: `TaskEnv` (one episode at a time) and `VecTaskEnv`
//! (many, stepped in parallel with the GIL released, autoreset on the next step). The Python
//! classes in `rapier_dlo.envs` give them gymnasium's spaces and API.

use crate::arrays::{Dim, float_array, to_array};
use crate::episode::{EnvError, ObservationRow, StepOutcome, TaskEnv};
use crate::errors::{sim_error, value_error};
use crate::scene::PyScene;
use crate::world::{observation_dict, oracle_array, randomization_arg};
use glam::Vec3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rapier_dlo::render::{Moment, render_rgb};
use rayon::prelude::*;

fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::Sim(s) => sim_error(s),
        EnvError::Scene(m) => value_error(m),
        e @ (EnvError::EpisodeOver | EnvError::NotReset) => {
            pyo3::exceptions::PyRuntimeError::new_err(e.to_string())
        }
    }
}

/// The sizes of one environment's observation.
#[derive(Clone, Copy)]
struct Sizes {
    m: usize,
    p: usize,
    k: usize,
}

impl Sizes {
    fn of(env: &TaskEnv) -> Sizes {
        Sizes {
            m: env.feature_count(),
            p: env.pose_dim(),
            k: env.goal_count(),
        }
    }
}

/// Batched observation buffers, `rows` environments.
struct Batch {
    features: Vec<f32>,
    feature_velocities: Vec<f32>,
    gripper_poses: Vec<f32>,
    goal: Vec<f32>,
    goal_error: Vec<f32>,
    target: Vec<i64>,
}

impl Batch {
    fn new(rows: usize, s: Sizes) -> Batch {
        Batch {
            features: vec![0.0; rows * 3 * s.m],
            feature_velocities: vec![0.0; rows * 3 * s.m],
            gripper_poses: vec![0.0; rows * s.p],
            goal: vec![0.0; rows * 3 * s.k],
            goal_error: vec![0.0; rows * 3 * s.k],
            target: vec![0; rows * s.k],
        }
    }

    fn rows(&mut self, s: Sizes) -> impl IndexedParallelIterator<Item = ObservationRow<'_>> {
        self.features
            .par_chunks_mut(3 * s.m)
            .zip(self.feature_velocities.par_chunks_mut(3 * s.m))
            .zip(self.gripper_poses.par_chunks_mut(s.p.max(1)))
            .zip(self.goal.par_chunks_mut(3 * s.k))
            .zip(self.goal_error.par_chunks_mut(3 * s.k))
            .zip(self.target.par_chunks_mut(s.k))
            .map(|(((((f, v), p), g), e), t)| ObservationRow {
                features: f,
                feature_velocities: v,
                gripper_poses: p,
                goal: g,
                goal_error: e,
                target: t,
            })
    }

    /// The batch as a dict of arrays; `batch` None drops the leading axis (one environment).
    fn into_dict(
        self,
        py: Python<'_>,
        batch: Option<usize>,
        s: Sizes,
    ) -> PyResult<Bound<'_, PyDict>> {
        let lead: Vec<usize> = batch.into_iter().collect();
        let shape = |rest: &[usize]| -> Vec<usize> { lead.iter().chain(rest).copied().collect() };
        let obs = PyDict::new(py);
        obs.set_item("features", to_array(py, self.features, &shape(&[s.m, 3]))?)?;
        obs.set_item(
            "feature_velocities",
            to_array(py, self.feature_velocities, &shape(&[s.m, 3]))?,
        )?;
        obs.set_item(
            "gripper_poses",
            to_array(py, self.gripper_poses, &shape(&[s.p]))?,
        )?;
        obs.set_item("goal", to_array(py, self.goal, &shape(&[s.k, 3]))?)?;
        obs.set_item(
            "goal_error",
            to_array(py, self.goal_error, &shape(&[s.k, 3]))?,
        )?;
        let target = PyArray1::from_vec(py, self.target).reshape(shape(&[s.k]))?;
        obs.set_item("target", target)?;
        Ok(obs)
    }
}

/// One task environment's episodes (the Rust side of `rapier_dlo.envs.TaskEnv`).
///
/// `reset(seed)` starts an episode and returns the observation; `step(action)` returns
/// `(observation, reward, terminated, truncated, info)`; its actions are physical commands
/// (m/s, rad/s: the Python class normalises them). Observations are dicts of float32 arrays
/// `features` (m, 3), `feature_velocities` (m, 3), `gripper_poses` (p,), `goal` (k, 3),
/// `goal_error` (k, 3) (each goal point less its feature's position) and int64 `target` (k,)
/// (the goal's features, numbered from 1). The reward is minus the largest distance of a
/// target feature from its goal point, m, less `tension_weight` per N of the rope's largest
/// tension at a gripper; a step whose physics fails is charged its error for every step the
/// episode had left.
#[pyclass(name = "TaskEnv", module = "rapier_dlo._native")]
pub struct PyTaskEnv {
    env: TaskEnv,
    first: Option<Moment>,
}

fn moment(env: &TaskEnv) -> Option<Moment> {
    let world = env.current_world()?;
    let centre_line = world.centre_line(rapier_dlo::episode::CENTRE_LINE_POINTS);
    let (features, points, _) = env.goal();
    let y = world.features();
    let pairs: Vec<(Vec3, Vec3)> = features
        .iter()
        .zip(&points)
        .map(|(&f, p)| (y[f], *p))
        .collect();
    let (target, shape_goal) = if pairs.len() == 1 {
        (Some(pairs[0]), Vec::new())
    } else {
        (None, pairs)
    };
    Some(Moment {
        t: world.time(),
        centre_line,
        features: y.to_vec(),
        target,
        shape_goal,
        nails: env.nail_points().to_vec(),
        gripper: world.gripper_position(),
        other_rods: world.other_rods().centre_lines(&world.physics.bodies),
    })
}

fn info<'py>(
    py: Python<'py>,
    env: &TaskEnv,
    outcome: Option<&StepOutcome>,
) -> PyResult<Bound<'py, PyDict>> {
    let info = PyDict::new(py);
    info.set_item("error", env.error())?;
    info.set_item("time", env.current_world().map_or(0.0, |w| w.time()))?;
    info.set_item("steps", env.steps())?;
    info.set_item("active_target", env.active_target())?;
    info.set_item("is_success", outcome.is_some_and(|o| o.success))?;
    if let Some(o) = outcome {
        if let Some(why) = &o.failure {
            info.set_item("failure", why)?;
        }
        if let Some(k) = o.nailed {
            info.set_item("nailed", k)?;
        }
        info.set_item("tension", o.tension)?;
        info.set_item("stalled", o.stalled)?;
        info.set_item("reward_error", -o.error)?;
        info.set_item("reward_tension", -env.tension_weight() * o.tension)?;
        info.set_item("reward_failure", o.failure_charge)?;
    }
    Ok(info)
}

/// An environment of `scene` with the constructor's options (see `PyTaskEnv::new`).
fn build_env(
    scene: &rapier_dlo::scene::Scene,
    ranges: crate::randomize::Randomization,
    tension_weight: f64,
    goal_offset: Option<[(f64, f64); 3]>,
) -> PyResult<TaskEnv> {
    let env = TaskEnv::new(scene.clone(), ranges)
        .and_then(|env| env.with_tension_weight(tension_weight))
        .map_err(env_error)?;
    match goal_offset {
        Some(ranges) => env.with_goal_offset(ranges).map_err(env_error),
        None => Ok(env),
    }
}

fn action_values(env: &TaskEnv, action: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    Ok(float_array(action, "action", &[Dim::Is(env.command_dim())])?.0)
}

impl PyTaskEnv {
    fn observation_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = Sizes::of(&self.env);
        let mut batch = Batch::new(1, s);
        batch.rows(s).for_each(|row| self.env.observe(row));
        batch.into_dict(py, None, s)
    }
}

#[pymethods]
impl PyTaskEnv {
    /// An environment on `scene`'s task, its rope drawn per episode from `randomize` (see
    /// `World`) and its goal moved by an offset drawn in `goal_offset`, `((low, high),) * 3`
    /// in m per axis.
    #[new]
    #[pyo3(signature = (scene, randomize = None, tension_weight = 0.0, goal_offset = None))]
    fn new(
        scene: &PyScene,
        randomize: Option<&Bound<'_, PyAny>>,
        tension_weight: f64,
        goal_offset: Option<[(f64, f64); 3]>,
    ) -> PyResult<PyTaskEnv> {
        let ranges = randomization_arg(randomize, &scene.inner)?;
        let env = build_env(&scene.inner, ranges, tension_weight, goal_offset)?;
        Ok(PyTaskEnv { env, first: None })
    }

    /// Starts an episode (reseeding first when `seed` is given); returns `(observation, info)`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let env = &mut self.env;
        py.detach(|| env.reset(seed)).map_err(env_error)?;
        self.first = moment(&self.env);
        Ok((self.observation_dict(py)?, info(py, &self.env, None)?))
    }

    /// One control period; returns `(observation, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyDict>, f64, bool, bool, Bound<'py, PyDict>)> {
        if !self.env.is_ready() {
            return Err(env_error(EnvError::NotReset));
        }
        let action = action_values(&self.env, action)?;
        let env = &mut self.env;
        let outcome = py.detach(|| env.step(&action)).map_err(env_error)?;
        Ok((
            self.observation_dict(py)?,
            outcome.reward,
            outcome.terminated,
            outcome.truncated,
            info(py, &self.env, Some(&outcome))?,
        ))
    }

    /// The observation now.
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if !self.env.is_ready() {
            return Err(env_error(EnvError::NotReset));
        }
        self.observation_dict(py)
    }

    /// What a `Controller` sees now (see `World.observation`).
    fn controller_observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let world = self
            .env
            .current_world()
            .ok_or_else(|| env_error(EnvError::NotReset))?;
        observation_dict(py, world)
    }

    /// The goal now as a `Controller` takes it: `feature` (from 1), `position`, `velocity`;
    /// or `features` and `positions` for a desired shape.
    fn controller_goal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (features, points, velocity) = self.env.goal();
        let goal = PyDict::new(py);
        if self.env.goal_count() > 1 {
            let numbers: Vec<usize> = features.iter().map(|f| f + 1).collect();
            let flat: Vec<f32> = points.iter().flat_map(|p| p.to_array()).collect();
            goal.set_item("features", numbers)?;
            goal.set_item("positions", to_array(py, flat, &[points.len(), 3])?)?;
        } else {
            goal.set_item("feature", features[0] + 1)?;
            goal.set_item(
                "position",
                to_array(py, points[0].to_array().to_vec(), &[3])?,
            )?;
            goal.set_item(
                "velocity",
                to_array(py, velocity.to_array().to_vec(), &[3])?,
            )?;
        }
        Ok(goal)
    }

    /// The scene now as an RGB image (height, width, 3) uint8, the camera fixed per episode.
    #[pyo3(signature = (width = 480, height = 360))]
    fn render_rgb<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
            return Err(value_error("width, height: each must be 16 to 4096 pixels"));
        }
        let now = moment(&self.env).ok_or_else(|| env_error(EnvError::NotReset))?;
        let mut framing: Vec<&Moment> = self.first.iter().collect();
        // The goal points stay in the picture.
        let goal_moment = Moment {
            centre_line: self.env.goal().1,
            ..Moment::default()
        };
        framing.push(&goal_moment);
        let path: Vec<Vec3> = match self.env.scene().task.as_ref().map(|t| &t.kind) {
            Some(rapier_dlo::scene::TaskKind::Path { waypoints, .. }) => {
                waypoints.iter().map(|w| Vec3::from(w.1)).collect()
            }
            _ => Vec::new(),
        };
        let scene = self.env.scene();
        let pixels = py
            .detach(|| render_rgb(scene, &framing, &now, &path, (width, height)))
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        Ok(PyArray1::from_vec(py, pixels)
            .reshape([height as usize, width as usize, 3])?
            .into_any())
    }

    /// The true local Jacobian (3, n) of feature `feature` (from 1) in the episode's world now,
    /// or the stacked (3 k, n) one of a list of k features, by finite differences of forks
    /// (the benchmark's oracle).
    fn oracle_jacobian<'py>(
        &self,
        py: Python<'py>,
        feature: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let world = self
            .env
            .current_world()
            .ok_or_else(|| env_error(EnvError::NotReset))?;
        oracle_array(py, world, feature)
    }

    /// Whether an episode has been started.
    #[getter]
    fn is_ready(&self) -> bool {
        self.env.is_ready()
    }

    /// Per action component, the bound b of the action space [-b, b].
    #[getter]
    fn action_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let b = self.env.action_bounds();
        let n = b.len();
        to_array(py, b, &[n])
    }

    /// Number of features m.
    #[getter]
    fn feature_count(&self) -> usize {
        self.env.feature_count()
    }

    /// Goal points k.
    #[getter]
    fn goal_count(&self) -> usize {
        self.env.goal_count()
    }

    /// Action components n.
    #[getter]
    fn command_dim(&self) -> usize {
        self.env.command_dim()
    }

    /// Gripper pose components p.
    #[getter]
    fn pose_dim(&self) -> usize {
        self.env.pose_dim()
    }

    /// Control steps before an episode is truncated.
    #[getter]
    fn max_steps(&self) -> usize {
        self.env.max_steps()
    }

    /// The task's tolerance, m.
    #[getter]
    fn tolerance(&self) -> f64 {
        self.env.tolerance()
    }

    /// The control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.env.base_scene().control_period() as f64
    }

    /// The scene of the current episode (the drawn rope).
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene::new(self.env.scene().clone())
    }
}

/// `num_envs` task environments stepped in parallel in Rust with the GIL released, reset
/// automatically on the step after their episode ended (gymnasium's next-step autoreset: that
/// step ignores the environment's action and returns its first observation, reward 0, neither
/// terminated nor truncated). `reset(seed)` seeds environment i with `seed + i`.
#[pyclass(name = "VecTaskEnv", module = "rapier_dlo._native")]
pub struct PyVecTaskEnv {
    envs: Vec<TaskEnv>,
    needs_reset: Vec<bool>,
    sizes: Sizes,
}

#[pymethods]
impl PyVecTaskEnv {
    #[new]
    #[pyo3(signature = (scene, num_envs, randomize = None, tension_weight = 0.0, goal_offset = None))]
    fn new(
        scene: &PyScene,
        num_envs: usize,
        randomize: Option<&Bound<'_, PyAny>>,
        tension_weight: f64,
        goal_offset: Option<[(f64, f64); 3]>,
    ) -> PyResult<PyVecTaskEnv> {
        if num_envs == 0 {
            return Err(value_error("num_envs: must be at least 1"));
        }
        let ranges = randomization_arg(randomize, &scene.inner)?;
        let envs = (0..num_envs)
            .map(|_| build_env(&scene.inner, ranges.clone(), tension_weight, goal_offset))
            .collect::<PyResult<Vec<_>>>()?;
        let sizes = Sizes::of(&envs[0]);
        Ok(PyVecTaskEnv {
            needs_reset: vec![false; num_envs],
            envs,
            sizes,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Resets every environment (environment i from `seed + i` when `seed` is given); returns
    /// the batched observation (arrays with a leading axis of `num_envs`).
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyDict>> {
        let envs = &mut self.envs;
        py.detach(|| {
            envs.par_iter_mut()
                .enumerate()
                .try_for_each(|(i, env)| env.reset(seed.map(|s| s.wrapping_add(i as u64))))
        })
        .map_err(env_error)?;
        self.needs_reset.fill(false);
        self.observe(py)
    }

    /// Starts a new episode in each environment of `indices` now (from its own generator, as
    /// an autoreset does), so that it skips the autoreset its next step would have made;
    /// returns the batched observation. This is the same-step autoreset of
    /// stable-baselines3's vector environments.
    fn reset_envs<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.envs.len();
        if let Some(&bad) = indices.iter().find(|&&i| i >= n) {
            return Err(value_error(format!(
                "indices: {bad} is not an environment of the {n}"
            )));
        }
        let mut chosen = vec![false; n];
        indices.iter().for_each(|&i| chosen[i] = true);
        let envs = &mut self.envs;
        let needs_reset = &mut self.needs_reset;
        py.detach(|| {
            envs.par_iter_mut()
                .zip(needs_reset.par_iter_mut())
                .zip(chosen.par_iter())
                .filter(|(_, chosen)| **chosen)
                .try_for_each(|((env, reset), _)| {
                    *reset = false;
                    env.reset(None)
                })
        })
        .map_err(env_error)?;
        self.observe(py)
    }

    /// Steps every environment with its row of `actions` (num_envs, n); returns `(observation,
    /// rewards, terminated, truncated, errors, successes, tensions, stalled, failures)`, the
    /// last a list of the physics failures' reasons (None where there was none). A physics failure ends only its
    /// own environment's episode; an error raised here (a randomised rope that cannot be built
    /// at an autoreset) leaves the vector to be reset.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyDict>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Vec<Option<String>>,
    )> {
        let rows = self.envs.len();
        let n = self.envs[0].command_dim();
        if self.envs.iter().any(|e| !e.is_ready()) {
            return Err(env_error(EnvError::NotReset));
        }
        let (actions, _) = float_array(actions, "actions", &[Dim::Is(rows), Dim::Is(n)])?;
        let envs = &mut self.envs;
        let needs_reset = &mut self.needs_reset;
        let outcomes = py.detach(|| {
            envs.par_iter_mut()
                .zip(needs_reset.par_iter_mut())
                .zip(actions.par_chunks(n))
                .map(|((env, reset), action)| {
                    if *reset {
                        env.reset(None)?;
                        *reset = false;
                        return Ok(StepOutcome {
                            error: env.error(),
                            ..StepOutcome::default()
                        });
                    }
                    let outcome = env.step(action)?;
                    *reset = outcome.terminated || outcome.truncated;
                    Ok(outcome)
                })
                .collect::<Result<Vec<StepOutcome>, EnvError>>()
        });
        let outcomes = outcomes.map_err(env_error)?;
        let numpy = py.import("numpy")?;
        let floats = |f: fn(&StepOutcome) -> f64| {
            PyArray1::from_vec(py, outcomes.iter().map(f).collect()).into_any()
        };
        let bools = |f: fn(&StepOutcome) -> bool| {
            numpy.call_method1(
                "array",
                (outcomes.iter().map(f).collect::<Vec<_>>(), "bool"),
            )
        };
        Ok((
            self.observe(py)?,
            floats(|o| o.reward),
            bools(|o| o.terminated)?,
            bools(|o| o.truncated)?,
            floats(|o| o.error),
            bools(|o| o.success)?,
            floats(|o| o.tension),
            bools(|o| o.stalled)?,
            outcomes.iter().map(|o| o.failure.clone()).collect(),
        ))
    }

    /// The batched observation now.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.sizes;
        let mut batch = Batch::new(self.envs.len(), s);
        let envs = &self.envs;
        py.detach(|| {
            batch
                .rows(s)
                .zip(envs.par_iter())
                .for_each(|(row, env)| env.observe(row))
        });
        batch.into_dict(py, Some(self.envs.len()), s)
    }
}
