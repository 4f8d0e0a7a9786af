//! `World`: a scene's rope simulated headless, stepped one control period at a time from numpy.

use crate::arrays::{Dim, float_array, matrix_array, to_array};
use crate::errors::{SimulationError, feature_number, sim_error, value_error};
use crate::json::{to_json, to_python};
use crate::randomize::Randomization;
use crate::scene::PyScene;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::scene::Scene;
use rapier_dlo::sim::{DloWorld, NailId, SimError};
use serde::Serialize;

/// A rope simulated headless at its scene's control rate.
///
/// Arrays are float32: `features` (m, 3) in m, `feature_velocities` (m, 3) in m/s,
/// `gripper_poses` (p,) (a position per gripper, then a rotating gripper's quaternion x, y, z,
/// w), `link_poses` (links, 7) (centre, then quaternion x, y, z, w), `command` (n,).
/// `step(command)` takes n floats (m/s, and rad/s for a six-DoF gripper's last three), limited
/// by the grippers' speed limits and workspaces. A physics failure raises `SimulationError`
/// naming the step; the world must then be `reset()`.
///
/// `randomize` (a dict of `"field.path": (low, high)` over the scene's numeric fields, e.g.
/// `{"dlo.length": (0.4, 0.6)}`; or the rope as a whole, as the benchmark's variants change it,
/// `"rope.length"` in m and the factors `"rope.stiffness"`, `"rope.mass"`, `"rope.damping"`)
/// draws a new rope at each `reset(seed)`. Without it the simulation is deterministic and `seed`
/// changes nothing.
#[pyclass(name = "World", module = "rapier_dlo._native")]
pub struct PyWorld {
    base: Scene,
    scene: Scene,
    randomization: Randomization,
    rng: Rng,
    pub(crate) world: DloWorld,
    nails: Vec<Option<NailId>>,
    failed: Option<String>,
}

/// A copy of a world's state (bodies, joints, contacts, features, nails), to `restore` later.
#[pyclass(name = "WorldState", module = "rapier_dlo._native", frozen)]
pub struct PyWorldState {
    world: DloWorld,
    scene: Scene,
    nails: Vec<Option<NailId>>,
}

/// The invariant readings of a world, for `World.invariants()`.
#[derive(Serialize)]
struct Invariants {
    now: rapier_dlo::sim::InvariantReading,
    worst: rapier_dlo::sim::InvariantReading,
    tolerances: rapier_dlo::scene::InvariantSpec,
}

impl PyWorld {
    /// The exception of a failed step; a physics failure also marks the world as unusable.
    fn failure(&mut self, e: SimError) -> PyErr {
        if e.is_physics_failure() {
            self.failed = Some(e.to_string());
        }
        sim_error(e)
    }

    fn check_usable(&self) -> PyResult<()> {
        match &self.failed {
            Some(why) => Err(SimulationError::new_err(format!(
                "the world failed earlier ({why}); call reset() before using it again"
            ))),
            None => Ok(()),
        }
    }

    /// The scene of the current rope.
    pub(crate) fn current_scene(&self) -> &Scene {
        &self.scene
    }

    fn nail_id(&self, nail: usize) -> PyResult<NailId> {
        self.nails
            .get(nail)
            .copied()
            .flatten()
            .ok_or_else(|| value_error(format!("nail: {nail} is not a nail in place")))
    }
}

/// The domain randomisation of a `randomize` argument (None: none) over `base`.
pub(crate) fn randomization_arg(
    randomize: Option<&Bound<'_, PyAny>>,
    base: &Scene,
) -> PyResult<Randomization> {
    match randomize {
        Some(r) if !r.is_none() => {
            Randomization::parse(to_json(r, "randomize")?, base).map_err(value_error)
        }
        _ => Ok(Randomization::default()),
    }
}

/// The true local Jacobian in `world` of `feature`, a feature number (from 1) or a list of
/// them, by finite differences of forks (the benchmark's oracle): a (3, n) array for one
/// feature, the stacked (3 k, n) one for k. The GIL is released while the forks step.
pub(crate) fn oracle_array<'py>(
    py: Python<'py>,
    world: &DloWorld,
    feature: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let count = world.features().len();
    let numbers: Vec<usize> = match feature.extract::<usize>() {
        Ok(f) => vec![f],
        Err(_) => feature.extract().map_err(|_| {
            value_error("feature: expected a feature number or a list of feature numbers")
        })?,
    };
    if numbers.is_empty() {
        return Err(value_error("feature: an empty list of features"));
    }
    let targets = numbers
        .iter()
        .map(|&f| {
            let t = feature_number(f, "feature")?;
            if t.index() >= count {
                return Err(value_error(format!(
                    "feature: {f} is not one of the features 1..={count}"
                )));
            }
            Ok(t)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let j = py
        .detach(|| rapier_dlo::sim::oracle_jacobian(world, &targets))
        .map_err(sim_error)?;
    matrix_array(py, &j)
}

/// `world`'s feature positions now, (m, 3).
fn features_array<'py>(py: Python<'py>, world: &DloWorld) -> PyResult<Bound<'py, PyAny>> {
    let m = world.features().len();
    to_array(py, world.flat_features().to_vec(), &[m, 3])
}

/// `world`'s feature velocities over the last period, (m, 3).
fn feature_velocities_array<'py>(py: Python<'py>, world: &DloWorld) -> PyResult<Bound<'py, PyAny>> {
    let m = world.features().len();
    to_array(py, world.flat_feature_velocities().to_vec(), &[m, 3])
}

/// `world`'s gripper poses now, (p,).
fn gripper_poses_array<'py>(py: Python<'py>, world: &DloWorld) -> PyResult<Bound<'py, PyAny>> {
    let poses = world.gripper_poses();
    let p = poses.len();
    to_array(py, poses, &[p])
}

/// The command `world` applied over the last period, (n,).
fn command_array<'py>(py: Python<'py>, world: &DloWorld) -> PyResult<Bound<'py, PyAny>> {
    let n = world.command().len();
    to_array(py, world.command().to_vec(), &[n])
}

/// Each gripper's wrench on the rope in the last physics step, (g, 6): force (N), torque (N m).
fn wrenches_array<'py>(py: Python<'py>, world: &DloWorld) -> PyResult<Bound<'py, PyAny>> {
    let wrenches = world.gripper_wrenches();
    let g = wrenches.len() / 6;
    to_array(py, wrenches, &[g, 6])
}

/// What a controller sees of `world` now (see `World.observation`).
pub(crate) fn observation_dict<'py>(
    py: Python<'py>,
    world: &DloWorld,
) -> PyResult<Bound<'py, PyDict>> {
    let obs = PyDict::new(py);
    obs.set_item("features", features_array(py, world)?)?;
    obs.set_item("feature_velocities", feature_velocities_array(py, world)?)?;
    obs.set_item("last_command", command_array(py, world)?)?;
    obs.set_item("gripper_poses", gripper_poses_array(py, world)?)?;
    obs.set_item("locked", world.locked())?;
    obs.set_item("gripper_wrenches", wrenches_array(py, world)?)?;
    obs.set_item("time", world.time())?;
    obs.set_item("period", world.control_period() as f64)?;
    Ok(obs)
}

#[pymethods]
impl PyWorld {
    /// Builds and settles the world of `scene` (its `settle_seconds` with the gripper still).
    #[new]
    #[pyo3(signature = (scene, randomize = None, seed = None))]
    fn new(
        py: Python<'_>,
        scene: &PyScene,
        randomize: Option<&Bound<'_, PyAny>>,
        seed: Option<u64>,
    ) -> PyResult<PyWorld> {
        let base = scene.inner.clone();
        let randomization = randomization_arg(randomize, &base)?;
        let mut rng = Rng::new(seed.unwrap_or(0));
        let scene = randomization.draw(&base, &mut rng).map_err(value_error)?;
        let world = py.detach(|| DloWorld::new(&scene)).map_err(sim_error)?;
        Ok(PyWorld {
            base,
            scene,
            randomization,
            rng,
            world,
            nails: Vec::new(),
            failed: None,
        })
    }

    /// Rebuilds the world from its scene, settled, at time 0; with `randomize`, draws a new
    /// rope (from `seed` when given, else from the generator's next numbers).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        if let Some(seed) = seed {
            self.rng = Rng::new(seed);
        }
        self.scene = self
            .randomization
            .draw(&self.base, &mut self.rng)
            .map_err(value_error)?;
        let scene = &self.scene;
        self.world = py.detach(|| DloWorld::new(scene)).map_err(sim_error)?;
        self.nails.clear();
        self.failed = None;
        Ok(())
    }

    /// One control period with `command` (n floats); returns the command applied after the
    /// grippers' limits, shape (n,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        command: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.check_usable()?;
        let n = self.world.command().len();
        let (command, _) = float_array(command, "command", &[Dim::Is(n)])?;
        let world = &mut self.world;
        let stepped = py.detach(|| world.step_command(&command).map(|a| a.to_vec()));
        match stepped {
            Ok(applied) => to_array(py, applied, &[n]),
            Err(e) => Err(self.failure(e)),
        }
    }

    /// Steps a control period per row of `commands` (N, n), or `count` periods with one
    /// command (n,), in a Rust loop with the GIL released: an open-loop trajectory without a
    /// Python call per step. Stops at the first failure, which raises as `step` does.
    #[pyo3(signature = (commands, count = None))]
    fn step_many(
        &mut self,
        py: Python<'_>,
        commands: &Bound<'_, PyAny>,
        count: Option<usize>,
    ) -> PyResult<()> {
        self.check_usable()?;
        let n = self.world.command().len();
        let (commands, rows) = match count {
            Some(count) => (float_array(commands, "commands", &[Dim::Is(n)])?.0, count),
            None => {
                let (values, shape) = float_array(commands, "commands", &[Dim::Any, Dim::Is(n)])?;
                (values, shape[0])
            }
        };
        let world = &mut self.world;
        let stepped: Result<(), SimError> = py.detach(|| {
            for k in 0..rows {
                let row = if count.is_some() { 0 } else { k };
                world.step_command(&commands[row * n..(row + 1) * n])?;
            }
            Ok(())
        });
        stepped.map_err(|e| self.failure(e))
    }

    /// Feature positions at the last control step, shape (m, 3), m.
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        features_array(py, &self.world)
    }

    /// Feature velocities over the last control period, shape (m, 3), m/s.
    #[getter]
    fn feature_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        feature_velocities_array(py, &self.world)
    }

    /// The grippers' poses, shape (p,).
    #[getter]
    fn gripper_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        gripper_poses_array(py, &self.world)
    }

    /// Every link's pose, shape (links, 7): centre (m), then quaternion x, y, z, w.
    #[getter]
    fn link_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let poses = self.world.link_poses();
        let links = poses.len() / 7;
        to_array(py, poses, &[links, 7])
    }

    /// The number of the scene's `other_rods`.
    #[getter]
    fn other_rod_count(&self) -> usize {
        self.world.other_rods().rods().len()
    }

    /// Every link's pose of the scene's `other_rods[rod]`, shape (links, 7), as `link_poses`.
    ///
    /// Raises `IndexError` for a rod the scene does not have.
    fn other_rod_link_poses<'py>(
        &self,
        py: Python<'py>,
        rod: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rods = self.world.other_rods().rods();
        let Some(other) = rods.get(rod) else {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "other_rods[{rod}]: the scene has {} other rods",
                rods.len()
            )));
        };
        let mut poses = Vec::with_capacity(7 * other.links().len());
        other.link_poses(&self.world.physics.bodies, &mut poses);
        let links = poses.len() / 7;
        to_array(py, poses, &[links, 7])
    }

    /// The command applied over the last control period, shape (n,).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        command_array(py, &self.world)
    }

    /// The grippers' motion over the last control period, (n,), laid out as `command`: less
    /// than the command where a gripper stalled at its force limit.
    #[getter]
    fn achieved_command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let achieved = self.world.achieved_command().to_vec();
        let n = achieved.len();
        to_array(py, achieved, &[n])
    }

    /// Each gripper's wrench on the rope in the last physics step, (g, 6) in command order:
    /// the force (N) then the torque (N m), world axes.
    #[getter]
    fn gripper_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        wrenches_array(py, &self.world)
    }

    /// The rope's tension where each gripper holds it, (g,) in N: the norm of its force.
    #[getter]
    fn tension<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let tension: Vec<f32> = self
            .world
            .gripper_loads()
            .iter()
            .map(|l| l.force.length())
            .collect();
        let g = tension.len();
        to_array(py, tension, &[g])
    }

    /// Whether each gripper stalled in the last step (at its force or torque limit, or its
    /// grasp slipping).
    #[getter]
    fn stalled(&self) -> Vec<bool> {
        self.world
            .gripper_loads()
            .iter()
            .map(|l| l.stalled)
            .collect()
    }

    /// Seconds each gripper spent stalled since time 0.
    #[getter]
    fn time_at_limit(&self) -> Vec<f64> {
        self.world.time_at_limit()
    }

    /// The features' arc lengths from the fixed end, shape (m,), m.
    #[getter]
    fn arc_lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let arc = self.world.feature_arc_lengths().to_vec();
        let m = arc.len();
        to_array(py, arc, &[m])
    }

    /// Simulated time since the end of settling, s.
    #[getter]
    fn time(&self) -> f64 {
        self.world.time()
    }

    /// Physics steps since the end of settling.
    #[getter]
    fn steps(&self) -> u64 {
        self.world.steps()
    }

    /// The control period, s.
    #[getter]
    fn control_period(&self) -> f32 {
        self.world.control_period()
    }

    /// Command components n.
    #[getter]
    fn command_dim(&self) -> usize {
        self.world.command().len()
    }

    /// Number of features m.
    #[getter]
    fn feature_count(&self) -> usize {
        self.world.features().len()
    }

    /// The scene of the current rope (with `randomize`, the drawn one).
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene::new(self.scene.clone())
    }

    /// The invariants: `now` (measured at this moment), `worst` (the maxima since the world was
    /// built, settling included) and the `tolerances` that stop a run, as dicts in SI units.
    fn invariants<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let now = rapier_dlo::sim::InvariantReading::measure(
            self.world.dlo(),
            &self.world.physics.bodies,
        );
        to_python(
            py,
            &Invariants {
                now,
                worst: self.world.invariants().run_maxima(),
                tolerances: self.world.invariants().tolerances().clone(),
            },
        )
    }

    /// What a controller sees now: a dict of `features`, `feature_velocities`,
    /// `last_command`, `gripper_poses`, `locked` (n bools), `time` and `period`, for
    /// `Controller.command`.
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        observation_dict(py, &self.world)
    }

    /// A copy of the state now, for `restore`: planners and MPC branch from it.
    fn snapshot(&self) -> PyResult<PyWorldState> {
        self.check_usable()?;
        Ok(PyWorldState {
            world: self.world.fork(),
            scene: self.scene.clone(),
            nails: self.nails.clone(),
        })
    }

    /// Puts the world back in the state of `snapshot()`: stepping on gives, bit for bit, what
    /// stepping from the snapshot's moment gave.
    fn restore(&mut self, state: &PyWorldState) {
        self.world = state.world.fork();
        self.scene = state.scene.clone();
        self.nails = state.nails.clone();
        self.failed = None;
    }

    /// An independent world in this world's state.
    fn fork(&self) -> PyResult<PyWorld> {
        self.check_usable()?;
        Ok(PyWorld {
            base: self.base.clone(),
            scene: self.scene.clone(),
            randomization: self.randomization.clone(),
            rng: self.rng.clone(),
            world: self.world.fork(),
            nails: self.nails.clone(),
            failed: None,
        })
    }

    /// Nails feature `feature` (numbered from 1, as in the paper) to the world where it is
    /// now; returns the nail's id for `release` and `nail_drift`.
    fn nail_feature(&mut self, feature: usize) -> PyResult<usize> {
        self.check_usable()?;
        let f = feature_number(feature, "feature")?;
        let nail = self.world.nail_feature(f).map_err(sim_error)?;
        self.nails.push(Some(nail));
        Ok(self.nails.len() - 1)
    }

    /// Nails the point at arc length `s` (m from the fixed end) where it is now.
    fn nail_at(&mut self, s: f32) -> PyResult<usize> {
        self.check_usable()?;
        let nail = self.world.nail_at(s).map_err(sim_error)?;
        self.nails.push(Some(nail));
        Ok(self.nails.len() - 1)
    }

    /// Removes a nail.
    fn release(&mut self, nail: usize) -> PyResult<()> {
        let id = self.nail_id(nail)?;
        self.world.release(id).map_err(sim_error)?;
        self.nails[nail] = None;
        Ok(())
    }

    /// How far a nailed point has moved since it was nailed, m.
    fn nail_drift(&self, nail: usize) -> PyResult<f32> {
        let id = self.nail_id(nail)?;
        self.world.nail_drift(id).map_err(sim_error)
    }

    /// The true local Jacobian of `feature` (from 1; or a list of features) by finite
    /// differences of forks of this world (the benchmark's oracle), shape (3, n), or the stacked
    /// (3 k, n) for k features: d(feature velocity)/d(command), a column per command component
    /// (m/s per m/s, or per rad/s for a turning one).
    fn oracle_jacobian<'py>(
        &self,
        py: Python<'py>,
        feature: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.check_usable()?;
        oracle_array(py, &self.world, feature)
    }

    fn __repr__(&self) -> String {
        format!(
            "World(links={}, features={}, n={}, t={:.3} s)",
            self.scene.dlo.links.get(),
            self.world.features().len(),
            self.world.command().len(),
            self.world.time()
        )
    }
}
