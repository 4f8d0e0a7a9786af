//! The paper's manipulation tasks: a fixed target (task 1), a path (task 2), targets in turn
//! with nails (task 3), each run with and without the online update.
//!
//! Owns the task loop (goal from the scene's [`TaskKind`], controller, nails), its log and its
//! summary. It drives a [`DloWorld`] and a [`Controller`] through their public APIs only.

use crate::control::{
    AdaptiveController, AdaptiveParams, ControlError, Controller, Goal, Observation,
};
use crate::dataset::{self, DatasetError};
use crate::rbfn::{ModelError, Rbfn};
use crate::scene::{Scene, TaskKind, TaskSpec, Vec3};
use crate::train::{self, TrainError};
use crate::world::{DloWorld, SimError};
use nalgebra::Vector3;
use rapier3d::math::Vector;
use serde::Serialize;
use std::path::Path;

/// An error while preparing or running a task.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The scene has no `task` section.
    #[error("the scene has no `task` section")]
    NoTask,
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The controller failed.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The model could not be loaded or does not fit the scene.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Collecting data for a missing model failed.
    #[error(transparent)]
    Data(#[from] DatasetError),
    /// Training a missing model failed.
    #[error(transparent)]
    Train(#[from] TrainError),
}

/// The task of a scene, or [`TaskError::NoTask`].
pub fn task_of(scene: &Scene) -> Result<&TaskSpec, TaskError> {
    scene.task.as_ref().ok_or(TaskError::NoTask)
}

/// Loads the task's model, or, when its file is missing, collects data with the scene's
/// `collect` settings, trains with its `training` settings and caches the model there. Either
/// way the model's dimensions are checked against the scene.
pub fn ensure_model(scene: &Scene, progress: bool) -> Result<Rbfn, TaskError> {
    let task = task_of(scene)?;
    let path = Path::new(&task.model);
    let model = if path.exists() {
        Rbfn::load(path)?
    } else {
        if progress {
            eprintln!(
                "{} is missing: collecting {} min of data and training it (cached for next time)",
                path.display(),
                task.model_minutes.0
            );
        }
        let data = dataset::collect(scene, task.model_minutes.0 as f64, progress)?;
        let (model, _) = train::train(&[&data], &scene.training, progress)?;
        model.save(path)?;
        model
    };
    model.check_dimensions(
        scene.features.count.0,
        3,
        3,
        &format!("the scene of task `{}`", task.name),
    )?;
    Ok(model)
}

/// The controller parameters of a task scene, with the gripper's locked axes and speed limit.
pub fn controller_params(scene: &Scene, online_update: bool) -> Result<AdaptiveParams, TaskError> {
    let task = task_of(scene)?;
    let c = &task.controller;
    let gripper = scene.gripper.clone().unwrap_or_default();
    Ok(AdaptiveParams {
        kp: c.kp.0 as f64,
        l_gain: c.l_gain.0 as f64,
        lambda: c.lambda.0 as f64,
        online_update,
        truncation: c.truncation.0 as f64,
        max_feature_speed: c.max_feature_speed.0 as f64,
        speed_limit: gripper.speed_limit.map_or(f64::INFINITY, |s| s.0 as f64),
        normalised_update: c.normalised_update,
        locked_axes: [
            gripper.locked_axes.x,
            gripper.locked_axes.y,
            gripper.locked_axes.z,
        ],
    })
}

fn v3(a: Vec3) -> Vector3<f64> {
    Vector3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

/// The desired position and velocity of a path at time `t` (see [`TaskKind::Path`]).
pub fn path_goal(waypoints: &[(f32, Vec3)], t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let first = waypoints[0];
    if t <= first.0 as f64 {
        return (v3(first.1), Vector3::zeros());
    }
    for pair in waypoints.windows(2) {
        let ((t0, p0), (t1, p1)) = (pair[0], pair[1]);
        if t <= t1 as f64 {
            let span = (t1 - t0) as f64;
            let velocity = (v3(p1) - v3(p0)) / span;
            return (v3(p0) + velocity * (t - t0 as f64), velocity);
        }
    }
    (v3(waypoints[waypoints.len() - 1].1), Vector3::zeros())
}

/// One control step of a task run.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRow {
    /// Time, s.
    pub t: f64,
    /// Index of the active target (0 for single-target tasks).
    pub target: usize,
    /// Desired position of the active target.
    pub desired: Vector3<f64>,
    /// `dy = y - y_d`.
    pub dy: Vector3<f64>,
    /// Command applied for the next period.
    pub command: Vector3<f64>,
    /// Gripper position.
    pub gripper: Vector3<f64>,
    /// Feature positions, `3 m` values.
    pub features: Vec<f32>,
    /// `||e_w||` seen by the controller.
    pub model_error: f64,
}

/// The shape of the DLO at one moment, for snapshots.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Time, s.
    pub t: f64,
    /// Points along the DLO centre line.
    pub centre_line: Vec<[f32; 3]>,
    /// Feature positions.
    pub features: Vec<[f32; 3]>,
    /// Active target feature (0-based) and its desired position.
    pub target: (usize, [f32; 3]),
    /// Nailed points.
    pub nails: Vec<[f32; 3]>,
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
    /// Largest command norm, m/s.
    pub max_command_m_s: f64,
    /// RMS of `||e_w||` over the run, m/s.
    pub rms_model_error_m_s: f64,
    /// Simulated seconds.
    pub sim_seconds: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Mean wall time of one controller call, microseconds.
    pub controller_us_per_step: f64,
    /// The simulation blew up (NaN) and the run stopped there; `blow_up` says where.
    pub nan_detected: bool,
    /// The simulation error that stopped the run, if any.
    pub blow_up: Option<String>,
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

fn centre_line(world: &DloWorld) -> Vec<[f32; 3]> {
    let length = world.dlo().constants().length;
    (0..=40)
        .map(|k| {
            let p = world
                .dlo()
                .point_at(&world.bodies, length * k as f32 / 40.0);
            [p.x, p.y, p.z]
        })
        .collect()
}

fn snapshot(
    world: &DloWorld,
    (feature, desired): (usize, Vector3<f64>),
    nails: &[[f32; 3]],
) -> Snapshot {
    Snapshot {
        t: world.time(),
        centre_line: centre_line(world),
        features: world.features().iter().map(|p| [p.x, p.y, p.z]).collect(),
        target: (
            feature,
            [desired.x as f32, desired.y as f32, desired.z as f32],
        ),
        nails: nails.to_vec(),
    }
}

/// Runs the scene's task once with `controller`, from a freshly settled world.
pub fn run_task(
    scene: &Scene,
    controller: &mut dyn Controller,
    online_update: bool,
) -> Result<TaskRun, TaskError> {
    let task = task_of(scene)?;
    let mut world = DloWorld::new(scene)?;
    let period = world.control_period() as f64;
    let steps = (task.duration.0 as f64 / period).round() as usize;
    let tol = task.tolerance.0 as f64;
    let m = scene.features.count.0;
    let targets: Vec<(usize, Vector3<f64>)> = match &task.kind {
        TaskKind::FixedTarget { feature, position } => vec![(feature - 1, v3(*position))],
        TaskKind::Path { feature, waypoints } => vec![(feature - 1, v3(waypoints[0].1))],
        TaskKind::Sequence { targets, .. } => {
            targets.iter().map(|(f, p)| (f - 1, v3(*p))).collect()
        }
    };
    let hold = match &task.kind {
        TaskKind::Sequence { hold_seconds, .. } => Some(hold_seconds.0 as f64),
        _ => None,
    };
    let mut snapshot_times: Vec<f64> = task.snapshots.iter().map(|t| *t as f64).collect();
    snapshot_times.sort_by(f64::total_cmp);

    let mut summary = TaskRunSummary {
        controller: controller.name(),
        online_update,
        ..TaskRunSummary::default()
    };
    let mut log = Vec::with_capacity(steps + 1);
    let mut snapshots = Vec::new();
    let mut nails = Vec::new();
    let mut nail_points: Vec<[f32; 3]> = Vec::new();
    let mut active = 0;
    let mut within_since: Option<f64> = None;
    let mut features = vec![0.0f32; 3 * m];
    let mut velocities = vec![0.0f32; 3 * m];
    let mut last_command = Vector3::zeros();
    let (mut tracking_sq, mut tracking_n, mut model_sq) = (0.0, 0usize, 0.0);
    let mut controller_seconds = 0.0;
    let clock = std::time::Instant::now();
    loop {
        let t = world.time();
        for (dst, p) in features.chunks_exact_mut(3).zip(world.features()) {
            dst.copy_from_slice(&[p.x, p.y, p.z]);
        }
        for (dst, v) in velocities
            .chunks_exact_mut(3)
            .zip(world.feature_velocities())
        {
            dst.copy_from_slice(&[v.x, v.y, v.z]);
        }
        let (feature, mut desired) = targets[active];
        let mut desired_velocity = Vector3::zeros();
        if let TaskKind::Path { waypoints, .. } = &task.kind {
            (desired, desired_velocity) = path_goal(waypoints, t);
        }
        let y = Vector3::new(
            features[3 * feature] as f64,
            features[3 * feature + 1] as f64,
            features[3 * feature + 2] as f64,
        );
        let dy = y - desired;
        let error = dy.norm();

        if let TaskKind::Path { waypoints, .. } = &task.kind
            && t >= waypoints[0].0 as f64
        {
            tracking_sq += error * error;
            tracking_n += 1;
        }
        if error < tol && summary.time_to_goal_s.is_none() && hold.is_none() {
            summary.time_to_goal_s = Some(t);
        }
        if snapshot_times
            .first()
            .is_some_and(|&s| t >= s - 0.5 * period)
        {
            snapshot_times.remove(0);
            snapshots.push(snapshot(&world, (feature, desired), &nail_points));
        }
        // Sequences: nail the active target once it has stayed within tolerance.
        if let Some(hold) = hold {
            if error < tol {
                let since = *within_since.get_or_insert(t);
                if t - since >= hold - 1e-9 {
                    nails.push(world.nail_feature(feature)?);
                    nail_points.push([
                        features[3 * feature],
                        features[3 * feature + 1],
                        features[3 * feature + 2],
                    ]);
                    summary.per_target_error_m.push(error);
                    summary.nail_times_s.push(t);
                    within_since = None;
                    active += 1;
                    if active == targets.len() {
                        summary.time_to_goal_s = Some(t);
                        summary.final_error_m = error;
                        break;
                    }
                    // The DLO is now shorter and its last motion says nothing about the next
                    // target: the next target starts from this same moment, from rest.
                    last_command = Vector3::zeros();
                    continue;
                }
            } else {
                within_since = None;
            }
        }
        summary.final_error_m = error;
        if log.len() >= steps {
            break;
        }
        let obs = Observation {
            time: t,
            period,
            features: &features,
            feature_velocities: &velocities,
            last_command,
        };
        let goal = Goal {
            feature,
            position: desired,
            velocity: desired_velocity,
        };
        let call = std::time::Instant::now();
        let u = controller.command(&obs, &goal)?;
        controller_seconds += call.elapsed().as_secs_f64();
        let model_error = controller.model_error().unwrap_or(0.0);
        model_sq += model_error * model_error;
        let applied = match world.step_control(Vector::new(u.x as f32, u.y as f32, u.z as f32)) {
            Ok(applied) => applied,
            Err(e @ SimError::NonFinite { .. }) => {
                summary.nan_detected = true;
                summary.blow_up = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e.into()),
        };
        last_command = Vector3::new(applied.x as f64, applied.y as f64, applied.z as f64);
        summary.max_command_m_s = summary.max_command_m_s.max(last_command.norm());
        for &nail in &nails {
            summary.max_nail_drift_m = summary.max_nail_drift_m.max(world.nail_drift(nail)? as f64);
        }
        let g = world.gripper_position().unwrap_or(Vector::ZERO);
        log.push(LogRow {
            t,
            target: active,
            desired,
            dy,
            command: last_command,
            gripper: Vector3::new(g.x as f64, g.y as f64, g.z as f64),
            features: features.clone(),
            model_error,
        });
    }
    // The end of the run is always drawn.
    if snapshots.last().is_none_or(|s| s.t < world.time() - 1e-6) {
        let (feature, desired) = targets[active.min(targets.len() - 1)];
        let desired = match &task.kind {
            TaskKind::Path { waypoints, .. } => path_goal(waypoints, world.time()).0,
            _ => desired,
        };
        snapshots.push(snapshot(&world, (feature, desired), &nail_points));
    }
    summary.sim_seconds = world.time();
    summary.wall_seconds = clock.elapsed().as_secs_f64();
    summary.rms_tracking_error_m =
        (tracking_n > 0).then(|| (tracking_sq / tracking_n as f64).sqrt());
    summary.rms_model_error_m_s = (model_sq / log.len().max(1) as f64).sqrt();
    summary.controller_us_per_step = controller_seconds * 1e6 / log.len().max(1) as f64;
    Ok(TaskRun {
        log,
        snapshots,
        summary,
    })
}

/// Runs the scene's task twice, with and without the online update, from the same model.
pub fn run_both(scene: &Scene, model: &Rbfn) -> Result<[TaskRun; 2], TaskError> {
    let run = |online: bool| -> Result<TaskRun, TaskError> {
        let mut controller =
            AdaptiveController::new(model.clone(), controller_params(scene, online)?);
        run_task(scene, &mut controller, online)
    };
    Ok([run(true)?, run(false)?])
}

/// Header of a run's CSV log for `m` features.
pub fn log_header(m: usize) -> String {
    let mut h =
        String::from("t,target,yd_x,yd_y,yd_z,dy_x,dy_y,dy_z,dy_norm,u_x,u_y,u_z,r_x,r_y,r_z");
    for i in 1..=m {
        for a in ["x", "y", "z"] {
            h.push_str(&format!(",x{i}_{a}"));
        }
    }
    h.push_str(",ew_norm");
    h
}

/// Writes a run's log as CSV.
pub fn write_log(path: &Path, run: &TaskRun, m: usize) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let mut text = log_header(m);
    text.push('\n');
    for r in &run.log {
        let _ = write!(text, "{:.4},{}", r.t, r.target + 1);
        for v in r.desired.iter().chain(r.dy.iter()) {
            let _ = write!(text, ",{v}");
        }
        let _ = write!(text, ",{}", r.dy.norm());
        for v in r.command.iter().chain(r.gripper.iter()) {
            let _ = write!(text, ",{v}");
        }
        for v in &r.features {
            let _ = write!(text, ",{v}");
        }
        let _ = writeln!(text, ",{}", r.model_error);
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, text)
}
