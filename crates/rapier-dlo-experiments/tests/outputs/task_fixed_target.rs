//! Task 1: the 5th feature reaches a fixed point, with and without the online update, with
//! bounded commands.

use crate::common;

use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::tasks::run_both;

#[test]
fn fifth_feature_reaches_its_point_both_ways() {
    let (scene, model) = common::task_with_model("task1_fixed_target.ron", 3.0, 30.0);
    let tolerance = scene.task.as_ref().unwrap().tolerance.get() as f64;
    let limit = common::speed_limit(&scene);
    let [online, offline] = run_both(&scene, &model, &RunOptions::default()).unwrap();
    for run in [&online, &offline] {
        let s = &run.summary;
        println!("{}", serde_json::to_string(s).unwrap());
        assert!(!s.nan_detected, "{:?}", s.blow_up);
        let reached = s
            .time_to_goal_s
            .unwrap_or_else(|| panic!("{} never reached the goal", s.controller));
        assert!(reached < 25.0, "{} took {reached} s", s.controller);
        assert!(
            s.final_error_m < tolerance,
            "{} ends {} m away",
            s.controller,
            s.final_error_m
        );
        assert!(
            s.max_command_m_s <= limit + 1e-6,
            "command {} over the limit {limit}",
            s.max_command_m_s
        );
        // The start is 10 cm away: the error must actually have come down from there.
        assert!(run.log[0].dy.length() > 0.05);
    }
    assert!(online.summary.online_update && !offline.summary.online_update);

    // The outputs users read: summary.json shaped {"task": NAME, "runs": [R, R]}, logs, plots.
    let dir = std::env::temp_dir().join(format!("rapier-dlo-task1-{}", std::process::id()));
    let runs = [online, offline];
    let files = rapier_dlo_experiments::report::write_task_outputs(&dir, &scene, &runs).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["task"], "task1_fixed_target");
    let summaries = json["runs"].as_array().unwrap();
    assert_eq!(summaries.len(), 2);
    for (r, online) in summaries.iter().zip([true, false]) {
        assert_eq!(r["online_update"], online);
        for field in [
            "time_to_goal_s",
            "final_error_m",
            "rms_tracking_error_m",
            "per_target_error_m",
            "max_command_m_s",
        ] {
            assert!(r.get(field).is_some(), "run summary lacks {field}");
        }
    }
    for name in ["log_online.csv", "log_offline.csv", "error.png"] {
        assert!(
            files.contains(&dir.join(name)),
            "{name} not written: {files:?}"
        );
        assert!(std::fs::metadata(dir.join(name)).unwrap().len() > 100);
    }
    // Perspective pictures of the online run at its snapshot times and overlaid, and an
    // animation of each run.
    for name in ["scene3d_t000.0s.png", "sequence3d.png"] {
        assert!(files.contains(&dir.join(name)), "{name} not written");
        let rope = common::png_pixels_of_hue(&dir.join(name), 190.0, 225.0);
        assert!(rope > 500, "{name}: the rope is {rope} pixels");
    }
    for name in ["animation_online.gif", "animation_offline.gif"] {
        assert!(common::gif_frames(&dir.join(name)) > 10, "{name}");
    }
    let log = std::fs::read_to_string(dir.join("log_online.csv")).unwrap();
    let header = log.lines().next().unwrap();
    assert!(
        header.starts_with("t,target,yd_x")
            && header.contains("dy_norm")
            && header.ends_with("ew_norm"),
        "{header}"
    );
}
