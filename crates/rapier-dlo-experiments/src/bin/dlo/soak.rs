//! Soak test: one simulated hour (by default) of the random open-loop motion of data
//! collection on one world, printing the worst value of every physical invariant per window.
//! A run that breaks an invariant stops there with the error. Not part of CI (about 90 s).
//!
//! ```text
//! cargo run --release --bin dlo -- soak scenes/task1_fixed_target.ron --minutes 60 --window 5
//! ```
//! Besides the invariants it prints the largest joint coordinate |q| (the angles Rapier
//! integrates for each spherical joint), the gripper's largest distance from the fixed end, and
//! the largest error of a link rotation's quaternion norm: before the DLO renormalised its joint
//! rotations, that error grew by about 1e-4 per simulated minute and the weld gap with it
//! (0.004 mm in the first 5 minutes, 0.015 mm in the last), while |q| and the reach stayed flat.

use rapier_dlo::Scene;
use rapier_dlo::collect::random_target_velocity;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;
use rapier3d::prelude::MultibodyJointHandle;
use std::path::PathBuf;

/// Run one world for a long time and report its invariants.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (RON); its `collect` section sets the random motion.
    scene: PathBuf,
    /// Simulated minutes.
    #[arg(long, default_value_t = 60.0)]
    minutes: f64,
    /// Minutes per reported window.
    #[arg(long, default_value_t = 5.0)]
    window: f64,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.minutes > 0.0 && args.window > 0.0,
        "--minutes and --window must be positive"
    );
    let mut scene = Scene::load(&args.scene)?;
    scene.control_rate_hz = scene.collect.sample_rate_hz;
    let spec = scene.collect.clone();
    let mut world = DloWorld::new(&scene)?;
    let mut rng = Rng::new(spec.seed);
    let period = world.control_period();
    let per_target = ((spec.period.get() / period).round() as usize).max(1);
    let per_window = (args.window * 60.0 / period as f64).round() as usize;
    let steps = (args.minutes * 60.0 / period as f64).round() as usize;
    let fixed_end = Vector::from(scene.dlo.fixed_end);
    println!(
        "window_end_min  joint_gap_um  weld_gap_mm  weld_angle_deg  nail_drift_mm  link_speed_m_s  max_abs_q_rad  max_reach_m  quat_norm_error"
    );
    let (mut max_q, mut reach) = (0.0f32, 0.0f32);
    let mut norm_error = 0.0f32;
    let clock = std::time::Instant::now();
    let mut velocity = Vector::ZERO;
    for k in 0..steps {
        if k % per_target == 0 {
            let r = world.gripper_position().unwrap_or(Vector::ZERO);
            velocity = random_target_velocity(&mut rng, &spec, r, per_target as f32 * period);
        }
        world.step_command(&velocity.to_array())?;
        max_q = max_q.max(largest_joint_coordinate(&world));
        norm_error = norm_error.max(largest_norm_error(&world));
        reach = reach.max((world.gripper_position().unwrap_or(fixed_end) - fixed_end).length());
        if (k + 1) % per_window == 0 || k + 1 == steps {
            let w = world.invariants_mut().take_window();
            println!(
                "{:>14.1}  {:>12.4}  {:>11.4}  {:>14.3}  {:>13.4}  {:>14.3}  {:>13.2}  {:>11.4}  {:>15.1e}",
                world.time() / 60.0,
                w.joint_gap_m * 1e6,
                w.weld_gap_m * 1e3,
                w.weld_angle_deg,
                w.nail_drift_m * 1e3,
                w.link_speed_m_s,
                max_q,
                reach,
                norm_error
            );
            (max_q, reach, norm_error) = (0.0, 0.0, 0.0);
        }
    }
    println!(
        "{:.0} simulated minutes in {:.1} s wall; every invariant held",
        world.time() / 60.0,
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The largest accumulated angular coordinate of any of the rod's spherical joints, rad.
fn largest_joint_coordinate(world: &DloWorld) -> f32 {
    let root = MultibodyJointHandle(world.dlo().links()[0].0);
    let Some((mb, _)) = world.physics.multibody_joints.get(root) else {
        return 0.0;
    };
    (1..mb.num_links())
        .filter_map(|i| mb.link(i))
        .flat_map(|l| {
            let q = l.joint.coords();
            [q[3], q[4], q[5]]
        })
        .fold(0.0, |a, q| a.max(q.abs()))
}

/// The largest error of a link rotation's quaternion norm (1 for an exact rotation).
fn largest_norm_error(world: &DloWorld) -> f32 {
    world
        .dlo()
        .links()
        .iter()
        .map(|&h| (world.physics.bodies[h].rotation().length() - 1.0).abs())
        .fold(0.0, f32::max)
}
