//! Task 2: the 6th feature tracks a path around a vertical cylinder and the DLO ends wrapped
//! around it.

use crate::common;

use rapier_dlo::experiments::tasks::run_both;
use rapier_dlo::scene::Obstacle;
use rapier_dlo::sim::RunOptions;

/// Total angle (rad) the centre line turns around the vertical axis through `c`.
fn winding_angle(points: &[rapier3d::math::Vector], c: [f32; 2]) -> f64 {
    let angle = |p: &rapier3d::math::Vector| ((p.y - c[1]) as f64).atan2((p.x - c[0]) as f64);
    points
        .windows(2)
        .map(|w| {
            let mut d = angle(&w[1]) - angle(&w[0]);
            while d > std::f64::consts::PI {
                d -= std::f64::consts::TAU;
            }
            while d < -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            d
        })
        .sum()
}

#[test]
fn sixth_feature_tracks_the_path_and_the_dlo_wraps_the_cylinder() {
    let (scene, model) = common::task_with_model("task2_cylinder_path.ron", 4.0, 30.0);
    let Obstacle::Cylinder { center, .. } = scene.obstacles[0] else {
        panic!("task 2 has a cylinder");
    };
    let limit = common::speed_limit(&scene);
    let [online, offline] = run_both(&scene, &model, &RunOptions::default()).unwrap();
    for run in [&online, &offline] {
        let s = &run.summary;
        println!("{}", serde_json::to_string(s).unwrap());
        assert!(!s.nan_detected, "{:?}", s.blow_up);
        let rms = s
            .rms_tracking_error_m
            .expect("a path task reports tracking error");
        assert!(rms < 0.015, "{}: RMS tracking error {rms} m", s.controller);
        assert!(s.max_command_m_s <= limit + 1e-6);
    }
    let end = online
        .snapshots
        .last()
        .expect("the end of the run is drawn");
    let turns = winding_angle(&end.centre_line, center);
    println!(
        "the DLO turns {:.0} degrees around the cylinder",
        turns.to_degrees()
    );
    assert!(
        turns.abs() > 1.2 * std::f64::consts::PI,
        "the DLO turns only {:.0} degrees around the cylinder",
        turns.to_degrees()
    );
}
