//! Task 3: on a table with the vertical command locked, features 2, 6 and 9 reach their points
//! in turn and are nailed there; the nails hold.

use crate::common;

use rapier_dlo::experiments::tasks::run_both;
use rapier_dlo::sim::RunOptions;

#[test]
fn three_targets_are_reached_and_nailed_in_turn() {
    let (scene, model) = common::task_with_model("task3_u_shape.ron", 8.0, 60.0);
    let tolerance = scene.task.as_ref().unwrap().tolerance.get() as f64;
    let limit = common::speed_limit(&scene);
    for run in run_both(&scene, &model, &RunOptions::default()).unwrap() {
        let s = &run.summary;
        println!("{}", serde_json::to_string(s).unwrap());
        assert!(!s.nan_detected, "{:?}", s.blow_up);
        assert_eq!(
            s.per_target_error_m.len(),
            3,
            "{}: nailed only {:?}",
            s.controller,
            s.nail_times_s
        );
        assert!(
            s.per_target_error_m.iter().all(|e| *e < tolerance),
            "{:?}",
            s.per_target_error_m
        );
        assert!(s.nail_times_s.windows(2).all(|w| w[1] > w[0]));
        assert!(
            s.max_nail_drift_m < 2e-3,
            "a nail let go by {} m",
            s.max_nail_drift_m
        );
        assert!(s.max_command_m_s <= limit + 1e-6);
        assert!(
            run.log.iter().all(|r| r.command[2] == 0.0),
            "the vertical command is locked at 0"
        );
    }
}
