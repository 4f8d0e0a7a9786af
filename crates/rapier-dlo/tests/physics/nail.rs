//! A nailed point stays where it was nailed while the gripper keeps moving, and is free again
//! once released.

use crate::common;

use rapier_dlo::Feature;
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;

#[test]
fn nailed_feature_holds_while_gripper_moves() {
    let scene = common::shipped_scene("free_motion.ron");
    let mut world = DloWorld::new(&scene).unwrap();
    let nail = world.nail_feature(Feature::new(5).unwrap()).unwrap();
    let nailed_at = world.features()[4];
    let mut worst: f32 = 0.0;
    let mut free_feature_moved: f32 = 0.0;
    let start_7 = world.features()[7];
    // 10 s of gripper motion within the reach of the free part of the rope: 5 cm closer to the
    // nail, then circles of 4 cm radius at 4 cm/s.
    for k in 0..100 {
        let t = k as f32 * 0.1;
        let u = if t < 2.0 {
            Vector::new(-0.025, 0.0, 0.0)
        } else {
            Vector::new(0.0, 0.04 * (t - 2.0).cos(), -0.04 * (t - 2.0).sin())
        };
        world.step_command(&u.to_array()).unwrap();
        assert!(
            world.gripper_gap() < 2e-3,
            "weld gap {}",
            world.gripper_gap()
        );
        worst = worst.max(world.nail_drift(nail).unwrap());
        worst = worst.max((world.features()[4] - nailed_at).length());
        free_feature_moved = free_feature_moved.max((world.features()[7] - start_7).length());
    }
    assert!(worst < 2e-3, "nailed feature drifted {worst} m");
    assert!(
        free_feature_moved > 0.05,
        "the rest of the rope should move: {free_feature_moved}"
    );

    world.release(nail).unwrap();
    assert!(
        world.nail_drift(nail).is_err(),
        "a released nail is not active"
    );
    for _ in 0..30 {
        world.step_command(&[0.0, 0.0, 0.04]).unwrap();
    }
    let moved = (world.features()[4] - nailed_at).length();
    assert!(
        moved > 5e-3,
        "released feature should follow the rope, moved {moved} m"
    );
}

#[test]
fn nailing_outside_the_rope_is_refused() {
    let scene = common::shipped_scene("free_motion.ron");
    let mut world = DloWorld::new(&scene).unwrap();
    let err = world
        .nail_feature(Feature::new(11).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("feature 11") && err.contains("10 features"),
        "{err}"
    );
    let err = world.nail_at(0.7).unwrap_err().to_string();
    assert!(err.contains("0.7"), "{err}");
}
