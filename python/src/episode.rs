//! The episodes of the gymnasium environments, in Rust: a task scene's world, its goal, reward
//! and termination, reset from a seed. The Python `Env` classes and the vector environment are
//! thin shells around [`TaskEnv`], so one environment stepped alone and many stepped in
//! parallel run exactly this code.
//!
//! Goal, reward and termination, per kind of task (the scene's `task.kind`):
//! - the goal is `k` points for `k` target features: the fixed point (`FixedTarget`), the
//!   path's point at the current time (`Path`), the active target (`Sequence`), or every
//!   target at once (`Shape`);
//! - the reward of a step is minus the error after it: the largest distance, in metres, of a
//!   target feature from its goal point, less an optional tension penalty (its weight per N of
//!   the rope's largest tension at a gripper, [`TaskEnv::with_tension_weight`]);
//! - a step whose physics fails is also charged its error for every step the episode had left
//!   ([`StepOutcome::failure_charge`]), so ending an episode by breaking the rope never scores
//!   better than carrying on at the same error until the end;
//! - a taut rope is a state, not an end: a gripper pulled past the rope's reach stalls
//!   ([`rapier_dlo::sim::stall`]) and the step reports its tension and stall;
//! - an episode terminates when its goal is reached: the error below the task's `tolerance`
//!   (`FixedTarget`, `Shape`; a `Path` once its last waypoint's time has passed), or, for a
//!   `Sequence`, when its last target is nailed (each target is nailed where it is once it
//!   has stayed within tolerance for `hold_seconds`); and when the physics truly fails (a
//!   non-finite state or a broken invariant), with the reason in [`StepOutcome::failure`];
//! - it is truncated at the task's `duration`.

use crate::randomize::Randomization;
use glam::Vec3;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::common::{Feature, gripper_kinds};
use rapier_dlo::scene::{GripperKind, Scene, TaskKind};
use rapier_dlo::sim::{DloWorld, SimError};
use rapier_dlo_experiments::tasks::{path_goal, task_targets};

/// The command bound of a translating axis without a speed limit, m/s.
pub const DEFAULT_SPEED_BOUND: f32 = 1.0;
/// The command bound of a rotating axis without an angular speed limit, rad/s.
pub const DEFAULT_ANGULAR_BOUND: f32 = std::f32::consts::PI;

/// What one step of an episode did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// Minus the error after the step, m, less the tension penalty
    /// ([`TaskEnv::with_tension_weight`]), plus the failure charge.
    pub reward: f64,
    /// When the physics failed in this step: minus its error for each step the episode had
    /// left before its duration (already in `reward`); 0 otherwise.
    pub failure_charge: f64,
    /// The goal was reached or the physics failed.
    pub terminated: bool,
    /// The task's duration passed.
    pub truncated: bool,
    /// The largest distance of a target feature from its goal point after the step, m.
    pub error: f64,
    /// The goal was reached.
    pub success: bool,
    /// Why the physics failed, if it did.
    pub failure: Option<String>,
    /// The index of the target nailed in this step (sequences).
    pub nailed: Option<usize>,
    /// The rope's largest tension at a gripper after the step, N.
    pub tension: f64,
    /// Whether a gripper was stalled (at its force limit, or its grasp slipping) in the last
    /// physics step: a taut rope, a state of the episode, not its end.
    pub stalled: bool,
}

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

/// What an episode's task asks, read from its scene's `task` section.
#[derive(Clone, Debug)]
struct TaskGoal {
    kind: TaskKind,
    tolerance: f64,
    hold: Option<f64>,
    max_steps: usize,
    targets: Vec<(Feature, Vec3)>,
}

impl TaskGoal {
    fn of(scene: &Scene) -> Result<TaskGoal, EnvError> {
        let task = scene.task.as_ref().ok_or_else(|| {
            EnvError::Scene("the scene has no `task` section: an environment needs one".into())
        })?;
        Ok(TaskGoal {
            targets: task_targets(&task.kind),
            hold: match &task.kind {
                TaskKind::Sequence { hold_seconds, .. } => Some(hold_seconds.get() as f64),
                _ => None,
            },
            kind: task.kind.clone(),
            tolerance: task.tolerance.get() as f64,
            max_steps: scene.task_control_steps().expect("the scene has a task"),
        })
    }

    /// Goal points at once: every target of a shape, one otherwise.
    fn targets_at_once(&self) -> usize {
        match self.kind {
            TaskKind::Shape { .. } => self.targets.len(),
            _ => 1,
        }
    }
}

/// One episode of a task scene at a time.
pub struct TaskEnv {
    base: Scene,
    randomization: Randomization,
    rng: Rng,
    /// The settled world of `base`, forked at each reset when nothing is randomised.
    template: Option<DloWorld>,
    scene: Scene,
    world: Option<DloWorld>,
    /// The task of the current episode (the base scene's until the first reset).
    goal: TaskGoal,
    /// Goal points at once, the same in every episode (the observation's `k`).
    goal_count: usize,
    active: usize,
    within_since: Option<f64>,
    nail_points: Vec<Vec3>,
    steps: usize,
    over: bool,
    error: f64,
    command_dim: usize,
    tension_weight: f64,
    /// Per axis, the range of the goal's translation drawn per episode.
    goal_offset: Option<[(f64, f64); 3]>,
}

impl TaskEnv {
    /// An environment on `scene`'s task, its rope drawn from `randomization` at each reset.
    /// It has no world until the first [`TaskEnv::reset`].
    ///
    /// # Errors
    /// [`EnvError::Scene`] for a scene without a task or without a gripper.
    pub fn new(scene: Scene, randomization: Randomization) -> Result<TaskEnv, EnvError> {
        let goal = TaskGoal::of(&scene)?;
        if scene.grippers().is_empty() {
            return Err(EnvError::Scene(
                "the scene has no gripper: an environment's action moves one".into(),
            ));
        }
        let command_dim = gripper_kinds::command_dim(&scene.gripper_kinds());
        Ok(TaskEnv {
            goal_count: goal.targets_at_once(),
            goal,
            scene: scene.clone(),
            base: scene,
            randomization,
            rng: Rng::new(0),
            template: None,
            world: None,
            active: 0,
            within_since: None,
            nail_points: Vec::new(),
            steps: 0,
            over: false,
            error: f64::NAN,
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
    /// rope is invalid.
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
        self.goal = TaskGoal::of(&self.scene)?;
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
        self.world = Some(world);
        self.active = 0;
        self.within_since = None;
        self.nail_points.clear();
        self.steps = 0;
        self.over = false;
        self.error = self.current_error();
        Ok(())
    }

    fn world(&self) -> &DloWorld {
        self.world.as_ref().expect("reset before use")
    }

    /// Whether the environment has been reset at least once.
    pub fn is_ready(&self) -> bool {
        self.world.is_some()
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
        self.world.as_ref()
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
        self.goal.max_steps
    }

    /// The task's tolerance, m.
    pub fn tolerance(&self) -> f64 {
        self.goal.tolerance
    }

    /// Control steps taken in this episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The error now, m.
    pub fn error(&self) -> f64 {
        self.error
    }

    /// The index of the active target (sequences; 0 otherwise).
    pub fn active_target(&self) -> usize {
        self.active.min(self.goal.targets.len() - 1)
    }

    /// The points nailed so far.
    pub fn nail_points(&self) -> &[Vec3] {
        &self.nail_points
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
        let t = self.world.as_ref().map_or(0.0, |w| w.time());
        match &self.goal.kind {
            TaskKind::Shape { .. } => (
                self.goal.targets.iter().map(|t| t.0.index()).collect(),
                self.goal.targets.iter().map(|t| t.1).collect(),
                Vec3::ZERO,
            ),
            TaskKind::Path { feature, waypoints } => {
                let (p, v) = path_goal(waypoints, t);
                (vec![feature.index()], vec![p], v)
            }
            _ => {
                let (f, p) = self.goal.targets[self.active_target()];
                (vec![f.index()], vec![p], Vec3::ZERO)
            }
        }
    }

    fn current_error(&self) -> f64 {
        let (features, points, _) = self.goal();
        let y = self.world().features();
        features
            .iter()
            .zip(&points)
            .map(|(&f, p)| (y[f] - *p).as_dvec3().length())
            .fold(0.0, f64::max)
    }

    /// One control period with `action` (n values, finite; limited by the grippers' speed
    /// limits and workspaces as every command is).
    ///
    /// # Errors
    /// [`EnvError::NotReset`], [`EnvError::EpisodeOver`], [`EnvError::Sim`] for a command of
    /// the wrong length. A physics failure or a nail that cannot be placed is not an error: it
    /// terminates the episode with its reason.
    pub fn step(&mut self, action: &[f32]) -> Result<StepOutcome, EnvError> {
        let Some(world) = self.world.as_mut() else {
            return Err(EnvError::NotReset);
        };
        if self.over {
            return Err(EnvError::EpisodeOver);
        }
        let mut outcome = StepOutcome::default();
        let stepped = world.step_command(action).map(|_| ());
        let loads = world.gripper_loads();
        outcome.tension = loads
            .iter()
            .map(|l| l.force.length() as f64)
            .fold(0.0, f64::max);
        outcome.stalled = loads.iter().any(|l| l.stalled);
        let penalty = self.tension_weight * outcome.tension;
        match stepped {
            Ok(_) => {}
            Err(e) if e.is_physics_failure() => {
                self.over = true;
                self.steps += 1;
                outcome.failure = Some(e.to_string());
                outcome.terminated = true;
                outcome.error = self.error;
                outcome.failure_charge = self.failure_charge(self.error);
                outcome.reward = -self.error - penalty + outcome.failure_charge;
                return Ok(outcome);
            }
            Err(e) => return Err(e.into()),
        }
        self.steps += 1;
        let t = world.time();
        let error = self.current_error();
        let within = error < self.goal.tolerance;
        match &self.goal.kind {
            TaskKind::FixedTarget { .. } | TaskKind::Shape { .. } => outcome.success = within,
            TaskKind::Path { waypoints, .. } => {
                let end = waypoints.last().map_or(0.0, |w| w.0 as f64);
                outcome.success = within && t >= end;
            }
            TaskKind::Sequence { .. } => {
                if within {
                    let since = *self.within_since.get_or_insert(t);
                    let hold = self.goal.hold.unwrap_or(0.0);
                    if t - since >= hold - 1e-9 {
                        let (feature, _) = self.goal.targets[self.active];
                        let world = self.world.as_mut().expect("checked above");
                        if let Err(e) = world.nail_feature(feature) {
                            // A nail that cannot be placed ends the episode as broken physics
                            // does, so a vector of environments keeps stepping the others.
                            self.over = true;
                            outcome.failure = Some(format!("nailing target {}: {e}", self.active));
                            outcome.terminated = true;
                            outcome.error = error;
                            outcome.failure_charge = self.failure_charge(error);
                            outcome.reward = -error - penalty + outcome.failure_charge;
                            self.error = error;
                            return Ok(outcome);
                        }
                        self.nail_points.push(world.features()[feature.index()]);
                        outcome.nailed = Some(self.active);
                        self.within_since = None;
                        self.active += 1;
                        outcome.success = self.active == self.goal.targets.len();
                    }
                } else {
                    self.within_since = None;
                }
            }
        }
        // After a nail the next target is the goal: report its error.
        self.error = if outcome.nailed.is_some() && !outcome.success {
            self.current_error()
        } else {
            error
        };
        outcome.error = self.error;
        outcome.reward = -self.error - penalty;
        outcome.terminated = outcome.success;
        outcome.truncated = !outcome.terminated && self.steps >= self.goal.max_steps;
        self.over = outcome.terminated || outcome.truncated;
        Ok(outcome)
    }

    /// The charge of a failure with `error` after `self.steps` steps: the error for each step
    /// left before the episode's duration.
    fn failure_charge(&self, error: f64) -> f64 {
        -error * self.goal.max_steps.saturating_sub(self.steps) as f64
    }

    /// Feature positions, `3 m` values.
    pub fn features(&self) -> &[f32] {
        self.world().flat_features()
    }

    /// Feature velocities over the last period, `3 m` values.
    pub fn feature_velocities(&self) -> &[f32] {
        self.world().flat_feature_velocities()
    }

    /// The grippers' poses, [`TaskEnv::pose_dim`] values.
    pub fn gripper_poses(&self) -> Vec<f32> {
        self.world().gripper_poses()
    }

    /// Writes the observation into the flat buffers of a batch row: features and their
    /// velocities (`3 m` each), gripper poses, goal points (`3 k`) and goal features (`k`,
    /// numbered from 1).
    pub fn observe(&self, out: ObservationRow<'_>) {
        out.features.copy_from_slice(self.features());
        out.feature_velocities
            .copy_from_slice(self.feature_velocities());
        out.gripper_poses.copy_from_slice(&self.gripper_poses());
        let (features, points, _) = self.goal();
        for (k, p) in points.iter().enumerate() {
            out.goal[3 * k..3 * k + 3].copy_from_slice(&p.to_array());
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
    /// `k` goal features, numbered from 1 as everywhere in the Python API.
    pub target: &'a mut [i64],
}
