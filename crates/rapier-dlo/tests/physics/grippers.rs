//! Grippers at either end or both, translating or 6-DoF: a turning gripper turns the end it
//! holds, each command component is limited and locked as its gripper says, and data
//! collection moves every controlled component.

use crate::common;

use rapier_dlo::collect::collect;
use rapier_dlo::learn::{GripperKind, Layout};
use rapier_dlo::scene::HeldEnd;
use rapier_dlo::sim::RunOptions;
use rapier_dlo::sim::{DloWorld, SimError};

/// The task-1 rope with its near end held by a 6-DoF gripper and its far end free.
const NEAR_ONLY: &str = "(
    dlo: (links: 20, length: 0.5, fixed_end: (0.0, 0.0, 0.3), direction: (1.0, 0.0, 0.0)),
    near_gripper: (kind: SixDof, speed_limit: 0.05, angular_speed_limit: 0.2,
                   locked_axes: (rz: true)),
    gripper: None,
    collect: (near_workspace: (min: (-0.03, -0.03, 0.27), max: (0.03, 0.03, 0.33)),
              angular_speed_limit: 0.2, max_rotation_deg: 15.0),
)";

#[test]
fn a_turning_near_gripper_turns_the_rope_with_it_and_respects_its_limits() {
    let scene = common::inline_scene(NEAR_ONLY);
    let mut world = DloWorld::new(&scene).unwrap();
    assert_eq!(world.command().len(), 6);
    assert_eq!(world.locked(), [false, false, false, false, false, true]);
    let start = world
        .dlo()
        .gripper_pose(&world.physics.bodies, HeldEnd::Near)
        .unwrap();
    let tip = world.features()[9];
    // 0.5 rad/s about y asks for more than the 0.2 rad/s limit; z is locked.
    let applied = world
        .step_command(&[0.0, 0.0, 0.0, 0.0, 0.5, 0.3])
        .unwrap()
        .to_vec();
    assert!(
        (applied[4] - 0.2).abs() < 1e-6 && applied[5] == 0.0,
        "{applied:?}"
    );
    for _ in 0..29 {
        world.step_command(&[0.0, 0.0, 0.0, 0.0, 0.5, 0.0]).unwrap();
    }
    // 3 s at 0.2 rad/s about y: the gripper turned 0.6 rad, and the rope's free end went down.
    let now = world
        .dlo()
        .gripper_pose(&world.physics.bodies, HeldEnd::Near)
        .unwrap();
    let turned = (now.rotation * start.rotation.inverse()).to_axis_angle();
    assert!((turned.1 - 0.6).abs() < 0.01, "turned {} rad", turned.1);
    assert!(turned.0.y > 0.99, "about {:?}", turned.0);
    assert!((now.translation - start.translation).length() < 1e-4);
    let tip_now = world.features()[9];
    assert!(
        tip_now.z < tip.z - 0.05,
        "the free end went from {tip} to {tip_now}"
    );
    let inv = world.invariants().run_maxima();
    assert!(inv.weld_gap_m < 1e-3 && inv.weld_angle_deg < 1.0, "{inv:?}");
    // The paper's 3-component command is refused by a 6-component gripper.
    let err = world.step_command(&[0.0; 3]).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::CommandDimension {
                got: 3,
                expected: 6
            }
        ),
        "{err}"
    );
}

#[test]
fn collection_moves_every_component_of_a_near_end_gripper() {
    let scene = common::inline_scene(NEAR_ONLY);
    let data = collect(&scene, 0.5, &RunOptions::default()).unwrap();
    assert_eq!(
        data.meta.layout(),
        Layout::new(10, vec![GripperKind::SixDof])
    );
    assert_eq!(data.len(), 300);
    for c in 0..6 {
        let moved = (0..data.len()).any(|t| data.command(t)[c].abs() > 1e-4);
        assert_eq!(moved, c != 5, "component {c}");
    }
    // Poses stay in the workspace box (give or take the last period's step) and quaternions
    // stay unit and within the rotation bound of the start.
    let first = data.poses(0).to_vec();
    for t in 0..data.len() {
        let p = data.poses(t);
        assert!(p[0].abs() < 0.035 && p[1].abs() < 0.035, "{p:?}");
        let norm = p[3..7].iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-4);
        let dot: f32 = p[3..7].iter().zip(&first[3..7]).map(|(a, b)| a * b).sum();
        assert!(
            2.0 * dot.abs().min(1.0).acos() < 0.3,
            "rotated too far at row {t}"
        );
    }
    // Without a workspace for the near gripper, collection refuses to guess one.
    let mut bad = scene.clone();
    bad.collect.near_workspace = None;
    let err = collect(&bad, 0.1, &RunOptions::default()).unwrap_err();
    assert!(err.to_string().contains("collect.near_workspace"), "{err}");
}
