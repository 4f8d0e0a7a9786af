//! The paper's manipulation tasks: a fixed target (task 1), a path (task 2), targets in turn
//! with nails (task 3), and a desired shape (several features at once), each run with and
//! without the online update.
//!
//! Owns the closed task loop (goal from the scene's [`TaskKind`], controller, nails) and what a
//! run measured. It drives a [`DloWorld`] and any [`Controller`] through their public APIs; the
//! model comes from [`super::model_cache`]; the log's file format is the experiment harness's.

use crate::common::Feature;
use crate::control::{AdaptiveController, AdaptiveParams, ControlError, Controller, Objective};
use crate::episode::CENTRE_LINE_POINTS;
use crate::learn::rbfn::Rbfn;
use crate::scene::{Scene, TaskKind, TaskSpec};
use crate::sim::RunOptions;
use crate::sim::{DloWorld, InvariantReading, SimError};
use crate::task::{PegCheck, TaskEnd, TaskRuntime, TraceRow};
use glam::Vec3;
use serde::Serialize;

/// An error while preparing or running a task.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The scene has no `task` section.
    #[error("the scene has no `task` section")]
    NoTask,
    /// The simulation could not be built or a nail failed. (A blow-up during the run is not
    /// an error: it ends the run and is recorded in its summary.)
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The controller failed.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The scene's task cannot run.
    #[error(transparent)]
    Task(#[from] crate::task::TaskError),
}

/// The task of a scene.
///
/// # Errors
/// [`TaskError::NoTask`] when the scene has none.
pub fn task_of(scene: &Scene) -> Result<&TaskSpec, TaskError> {
    scene.task.as_ref().ok_or(TaskError::NoTask)
}

/// The adaptive controller's parameters for a task scene: its `controller` section, with the
/// online update on or off.
///
/// # Errors
/// [`TaskError::NoTask`] when the scene has no task.
pub fn adaptive_params(scene: &Scene, online_update: bool) -> Result<AdaptiveParams, TaskError> {
    Ok(AdaptiveParams::from_spec(
        &task_of(scene)?.controller,
        online_update,
    ))
}

/// One control step of a task run.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRow {
    /// Time, s.
    pub t: f64,
    /// Index of the active target (0 for single-target tasks; for a shape, the target
    /// furthest from its point).
    pub target: usize,
    /// Desired position of the active target.
    pub desired: Vec3,
    /// `dy = y - y_d`.
    pub dy: Vec3,
    /// Command applied for the next period, `n` values (see [`crate::sim::grippers`]).
    pub command: Vec<f32>,
    /// The grippers' poses (see [`crate::sim::DloWorld::gripper_poses`]).
    pub grippers: Vec<f32>,
    /// The motion the grippers achieved over the period, laid out as `command`: less than it
    /// where a gripper stalled on a taut rope.
    pub achieved: Vec<f32>,
    /// The rope's tension at each gripper at the end of the period, N.
    pub tension: Vec<f32>,
    /// Feature positions, `3 m` values.
    pub features: Vec<f32>,
    /// Every link's pose, 7 values per link (see [`crate::sim::Dlo::link_poses`]).
    pub link_poses: Vec<f32>,
    /// `||e_w||` seen by the controller.
    pub model_error: f64,
}

impl LogRow {
    /// The first gripper's linear velocity command (the paper's whole command).
    pub fn linear_command(&self) -> Vec3 {
        match self.command.as_slice() {
            [x, y, z, ..] => Vec3::new(*x, *y, *z),
            _ => Vec3::ZERO,
        }
    }
}

/// The shape of the DLO at one moment, for snapshots.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Time, s.
    pub t: f64,
    /// Points along the DLO centre line.
    pub centre_line: Vec<Vec3>,
    /// Feature positions.
    pub features: Vec<Vec3>,
    /// Active target feature and its desired position.
    pub target: (Feature, Vec3),
    /// Nailed points.
    pub nails: Vec<Vec3>,
}

/// What one run measured (one entry of `summary.json`'s `runs`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TaskRunSummary {
    /// The controller.
    pub controller: String,
    /// Whether the online update was on.
    pub online_update: bool,
    /// First time `||dy||` fell below the tolerance (task 3: when the last target was
    /// nailed); `None` if never.
    pub time_to_goal_s: Option<f64>,
    /// `||dy||` at the end of the run.
    pub final_error_m: f64,
    /// RMS of `||dy||` after the first path waypoint's time (paths only).
    pub rms_tracking_error_m: Option<f64>,
    /// Error of each target at the moment it was nailed (sequences only).
    pub per_target_error_m: Vec<f64>,
    /// When each target was nailed, s.
    pub nail_times_s: Vec<f64>,
    /// Largest drift of a nailed point from where it was nailed, m.
    pub max_nail_drift_m: f64,
    /// Largest norm of a gripper's linear command, m/s.
    pub max_command_m_s: f64,
    /// How far the grippers were commanded to travel, summed over grippers and control steps,
    /// m: the linear commands' norms times the control period.
    pub commanded_travel_m: f64,
    /// How far the grippers travelled, m, counted as `commanded_travel_m`: less than it where a
    /// gripper stalled.
    pub achieved_travel_m: f64,
    /// Seconds each gripper spent stalled (at its force limit, or its grasp slipping on a
    /// taut rope), in command order.
    pub time_at_limit_s: Vec<f64>,
    /// The rope's largest tension at a gripper over the run, N.
    pub max_tension_n: f64,
    /// RMS of `||e_w||` over the run, m/s.
    pub rms_model_error_m_s: f64,
    /// Simulated seconds.
    pub sim_seconds: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Mean wall time of one controller call, microseconds.
    pub controller_us_per_step: f64,
    /// The worst value of each physical invariant seen at any control step (settling
    /// included).
    pub invariants: InvariantReading,
    /// The simulation blew up (NaN) and the run stopped there; `blow_up` says where.
    pub nan_detected: bool,
    /// The physics failure that stopped the run, if any: a non-finite state or a broken
    /// invariant, with the step where it happened.
    pub blow_up: Option<String>,
    /// How the model's training data differ from the rope it drove, when that was allowed
    /// explicitly (see [`super::model_cache::load_model`]).
    pub model_mismatch: Option<String>,
    /// Each peg of a routing task at the end of the run, in the task's order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub route: Vec<PegCheck>,
    /// Whether the rope ended routed around every peg (routing tasks only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub routed: Option<bool>,
    /// The task's verdict ([`crate::task`]): its goal reached, with no physics failure
    /// before. The run may go on after it to its duration; the verdict stays.
    pub success: bool,
    /// Why the task ended and when, s (`None`: the run stopped before its task ended).
    pub ended: Option<(TaskEnd, f64)>,
}

impl TaskRunSummary {
    /// Whether the run did its task: the task runtime's verdict ([`crate::task`]).
    pub fn succeeded(&self) -> bool {
        self.success
    }
}

/// A finished run: its log, snapshots and summary.
#[derive(Clone, Debug)]
pub struct TaskRun {
    /// Per-step log.
    pub log: Vec<LogRow>,
    /// Snapshots at the task's snapshot times.
    pub snapshots: Vec<Snapshot>,
    /// The summary.
    pub summary: TaskRunSummary,
    /// The task runtime's record: one row per observation, from time 0.
    pub trace: Vec<TraceRow>,
}

/// 41 points along the DLO's centre line now, from the fixed end: what pictures draw and
/// routes are checked on.
pub fn centre_line(world: &DloWorld) -> Vec<Vec3> {
    world.centre_line(CENTRE_LINE_POINTS)
}

fn snapshot(world: &DloWorld, target: (Feature, Vec3), nails: &[Vec3]) -> Snapshot {
    Snapshot {
        t: world.time(),
        centre_line: centre_line(world),
        features: world.features().to_vec(),
        target,
        nails: nails.to_vec(),
    }
}

/// Runs the scene's task once with `controller`, from a freshly settled world with the app's
/// objects from `options.setup`.
///
/// # Errors
/// [`TaskError::NoTask`], [`TaskError::Sim`] when the world cannot be built (an invalid scene,
/// a failure while settling) or a nail fails, [`TaskError::Control`] when the controller
/// refuses a step. A blow-up or a broken invariant during the run ends it and is recorded in
/// the summary (`blow_up`, and `nan_detected` for a non-finite state).
pub fn run_task(
    scene: &Scene,
    controller: &mut dyn Controller,
    online_update: bool,
    options: &RunOptions<'_>,
) -> Result<TaskRun, TaskError> {
    let mut world = DloWorld::with_setup(scene, options.setup)?;
    let mut runner = TaskRunner::new(scene, &world, controller, online_update)?;
    while runner.step(&mut world, controller)? {}
    Ok(runner.finish(&world))
}

/// The task loop one control period at a time, for a caller that owns the loop (a viewer, a
/// debugger); [`run_task`] is `new`, `step` until it returns `false`, then `finish`. The task
/// (goal, nails, verdict) is a [`TaskRuntime`]; this loop adds the controller, the log and the
/// run's measurements, and goes on after the verdict to the task's duration while a goal is
/// left to hold (not after a sequence's last nail or a physics failure).
pub struct TaskRunner {
    task: TaskRuntime,
    period: f64,
    /// Which command components are linear velocities, for the command-speed summary.
    linear_blocks: Vec<usize>,
    snapshot_times: Vec<f64>,
    summary: TaskRunSummary,
    log: Vec<LogRow>,
    snapshots: Vec<Snapshot>,
    nails: Vec<crate::sim::NailId>,
    last_command: Vec<f32>,
    command: Vec<f32>,
    tracking_sq: f64,
    tracking_n: usize,
    model_sq: f64,
    controller_seconds: f64,
    clock: std::time::Instant,
    done: bool,
}

impl TaskRunner {
    /// Starts the scene's task on `world` (settled, at time 0).
    ///
    /// # Errors
    /// [`TaskError::NoTask`] when the scene has no task, [`TaskError::Task`] when it cannot
    /// run.
    pub fn new(
        scene: &Scene,
        world: &DloWorld,
        controller: &dyn Controller,
        online_update: bool,
    ) -> Result<Self, TaskError> {
        let spec = task_of(scene)?;
        let task = TaskRuntime::of_scene(scene)?;
        let n = world.command().len();
        let mut linear_blocks = Vec::new();
        let mut at = 0;
        for g in world.grippers() {
            linear_blocks.push(at);
            at += g.kind.command_dim();
        }
        let mut snapshot_times: Vec<f64> = spec.snapshots.iter().map(|t| *t as f64).collect();
        snapshot_times.sort_by(f64::total_cmp);
        Ok(TaskRunner {
            log: Vec::with_capacity(task.max_steps() + 1),
            task,
            period: world.control_period() as f64,
            linear_blocks,
            snapshot_times,
            summary: TaskRunSummary {
                controller: controller.name().to_string(),
                online_update,
                ..TaskRunSummary::default()
            },
            snapshots: Vec::new(),
            nails: Vec::new(),
            last_command: vec![0.0; n],
            command: vec![0.0; n],
            tracking_sq: 0.0,
            tracking_n: 0,
            model_sq: 0.0,
            controller_seconds: 0.0,
            clock: std::time::Instant::now(),
            done: false,
        })
    }

    /// The active target feature and where it should be at the last observation (a path's
    /// point moves; a shape's target is the one furthest from its point).
    pub fn goal(&self) -> (Feature, Vec3) {
        match self.task.objective() {
            Some(Objective::Point(goal)) => (goal.feature, goal.position),
            _ => self.task.targets()[self.task.active_target()],
        }
    }

    /// The task: its goal, verdict and record.
    pub fn task(&self) -> &TaskRuntime {
        &self.task
    }

    /// The log so far.
    pub fn log(&self) -> &[LogRow] {
        &self.log
    }

    /// The nailed points so far.
    pub fn nail_points(&self) -> Vec<Vec3> {
        self.task.nails().iter().map(|n| n.point).collect()
    }

    /// The summary so far (times and errors filled in as the run goes).
    pub fn summary(&self) -> &TaskRunSummary {
        &self.summary
    }

    /// One control period: the task observes the world (and nails a held target), the
    /// controller is asked for a command and `world` steps. Returns `false` once the run is
    /// over (duration reached, last target nailed, or the physics failed, which the summary
    /// records).
    ///
    /// # Errors
    /// [`TaskError::Sim`] when a nail fails, [`TaskError::Control`] when the controller
    /// refuses a step.
    pub fn step(
        &mut self,
        world: &mut DloWorld,
        controller: &mut dyn Controller,
    ) -> Result<bool, TaskError> {
        if self.done {
            return Ok(false);
        }
        let running = self.control_period(world, controller)?;
        self.done = !running;
        Ok(running)
    }

    fn control_period(
        &mut self,
        world: &mut DloWorld,
        controller: &mut dyn Controller,
    ) -> Result<bool, TaskError> {
        let t = world.time();
        let nailed = self
            .task
            .observe(t, world.features(), &self.last_command, || {
                centre_line(world)
            });
        for feature in &nailed {
            self.nails.push(world.nail_feature(*feature)?);
        }
        if !nailed.is_empty() {
            // The DLO is now shorter and its last motion says nothing about the next target:
            // the next target starts from this same moment, from rest.
            self.last_command.fill(0.0);
        }
        let row = *self.task.trace().last().expect("observed above");
        self.summary.final_error_m = row.error;
        if let TaskKind::Path { waypoints, .. } = self.task.kind()
            && t >= waypoints[0].0 as f64
        {
            self.tracking_sq += row.error * row.error;
            self.tracking_n += 1;
        }
        let goal = self.goal();
        if self
            .snapshot_times
            .first()
            .is_some_and(|&s| t >= s - 0.5 * self.period)
        {
            self.snapshot_times.remove(0);
            let nails = self.nail_points();
            self.snapshots.push(snapshot(world, goal, &nails));
        }
        if !self.task.goal_left() || self.log.len() >= self.task.max_steps() {
            return Ok(false);
        }
        let objective = self.task.objective().expect("a goal is left").clone();
        let obs = world.observation(t, &self.last_command);
        let call = std::time::Instant::now();
        controller.pursue(&obs, &objective, &mut self.command)?;
        self.controller_seconds += call.elapsed().as_secs_f64();
        let model_error = controller.model_error().unwrap_or(0.0);
        self.model_sq += model_error * model_error;
        let features = world.flat_features().to_vec();
        let (feature, desired) = goal;
        let dy = world.features()[feature.index()] - desired;
        match world.step_command(&self.command) {
            Ok(applied) => self.last_command.copy_from_slice(applied),
            Err(e) if e.is_physics_failure() => {
                self.summary.nan_detected = matches!(e, SimError::NonFinite { .. });
                self.summary.blow_up = Some(e.to_string());
                self.task.fail(world.time(), e.to_string());
                return Ok(false);
            }
            Err(e) => return Err(e.into()),
        };
        let achieved = world.achieved_command().to_vec();
        let period = self.period;
        for &at in &self.linear_blocks {
            let v = Vec3::from_slice(&self.last_command[at..at + 3]);
            self.summary.max_command_m_s = self.summary.max_command_m_s.max(v.length() as f64);
            self.summary.commanded_travel_m += v.length() as f64 * period;
            let moved = Vec3::from_slice(&achieved[at..at + 3]);
            self.summary.achieved_travel_m += moved.length() as f64 * period;
        }
        let tension: Vec<f32> = world
            .gripper_loads()
            .iter()
            .map(|l| l.force.length())
            .collect();
        let largest = tension.iter().copied().fold(0.0, f32::max) as f64;
        self.summary.max_tension_n = self.summary.max_tension_n.max(largest);
        for &nail in &self.nails {
            self.summary.max_nail_drift_m = self
                .summary
                .max_nail_drift_m
                .max(world.nail_drift(nail)? as f64);
        }
        self.log.push(LogRow {
            t,
            target: row.target,
            desired,
            dy,
            command: self.last_command.clone(),
            grippers: world.gripper_poses(),
            achieved,
            tension,
            features,
            link_poses: world.link_poses(),
            model_error,
        });
        Ok(true)
    }

    /// Ends the run: the final snapshot and the summary's totals and verdict.
    pub fn finish(mut self, world: &DloWorld) -> TaskRun {
        // The end of the run is always drawn.
        if self
            .snapshots
            .last()
            .is_none_or(|s| s.t < world.time() - 1e-6)
        {
            let goal = self.goal();
            let nails = self.nail_points();
            self.snapshots.push(snapshot(world, goal, &nails));
        }
        let task = &self.task;
        let summary = &mut self.summary;
        if task.has_route() {
            summary.route = task.check_route(&centre_line(world));
            summary.routed = Some(
                summary.route.len() == task.pegs().len() && summary.route.iter().all(|p| p.routed),
            );
        }
        summary.success = task.succeeded();
        summary.ended = task.end().cloned().zip(task.ended_at());
        summary.time_to_goal_s = task.first_within();
        summary.per_target_error_m = task.nails().iter().map(|n| n.error).collect();
        summary.nail_times_s = task.nails().iter().map(|n| n.time).collect();
        summary.sim_seconds = world.time();
        summary.invariants = world.invariants().run_maxima();
        summary.time_at_limit_s = world.time_at_limit();
        summary.wall_seconds = self.clock.elapsed().as_secs_f64();
        summary.rms_tracking_error_m =
            (self.tracking_n > 0).then(|| (self.tracking_sq / self.tracking_n as f64).sqrt());
        summary.rms_model_error_m_s = (self.model_sq / self.log.len().max(1) as f64).sqrt();
        summary.controller_us_per_step =
            self.controller_seconds * 1e6 / self.log.len().max(1) as f64;
        TaskRun {
            log: self.log,
            snapshots: self.snapshots,
            summary: self.summary,
            trace: self.task.trace().to_vec(),
        }
    }
}

/// Runs the scene's task twice, with and without the online update, from the same model.
///
/// # Errors
/// As [`run_task`].
pub fn run_both(
    scene: &Scene,
    model: &Rbfn,
    options: &RunOptions<'_>,
) -> Result<[TaskRun; 2], TaskError> {
    let run = |online: bool| -> Result<TaskRun, TaskError> {
        let mut controller =
            AdaptiveController::new(model.clone(), adaptive_params(scene, online)?);
        run_task(scene, &mut controller, online, options)
    };
    Ok([run(true)?, run(false)?])
}
