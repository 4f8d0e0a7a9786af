//! Trained on simulator data, the RBFN predicts held-out velocities far better than the best
//! constant Jacobian; its files round-trip and bad files are refused with clear messages.

use crate::common;

use rapier_dlo::Feature;
use rapier_dlo::collect::collect;
use rapier_dlo::learn::eval::{ConstantJacobian, evaluate};
use rapier_dlo::learn::{Dataset, DatasetError, ModelError, Rbfn, train};
use rapier_dlo::sim::RunOptions;
use std::sync::OnceLock;

/// Two simulated minutes of training data, half a minute of test data, and a model: shared by
/// the tests of this file (the collection is the slow part).
fn fixture() -> &'static (Dataset, Dataset, Rbfn) {
    static FIXTURE: OnceLock<(Dataset, Dataset, Rbfn)> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let mut scene = common::learning_scene();
        scene.collect.episode_seconds = rapier_dlo::scene::Positive::new(30.0).unwrap();
        let train_set = collect(&scene, 2.0, &RunOptions::default()).unwrap();
        scene.collect.seed = 77;
        let test_set = collect(&scene, 0.5, &RunOptions::default()).unwrap();
        let (model, _) = train(&[&train_set], &scene.training, &()).unwrap();
        (train_set, test_set, model)
    })
}

#[test]
fn model_beats_constant_jacobian_on_held_out_data() {
    let (train_set, test_set, model) = fixture();
    let target = Feature::new(5).unwrap();
    let (learned, _) = evaluate(model, test_set, target).unwrap();
    let (floor, _) = evaluate(&ConstantJacobian::fit(&[train_set]), test_set, target).unwrap();
    println!("learned {learned:?}\nconstant {floor:?}");
    assert!(
        learned.ydot_rel_rms_target < 0.6 * floor.ydot_rel_rms_target,
        "target: learned {:.3} vs constant {:.3}",
        learned.ydot_rel_rms_target,
        floor.ydot_rel_rms_target
    );
    assert!(learned.ydot_rel_rms_all < 0.6 * floor.ydot_rel_rms_all);
    assert!(learned.rdot_rel_rms_target < floor.rdot_rel_rms_target);
}

#[test]
fn model_round_trips_with_identical_predictions() {
    let (_, test_set, model) = fixture();
    let dir = common::tempdir("roundtrip");
    let path = dir.join("model.ron");
    model.save(&path).unwrap();
    let loaded = Rbfn::load(&path).unwrap();
    assert_eq!(&loaded, model);
    let (mut a, mut b) = (vec![0.0; 90], vec![0.0; 90]);
    for t in 0..test_set.len() {
        model.jacobians(test_set.shape(t), test_set.poses(t), &mut a);
        loaded.jacobians(test_set.shape(t), test_set.poses(t), &mut b);
        assert_eq!(
            a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn model_of_wrong_dimension_is_refused() {
    let (_, _, model) = fixture();
    let err = model
        .check_dimensions(12, 3, 3, "scene task1.ron")
        .unwrap_err();
    assert!(matches!(
        err,
        ModelError::Dimension {
            name: "m",
            model: 10,
            expected: 12,
            ..
        }
    ));
    let msg = err.to_string();
    assert!(
        msg.contains("m is 10") && msg.contains("12") && msg.contains("task1.ron"),
        "{msg}"
    );

    // A file whose arrays do not match its dimensions.
    let dir = common::tempdir("wrongdim");
    let mut broken = model.clone();
    broken.sigma.pop();
    let path = dir.join("broken.ron");
    broken.save(&path).unwrap();
    let msg = Rbfn::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("broken.ron") && msg.contains("sigma") && msg.contains("63"),
        "{msg}"
    );

    std::fs::write(&path, "(format_version: 1, m: 10,").unwrap();
    assert!(matches!(Rbfn::load(&path), Err(ModelError::Format { .. })));
}

#[test]
fn dataset_round_trips_and_corrupt_rows_are_refused_by_line() {
    let (train_set, _, _) = fixture();
    let dir = common::tempdir("csv");
    let path = dir.join("data.csv");
    train_set.save(&path).unwrap();
    let loaded = Dataset::load(&path).unwrap();
    assert_eq!(&loaded, train_set);

    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // Line 6 of the file (the 5th data row): a value that is not a number.
    lines[5] = lines[5].replacen(',', ",abc,", 1);
    std::fs::write(&path, lines.join("\n")).unwrap();
    let err = Dataset::load(&path).unwrap_err();
    assert!(matches!(err, DatasetError::Row { line: 6, .. }), "{err}");
    assert!(err.to_string().contains("data.csv:6"), "{err}");

    // A NaN on line 3.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<&str> = lines[2].split(',').collect();
    fields[9] = "NaN";
    lines[2] = fields.join(",");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let msg = Dataset::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("data.csv:3") && msg.contains("x1_z") && msg.contains("not finite"),
        "{msg}"
    );

    // A short row.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[3] = lines[3].rsplit_once(',').unwrap().0.to_string();
    std::fs::write(&path, lines.join("\n")).unwrap();
    let msg = Dataset::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("data.csv:4") && msg.contains("columns"),
        "{msg}"
    );
}

#[test]
fn absurd_dimensions_and_widths_in_files_are_refused_before_allocation() {
    let (train_set, _, model) = fixture();
    let dir = common::tempdir("absurd");
    // A model claiming a huge n with no weights, widths that square to zero or are negative,
    // and scales that overflow.
    for (edit, expect) in [
        (
            Box::new(|m: &mut Rbfn| {
                m.n = 9_223_372_036_854_775_808;
                m.w.clear();
            }) as Box<dyn Fn(&mut Rbfn)>,
            "`n`",
        ),
        (Box::new(|m: &mut Rbfn| m.sigma[3] = 1e-30), "sigma[3]"),
        (Box::new(|m: &mut Rbfn| m.sigma[0] = -1.0), "sigma[0]"),
        // Finite scales whose ratio overflows: every Jacobian would be infinite.
        (
            Box::new(|m: &mut Rbfn| {
                m.normalisation.xdot_scale = 1e30;
                m.normalisation.rdot_scale = 1e-30;
            }),
            "xdot_scale / rdot_scale",
        ),
    ] {
        let mut broken = model.clone();
        edit(&mut broken);
        let path = dir.join("absurd.ron");
        broken.save(&path).unwrap();
        let msg = Rbfn::load(&path).unwrap_err().to_string();
        assert!(msg.contains("absurd.ron") && msg.contains(expect), "{msg}");
    }
    // A sidecar claiming an absurd feature count; an episode that is not a whole number.
    let path = dir.join("data.csv");
    train_set.save(&path).unwrap();
    let meta_path = Dataset::meta_path(&path);
    let meta = std::fs::read_to_string(&meta_path).unwrap();
    std::fs::write(
        &meta_path,
        meta.replacen("m: 10,", "m: 18446744073709551615,", 1),
    )
    .unwrap();
    let msg = Dataset::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("meta.ron") && msg.contains("m = 18446744073709551615"),
        "{msg}"
    );
    std::fs::write(&meta_path, &meta).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let (head, _) = lines[2].rsplit_once(',').unwrap();
    lines[2] = format!("{head},-7.9");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let msg = Dataset::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("data.csv:3") && msg.contains("episode"),
        "{msg}"
    );
}

#[test]
fn a_torn_csv_and_sidecar_pair_is_refused_and_failed_writes_leave_nothing() {
    let (train_set, test_set, _) = fixture();
    let dir = common::tempdir("torn");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    train_set.save(&a).unwrap();
    test_set.save(&b).unwrap();
    // A crash between the two renames of a save: the new CSV beside the old sidecar.
    std::fs::copy(&b, &a).unwrap();
    let err = Dataset::load(&a).unwrap_err();
    assert!(matches!(err, DatasetError::Meta { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("a.csv.meta.ron") && msg.contains("does not belong") && msg.contains("torn"),
        "{msg}"
    );
    // Saving onto a directory fails with the path named and no temporary file left.
    let target = dir.join("is_a_dir");
    std::fs::create_dir_all(&target).unwrap();
    let err = train_set.save(&target).unwrap_err();
    assert!(err.to_string().contains("is_a_dir"), "{err}");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
}

/// The JSON export carries everything a Python user needs: the README's numpy recipe, written
/// here in plain Rust on the parsed JSON, predicts the model's own Jacobians.
#[test]
fn json_export_reproduces_the_models_jacobians_by_the_readme_recipe() {
    let (_, test_set, model) = fixture();
    let dir = common::tempdir("json");
    let path = dir.join("model.json");
    model.save_json(&path).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let values = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let dim = |k: &str| json[k].as_u64().unwrap() as usize;
    let (m, l, n, q) = (dim("m"), dim("l"), dim("n"), dim("q"));
    let (mu, sigma, w) = (
        values(&json["mu"]),
        values(&json["sigma"]),
        values(&json["w"]),
    );
    let nrm = &json["normalisation"];
    let mean = values(&nrm["phi_mean"]);
    let scale = |k: &str| nrm[k].as_f64().unwrap();
    let d = m * l;
    let mut ours = vec![0.0f32; m * l * n];
    for t in (0..test_set.len()).step_by(50) {
        let phi = test_set.shape(t);
        // x = (phi - phi_mean) / phi_scale; theta_k = exp(-|x - mu_k|^2 / sigma_k^2)
        let x: Vec<f64> = (0..d)
            .map(|j| (phi[j] as f64 - mean[j]) / scale("phi_scale"))
            .collect();
        let theta: Vec<f64> = (0..q)
            .map(|k| {
                let dist2: f64 = (0..d).map(|j| (x[j] - mu[k * d + j]).powi(2)).sum();
                (-dist2 / sigma[k].powi(2)).exp()
            })
            .collect();
        // J = xdot_scale / rdot_scale * w @ theta; entry (i, c, j) is J_i[j][c].
        model.jacobians(phi, &[], &mut ours);
        for (r, o) in ours.iter().enumerate() {
            let row = &w[r * q..(r + 1) * q];
            let j = scale("xdot_scale") / scale("rdot_scale")
                * row.iter().zip(&theta).map(|(a, b)| a * b).sum::<f64>();
            assert!(
                (j - *o as f64).abs() <= 1e-4 * (1.0 + j.abs()),
                "{j} vs {o}"
            );
        }
    }
}

#[test]
fn a_model_on_a_prior_falls_back_to_it_far_from_its_data_and_its_file_is_checked() {
    use rapier_dlo::learn::JacobianPrior;
    use rapier_dlo::learn::prior::AngularScale;
    use rapier_dlo::scene::PriorKind;
    let (train_set, test_set, plain) = fixture();
    let spec = rapier_dlo::scene::TrainSpec {
        prior: PriorKind::Constant,
        ..common::learning_scene().training
    };
    let (model, _) = train(&[train_set], &spec, &()).unwrap();
    let constant = ConstantJacobian::fit(&[train_set]);
    assert_eq!(
        model.prior,
        JacobianPrior::Constant {
            values: constant.values.clone(),
            angular_scale: AngularScale::None
        }
    );
    let target = Feature::new(5).unwrap();
    let (learned, _) = evaluate(&model, test_set, target).unwrap();
    let (floor, _) = evaluate(&constant, test_set, target).unwrap();
    assert!(
        learned.ydot_rel_rms_all < 0.6 * floor.ydot_rel_rms_all,
        "{learned:?} against {floor:?}"
    );
    // Ten metres from every training shape no neuron fires: the prediction is the prior's,
    // where the network alone predicts nothing.
    let far: Vec<f32> = test_set.shape(0).iter().map(|v| v + 10.0).collect();
    let mut j = vec![0.0; 90];
    model.jacobians(&far, &[0.0; 3], &mut j);
    for (a, b) in j.iter().zip(&constant.values) {
        assert!((a - b).abs() < 1e-6, "{a} against the prior's {b}");
    }
    plain.jacobians(&far, &[0.0; 3], &mut j);
    assert!(j.iter().all(|v| v.abs() < 1e-6));

    let dir = common::tempdir("prior");
    let path = dir.join("prior.ron");
    model.save(&path).unwrap();
    assert_eq!(Rbfn::load(&path).unwrap(), model);
    // A model without a prior writes no `prior` field: its file is as before priors.
    let old = dir.join("plain.ron");
    plain.save(&old).unwrap();
    assert!(!std::fs::read_to_string(&old).unwrap().contains("prior"));
    assert_eq!(Rbfn::load(&old).unwrap().prior, JacobianPrior::None);
    // A prior of the wrong size is refused, naming the file and the field.
    let mut broken = model.clone();
    broken.prior = JacobianPrior::Constant {
        values: vec![0.0; 9],
        angular_scale: AngularScale::None,
    };
    broken.save(&path).unwrap();
    let msg = Rbfn::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("prior.ron") && msg.contains("`prior`") && msg.contains("90"),
        "{msg}"
    );
}
