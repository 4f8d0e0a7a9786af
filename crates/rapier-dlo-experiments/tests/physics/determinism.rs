//! The same scene gives the same trajectory, bit for bit.

use crate::common;

use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::run_scripted;

fn trajectory_bits(duration: f32) -> Vec<u32> {
    let mut scene = common::shipped_scene("free_motion.ron");
    scene.duration = rapier_dlo::scene::NonNegative::new(duration).unwrap();
    let mut bits = Vec::new();
    run_scripted(&scene, &RunOptions::default(), |w| {
        let r = w.gripper_position().unwrap();
        bits.extend([r.x, r.y, r.z].map(f32::to_bits));
        for p in w.features().iter().chain(w.feature_velocities()) {
            bits.extend([p.x, p.y, p.z].map(f32::to_bits));
        }
    })
    .unwrap();
    bits
}

#[test]
fn two_runs_are_bitwise_identical() {
    let a = trajectory_bits(15.0);
    let b = trajectory_bits(15.0);
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 150 * 60);
    let first_difference = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(first_difference, None);
}
