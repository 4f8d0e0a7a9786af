//! Dual-arm shape control (`scenes/dual_arm_shape.ron`): two 6-DoF grippers (n = 12) bring all
//! ten features to a desired shape at once, the controller stacking their Jacobians.

use crate::common;

use rapier_dlo::scene::{Scene, TaskKind};
use rapier_dlo::sim::DloWorld;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::tasks::run_both;

/// The open-loop run the scene's comment documents, from the settled start.
fn open_loop_shape(scene: &Scene) -> Vec<f32> {
    let mut world = DloWorld::new(scene).unwrap();
    let command = [
        0.0, 0.01, 0.01, 0.05, 0.0, 0.0, // near gripper: linear, angular
        -0.01, -0.01, 0.0, 0.0, 0.05, 0.05, // far gripper
    ];
    for _ in 0..40 {
        world.step_command(&command).unwrap();
    }
    world.flat_features().to_vec()
}

#[test]
fn the_desired_shape_is_where_the_documented_open_loop_run_goes() {
    let scene = common::shipped_scene("dual_arm_shape.ron");
    let shape = open_loop_shape(&scene);
    let Some(TaskKind::Shape { targets }) = scene.task.as_ref().map(|t| &t.kind) else {
        panic!("the scene's task is a shape");
    };
    assert_eq!(targets.len(), 10);
    for (f, p) in targets {
        let i = f.index();
        let d = ((shape[3 * i] - p[0]).powi(2)
            + (shape[3 * i + 1] - p[1]).powi(2)
            + (shape[3 * i + 2] - p[2]).powi(2))
        .sqrt();
        assert!(d < 1e-3, "{f} is {d} m from the open-loop shape");
    }
}

#[test]
fn both_grippers_bring_every_feature_to_the_shape_with_the_update_on() {
    let (scene, model) = common::task_with_model("dual_arm_shape.ron", 5.0, 30.0);
    assert_eq!((model.n, model.grippers.len()), (12, 2));
    let [online, offline] = run_both(&scene, &model, &RunOptions::default()).unwrap();
    let Some(TaskKind::Shape { targets }) = scene.task.as_ref().map(|t| &t.kind) else {
        panic!("the scene's task is a shape");
    };
    let last = online.log.last().unwrap();
    for (f, p) in targets {
        let y = &last.features[3 * f.index()..3 * f.index() + 3];
        let d = ((y[0] - p[0]).powi(2) + (y[1] - p[1]).powi(2) + (y[2] - p[2]).powi(2)).sqrt();
        assert!(d < 5e-3, "{f} ends {d} m from its place in the shape");
    }
    let s = &online.summary;
    println!("{}", serde_json::to_string(s).unwrap());
    assert!(s.blow_up.is_none(), "{:?}", s.blow_up);
    assert!(
        s.time_to_goal_s.is_some(),
        "the online run never reached the shape"
    );
    assert!(s.final_error_m < 5e-3);
    // The start is centimetres from the shape: the error had to come down.
    assert!(online.log[0].dy.length() > 0.02);
    // Both grippers moved and turned: the controller used all twelve components.
    for c in 0..12 {
        assert!(
            online.log.iter().any(|r| r.command[c].abs() > 1e-4),
            "command component {c} was never used"
        );
    }
    // Gripper speed limits held, linear and angular, on both grippers.
    let limit = 0.05 + 1e-6;
    let angular_limit = 0.3 + 1e-6;
    for r in online.log.iter().chain(&offline.log) {
        for at in [0, 6] {
            let v = &r.command[at..at + 3];
            let w = &r.command[at + 3..at + 6];
            assert!(v.iter().map(|x| x * x).sum::<f32>().sqrt() <= limit);
            assert!(w.iter().map(|x| x * x).sum::<f32>().sqrt() <= angular_limit);
        }
    }
    println!("{}", serde_json::to_string(&offline.summary).unwrap());
    assert!(offline.summary.blow_up.is_none());

    // The same outputs as the other tasks, with the twelve command columns in the logs.
    let dir = common::tempdir("dual-arm");
    rapier_dlo_experiments::report::write_task_outputs(&dir, &scene, &[online, offline]).unwrap();
    let log = std::fs::read_to_string(dir.join("log_online.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert!(header.contains(",u1_vx,") && header.contains(",u2_wz,") && header.contains(",g2_qw,"));
    for name in [
        "summary.json",
        "error.png",
        "sequence3d.png",
        "animation_online.gif",
    ] {
        assert!(dir.join(name).exists(), "{name} missing");
    }
}
