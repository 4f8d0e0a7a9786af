//! Open-loop data collection in simulation (the paper's offline phase): every controlled gripper
//! moves to random targets in its workspace (and a rotating one turns to random orientations
//! near its start) while feature positions, their velocities, the gripper poses and commands
//! are recorded into a [`Dataset`].
//!
//! Long collections run as independent episodes on all cores. Each episode has its own seed,
//! derived from the scene's, and episodes are concatenated in order, so the data set is the same
//! bit for bit whatever the thread count. Episodes drive [`DloWorld`]s through their public API.

use crate::common::GripperKind;
use crate::common::progress::{Progress, Stage};
use crate::common::rng::{Rng, derive_seed};
use crate::learn::dataset::{
    DATASET_FORMAT_VERSION, DataSource, Dataset, DatasetMeta, DroppedEpisode,
};
use crate::scene::{CollectSpec, HeldEnd, Provenance, Scene, bounds};
use crate::sim::RunOptions;
use crate::sim::{DloWorld, SimError};
use glam::Quat;
use rapier3d::math::Vector;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// An error while collecting data.
#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    /// The simulation failed during an episode.
    #[error("collection episode {episode}: {source}")]
    Sim {
        /// The episode index.
        episode: usize,
        /// What failed.
        source: SimError,
    },
    /// Every episode failed (see [`DatasetMeta::dropped_episodes`]); the first failure.
    #[error("every one of the {episodes} collection episodes failed; episode 0: {first}")]
    AllEpisodesFailed {
        /// Episodes run.
        episodes: usize,
        /// Why episode 0 failed.
        first: String,
    },
    /// More data than the documented bounds allow (see [`crate::scene::bounds`]).
    #[error(
        "{minutes} min of collection is outside the bounds (more than 0, at most {max_minutes} \
         min and {max_values} values in memory; this would hold {values})"
    )]
    TooMuch {
        /// Minutes asked for.
        minutes: f64,
        /// Values the data set would hold.
        values: f64,
        /// [`crate::scene::bounds::MAX_MINUTES`].
        max_minutes: f32,
        /// [`crate::scene::bounds::MAX_DATASET_VALUES`].
        max_values: f64,
    },
    /// The scene holds its near end with a gripper but says nowhere to move it.
    #[error("the scene has a `near_gripper`: `collect.near_workspace` must say where it moves")]
    NoNearWorkspace,
    /// A sample period is not a whole number of physics steps (or too many of them).
    #[error("collect.sample_rate_hz: {0}")]
    SampleRate(String),
    /// The scene has no gripper to move.
    #[error("data collection needs a gripper; the scene has `gripper: None`")]
    NoGripper,
}

/// Collects `minutes` of open-loop data from `scene` with its `collect` settings, in parallel
/// episodes on the current rayon pool, with the app's objects from `options.setup` in every
/// episode's world. Progress is reported in samples.
///
/// An episode whose physics fails (a non-finite state or a broken invariant, see
/// [`crate::sim::InvariantMonitor`]) is left out whole: it is listed in the data set's
/// [`DatasetMeta::dropped_episodes`] and logged as a warning, and the data set is that much
/// shorter. A taut rope is not a failure: a gripper pulled past the rope's reach stalls
/// ([`crate::sim::stall`]), the samples record the motion it achieved, and
/// [`DatasetMeta::taut_samples`] counts them.
///
/// # Errors
/// [`CollectError::NoGripper`], [`CollectError::SampleRate`], [`CollectError::TooMuch`]
/// beyond the documented bounds (a NaN or negative `minutes` too), [`CollectError::Sim`]
/// naming the episode that could not run (an invalid scene fails in episode 0),
/// [`CollectError::AllEpisodesFailed`].
pub fn collect(
    scene: &Scene,
    minutes: f64,
    options: &RunOptions<'_>,
) -> Result<Dataset, CollectError> {
    if scene.grippers().is_empty() {
        return Err(CollectError::NoGripper);
    }
    if scene.near_gripper.is_some() && scene.collect.near_workspace.is_none() {
        return Err(CollectError::NoNearWorkspace);
    }
    let rate = scene.collect.sample_rate_hz.get();
    match crate::common::steps_per_control(scene.physics.dt.get(), rate) {
        Err(e) => return Err(CollectError::SampleRate(e.to_string())),
        Ok(steps) if steps as f32 > bounds::MAX_STEPS_PER_CONTROL => {
            return Err(CollectError::SampleRate(format!(
                "{steps} physics steps per sample exceed the limit of {}",
                bounds::MAX_STEPS_PER_CONTROL
            )));
        }
        Ok(_) => {}
    }
    let values = scene.dataset_values(minutes);
    if !(minutes > 0.0
        && minutes <= bounds::MAX_MINUTES as f64
        && values <= bounds::MAX_DATASET_VALUES)
    {
        return Err(CollectError::TooMuch {
            minutes,
            values,
            max_minutes: bounds::MAX_MINUTES,
            max_values: bounds::MAX_DATASET_VALUES,
        });
    }
    let spec = &scene.collect;
    let mut scene = scene.clone();
    scene.control_rate_hz = spec.sample_rate_hz;
    let period = scene.control_period();
    let total_samples = (minutes * 60.0 / period as f64).round() as usize;
    let per_episode = ((spec.episode_seconds.get() / period).round() as usize).max(1);
    let episodes = total_samples.div_ceil(per_episode);
    let meta = DatasetMeta {
        format_version: DATASET_FORMAT_VERSION,
        m: scene.features.count.get(),
        l: 3,
        n: crate::common::gripper_kinds::command_dim(&scene.gripper_kinds()),
        grippers: scene.gripper_kinds(),
        sample_period: period,
        episodes,
        source: DataSource::Simulated {
            dlo: scene.dlo.clone(),
            collect: spec.clone(),
            seed: spec.seed,
            provenance: Some(Provenance::of(&scene)),
        },
        dropped_episodes: Vec::new(),
        taut_samples: 0,
    };
    let done = AtomicU64::new(0);
    let report = |samples: u64| {
        let now = done.fetch_add(samples, Ordering::Relaxed) + samples;
        options.progress.report(Progress {
            stage: Stage::Collecting,
            done: now,
            total: total_samples as u64,
            seconds_per_unit: period as f64,
            loss: None,
        });
    };
    let parts: Vec<Result<Dataset, CollectError>> = (0..episodes)
        .into_par_iter()
        .map(|e| {
            let samples = per_episode.min(total_samples - e * per_episode);
            collect_episode(&scene, &meta, e, samples, options, &report)
        })
        .collect();
    let mut all = Dataset::empty(meta);
    for part in parts {
        let part = match part {
            Ok(part) => part,
            Err(CollectError::Sim { episode, source }) if source.is_physics_failure() => {
                log::warn!("collection episode {episode} dropped: {source}");
                all.meta.dropped_episodes.push(DroppedEpisode {
                    episode,
                    reason: source.to_string(),
                });
                continue;
            }
            Err(e) => return Err(e),
        };
        all.t.extend(part.t);
        all.episode.extend(part.episode);
        all.r.extend(part.r);
        all.rdot.extend(part.rdot);
        all.x.extend(part.x);
        all.xdot.extend(part.xdot);
        all.meta.taut_samples += part.meta.taut_samples;
    }
    if episodes > 0 && all.meta.dropped_episodes.len() == episodes {
        return Err(CollectError::AllEpisodesFailed {
            episodes,
            first: all.meta.dropped_episodes[0].reason.clone(),
        });
    }
    Ok(all)
}

fn collect_episode(
    scene: &Scene,
    meta: &DatasetMeta,
    episode: usize,
    samples: usize,
    options: &RunOptions<'_>,
    report: &(dyn Fn(u64) + Sync),
) -> Result<Dataset, CollectError> {
    let sim_error = |source| CollectError::Sim { episode, source };
    let spec = &scene.collect;
    let mut world = DloWorld::with_setup(scene, options.setup).map_err(sim_error)?;
    let mut rng = Rng::new(derive_seed(spec.seed, episode as u64));
    let period = world.control_period();
    let steps_per_target = ((spec.period.get() / period).round() as usize).max(1);
    let m = meta.m;
    let mut data = Dataset::empty(meta.clone());
    data.t.reserve(samples);
    data.x.reserve(samples * m * 3);
    data.xdot.reserve(samples * m * 3);
    let starts = gripper_orientations(&world);
    let mut command = vec![0.0f32; meta.n];
    for k in 0..samples {
        if k % steps_per_target == 0 {
            let horizon = steps_per_target as f32 * period;
            random_command(&mut rng, spec, &world, &starts, horizon, &mut command);
        }
        let applied = world.step_command(&command).map_err(sim_error)?.to_vec();
        data.t.push(world.time() as f32);
        data.episode.push(episode as u32);
        data.r.extend(world.gripper_poses());
        // A taut rope is data too: where a gripper stalled, what it did, not what it was told.
        if world.stalled_in_period() {
            data.rdot.extend_from_slice(world.achieved_command());
            data.meta.taut_samples += 1;
        } else {
            data.rdot.extend(applied);
        }
        data.x.extend_from_slice(world.flat_features());
        data.xdot.extend_from_slice(world.flat_feature_velocities());
        if k % 60 == 59 || k + 1 == samples {
            report((k % 60 + 1) as u64);
        }
    }
    Ok(data)
}

/// The orientations of `world`'s grippers now, in command order: where
/// [`random_command`]'s rotations are drawn around.
pub fn gripper_orientations(world: &DloWorld) -> Vec<Quat> {
    world
        .grippers()
        .iter()
        .map(|g| gripper_pose(world, g.end).rotation)
        .collect()
}

/// The open-loop command of data collection for every gripper of `world` over the next
/// `horizon` seconds, written into `command`: each to a random target of its workspace
/// ([`random_target_velocity`], `spec.near_workspace` for the near end) and each rotating one
/// towards a random orientation near its start in `starts` ([`random_target_rotation`]).
///
/// # Panics
/// When the world has a near gripper and `spec.near_workspace` is `None` ([`collect`] checks).
pub fn random_command(
    rng: &mut Rng,
    spec: &CollectSpec,
    world: &DloWorld,
    starts: &[Quat],
    horizon: f32,
    command: &mut Vec<f32>,
) {
    command.clear();
    for (g, start) in world.grippers().iter().zip(starts) {
        let pose = gripper_pose(world, g.end);
        let mut spec = spec.clone();
        if g.end == HeldEnd::Near {
            spec.workspace = spec
                .near_workspace
                .expect("a workspace for the near gripper");
        }
        let v = random_target_velocity(rng, &spec, pose.translation, horizon);
        command.extend(v.to_array());
        if g.kind == GripperKind::SixDof {
            let w = random_target_rotation(rng, &spec, *start, pose.rotation, horizon);
            command.extend(w.to_array());
        }
    }
}

fn gripper_pose(world: &DloWorld, end: HeldEnd) -> rapier3d::math::Pose {
    world
        .dlo()
        .gripper_pose(&world.physics.bodies, end)
        .unwrap_or_default()
}

/// The constant angular velocity (world frame, rad/s) that turns a gripper from `now` to a
/// random orientation within `spec.max_rotation_deg` of `start` at the end of `horizon`,
/// pulled in to `spec.angular_speed_limit`.
pub fn random_target_rotation(
    rng: &mut Rng,
    spec: &CollectSpec,
    start: Quat,
    now: Quat,
    horizon: f32,
) -> Vector {
    // A direction uniform on the sphere, and an angle up to the limit.
    let axis = loop {
        let v = Vector::new(
            rng.range(-1.0, 1.0) as f32,
            rng.range(-1.0, 1.0) as f32,
            rng.range(-1.0, 1.0) as f32,
        );
        let len = v.length();
        if len > 1e-3 && len <= 1.0 {
            break v / len;
        }
    };
    let angle = rng.range(0.0, spec.max_rotation_deg.get().to_radians() as f64) as f32;
    let target = Quat::from_axis_angle(axis, angle) * start;
    let mut turn = target * now.inverse();
    if turn.w < 0.0 {
        turn = -turn;
    }
    let (axis, angle) = turn.to_axis_angle();
    let w = axis * (angle / horizon);
    let limit = spec.angular_speed_limit.get();
    if w.length() > limit {
        w * (limit / w.length())
    } else {
        w
    }
}

/// The constant velocity that takes the gripper from `gripper` to a random target in the
/// workspace at the end of `horizon`, pulled in to the speed limit: the open-loop motion of
/// data collection, for anyone who wants to drive a world the same way.
pub fn random_target_velocity(
    rng: &mut Rng,
    spec: &CollectSpec,
    gripper: Vector,
    horizon: f32,
) -> Vector {
    let ws = &spec.workspace;
    let target = Vector::new(
        rng.range(ws.min[0] as f64, ws.max[0] as f64) as f32,
        rng.range(ws.min[1] as f64, ws.max[1] as f64) as f32,
        rng.range(ws.min[2] as f64, ws.max[2] as f64) as f32,
    );
    let v = (target - gripper) / horizon;
    let limit = spec.speed_limit.get();
    if v.length() > limit {
        v * (limit / v.length())
    } else {
        v
    }
}
