//! The unknown-DLO benchmark: its targets are feasible, every controller works on the nominal
//! rope, runs are deterministic, shards merge into the unsharded result, and bad input is
//! refused by name.

use crate::common;

use rapier_dlo::learn::{Normalisation, Rbfn};
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::benchmark::{
    BenchmarkError, BenchmarkSpec, ControllerKind, RunRecord, Shard, merge, run_benchmark,
    summarise, write_outputs,
};

fn base() -> rapier_dlo::Scene {
    common::shipped_scene("task1_fixed_target.ron")
}

/// A small benchmark: the nominal rope, two targets, two cheap model-free controllers.
fn tiny() -> BenchmarkSpec {
    let mut spec = BenchmarkSpec::quick(base())
        .select(
            &["broyden".into(), "diminishing-rigidity".into()],
            &["nominal".into()],
        )
        .unwrap();
    spec.targets = 2;
    spec.paths = 1;
    spec
}

/// The records without their wall times, which no machine repeats.
fn deterministic(records: &[RunRecord]) -> Vec<RunRecord> {
    records
        .iter()
        .cloned()
        .map(|r| RunRecord { step_us: 0.0, ..r })
        .collect()
}

#[test]
fn the_oracle_reaches_almost_every_quick_target() {
    let spec = BenchmarkSpec::quick(base())
        .select(&["oracle".into()], &[])
        .unwrap();
    let records = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    let fixed: Vec<&RunRecord> = records
        .iter()
        .filter(|r| r.task == "fixed_target")
        .collect();
    assert_eq!(fixed.len(), 3 * 8);
    let reached = fixed.iter().filter(|r| r.success).count();
    assert!(
        reached as f64 >= 0.95 * fixed.len() as f64,
        "the oracle reached only {reached} of {} targets: {:?}",
        fixed.len(),
        fixed.iter().filter(|r| !r.success).collect::<Vec<_>>()
    );
    assert!(records.iter().all(|r| r.blow_up.is_none()));
}

#[test]
fn every_controller_reaches_a_near_target_on_the_nominal_rope() {
    // The literal eq. 12 in network units with the paper's L = 20 diverges with this network
    // (the README's benchmark section shows why). A relative-input model offline cannot see
    // the rope go taut and pulls its weld open (docs/grippers_and_data.md). Every other
    // controller must succeed.
    let controllers: Vec<String> = ControllerKind::ALL
        .iter()
        .filter(|c| {
            ![
                ControllerKind::AdaptiveNetworkUnits,
                ControllerKind::OfflineRelativePrior,
            ]
            .contains(*c)
        })
        .map(|c| c.name().to_string())
        .collect();
    let mut spec = BenchmarkSpec::quick(base())
        .select(&controllers, &["nominal".into()])
        .unwrap();
    spec.targets = 3;
    spec.paths = 0;
    let records = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    assert_eq!(records.len(), 3 * controllers.len());
    // A model's bias can leave one target a few millimetres out (the offline model stops
    // 6 mm from the nearest one): each controller must reach at least two of the three.
    for c in &controllers {
        let reached: Vec<&RunRecord> = records
            .iter()
            .filter(|r| &r.controller == c && r.success && r.final_error_m < 5e-3)
            .collect();
        assert!(
            reached.len() >= 2,
            "{c} reached {} of the 3 nearest targets: {:?}",
            reached.len(),
            records
                .iter()
                .filter(|r| &r.controller == c)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn the_benchmark_is_deterministic_and_shards_merge_into_the_whole() {
    let spec = tiny();
    let whole = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    assert_eq!(whole.len(), 2 * 3, "2 controllers x (2 targets + 1 path)");
    let again = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    assert_eq!(deterministic(&whole), deterministic(&again));

    let dir = std::env::temp_dir().join(format!("rapier-dlo-shards-{}", std::process::id()));
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let shard = Shard::parse(&format!("{k}/2")).unwrap();
        let part = run_benchmark(&spec, shard, &RunOptions::default()).unwrap();
        assert!(part.len() < whole.len());
        let d = dir.join(format!("shard{k}"));
        write_outputs(&d, &part).unwrap();
        dirs.push(d);
    }
    let merged = merge(&dirs).unwrap();
    assert_eq!(deterministic(&merged), deterministic(&whole));
    let (a, b) = (summarise(&merged), summarise(&whole));
    assert_eq!(a.controllers, b.controllers);
    assert_eq!(a.variants, b.variants);
    for (x, y) in a.cells.iter().zip(&b.cells) {
        assert_eq!(
            (
                x.success_rate,
                x.median_time_s,
                x.median_final_error_m,
                x.runs
            ),
            (
                y.success_rate,
                y.median_time_s,
                y.median_final_error_m,
                y.runs
            )
        );
    }
    // A shard merged twice is refused, not double counted.
    let err = merge(&[dirs[0].clone(), dirs[0].clone()]).unwrap_err();
    assert!(err.to_string().contains("appears in two shards"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_refused_by_name() {
    let err = BenchmarkSpec::quick(base())
        .select(&["kalman".into()], &[])
        .unwrap_err();
    assert!(matches!(err, BenchmarkError::UnknownController { .. }));
    assert!(err.to_string().contains("kalman") && err.to_string().contains("broyden"));
    let err = BenchmarkSpec::quick(base())
        .select(&[], &["length 2 m".into()])
        .unwrap_err();
    assert!(err.to_string().contains("length 2 m") && err.to_string().contains("nominal"));
    for bad in ["0/4", "5/4", "3", "a/b", "1/0"] {
        let err = Shard::parse(bad).unwrap_err();
        assert!(err.to_string().contains(bad), "{err}");
    }
    // A model whose dimensions do not fit the rope: refused before any run, by variant.
    let wrong = Rbfn::new(
        &rapier_dlo::learn::Layout::paper(6),
        Normalisation {
            phi_mean: vec![0.0; 18],
            phi_scale: 1.0,
            phi_scale_orientation: 1.0,
            xdot_scale: 1.0,
            rdot_scale: 1.0,
            rdot_scale_angular: 1.0,
        },
        vec![0.0; 4 * 18],
        vec![1.0; 4],
    );
    let mut spec = tiny().select(&["adaptive".into()], &[]).unwrap();
    spec.models = vec![(5.0, wrong)];
    let err = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap_err();
    assert!(matches!(err, BenchmarkError::Model(_)), "{err}");
    assert!(
        err.to_string().contains("m is 6") && err.to_string().contains("variant `nominal`"),
        "{err}"
    );
    // Unreadable runs files name the file and line.
    let dir = std::env::temp_dir().join(format!("rapier-dlo-badruns-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("runs.csv"), "index,controller\n1,x\n").unwrap();
    let err = merge(std::slice::from_ref(&dir)).unwrap_err();
    assert!(
        err.to_string().contains("runs.csv:1"),
        "the header is named: {err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_dual_arm_rope_gets_shape_goals_and_the_learned_controllers_reach_them() {
    let scene = common::shipped_scene("dual_arm_shape.ron");
    // Every default controller runs on two arms, the classic estimators included.
    let full = BenchmarkSpec::full(scene.clone());
    let single = BenchmarkSpec::full(base());
    assert_eq!(full.controllers, single.controllers);
    let mut spec = BenchmarkSpec::quick(scene)
        .select(
            &["adaptive".into(), "adaptive-relative-input".into()],
            &["nominal".into(), "length 0.6 m".into()],
        )
        .unwrap();
    spec.targets = 2;
    let records = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    assert_eq!(records.len(), 2 * 2 * 2);
    for r in &records {
        assert_eq!(r.task, "shape");
        assert!(r.blow_up.is_none(), "{r:?}");
        assert!(r.success && r.final_error_m < 5e-3, "{r:?}");
    }
}

#[test]
fn the_classic_estimators_servo_a_dual_arm_shape_on_its_stacked_jacobian() {
    // Two 6-DoF grippers: the estimators' Jacobian is 3 m x 12. The oracle and the windowed
    // least squares reach the two nearest shapes; Broyden and diminishing rigidity must run
    // them to the end without a physics failure and end nearer than they started.
    let scene = common::shipped_scene("dual_arm_shape.ron");
    let mut spec = BenchmarkSpec::quick(scene)
        .select(
            &[
                "oracle".into(),
                "least-squares".into(),
                "broyden".into(),
                "diminishing-rigidity".into(),
            ],
            &["nominal".into()],
        )
        .unwrap();
    spec.targets = 2;
    let records = run_benchmark(&spec, Shard::ALL, &RunOptions::default()).unwrap();
    assert_eq!(records.len(), 4 * 2);
    for r in &records {
        assert_eq!(r.task, "shape");
        assert!(r.blow_up.is_none() && !r.lost, "{r:?}");
        assert!(r.final_error_m < 0.02, "{r:?}");
        if r.controller == "oracle" || r.controller == "least-squares" {
            assert!(r.success && r.final_error_m < 5e-3, "{r:?}");
        }
    }
}

#[test]
fn the_oracle_jacobian_of_two_six_dof_grippers_predicts_a_small_motion() {
    use rapier_dlo::common::Feature;
    use rapier_dlo::sim::DloWorld;
    use rapier_dlo_experiments::benchmark::oracle_jacobian;
    let scene = common::shipped_scene("dual_arm_shape.ron");
    let world = DloWorld::new(&scene).unwrap();
    let targets = [Feature::from_index(2), Feature::from_index(7)];
    let j = oracle_jacobian(&world, &targets).unwrap();
    assert_eq!(j.shape(), (6, 12));
    // Both grippers move and turn a little at once: the prediction is the Jacobian's.
    let u: Vec<f32> = (0..12)
        .map(|c| if c % 6 < 3 { 0.004 } else { -0.03 } * if c < 6 { 1.0 } else { -0.5 })
        .collect();
    let still = {
        let mut fork = world.fork();
        fork.step_command(&[0.0; 12]).unwrap();
        targets.map(|f| fork.features()[f.index()])
    };
    let mut fork = world.fork();
    fork.step_command(&u).unwrap();
    let period = world.control_period() as f64;
    let predicted = &j * nalgebra::DVector::from_iterator(12, u.iter().map(|v| *v as f64 * period));
    let mut worst: f64 = 0.0;
    let mut moved: f64 = 0.0;
    for (t, f) in targets.iter().enumerate() {
        let dy = (fork.features()[f.index()] - still[t]).as_dvec3();
        for (a, v) in dy.to_array().into_iter().enumerate() {
            worst = worst.max((v - predicted[3 * t + a]).abs());
            moved = moved.max(v.abs());
        }
    }
    assert!(moved > 1e-4, "the probe moved the rope {moved} m");
    assert!(
        worst < 0.1 * moved,
        "prediction off by {worst} m of {moved} m"
    );
}
