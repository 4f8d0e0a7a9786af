//! The files a run writes: `trajectory.csv`, `links.csv`, `summary.json`,
//! `shape_sequence.png`, the perspective `sequence3d.png` and `scene3d_end.png` and
//! `animation.gif` of a scripted scene, with the columns and fields users read.

use crate::common;

use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::run_to_dir;

#[test]
fn scripted_run_writes_trajectory_and_summary() {
    let mut scene = common::shipped_scene("free_motion.ron");
    scene.duration = rapier_dlo::scene::NonNegative::new(3.0).unwrap();
    let dir = std::env::temp_dir().join(format!("rapier-dlo-outputs-{}", std::process::id()));
    let summary = run_to_dir(&scene, &dir, &RunOptions::default()).unwrap();

    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..4], ["t", "r_x", "r_y", "r_z"]);
    assert_eq!(header.len(), 4 + 3 * 10);
    assert_eq!(header.last(), Some(&"x10_z"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 31, "time 0 and 30 control steps");
    assert!(
        rows.iter()
            .all(|r| r.len() == header.len() && r.iter().all(|v| v.is_finite()))
    );
    assert!((rows[30][0] - 3.0).abs() < 1e-3);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for field in [
        "sim_seconds",
        "wall_seconds",
        "steps",
        "invariants",
        "nan_detected",
        "blow_up",
    ] {
        assert!(
            json.get(field).is_some(),
            "summary.json lacks {field}: {json}"
        );
    }
    assert_eq!(json["steps"].as_u64(), Some(summary.steps));
    assert_eq!(json["nan_detected"], serde_json::Value::Bool(false));
    assert!(json["blow_up"].is_null(), "{json}");
    assert!(json["invariants"]["weld_gap_m"].as_f64().unwrap() > 0.0);

    let figure = std::fs::metadata(dir.join("shape_sequence.png")).unwrap();
    assert!(
        figure.len() > 10_000,
        "shape_sequence.png is {} bytes",
        figure.len()
    );

    // Perspective pictures: the rope in its colour, and an animation of the run (a frame per
    // half second of the 3 s, and the last moment).
    for name in ["sequence3d.png", "scene3d_end.png"] {
        let rope = common::png_pixels_of_hue(&dir.join(name), 190.0, 225.0);
        assert!(rope > 500, "{name}: the rope is {rope} pixels");
    }
    let frames = common::gif_frames(&dir.join("animation.gif"));
    assert_eq!(frames, 7, "animation.gif has {frames} frames");

    // links.csv replays the rope: unit quaternions, and each link's far end is where the next
    // one starts (a link's local x axis runs along the rope).
    let links = std::fs::read_to_string(dir.join("links.csv")).unwrap();
    let mut lines = links.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 7 * 20);
    assert_eq!(
        &header[1..8],
        [
            "link1_x", "link1_y", "link1_z", "link1_qx", "link1_qy", "link1_qz", "link1_qw"
        ]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 31, "the same control steps as trajectory.csv");
    let half = 0.5 * 0.5 / 20.0;
    let end = |pose: &[f64], sign: f64| {
        let (c, q) = (
            glam::DVec3::new(pose[0], pose[1], pose[2]),
            glam::DQuat::from_xyzw(pose[3], pose[4], pose[5], pose[6]),
        );
        assert!((q.length() - 1.0).abs() < 1e-5, "{q}");
        c + q * glam::DVec3::new(sign * half, 0.0, 0.0)
    };
    for row in &rows {
        for i in 0..19 {
            let a = end(&row[1 + 7 * i..8 + 7 * i], 1.0);
            let b = end(&row[8 + 7 * i..15 + 7 * i], -1.0);
            assert!(
                (a - b).length() < 1e-4,
                "links {} and {} are {} m apart",
                i + 1,
                i + 2,
                (a - b).length()
            );
        }
        let fixed = end(&row[1..8], -1.0);
        assert!(
            (fixed - glam::DVec3::new(0.0, 0.0, 0.3)).length() < 1e-4,
            "{fixed}"
        );
    }
}
