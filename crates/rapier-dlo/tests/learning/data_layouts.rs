//! Data sets and models for any features and grippers: files round-trip for every layout, data
//! made elsewhere (a CSV and a hand-written sidecar) trains and evaluates without a scene, and
//! whatever does not fit together is refused with a typed error naming the mismatch.

use crate::common;

use rapier_dlo::Feature;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::control::{
    AdaptiveController, AdaptiveParams, ControlError, Controller, Goal, Observation,
};
use rapier_dlo::learn::eval::{ConstantJacobian, evaluate};
use rapier_dlo::learn::{
    Dataset, DatasetError, DatasetMeta, GripperKind, InputRepresentation, Layout, ModelError, Rbfn,
    train,
};
use rapier_dlo::scene::{Count, TrainSpec};
use std::fmt::Write as _;

use GripperKind::{SixDof, Translating};

/// Random rows of `layout`, unit quaternions for rotating grippers.
fn random_set(layout: &Layout, rows: usize, seed: u64) -> Dataset {
    let mut rng = Rng::new(seed);
    let mut g = |s: f64| (rng.normal() * s) as f32;
    let mut set = Dataset::empty(DatasetMeta::external(layout, 0.1, "random rows"));
    for t in 0..rows {
        set.t.push(t as f32 * 0.1);
        set.episode.push((t / 10) as u32);
        for kind in &layout.grippers {
            set.r.extend((0..3).map(|_| g(0.2)));
            if *kind == SixDof {
                let q: Vec<f32> = (0..4).map(|_| g(1.0)).collect();
                let norm = q.iter().map(|v| v * v).sum::<f32>().sqrt();
                set.r.extend(q.iter().map(|v| v / norm));
            }
        }
        set.rdot.extend((0..layout.n()).map(|_| g(0.05)));
        set.x.extend((0..3 * layout.m).map(|_| g(0.3)));
        set.xdot.extend((0..3 * layout.m).map(|_| g(0.02)));
    }
    set
}

fn layouts() -> Vec<Layout> {
    vec![
        Layout::paper(10),
        Layout::new(4, vec![SixDof]),
        Layout::new(5, vec![Translating, Translating]),
        Layout::new(10, vec![SixDof, SixDof]),
        Layout::new(3, vec![Translating, SixDof]),
    ]
}

#[test]
fn csv_and_sidecar_round_trip_bit_for_bit_for_every_gripper_layout() {
    let dir = common::tempdir("layouts");
    for (k, layout) in layouts().into_iter().enumerate() {
        let set = random_set(&layout, 30, k as u64);
        let path = dir.join(format!("set{k}.csv"));
        set.save(&path).unwrap();
        let back = Dataset::load(&path).unwrap_or_else(|e| panic!("{layout:?}: {e}"));
        assert_eq!(back, set, "{layout:?}");
        let text = std::fs::read_to_string(&path).unwrap();
        let header = text.lines().next().unwrap();
        assert_eq!(header, layout.csv_header());
        let columns = 2 + layout.pose_dim() + layout.n() + 6 * layout.m;
        assert_eq!(header.split(',').count(), columns, "{layout:?}");
    }
}

/// A data set as another simulator would export it: a known shape-dependent Jacobian field
/// for two 6-DoF grippers, written with nothing of this library but the documented columns.
fn external_csv(rows: usize, seed: u64) -> String {
    let layout = Layout::new(3, vec![SixDof, SixDof]);
    let mut rng = Rng::new(seed);
    let mut text = layout.csv_header();
    text.push('\n');
    for t in 0..rows {
        // One latent parameter bends the rope; the Jacobian depends on it smoothly.
        let a = rng.range(-1.0, 1.0);
        let shape: Vec<f64> = (0..3)
            .flat_map(|i| {
                let s = (i + 1) as f64 / 3.0;
                [0.4 * s, 0.1 * a * s * s, 0.3 - 0.05 * s]
            })
            .collect();
        let u: Vec<f64> = (0..12).map(|_| 0.03 * rng.normal()).collect();
        let _ = write!(text, "{}", t as f64 * 0.1);
        // Poses: positions, and a fixed orientation for both grippers.
        for v in [
            0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0, 0.4, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0,
        ] {
            let _ = write!(text, ",{v}");
        }
        for v in &u {
            let _ = write!(text, ",{v}");
        }
        for v in &shape {
            let _ = write!(text, ",{v}");
        }
        for i in 0..3 {
            let s = (i + 1) as f64 / 3.0;
            for j in 0..3 {
                let v: f64 = (0..12)
                    .map(|c| {
                        let base = if c % 3 == j { 1.0 - s } else { 0.1 };
                        (base + 0.5 * a * s * ((c + j) as f64).cos()) * u[c]
                    })
                    .sum();
                let _ = write!(text, ",{v}");
            }
        }
        let _ = writeln!(text, ",0");
    }
    text
}

const EXTERNAL_SIDECAR: &str = "(meta: (format_version: 3, m: 3, l: 3, n: 12, \
    grippers: [SixDof, SixDof], sample_period: 0.1, episodes: 1, \
    source: External(description: \"a known field, exported by hand\")))";

#[test]
fn an_external_csv_with_no_scene_trains_and_evaluates_and_beats_a_constant_jacobian() {
    let dir = common::tempdir("external");
    let (train_path, test_path) = (dir.join("train.csv"), dir.join("test.csv"));
    for (path, rows, seed) in [(&train_path, 3000, 1), (&test_path, 600, 2)] {
        std::fs::write(path, external_csv(rows, seed)).unwrap();
        std::fs::write(Dataset::meta_path(path), EXTERNAL_SIDECAR).unwrap();
    }
    let train_set = Dataset::load(&train_path).unwrap();
    let test_set = Dataset::load(&test_path).unwrap();
    assert_eq!(
        train_set.meta.layout(),
        Layout::new(3, vec![SixDof, SixDof])
    );
    assert!(train_set.meta.provenance().is_none());
    for input in [
        InputRepresentation::WorldPositions,
        InputRepresentation::Relative,
    ] {
        let spec = TrainSpec {
            neurons: Count::new(32).unwrap(),
            epochs: Count::new(40).unwrap(),
            input,
            ..TrainSpec::default()
        };
        let (model, _) = train(&[&train_set], &spec, &()).unwrap();
        assert_eq!((model.n, model.input), (12, input));
        let path = dir.join("model.ron");
        model.save(&path).unwrap();
        let model = Rbfn::load(&path).unwrap();
        let target = Feature::new(3).unwrap();
        let (learned, _) = evaluate(&model, &test_set, target).unwrap();
        let constant = ConstantJacobian::fit(&[&train_set]);
        let (floor, _) = evaluate(&constant, &test_set, target).unwrap();
        println!(
            "{input:?}: model {:.3}, constant Jacobian {:.3}",
            learned.ydot_rel_rms_all, floor.ydot_rel_rms_all
        );
        assert!(
            learned.ydot_rel_rms_all < 0.8 * floor.ydot_rel_rms_all,
            "{input:?}: {learned:?} against {floor:?}"
        );
    }
}

#[test]
fn columns_that_do_not_match_the_sidecar_are_refused_naming_the_column() {
    let dir = common::tempdir("columns");
    let path = dir.join("d.csv");
    let layout = Layout::new(2, vec![SixDof]);
    random_set(&layout, 5, 3).save(&path).unwrap();
    // The sidecar says one translating gripper: the pose columns no longer match.
    let sidecar = std::fs::read_to_string(Dataset::meta_path(&path)).unwrap();
    let edited = sidecar
        .replacen("n: 6", "n: 3", 1)
        .replacen("SixDof", "Translating", 1);
    assert_ne!(edited, sidecar);
    std::fs::write(Dataset::meta_path(&path), &edited).unwrap();
    let err = Dataset::load(&path).unwrap_err();
    assert!(matches!(err, DatasetError::Row { line: 1, .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("g1_qx") && msg.contains("u1_vx") && msg.contains("Translating"),
        "{msg}"
    );

    // n disagreeing with the grippers.
    std::fs::write(
        Dataset::meta_path(&path),
        sidecar.replacen("n: 6", "n: 12", 1),
    )
    .unwrap();
    let msg = Dataset::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("meta.ron") && msg.contains("n = 12") && msg.contains("SixDof"),
        "{msg}"
    );
}

#[test]
fn a_version_2_data_set_still_loads_as_the_papers_layout() {
    let dir = common::tempdir("v2");
    let path = dir.join("old.csv");
    let set = random_set(&Layout::paper(2), 4, 5);
    set.save(&path).unwrap();
    let csv = std::fs::read_to_string(&path).unwrap().replacen(
        "g1_x,g1_y,g1_z,u1_vx,u1_vy,u1_vz",
        "r_x,r_y,r_z,rdot_x,rdot_y,rdot_z",
        1,
    );
    std::fs::write(&path, &csv).unwrap();
    let rows = csv.lines().count() - 1;
    let hash = rapier_dlo::common::hash::fnv1a(csv.as_bytes());
    let scene = rapier_dlo::Scene::default();
    let sidecar = format!(
        "(meta: (format_version: 2, m: 2, l: 3, n: 3, sample_period: 0.1, seed: 0, episodes: 1, \
         dlo: {}, collect: {}), csv: (rows: {rows}, fnv1a: {hash}))",
        ron::to_string(&scene.dlo).unwrap(),
        ron::to_string(&scene.collect).unwrap()
    );
    std::fs::write(Dataset::meta_path(&path), sidecar).unwrap();
    let back = Dataset::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.meta.layout(), Layout::paper(2));
    assert_eq!((back.x, back.rdot), (set.x, set.rdot));
}

#[test]
fn a_model_fed_observations_of_other_dimensions_grippers_or_representation_is_refused() {
    let dual = Layout::new(3, vec![SixDof, SixDof]);
    let spec = TrainSpec {
        neurons: Count::new(8).unwrap(),
        epochs: Count::new(2).unwrap(),
        input: InputRepresentation::Relative,
        ..TrainSpec::default()
    };
    let (model, _) = train(&[&random_set(&dual, 200, 7)], &spec, &()).unwrap();
    let target = Feature::new(1).unwrap();

    // Another n.
    let paper = random_set(&Layout::paper(3), 20, 8);
    let err = evaluate(&model, &paper, target).unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::Dimension {
                name: "n",
                model: 12,
                expected: 3,
                ..
            }
        ),
        "{err}"
    );
    // The same n from other grippers.
    let two_translating = Layout::new(3, vec![Translating; 4]);
    let err = evaluate(&model, &random_set(&two_translating, 20, 9), target).unwrap_err();
    assert!(matches!(err, ModelError::Grippers { .. }), "{err}");
    assert!(err.to_string().contains("SixDof"), "{err}");
    let err = model.check_layout(&two_translating, "the app").unwrap_err();
    assert!(err.to_string().contains("the app"), "{err}");
    // An input encoded for another representation (world positions plus orientations are
    // as long as relative ones, so give one of a single gripper's).
    let err = model.check_input(&[0.0; 9 + 6]).unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::Input {
                representation: InputRepresentation::Relative,
                expected: 21,
                got: 15
            }
        ),
        "{err}"
    );
    // The controller refuses observations of the paper's gripper.
    let mut controller = AdaptiveController::new(model, AdaptiveParams::default());
    let features = [0.1f32; 9];
    let obs = Observation {
        time: 0.0,
        period: 0.1,
        features: &features,
        feature_velocities: &features,
        last_command: &[0.0; 3],
        gripper_poses: &[0.0; 3],
        locked: &[false; 3],
        gripper_wrenches: &[],
    };
    let err = controller
        .command(&obs, &Goal::point(target, glam::Vec3::ZERO), &mut [0.0; 3])
        .unwrap_err();
    assert!(
        matches!(err, ControlError::Dimension { expected: 12, .. }),
        "{err}"
    );
}
