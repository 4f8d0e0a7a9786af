//! The paper's manipulation tasks: a fixed target (task 1), a path (task 2), targets in turn
//! with nails (task 3), and a desired shape (several features at once), each run with and
//! without the online update.
//!
//! Owns the closed task loop (goal from the scene's [`TaskKind`], controller, nails) and what a
//! run measured. It drives a [`DloWorld`] and any [`Controller`] through their public APIs; the
//! model comes from [`super::model_cache`], the log format lives in [`super::task_log`].

use glam::{DVec3, Vec3};
use rapier_dlo::common::Feature;
use rapier_dlo::control::{
    AdaptiveController, AdaptiveParams, ControlError, Controller, Goal, Observation, ShapeGoal,
};
use rapier_dlo::learn::rbfn::Rbfn;
use rapier_dlo::scene::curve::pass_by;
use rapier_dlo::scene::{Obstacle, RouteSpec, Scene, Side, TaskKind, TaskSpec, Vec3 as SceneVec3};
use rapier_dlo::sim::RunOptions;
use rapier_dlo::sim::{DloWorld, InvariantReading, SimError};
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

fn dvec(a: SceneVec3) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

/// The desired position and velocity of a path at time `t` (see [`TaskKind::Path`]).
pub fn path_goal(waypoints: &[(f32, SceneVec3)], t: f64) -> (Vec3, Vec3) {
    let first = waypoints[0];
    if t <= first.0 as f64 {
        return (Vec3::from(first.1), Vec3::ZERO);
    }
    for pair in waypoints.windows(2) {
        let ((t0, p0), (t1, p1)) = (pair[0], pair[1]);
        if t <= t1 as f64 {
            let velocity = (dvec(p1) - dvec(p0)) / (t1 - t0) as f64;
            let position = dvec(p0) + velocity * (t - t0 as f64);
            return (position.as_vec3(), velocity.as_vec3());
        }
    }
    (Vec3::from(waypoints[waypoints.len() - 1].1), Vec3::ZERO)
}

/// The target features of a task and their points: the fixed point, a path's first waypoint,
/// a sequence's targets in order, or a shape's targets.
pub fn task_targets(kind: &TaskKind) -> Vec<(Feature, Vec3)> {
    match kind {
        TaskKind::FixedTarget { feature, position } => vec![(*feature, Vec3::from(*position))],
        TaskKind::Path { feature, waypoints } => vec![(*feature, Vec3::from(waypoints[0].1))],
        TaskKind::Sequence { targets, .. } | TaskKind::Shape { targets } => {
            targets.iter().map(|(f, p)| (*f, Vec3::from(*p))).collect()
        }
    }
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
    /// Command applied for the next period, `n` values (see [`rapier_dlo::sim::grippers`]).
    pub command: Vec<f32>,
    /// The grippers' poses (see [`rapier_dlo::sim::DloWorld::gripper_poses`]).
    pub grippers: Vec<f32>,
    /// The motion the grippers achieved over the period, laid out as `command`: less than it
    /// where a gripper stalled on a taut rope.
    pub achieved: Vec<f32>,
    /// The rope's tension at each gripper at the end of the period, N.
    pub tension: Vec<f32>,
    /// Feature positions, `3 m` values.
    pub features: Vec<f32>,
    /// Every link's pose, 7 values per link (see [`rapier_dlo::sim::Dlo::link_poses`]).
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
}

impl TaskRunSummary {
    /// Whether the run did its task: no physics failure, and the rope routed around every peg
    /// (a routing task) or the target within `tolerance` at the end (any other).
    pub fn succeeded(&self, tolerance: f64) -> bool {
        self.blow_up.is_none() && self.routed.unwrap_or(self.final_error_m <= tolerance)
    }
}

/// Where the rope ended against one peg of a routing task ([`rapier_dlo::scene::RouteSpec`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PegCheck {
    /// The peg's index among the scene's obstacles.
    pub obstacle: usize,
    /// The side of the rope the peg had to be on.
    pub wanted: Side,
    /// The side it is on.
    pub side: Side,
    /// The gap between the rope's surface and the peg's, seen from above, m (negative: the
    /// rope presses into the peg's outline, e.g. where it is on top of it).
    pub standoff_m: f64,
    /// On the wanted side, and no farther off than the task's `slack`.
    pub routed: bool,
}

/// A peg of the scene's routing task: its axis (x, y), what the rope's centre line may stand
/// off its axis and still touch it (peg radius plus rope radius), the slack and the side.
#[derive(Clone, Copy, Debug)]
struct Peg {
    obstacle: usize,
    axis: [f32; 2],
    contact: f32,
    slack: f32,
    side: Side,
}

impl Peg {
    fn of(scene: &Scene, route: &RouteSpec) -> Option<Peg> {
        let Some(Obstacle::Cylinder { center, radius, .. }) = scene.obstacles.get(route.obstacle)
        else {
            return None;
        };
        Some(Peg {
            obstacle: route.obstacle,
            axis: *center,
            contact: radius.get() + scene.dlo.radius.get(),
            slack: route.slack.get(),
            side: route.side,
        })
    }

    fn check(&self, centre_line: &[Vec3]) -> Option<PegCheck> {
        let (distance, side) = pass_by(centre_line, self.axis)?;
        let standoff = distance - self.contact;
        Some(PegCheck {
            obstacle: self.obstacle,
            wanted: self.side,
            side,
            standoff_m: standoff as f64,
            routed: side == self.side && standoff <= self.slack,
        })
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
}

/// 41 points along the DLO's centre line now, from the fixed end, for pictures.
pub fn centre_line(world: &DloWorld) -> Vec<Vec3> {
    let length = world.dlo().constants().length;
    (0..=40)
        .map(|k| {
            world
                .dlo()
                .point_at(&world.physics.bodies, length * k as f32 / 40.0)
        })
        .collect()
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
/// debugger); [`run_task`] is `new`, `step` until it returns `false`, then `finish`.
pub struct TaskRunner {
    kind: TaskKind,
    pegs: Vec<Peg>,
    steps: usize,
    tolerance: f64,
    period: f64,
    targets: Vec<(Feature, Vec3)>,
    hold: Option<f64>,
    /// The whole of `targets` at once (a shape task).
    shape: Option<ShapeGoal>,
    locked: Vec<bool>,
    /// Which command components are linear velocities, for the command-speed summary.
    linear_blocks: Vec<usize>,
    snapshot_times: Vec<f64>,
    summary: TaskRunSummary,
    log: Vec<LogRow>,
    snapshots: Vec<Snapshot>,
    nails: Vec<rapier_dlo::sim::NailId>,
    nail_points: Vec<Vec3>,
    active: usize,
    within_since: Option<f64>,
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
    /// [`TaskError::NoTask`] when the scene has no task.
    pub fn new(
        scene: &Scene,
        world: &DloWorld,
        controller: &dyn Controller,
        online_update: bool,
    ) -> Result<Self, TaskError> {
        let task = task_of(scene)?;
        let period = world.control_period() as f64;
        let targets = task_targets(&task.kind);
        let shape = match &task.kind {
            TaskKind::Shape { .. } => Some(ShapeGoal::new(
                targets.iter().map(|t| t.0).collect(),
                targets.iter().map(|t| t.1).collect(),
            )?),
            _ => None,
        };
        let n = world.command().len();
        let mut linear_blocks = Vec::new();
        let mut at = 0;
        for g in world.grippers() {
            linear_blocks.push(at);
            at += g.kind.command_dim();
        }
        let hold = match &task.kind {
            TaskKind::Sequence { hold_seconds, .. } => Some(hold_seconds.get() as f64),
            _ => None,
        };
        let mut snapshot_times: Vec<f64> = task.snapshots.iter().map(|t| *t as f64).collect();
        snapshot_times.sort_by(f64::total_cmp);
        let steps = scene.task_control_steps().expect("the scene has a task");
        Ok(TaskRunner {
            kind: task.kind.clone(),
            // Validation has made sure every peg is a cylinder.
            pegs: task
                .route
                .iter()
                .filter_map(|r| Peg::of(scene, r))
                .collect(),
            steps,
            tolerance: task.tolerance.get() as f64,
            period,
            targets,
            hold,
            shape,
            locked: world.locked(),
            linear_blocks,
            snapshot_times,
            summary: TaskRunSummary {
                controller: controller.name().to_string(),
                online_update,
                ..TaskRunSummary::default()
            },
            log: Vec::with_capacity(steps + 1),
            snapshots: Vec::new(),
            nails: Vec::new(),
            nail_points: Vec::new(),
            active: 0,
            within_since: None,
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

    /// The active target feature and where it should be now (a path's point moves).
    pub fn goal(&self, t: f64) -> (Feature, Vec3) {
        let (feature, desired) = self.targets[self.active.min(self.targets.len() - 1)];
        match &self.kind {
            TaskKind::Path { waypoints, .. } => (feature, path_goal(waypoints, t).0),
            _ => (feature, desired),
        }
    }

    /// The log so far.
    pub fn log(&self) -> &[LogRow] {
        &self.log
    }

    /// The nailed points so far.
    pub fn nail_points(&self) -> &[Vec3] {
        &self.nail_points
    }

    /// The summary so far (times and errors filled in as the run goes).
    pub fn summary(&self) -> &TaskRunSummary {
        &self.summary
    }

    /// One control period: checks the goal, nails a held target, asks `controller` for a
    /// command and steps `world`. Returns `false` once the run is over (duration reached,
    /// last target nailed, or the physics failed, which the summary records).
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
        if self.shape.is_some() {
            // The shape's error is its worst feature's: log and judge that one.
            let errors = self
                .targets
                .iter()
                .map(|(f, p)| (world.features()[f.index()] - *p).as_dvec3().length());
            self.active = errors
                .enumerate()
                .fold(
                    (0, f64::MIN),
                    |best, (k, e)| if e > best.1 { (k, e) } else { best },
                )
                .0;
        }
        let (feature, mut desired) = self.targets[self.active];
        let mut desired_velocity = Vec3::ZERO;
        if let TaskKind::Path { waypoints, .. } = &self.kind {
            (desired, desired_velocity) = path_goal(waypoints, t);
        }
        let y = world.features()[feature.index()];
        let dy = y - desired;
        let error = dy.as_dvec3().length();

        if let TaskKind::Path { waypoints, .. } = &self.kind
            && t >= waypoints[0].0 as f64
        {
            self.tracking_sq += error * error;
            self.tracking_n += 1;
        }
        if error < self.tolerance && self.summary.time_to_goal_s.is_none() && self.hold.is_none() {
            self.summary.time_to_goal_s = Some(t);
        }
        if self
            .snapshot_times
            .first()
            .is_some_and(|&s| t >= s - 0.5 * self.period)
        {
            self.snapshot_times.remove(0);
            self.snapshots
                .push(snapshot(world, (feature, desired), &self.nail_points));
        }
        // Sequences: nail the active target once it has stayed within tolerance.
        if let Some(hold) = self.hold {
            if error < self.tolerance {
                let since = *self.within_since.get_or_insert(t);
                if t - since >= hold - 1e-9 {
                    self.nails.push(world.nail_feature(feature)?);
                    self.nail_points.push(y);
                    self.summary.per_target_error_m.push(error);
                    self.summary.nail_times_s.push(t);
                    self.within_since = None;
                    self.active += 1;
                    if self.active == self.targets.len() {
                        self.summary.time_to_goal_s = Some(t);
                        self.summary.final_error_m = error;
                        return Ok(false);
                    }
                    // The DLO is now shorter and its last motion says nothing about the next
                    // target: the next target starts from this same moment, from rest.
                    self.last_command.fill(0.0);
                    return Ok(true);
                }
            } else {
                self.within_since = None;
            }
        }
        self.summary.final_error_m = error;
        if self.log.len() >= self.steps {
            return Ok(false);
        }
        let poses = world.gripper_poses();
        let obs = Observation {
            time: t,
            period: self.period,
            features: world.flat_features(),
            feature_velocities: world.flat_feature_velocities(),
            last_command: &self.last_command,
            gripper_poses: &poses,
            locked: &self.locked,
            gripper_wrenches: &world.gripper_wrenches(),
        };
        let call = std::time::Instant::now();
        match &self.shape {
            Some(shape) => controller.command_shape(&obs, shape, &mut self.command)?,
            None => {
                let goal = Goal {
                    feature,
                    position: desired,
                    velocity: desired_velocity,
                };
                controller.command(&obs, &goal, &mut self.command)?
            }
        }
        self.controller_seconds += call.elapsed().as_secs_f64();
        let model_error = controller.model_error().unwrap_or(0.0);
        self.model_sq += model_error * model_error;
        let features = world.flat_features().to_vec();
        match world.step_command(&self.command) {
            Ok(applied) => self.last_command.copy_from_slice(applied),
            Err(e) if e.is_physics_failure() => {
                self.summary.nan_detected = matches!(e, SimError::NonFinite { .. });
                self.summary.blow_up = Some(e.to_string());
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
            target: self.active,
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

    /// Ends the run: the final snapshot and the summary's totals.
    pub fn finish(mut self, world: &DloWorld) -> TaskRun {
        // The end of the run is always drawn.
        if self
            .snapshots
            .last()
            .is_none_or(|s| s.t < world.time() - 1e-6)
        {
            let goal = self.goal(world.time());
            self.snapshots
                .push(snapshot(world, goal, &self.nail_points));
        }
        let summary = &mut self.summary;
        if !self.pegs.is_empty() {
            let line = centre_line(world);
            summary.route = self.pegs.iter().filter_map(|p| p.check(&line)).collect();
            summary.routed = Some(summary.route.iter().all(|p| p.routed));
        }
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
