//! Data sets and models carry the rope they came from: mixing ropes, deploying a model on
//! another rope and reusing a stale cached model are refused (or, explicitly allowed, recorded).

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::experiments::model_cache::{self, ModelCacheError};
use rapier_dlo::learn::{Dataset, ModelError, TrainError, train};
use rapier_dlo::scene::{Count, Mass, Positive, Provenance};
use rapier_dlo::sim::RunOptions;

/// Task 1 with a tiny, quickly made model cached under `dir`.
fn quick_task_scene(dir: &std::path::Path) -> Scene {
    let mut scene = common::shipped_scene("task1_fixed_target.ron");
    scene.training.neurons = Count::new(16).unwrap();
    scene.training.epochs = Count::new(3).unwrap();
    scene.training.kmeans_samples = Count::new(500).unwrap();
    let task = scene.task.as_mut().unwrap();
    task.model = dir.join("task1.ron").to_string_lossy().into_owned();
    task.model_minutes = Positive::new(0.2).unwrap();
    scene
}

fn heavier(scene: &Scene) -> Scene {
    let mut other = scene.clone();
    other.dlo.mass = Mass::Total(Positive::new(0.094).unwrap());
    other
}

#[test]
fn data_sets_of_different_ropes_are_not_mixed_unless_asked() {
    let scene = common::learning_scene();
    let a = collect(&scene, 0.2, &RunOptions::default()).unwrap();
    let b = collect(&heavier(&scene), 0.2, &RunOptions::default()).unwrap();
    assert_ne!(a.meta.provenance(), b.meta.provenance());

    let err = train(&[&a, &b], &scene.training, &()).unwrap_err();
    assert!(matches!(err, TrainError::Data(_)), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("data set 2") && msg.contains("the rope"),
        "{msg}"
    );
    assert!(msg.contains("mix_ropes"), "{msg}");

    let mut spec = scene.training.clone();
    spec.mix_ropes = true;
    spec.epochs = Count::new(2).unwrap();
    let (model, _) = train(&[&a, &b], &spec, &()).unwrap();
    let sources = [
        a.meta.provenance().cloned().unwrap(),
        b.meta.provenance().cloned().unwrap(),
    ];
    assert_eq!(model.provenance, sources, "the model records both ropes");
}

#[test]
fn the_model_cache_is_keyed_by_the_rope() {
    let dir = common::tempdir("cache-key");
    let scene = quick_task_scene(&dir);
    let first = model_cache::ensure_model(&scene, &RunOptions::default()).unwrap();
    assert_eq!(first.provenance, vec![Provenance::of(&scene)]);
    let files = |d: &std::path::Path| std::fs::read_dir(d).unwrap().count();
    assert_eq!(files(&dir), 1);

    // The same rope reuses the cached file; a changed rope or recipe gets a model of its own.
    let again = model_cache::ensure_model(&scene, &RunOptions::default()).unwrap();
    assert_eq!(again, first);
    let other = heavier(&scene);
    let second = model_cache::ensure_model(&other, &RunOptions::default()).unwrap();
    assert_eq!(files(&dir), 2, "a second cache file for the heavier rope");
    assert_eq!(second.provenance, vec![Provenance::of(&other)]);
    let mut longer = scene.clone();
    longer.training.epochs = Count::new(4).unwrap();
    model_cache::ensure_model(&longer, &RunOptions::default()).unwrap();
    assert_eq!(
        files(&dir),
        3,
        "a third cache file for the other training settings"
    );

    // A cache file renamed to the other rope's key is caught.
    let path = |s: &Scene| model_cache::cache_file(s).unwrap();
    std::fs::copy(path(&scene), path(&other)).unwrap();
    let err = model_cache::ensure_model(&other, &RunOptions::default()).unwrap_err();
    assert!(
        matches!(err, ModelCacheError::Model(ModelError::Provenance { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("the rope"), "{err}");
}

#[test]
fn a_model_of_another_rope_is_refused_unless_allowed_and_then_recorded() {
    let dir = common::tempdir("deploy");
    let scene = quick_task_scene(&dir);
    model_cache::ensure_model(&scene, &RunOptions::default()).unwrap();
    let file = model_cache::cache_file(&scene).unwrap();
    let other = heavier(&scene);
    let err = model_cache::load_model(&other, &file, false).unwrap_err();
    assert!(err.to_string().contains("differs in the rope"), "{err}");
    let allowed = model_cache::load_model(&other, &file, true).unwrap();
    assert!(
        allowed
            .mismatch
            .as_deref()
            .is_some_and(|m| m.contains("the rope")),
        "{:?}",
        allowed.mismatch
    );
    assert!(
        model_cache::load_model(&scene, &file, false)
            .unwrap()
            .mismatch
            .is_none()
    );
}

#[test]
fn a_data_set_keeps_its_provenance_through_its_files() {
    let dir = common::tempdir("provenance-files");
    let scene = common::learning_scene();
    let data = collect(&scene, 0.1, &RunOptions::default()).unwrap();
    data.save(&dir.join("d.csv")).unwrap();
    let back = Dataset::load(&dir.join("d.csv")).unwrap();
    assert_eq!(back.meta.provenance(), Some(&Provenance::of(&scene)));
}

#[test]
fn relative_paths_in_a_scene_resolve_against_its_file() {
    let dir = common::tempdir("relative");
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    let text = std::fs::read_to_string(common::scene_path("task1_unseen_rope.ron")).unwrap();
    std::fs::write(dir.join("scenes/unseen.ron"), text).unwrap();
    let scene = Scene::load(dir.join("scenes/unseen.ron")).unwrap();
    let task = scene.task.unwrap();
    assert_eq!(
        std::path::Path::new(&task.model),
        dir.join("scenes/../models/cache/task1_5min.ron")
    );
    assert_eq!(
        std::path::Path::new(task.model_from.as_deref().unwrap()),
        dir.join("scenes/task1_fixed_target.ron")
    );
}
