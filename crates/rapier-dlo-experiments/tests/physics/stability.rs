//! The rope stays connected and finite through the shipped 60 s free-space motion.

use crate::common;

use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::run_scripted;

#[test]
fn free_motion_stays_connected_and_finite() {
    let scene = common::shipped_scene("free_motion.ron");
    assert_eq!(scene.duration.get(), 60.0);
    let mut fastest_gripper: f32 = 0.0;
    let summary = run_scripted(&scene, &RunOptions::default(), |w| {
        fastest_gripper = fastest_gripper.max(w.gripper_velocity().length());
    })
    .unwrap();
    assert!(summary.blow_up.is_none(), "{:?}", summary.blow_up);
    assert!(
        (summary.sim_seconds - 60.0).abs() < 1e-3,
        "{}",
        summary.sim_seconds
    );
    assert!(
        fastest_gripper > 0.03 && fastest_gripper <= 0.05 + 1e-4,
        "{fastest_gripper}"
    );
    assert!(
        summary.invariants.joint_gap_m < 1e-3,
        "joint gap {} m",
        summary.invariants.joint_gap_m
    );
    assert!(
        summary.invariants.weld_gap_m < 2e-3,
        "gripper weld gap {} m",
        summary.invariants.weld_gap_m
    );
}
