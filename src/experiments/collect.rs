//! Open-loop data collection in simulation (the paper's offline phase): the gripper moves to
//! random targets in the workspace while feature positions, their velocities and the gripper
//! velocity are recorded into a [`Dataset`].
//!
//! Long collections run as independent episodes on all cores. Each episode has its own seed,
//! derived from the scene's, and episodes are concatenated in order, so the data set is the same
//! bit for bit whatever the thread count. Episodes drive [`DloWorld`]s through their public API.

use super::RunOptions;
use crate::common::progress::{Progress, Stage};
use crate::common::rng::{Rng, derive_seed};
use crate::learn::dataset::{DATASET_FORMAT_VERSION, Dataset, DatasetMeta};
use crate::scene::{CollectSpec, Scene};
use crate::sim::{DloWorld, SimError};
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
    /// The scene has no gripper to move.
    #[error("data collection needs a gripper; the scene has `gripper: None`")]
    NoGripper,
}

/// Collects `minutes` of open-loop data from `scene` with its `collect` settings, in parallel
/// episodes on the current rayon pool, with the app's objects from `options.setup` in every
/// episode's world. Progress is reported in samples.
///
/// # Errors
/// [`CollectError::NoGripper`], or [`CollectError::Sim`] naming the episode that failed (an
/// invalid scene fails in episode 0).
pub fn collect(
    scene: &Scene,
    minutes: f64,
    options: &RunOptions<'_>,
) -> Result<Dataset, CollectError> {
    if scene.gripper.is_none() {
        return Err(CollectError::NoGripper);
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
        n: 3,
        sample_period: period,
        seed: spec.seed,
        episodes,
        dlo: scene.dlo.clone(),
        collect: spec.clone(),
    };
    let done = AtomicU64::new(0);
    let report = |samples: u64| {
        let now = done.fetch_add(samples, Ordering::Relaxed) + samples;
        (options.progress)(Progress {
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
        let part = part?;
        all.t.extend(part.t);
        all.episode.extend(part.episode);
        all.r.extend(part.r);
        all.rdot.extend(part.rdot);
        all.x.extend(part.x);
        all.xdot.extend(part.xdot);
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
    let mut velocity = Vector::ZERO;
    for k in 0..samples {
        if k % steps_per_target == 0 {
            let gripper = world.gripper_position().unwrap_or(Vector::ZERO);
            velocity =
                random_target_velocity(&mut rng, spec, gripper, steps_per_target as f32 * period);
        }
        let applied = world.step_control(velocity).map_err(sim_error)?;
        let r = world.gripper_position().unwrap_or(Vector::ZERO);
        data.t.push(world.time() as f32);
        data.episode.push(episode as u32);
        data.r.extend(r.to_array());
        data.rdot.extend(applied.to_array());
        data.x.extend_from_slice(world.flat_features());
        data.xdot.extend_from_slice(world.flat_feature_velocities());
        if k % 60 == 59 || k + 1 == samples {
            report((k % 60 + 1) as u64);
        }
    }
    Ok(data)
}

/// The constant velocity that takes the gripper from `gripper` to a random target in the
/// workspace at the end of `horizon`, pulled in to the speed limit.
pub(crate) fn random_target_velocity(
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
