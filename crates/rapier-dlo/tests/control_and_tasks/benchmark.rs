//! The unknown-DLO benchmark: its targets are feasible, every controller works on the nominal
//! rope, runs are deterministic, model draws are independent and compared run for run, shards
//! merge into the unsharded result only when they come from the same code and settings, and bad
//! input is refused by name.

use crate::common;

use rapier_dlo::experiments::benchmark::{
    BenchmarkError, BenchmarkSpec, ControllerKind, DeployedModel, RunRecord, Runs, Shard, Variant,
    merge, run_benchmark, summarise, write_tables,
};
use rapier_dlo::learn::{Normalisation, Rbfn};
use rapier_dlo::sim::RunOptions;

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
    spec.revision = "0123abc-test".into();
    spec
}

/// The runs of `spec`'s `shard`.
fn run(spec: &BenchmarkSpec, shard: Shard) -> Vec<RunRecord> {
    run_benchmark(spec, shard, &RunOptions::default())
        .unwrap()
        .records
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
    let records = run(&spec, Shard::ALL);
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
    // controller must work; a controller with a model works with a good model, and whether a
    // model is good depends on its draw: the first draw's offline RBFN pulls its weld open
    // on 28 of the nominal rope's 30 targets, the second draw's reaches all 30
    // (docs/studies.md has the spread over five draws). So each controller gets two draws.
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
    spec.seeds = 2;
    let records = run(&spec, Shard::ALL);
    let with_model = ControllerKind::ALL
        .iter()
        .filter(|c| c.uses_model() && controllers.contains(&c.name().to_string()))
        .count();
    assert_eq!(records.len(), 3 * (controllers.len() + with_model));
    // A model's bias can leave one target a few millimetres out (the offline model stops
    // 6 mm from the nearest one): each controller must reach at least two of the three with
    // one of its draws at least, and a model-free one has a single draw.
    for c in &controllers {
        let reached_by_draw: Vec<usize> = (0..spec.seeds)
            .map(|draw| {
                records
                    .iter()
                    .filter(|r| &r.controller == c && r.draw == draw)
                    .filter(|r| r.success && r.final_error_m < 5e-3)
                    .count()
            })
            .collect();
        assert!(
            reached_by_draw.iter().any(|&reached| reached >= 2),
            "{c} reached {reached_by_draw:?} of the 3 nearest targets by draw: {:?}",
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
    assert_eq!(
        whole.records.len(),
        2 * 3,
        "2 controllers x (2 targets + 1 path), one draw each: they have no model"
    );
    assert_eq!(
        whole.info.revision, "0123abc-test",
        "the spec's revision is recorded"
    );
    assert_eq!(whole.info.settings.targets, 2);
    let again = run(&spec, Shard::ALL);
    assert_eq!(deterministic(&whole.records), deterministic(&again));

    let dir = std::env::temp_dir().join(format!("rapier-dlo-shards-{}", std::process::id()));
    let shard_dir = |name: &str, runs: &Runs| {
        let d = dir.join(name);
        write_tables(&d, runs, &summarise(&runs.records)).unwrap();
        d
    };
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let shard = Shard::parse(&format!("{k}/2")).unwrap();
        let part = run_benchmark(&spec, shard, &RunOptions::default()).unwrap();
        assert!(part.records.len() < whole.records.len());
        dirs.push(shard_dir(&format!("shard{k}"), &part));
    }
    let merged = merge(&dirs).unwrap();
    assert_eq!(merged.info, whole.info, "a merged run is the whole run");
    assert_eq!(
        deterministic(&merged.records),
        deterministic(&whole.records)
    );
    assert_eq!(
        summarise(&deterministic(&merged.records)),
        summarise(&deterministic(&whole.records))
    );
    // A path's tracking error has its interval too.
    let path = summarise(&whole.records)
        .cells
        .into_iter()
        .find(|c| c.task == "path")
        .unwrap();
    let (median, [low, high]) = (
        path.median_rms_tracking_error_m.unwrap(),
        path.median_rms_tracking_error_interval_m,
    );
    assert!(
        low.unwrap() <= median && median <= high.unwrap(),
        "{path:?}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dirs[0].join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["revision"], "0123abc-test");
    assert_eq!(summary["shard"]["count"], 2);
    assert_eq!(summary["settings"]["seeds"], spec.seeds);

    // A shard merged twice, or one missing, is refused, not double counted or dropped.
    let err = merge(&[dirs[0].clone(), dirs[0].clone()]).unwrap_err();
    assert!(err.to_string().contains("shard 1/2 is also"), "{err}");
    let err = merge(&dirs[..1]).unwrap_err();
    assert!(err.to_string().contains("shards 2/2 are missing"), "{err}");
    // Shards of other settings or another revision are refused, naming the difference.
    let other = BenchmarkSpec {
        tolerance_m: 0.004,
        ..spec.clone()
    };
    let part = run_benchmark(&other, Shard::parse("2/2").unwrap(), &RunOptions::default()).unwrap();
    let odd = shard_dir("other-settings", &part);
    let err = merge(&[dirs[0].clone(), odd]).unwrap_err();
    assert!(
        err.to_string()
            .contains("setting `tolerance_m`: 0.004 against 0.005"),
        "{err}"
    );
    let mut part =
        run_benchmark(&spec, Shard::parse("2/2").unwrap(), &RunOptions::default()).unwrap();
    part.info.revision = "0000000-elsewhere".into();
    let odd = shard_dir("other-revision", &part);
    let err = merge(&[dirs[0].clone(), odd]).unwrap_err();
    assert!(
        err.to_string().contains("revision `0000000-elsewhere`"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_model_draw_is_run_and_the_update_is_compared_run_for_run() {
    // Under camera noise every controller runs once per draw: the models differ, and so
    // does the noise. Small models (0.5 min of data) keep the test short.
    let mut spec = BenchmarkSpec::quick(base())
        .select(
            &["adaptive".into(), "offline-rbfn".into(), "broyden".into()],
            &["camera 1 mm + 1 step late".into()],
        )
        .unwrap();
    spec.variants[0] = Variant {
        model_minutes: 0.5,
        ..spec.variants[0].clone()
    };
    spec.targets = 2;
    spec.paths = 0;
    spec.seeds = 2;
    let records = run(&spec, Shard::ALL);
    assert_eq!(
        records.len(),
        3 * 2 * 2,
        "3 controllers x 2 targets x 2 draws"
    );
    for c in ["adaptive", "offline-rbfn", "broyden"] {
        let of = |draw| -> Vec<&RunRecord> {
            records
                .iter()
                .filter(|r| r.controller == c && r.draw == draw)
                .collect()
        };
        let (zero, one) = (of(0), of(1));
        assert_eq!(zero.len(), 2, "{c}");
        assert_eq!(one.len(), 2, "{c}");
        assert_ne!(
            zero.iter().map(|r| r.final_error_m).collect::<Vec<_>>(),
            one.iter().map(|r| r.final_error_m).collect::<Vec<_>>(),
            "{c}: the draws are not independent"
        );
    }
    // Draw 0 is the benchmark of one draw, run for run.
    let single = run(
        &BenchmarkSpec {
            seeds: 1,
            ..spec.clone()
        },
        Shard::ALL,
    );
    let draw_zero: Vec<RunRecord> = records
        .iter()
        .filter(|r| r.draw == 0)
        .cloned()
        .map(|r| RunRecord { index: 0, ..r })
        .collect();
    let single: Vec<RunRecord> = single
        .into_iter()
        .map(|r| RunRecord { index: 0, ..r })
        .collect();
    assert_eq!(deterministic(&draw_zero), deterministic(&single));

    let summary = summarise(&records);
    let cell = summary
        .cells
        .iter()
        .find(|c| c.controller == "adaptive")
        .unwrap();
    assert_eq!((cell.draws, cell.goals, cell.runs), (2, 2, 4));
    assert_eq!(cell.success_rate_by_draw.len(), 2);
    let [low, high] = cell.success_rate_interval;
    assert!(
        low <= cell.success_rate && cell.success_rate <= high,
        "{cell:?}"
    );
    let [low, high] = cell.median_final_error_interval_m;
    assert!(low <= cell.median_final_error_m && cell.median_final_error_m <= high);
    assert_eq!(summary.comparisons.len(), 1);
    let paired = &summary.comparisons[0];
    assert_eq!(
        (paired.adaptive.as_str(), paired.offline.as_str()),
        ("adaptive", "offline-rbfn")
    );
    assert_eq!(paired.pairs, 4);
    let rate = |c: &str| {
        summary
            .cells
            .iter()
            .find(|x| x.controller == c)
            .unwrap()
            .success_rate
    };
    assert!((paired.success_difference - (rate("adaptive") - rate("offline-rbfn"))).abs() < 1e-12);
    let [low, high] = paired.success_difference_interval;
    assert!(low <= paired.success_difference && paired.success_difference <= high);
    assert!((0.0..=1.0).contains(&paired.mcnemar_p));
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
    spec.models = vec![DeployedModel {
        draw: 0,
        minutes: 5.0,
        model: wrong,
    }];
    let err = run_benchmark(
        &BenchmarkSpec {
            seeds: 0,
            ..spec.clone()
        },
        Shard::ALL,
        &RunOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("seeds"), "{err}");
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
        err.to_string().contains("runs.csv:1") && err.to_string().contains("revision"),
        "the missing provenance is named: {err}"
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
    spec.seeds = 1;
    let records = run(&spec, Shard::ALL);
    assert_eq!(records.len(), 2 * 2 * 2);
    for r in &records {
        assert_eq!(r.task, "shape");
        assert!(r.blow_up.is_none(), "{r:?}");
        assert!(!r.success || r.final_error_m < 5e-3, "{r:?}");
    }
    // Seven of the eight, not all: the adaptive run on the 0.6 m rope's second goal reaches it
    // on the dense solver's trajectories, and reached it at 21.3 s of 30 on the articulated
    // solver's before its factorisation was symmetrised; after, it ends 10 mm away. That was a
    // change in the solve's last digits (old and new agree with the dense LU to 5e-7 on this
    // rope): the goal is marginal. The relative-input model reaches it in 11 s either way.
    let reached = records.iter().filter(|r| r.success).count();
    assert!(reached >= 7, "{reached} of 8 reached: {records:#?}");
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
    let records = run(&spec, Shard::ALL);
    assert_eq!(records.len(), 4 * 2, "no model: one draw each");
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
    use rapier_dlo::sim::oracle_jacobian;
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

#[test]
fn a_run_that_ends_stalled_on_a_taut_rope_is_the_controllers_failure() {
    let run = |index, success, ended_stalled| RunRecord {
        index,
        controller: "offline-rbfn".into(),
        variant: "nominal".into(),
        task: "fixed_target".into(),
        target: format!("t{index}"),
        success,
        ended_stalled,
        stalled_s: if ended_stalled { 2.5 } else { 0.0 },
        ..RunRecord::default()
    };
    // Two failures that end stalled, one that does not, and a success that passed a stall.
    let records = [
        run(0, false, true),
        run(1, false, true),
        run(2, false, false),
        run(3, true, true),
    ];
    let summary = summarise(&records);
    let cell = &summary.cells[0];
    assert_eq!((cell.runs, cell.ended_stalled, cell.blow_ups), (4, 2, 0));
    assert!((cell.success_rate - 0.25).abs() < 1e-12);
}
