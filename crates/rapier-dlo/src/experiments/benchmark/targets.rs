//! Goals every rope can reach: taken from open-loop random motion of *that* rope, from its
//! settled shape, so no controller is asked for the impossible.

use super::BenchmarkError;
use super::variants::Variant;
use crate::collect::{gripper_orientations, random_command, random_target_velocity};
use crate::common::rng::Rng;
use crate::scene::{CollectSpec, Scene};
use crate::sim::DloWorld;
use glam::Vec3;

/// Targets closer than this to where the feature starts are skipped: they would be reached
/// before any controller acts.
const MIN_DISTANCE_M: f32 = 0.02;
/// A path is this many seconds of the feature's open-loop trajectory, one waypoint a second.
const PATH_SECONDS: usize = 20;

/// What the open-loop motion of one rope offers.
#[derive(Clone, Debug, PartialEq)]
pub struct Reachable {
    /// Fixed targets of the variant's feature (positions at the ends of random segments).
    pub points: Vec<Vec3>,
    /// Paths of the feature from its settled position: `(time s, position)` waypoints.
    pub paths: Vec<Vec<(f32, Vec3)>>,
    /// Desired shapes (every feature's position) for ropes held by other grippers than the
    /// paper's: where open-loop motion of every gripper took the rope.
    pub shapes: Vec<Vec<Vec3>>,
    /// Where the feature starts, settled.
    pub start: Vec3,
}

impl Reachable {
    /// Keeps the `count` targets nearest the start, in the order they were drawn (and the
    /// first `count` shapes).
    pub fn keep_nearest(&mut self, count: usize) {
        self.shapes.truncate(count);
        let mut order: Vec<usize> = (0..self.points.len()).collect();
        let d = |i: usize| (self.points[i] - self.start).length();
        order.sort_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)));
        order.truncate(count);
        order.sort_unstable();
        self.points = order.iter().map(|&i| self.points[i]).collect();
    }
}

/// `count` shapes, each where two random segments of every gripper's open-loop motion (as in
/// data collection) take the settled rope, keeping those whose features moved at least
/// [`MIN_DISTANCE_M`].
fn shapes(
    settled: impl Fn() -> Result<DloWorld, BenchmarkError>,
    variant: &Variant,
    spec: &CollectSpec,
    count: usize,
    rng: &mut Rng,
) -> Result<Vec<Vec<Vec3>>, BenchmarkError> {
    let mut out = Vec::new();
    let mut tries = 0;
    while out.len() < count {
        if tries >= 20 * count.max(1) {
            return Err(BenchmarkError::Targets {
                variant: variant.name.into(),
                found: out.len(),
                wanted: count,
            });
        }
        tries += 1;
        let mut world = settled()?;
        let start = world.features().to_vec();
        let period = world.control_period();
        let steps = ((spec.period.get() / period).round() as usize).max(1);
        let starts = gripper_orientations(&world);
        let mut command = Vec::new();
        let mut failed = false;
        'motion: for _ in 0..2 {
            random_command(
                rng,
                spec,
                &world,
                &starts,
                steps as f32 * period,
                &mut command,
            );
            for _ in 0..steps {
                match world.step_command(&command) {
                    Ok(_) => {}
                    // Two grippers can pull the rope taut: that motion reached no shape.
                    Err(e) if e.is_physics_failure() => {
                        failed = true;
                        break 'motion;
                    }
                    Err(e) => return Err(e.into()),
                }
            }
        }
        if failed {
            continue;
        }
        let shape = world.features().to_vec();
        let moved = shape
            .iter()
            .zip(&start)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f32::max);
        if moved >= MIN_DISTANCE_M {
            out.push(shape);
        }
    }
    Ok(out)
}

/// Moves the gripper of `scene`'s rope open-loop to random points of its `collect` workspace
/// (one every `collect.period` seconds, at most `collect.speed_limit`), with the midpoint
/// nailed from the start if the variant nails it, and records the variant's feature. A rope
/// held by other grippers than the paper's gets `points` desired shapes instead (and no
/// points or paths).
///
/// # Errors
/// [`BenchmarkError::Sim`] if the motion blows up; [`BenchmarkError::Targets`] if too few
/// targets were far enough from the start.
pub fn reachable(
    scene: &Scene,
    variant: &Variant,
    points: usize,
    paths: usize,
    seed: u64,
) -> Result<Reachable, BenchmarkError> {
    let settled = || -> Result<DloWorld, BenchmarkError> {
        let mut world = DloWorld::new(scene)?;
        if variant.nail_midpoint_at_s.is_some() {
            let half = 0.5 * world.dlo().constants().length;
            world.nail_at(half)?;
        }
        Ok(world)
    };
    let spec = &scene.collect;
    let feature = variant.feature.index();
    let mut rng = Rng::new(seed);
    let mut world = settled()?;
    let period = world.control_period();
    let steps_per_segment = ((spec.period.get() / period).round() as usize).max(1);
    let start = world.features()[feature];
    let mut out = Reachable {
        points: Vec::new(),
        paths: Vec::new(),
        shapes: Vec::new(),
        start,
    };
    if !scene.holds_the_papers_way() {
        out.shapes = shapes(settled, variant, spec, points, &mut rng)?;
        return Ok(out);
    }
    let mut segments = 0;
    while out.points.len() < points {
        if segments >= 20 * points.max(1) {
            return Err(BenchmarkError::Targets {
                variant: variant.name.into(),
                found: out.points.len(),
                wanted: points,
            });
        }
        segments += 1;
        let velocity = random_target_velocity(
            &mut rng,
            spec,
            world.gripper_position().unwrap_or(Vec3::ZERO),
            steps_per_segment as f32 * period,
        );
        for _ in 0..steps_per_segment {
            world.step_command(&velocity.to_array())?;
        }
        let y = world.features()[feature];
        if (y - start).length() >= MIN_DISTANCE_M {
            out.points.push(y);
        }
    }
    for _ in 0..paths {
        let mut world = settled()?;
        let mut waypoints = vec![(0.0, world.features()[feature])];
        let mut velocity = Vec3::ZERO;
        let steps_per_second = (1.0 / period).round() as usize;
        for k in 0..PATH_SECONDS * steps_per_second {
            if k % steps_per_segment == 0 {
                velocity = random_target_velocity(
                    &mut rng,
                    spec,
                    world.gripper_position().unwrap_or(Vec3::ZERO),
                    steps_per_segment as f32 * period,
                );
            }
            world.step_command(&velocity.to_array())?;
            if (k + 1) % steps_per_second == 0 {
                waypoints.push((world.time() as f32, world.features()[feature]));
            }
        }
        out.paths.push(waypoints);
    }
    Ok(out)
}
