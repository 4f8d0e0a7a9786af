//! The episodes of the gymnasium environments: a task scene's [`Episode`] (the library's
//! world, task runtime and reward) reset from a seed, with the rope drawn from a
//! randomisation and the goal moved by a drawn offset. The Python `Env` classes and the
//! vector environment are thin shells around [`TaskEnv`], so one environment stepped alone
//! and many stepped in parallel run exactly this code, and an episode's verdict is the task
//! runtime's ([`rapier_dlo::task`]), as the command line's runs are.
//!
//! Goal, reward and termination are the library's ([`rapier_dlo::episode`]): the goal is `k`
//! points for `k` target features (the fixed point, the path's point at the current time, the
//! active target of a sequence, or every target of a shape); the reward of a step is minus
//! the error after it, less the tension penalty, plus the failure charge of a failed step;
//! an episode terminates when the task is done or fails and is truncated at its duration.

use crate::randomize::Randomization;
use glam::Vec3;
use rapier_dlo::common::gripper_kinds;
use rapier_dlo::common::rng::Rng;
pub use rapier_dlo::episode::StepOutcome;
use rapier_dlo::episode::{Episode, EpisodeError};
use rapier_dlo::scene::{GripperKind, Scene, TaskKind};
use rapier_dlo::sim::{DloWorld, SimError};
use rapier_dlo::task::{TaskError, TaskRuntime};

/// The command bound of a translating axis without a speed limit, m/s.
pub const DEFAULT_SPEED_BOUND: f32 = 1.0;
/// The command bound of a rotating axis without an angular speed limit, rad/s.
pub const DEFAULT_ANGULAR_BOUND: f32 = std::f32::consts::PI;

/// An error that ends the environment's use until it is reset or rebuilt.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The scene cannot make an environment.
    #[error("{0}")]
    Scene(String),
    /// The world could not be built (an invalid randomised rope, settling that failed).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// `step` after the episode ended, before `reset`.
    #[error("the episode is over (terminated or truncated): call reset() before step()")]
    EpisodeOver,
    /// `step` before the first `reset`.
    #[error("call reset() before step()")]
    NotReset,
}

/// One episode of a task scene at a time.
pub struct TaskEnv {
    base: Scene,
    randomization: Randomization,
    rng: Rng,
    /// The settled world of `base`, forked at each reset when nothing is randomised.
    template: Option<DloWorld>,
    scene: Scene,
    /// The current episode; `None` until the first reset.
    episode: Option<Episode>,
    /// The base scene's task, for what is asked before the first reset.
    base_task: TaskRuntime,
    /// Goal points at once, the same in every episode (the observation's `k`).
    goal_count: usize,
    command_dim: usize,
    tension_weight: f64,
    /// Per axis, the range of the goal's translation drawn per episode.
    goal_offset: Option<[(f64, f64); 3]>,
}

fn task_of(scene: &Scene) -> Result<TaskRuntime, EnvError> {
    TaskRuntime::of_scene(scene).map_err(|e| match e {
        TaskError::NoTask => {
            EnvError::Scene("the scene has no `task` section: an environment needs one".into())
        }
        e => EnvError::Scene(e.to_string()),
    })
}

impl TaskEnv {
    /// An environment on `scene`'s task, its rope drawn from `randomization` at each reset.
    /// It has no world until the first [`TaskEnv::reset`].
    ///
    /// # Errors
    /// [`EnvError::Scene`] for a scene without a task or without a gripper.
    pub fn new(scene: Scene, randomization: Randomization) -> Result<TaskEnv, EnvError> {
        let base_task = task_of(&scene)?;
        if scene.grippers().is_empty() {
            return Err(EnvError::Scene(
                "the scene has no gripper: an environment's action moves one".into(),
            ));
        }
        let command_dim = gripper_kinds::command_dim(&scene.gripper_kinds());
        let goal_count = match base_task.kind() {
            TaskKind::Shape { .. } => base_task.targets().len(),
            _ => 1,
        };
        Ok(TaskEnv {
            goal_count,
            base_task,
            scene: scene.clone(),
            base: scene,
            randomization,
            rng: Rng::new(0),
            template: None,
            episode: None,
            command_dim,
            tension_weight: 0.0,
            goal_offset: None,
        })
    }

    /// Starts an episode: a settled world of a rope drawn from the randomisation (the base
    /// scene's when there is none), and the task drawn with it (its goal moved by the goal
    /// offset, and any field of `task` a range names), reseeding the generator first when
    /// `seed` is given. The base scene's settled world is forked, not rebuilt, when only the
    /// task was drawn.
    ///
    /// # Errors
    /// [`EnvError::Sim`] when the world cannot be built; [`EnvError::Scene`] when a drawn
    /// rope or task is invalid.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        if let Some(seed) = seed {
            self.rng = Rng::new(seed);
        }
        self.scene = self
            .randomization
            .draw(&self.base, &mut self.rng)
            .map_err(EnvError::Scene)?;
        if let (Some(ranges), Some(task)) = (self.goal_offset, self.scene.task.as_mut()) {
            let offset = ranges.map(|(low, high)| self.rng.range(low, high) as f32);
            task.kind.translate(offset);
        }
        let task = task_of(&self.scene)?;
        let same_rope = Scene {
            task: self.base.task.clone(),
            ..self.scene.clone()
        } == self.base;
        let world = if same_rope {
            if self.template.is_none() {
                self.template = Some(DloWorld::new(&self.base)?);
            }
            self.template.as_ref().expect("built above").fork()
        } else {
            DloWorld::new(&self.scene)?
        };
        self.episode = Some(Episode::new(world, task, self.tension_weight));
        Ok(())
    }

    fn episode(&self) -> &Episode {
        self.episode.as_ref().expect("reset before use")
    }

    /// The task now: the episode's, or the base scene's before the first reset.
    fn task(&self) -> &TaskRuntime {
        self.episode.as_ref().map_or(&self.base_task, |e| e.task())
    }

    /// Whether the environment has been reset at least once.
    pub fn is_ready(&self) -> bool {
        self.episode.is_some()
    }

    /// The scene of the current episode (the randomised rope).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The base scene.
    pub fn base_scene(&self) -> &Scene {
        &self.base
    }

    /// The world of the current episode.
    pub fn current_world(&self) -> Option<&DloWorld> {
        self.episode.as_ref().map(|e| e.world())
    }

    /// Number of features m.
    pub fn feature_count(&self) -> usize {
        self.base.features.count.get()
    }

    /// Number of goal points k.
    pub fn goal_count(&self) -> usize {
        self.goal_count
    }

    /// Command components n.
    pub fn command_dim(&self) -> usize {
        self.command_dim
    }

    /// Pose components of the grippers.
    pub fn pose_dim(&self) -> usize {
        gripper_kinds::pose_dim(&self.base.gripper_kinds())
    }

    /// The same environment charging `weight` per newton of the rope's largest tension at a
    /// gripper in each step's reward (0 by default: a taut rope costs nothing but its error).
    ///
    /// # Errors
    /// [`EnvError::Scene`] for a negative or non-finite weight.
    pub fn with_tension_weight(mut self, weight: f64) -> Result<TaskEnv, EnvError> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(EnvError::Scene(format!(
                "tension_weight: must be a finite number >= 0, got {weight}"
            )));
        }
        self.tension_weight = weight;
        Ok(self)
    }

    /// The same environment translating the task's goal (every goal point together,
    /// [`TaskKind::translate`]) per episode by an offset drawn uniformly in `ranges`, one
    /// `(low, high)` per axis in m, from the episode's generator after the rope's fields.
    ///
    /// # Errors
    /// [`EnvError::Scene`] for a range that is not finite with `low <= high`.
    pub fn with_goal_offset(mut self, ranges: [(f64, f64); 3]) -> Result<TaskEnv, EnvError> {
        for (axis, (low, high)) in ["x", "y", "z"].iter().zip(ranges) {
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(EnvError::Scene(format!(
                    "goal_offset[{axis}]: ({low}, {high}) is not a finite range with low <= high"
                )));
            }
        }
        self.goal_offset = Some(ranges);
        Ok(self)
    }

    /// The weight of the tension penalty, per N.
    pub fn tension_weight(&self) -> f64 {
        self.tension_weight
    }

    /// Control steps before truncation.
    pub fn max_steps(&self) -> usize {
        self.task().max_steps()
    }

    /// The task's tolerance, m.
    pub fn tolerance(&self) -> f64 {
        self.task().tolerance()
    }

    /// Control steps taken in this episode.
    pub fn steps(&self) -> usize {
        self.episode.as_ref().map_or(0, |e| e.steps())
    }

    /// The error now, m.
    pub fn error(&self) -> f64 {
        self.episode.as_ref().map_or(f64::NAN, |e| e.error())
    }

    /// The index of the active target (sequences; 0 otherwise).
    pub fn active_target(&self) -> usize {
        match self.task().kind() {
            TaskKind::Shape { .. } => 0,
            _ => self.task().active_target(),
        }
    }

    /// The points nailed so far.
    pub fn nail_points(&self) -> Vec<Vec3> {
        self.task().nails().iter().map(|n| n.point).collect()
    }

    /// Per command component, the bound of the action space: a translating axis's speed
    /// limit ([`DEFAULT_SPEED_BOUND`] without one), a rotating axis's angular limit
    /// ([`DEFAULT_ANGULAR_BOUND`] without one).
    pub fn action_bounds(&self) -> Vec<f32> {
        let mut bounds = Vec::with_capacity(self.command_dim);
        for (_, g) in self.base.grippers() {
            let linear = g.speed_limit.map_or(DEFAULT_SPEED_BOUND, |s| s.get());
            bounds.extend([linear; 3]);
            if g.kind == GripperKind::SixDof {
                let angular = g
                    .angular_speed_limit
                    .map_or(DEFAULT_ANGULAR_BOUND, |s| s.get());
                bounds.extend([angular; 3]);
            }
        }
        bounds
    }

    /// The goal's features (0-based indices) and points now, and the goal velocity of a path.
    pub fn goal(&self) -> (Vec<usize>, Vec<Vec3>, Vec3) {
        match &self.episode {
            Some(episode) => {
                let (features, points, velocity) = episode.goal();
                (
                    features.iter().map(|f| f.index()).collect(),
                    points,
                    velocity,
                )
            }
            None => {
                let task = self.task();
                let targets = match task.kind() {
                    TaskKind::Shape { .. } => task.targets(),
                    _ => &task.targets()[..1],
                };
                (
                    targets.iter().map(|t| t.0.index()).collect(),
                    targets.iter().map(|t| t.1).collect(),
                    Vec3::ZERO,
                )
            }
        }
    }

    /// One control period with `action` (n values, finite; limited by the grippers' speed
    /// limits and workspaces as every command is).
    ///
    /// # Errors
    /// [`EnvError::NotReset`], [`EnvError::EpisodeOver`], [`EnvError::Sim`] for a command of
    /// the wrong length. A physics failure or a nail that cannot be placed is not an error: it
    /// terminates the episode with its reason.
    pub fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let episode = self.episode.as_mut().ok_or(EnvError::NotReset)?;
        episode.step(action).map_err(|e| match e {
            EpisodeError::Over => EnvError::EpisodeOver,
            EpisodeError::Sim(e) => EnvError::Sim(e),
            EpisodeError::Task(e) => EnvError::Scene(e.to_string()),
        })
    }

    /// Feature positions, `3 m` values.
    pub fn features(&self) -> &[f32] {
        self.episode().world().flat_features()
    }

    /// Feature velocities over the last period, `3 m` values.
    pub fn feature_velocities(&self) -> &[f32] {
        self.episode().world().flat_feature_velocities()
    }

    /// The grippers' poses, [`TaskEnv::pose_dim`] values.
    pub fn gripper_poses(&self) -> Vec<f32> {
        self.episode().world().gripper_poses()
    }

    /// Writes the observation into the flat buffers of a batch row: features and their
    /// velocities (`3 m` each), gripper poses, goal points (`3 k`), each goal point less its
    /// feature's position (`3 k`) and goal features (`k`, numbered from 1).
    pub fn observe(&self, out: ObservationRow<'_>) {
        let y = self.features();
        out.features.copy_from_slice(y);
        out.feature_velocities
            .copy_from_slice(self.feature_velocities());
        out.gripper_poses.copy_from_slice(&self.gripper_poses());
        let (features, points, _) = self.goal();
        for (k, (p, &f)) in points.iter().zip(&features).enumerate() {
            out.goal[3 * k..3 * k + 3].copy_from_slice(&p.to_array());
            for axis in 0..3 {
                out.goal_error[3 * k + axis] = p[axis] - y[3 * f + axis];
            }
        }
        for (o, f) in out.target.iter_mut().zip(features) {
            *o = f as i64 + 1;
        }
    }
}

/// Where one environment's observation goes in a batch.
pub struct ObservationRow<'a> {
    /// `3 m` feature positions.
    pub features: &'a mut [f32],
    /// `3 m` feature velocities.
    pub feature_velocities: &'a mut [f32],
    /// The grippers' poses.
    pub gripper_poses: &'a mut [f32],
    /// `3 k` goal points.
    pub goal: &'a mut [f32],
    /// `3 k`: each goal point less its feature's position, where the target still has to go.
    pub goal_error: &'a mut [f32],
    /// `k` goal features, numbered from 1 as everywhere in the Python API.
    pub target: &'a mut [i64],
}
