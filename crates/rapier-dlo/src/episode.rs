//! A task scene's episode: its world, its [`TaskRuntime`] and the reward of each step, one
//! control period at a time. The Python package's gymnasium environments are shells around
//! [`Episode`] (they add the randomised rope, the drawn goal and the observation arrays), so
//! an environment's verdict is the task runtime's, as the harness's runs are.
//!
//! The reward of a step is minus the error after it (m, [`TaskRuntime::error`]), less the
//! tension penalty (its weight per N of the rope's largest tension at a gripper). A step whose
//! physics fails, or whose nail cannot be placed, is also charged its error for every step the
//! episode had left ([`StepOutcome::failure_charge`]), so ending an episode by breaking the
//! rope never scores better than carrying on at the same error until the end. A taut rope is
//! a state, not an end: a gripper pulled past the rope's reach stalls ([`crate::sim::stall`])
//! and the step reports its tension and stall.
//!
//! An episode terminates when the task ends with its goal reached or with a failure, and is
//! truncated when the task's time is up ([`TaskEnd`]).

use crate::common::Feature;
use crate::scene::Scene;
use crate::sim::{DloWorld, SimError};
use crate::task::{TaskEnd, TaskError, TaskRuntime};
use glam::Vec3;

/// Points along the centre line a route is checked on.
pub const CENTRE_LINE_POINTS: usize = 41;

/// What one step of an episode did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// Minus the error after the step, m, less the tension penalty, plus the failure charge.
    pub reward: f64,
    /// When the step failed: minus its error for each step the episode had left before its
    /// duration (already in `reward`); 0 otherwise.
    pub failure_charge: f64,
    /// The task ended: its goal reached, or a failure.
    pub terminated: bool,
    /// The task's time was up.
    pub truncated: bool,
    /// The task's error after the step, m.
    pub error: f64,
    /// The goal was reached.
    pub success: bool,
    /// Why the step failed (the physics, or a nail), if it did.
    pub failure: Option<String>,
    /// The index of the target nailed in this step (sequences).
    pub nailed: Option<usize>,
    /// The rope's largest tension at a gripper after the step, N.
    pub tension: f64,
    /// Whether a gripper was stalled (at its force limit, or its grasp slipping) in the last
    /// physics step: a taut rope, a state of the episode, not its end.
    pub stalled: bool,
}

/// An error of an episode's step.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// `step` after the task ended.
    #[error("the episode is over (terminated or truncated): start a new one before stepping")]
    Over,
    /// The command does not fit the world (a wrong length, a non-finite value).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The scene's task cannot run.
    #[error(transparent)]
    Task(#[from] TaskError),
}

/// One episode of a task on a world. See the module's documentation.
pub struct Episode {
    world: DloWorld,
    task: TaskRuntime,
    tension_weight: f64,
    /// Control steps taken, a failed one included.
    steps: usize,
    /// The outcome of a task that ended at its first observation: the first step returns it
    /// and ends the episode without moving the world.
    ended_at_start: Option<StepOutcome>,
}

impl Episode {
    /// The episode of `task` on `world` (settled, at its start), charging `tension_weight`
    /// per N of the rope's largest tension at a gripper: the task observes the world once.
    pub fn new(world: DloWorld, task: TaskRuntime, tension_weight: f64) -> Episode {
        let mut episode = Episode {
            world,
            task,
            tension_weight,
            steps: 0,
            ended_at_start: None,
        };
        let (nailed, failure) = match episode.observe() {
            Ok(nailed) => (nailed, None),
            Err(reason) => (None, Some(reason)),
        };
        if episode.task.end().is_some() {
            episode.ended_at_start = Some(episode.outcome(nailed, failure, 0.0));
        }
        episode
    }

    /// The episode of `scene`'s task on a freshly settled world of it, with no tension
    /// penalty.
    ///
    /// # Errors
    /// [`EpisodeError::Task`] for a scene without a task, [`EpisodeError::Sim`] when the
    /// world cannot be built.
    pub fn of_scene(scene: &Scene) -> Result<Episode, EpisodeError> {
        let task = TaskRuntime::of_scene(scene)?;
        Ok(Episode::new(DloWorld::new(scene)?, task, 0.0))
    }

    /// Observes the world and nails what the task asks; `Err` with the reason when a nail
    /// cannot be placed (the task is then failed).
    fn observe(&mut self) -> Result<Option<usize>, String> {
        let world = &self.world;
        let nails = self
            .task
            .observe(world.time(), world.features(), world.command(), || {
                world.centre_line(CENTRE_LINE_POINTS)
            });
        let mut nailed = None;
        for feature in nails {
            let target = self
                .task
                .nails()
                .iter()
                .rev()
                .find(|n| n.feature == feature)
                .map_or(0, |n| n.target);
            if let Err(e) = self.world.nail_feature(feature) {
                let reason = format!("nailing target {target}: {e}");
                self.task.fail(self.world.time(), reason.clone());
                return Err(reason);
            }
            nailed = Some(target);
        }
        Ok(nailed)
    }

    /// One control period with `command` (`n` values; limited by the grippers' speed limits
    /// and workspaces as every command is), the task observing the world after it.
    ///
    /// # Errors
    /// [`EpisodeError::Over`] once the task has ended, [`EpisodeError::Sim`] for a command of
    /// the wrong length. A physics failure or a nail that cannot be placed is not an error: it
    /// terminates the episode with its reason.
    pub fn step(&mut self, command: &[f32]) -> Result<StepOutcome, EpisodeError> {
        if let Some(outcome) = self.ended_at_start.take() {
            return Ok(outcome);
        }
        if self.task.end().is_some() {
            return Err(EpisodeError::Over);
        }
        let stepped = self.world.step_command(command).map(|_| ());
        if !matches!(&stepped, Err(e) if !e.is_physics_failure()) {
            self.steps += 1;
        }
        let loads = self.world.gripper_loads();
        let tension = loads
            .iter()
            .map(|l| l.force.length() as f64)
            .fold(0.0, f64::max);
        let stalled = loads.iter().any(|l| l.stalled);
        let (nailed, failure) = match stepped {
            Ok(()) => match self.observe() {
                Ok(nailed) => (nailed, None),
                Err(reason) => (None, Some(reason)),
            },
            Err(e) if e.is_physics_failure() => {
                let reason = e.to_string();
                self.task.fail(self.world.time(), reason.clone());
                (None, Some(reason))
            }
            Err(e) => return Err(e.into()),
        };
        let mut outcome = self.outcome(nailed, failure, tension);
        outcome.stalled = stalled;
        Ok(outcome)
    }

    /// The outcome after a step; `failure` is the reason the step failed.
    fn outcome(&self, nailed: Option<usize>, failure: Option<String>, tension: f64) -> StepOutcome {
        let error = self.task.error();
        let failure_charge = if failure.is_some() {
            -error * self.task.max_steps().saturating_sub(self.steps) as f64
        } else {
            0.0
        };
        let end = self.task.end();
        StepOutcome {
            reward: -error - self.tension_weight * tension + failure_charge,
            failure_charge,
            terminated: matches!(
                end,
                Some(TaskEnd::Succeeded | TaskEnd::Failed(_) | TaskEnd::Lost | TaskEnd::Stalled)
            ),
            truncated: matches!(end, Some(TaskEnd::TimeUp)),
            error,
            success: self.task.succeeded(),
            failure,
            nailed,
            tension,
            stalled: false,
        }
    }

    /// Whether the episode is over (the task ended).
    pub fn is_over(&self) -> bool {
        self.task.end().is_some() && self.ended_at_start.is_none()
    }

    /// The world.
    pub fn world(&self) -> &DloWorld {
        &self.world
    }

    /// The task.
    pub fn task(&self) -> &TaskRuntime {
        &self.task
    }

    /// Control steps taken, a failed one included.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The error now, m.
    pub fn error(&self) -> f64 {
        self.task.error()
    }

    /// The weight of the tension penalty, per N.
    pub fn tension_weight(&self) -> f64 {
        self.tension_weight
    }

    /// The goal now: its features, their points, and a path's desired velocity. After a
    /// sequence's last nail, its last target.
    pub fn goal(&self) -> (Vec<Feature>, Vec<Vec3>, Vec3) {
        match self.task.objective() {
            Some(objective) => (
                objective.features(),
                objective.positions(),
                objective.velocity(),
            ),
            None => {
                let (f, p) = self.task.targets()[self.task.active_target()];
                (vec![f], vec![p], Vec3::ZERO)
            }
        }
    }
}
