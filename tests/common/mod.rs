//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

use rapier_dlo::Scene;
use std::path::PathBuf;

/// Path of a file in the crate's `scenes/` directory.
pub fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// Loads a shipped scene, panicking with the scene error's message.
pub fn shipped_scene(name: &str) -> Scene {
    Scene::load(scene_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Parses inline scene text, panicking with the scene error's message.
pub fn inline_scene(text: &str) -> Scene {
    Scene::from_ron_str("inline.ron", text).unwrap_or_else(|e| panic!("{e}"))
}

/// A scene for learning tests: the shipped free-motion rope with a small, fast network.
pub fn learning_scene() -> Scene {
    let mut scene = shipped_scene("free_motion.ron");
    scene.training.neurons.0 = 64;
    scene.training.epochs.0 = 60;
    scene
}

/// A task scene with a model trained in the test from `minutes` of its own collection
/// settings (never the on-disk cache), and the task shortened to `duration` seconds.
pub fn task_with_model(name: &str, minutes: f64, duration: f32) -> (Scene, rapier_dlo::rbfn::Rbfn) {
    let mut scene = shipped_scene(name);
    let data =
        rapier_dlo::dataset::collect(&scene, minutes, false).unwrap_or_else(|e| panic!("{e}"));
    let (model, _) = rapier_dlo::train::train(&[&data], &scene.training, false)
        .unwrap_or_else(|e| panic!("{e}"));
    let task = scene.task.as_mut().expect("a task scene");
    task.duration.0 = duration;
    task.model = "<trained in the test>".into();
    (scene, model)
}

/// The speed limit of a scene's gripper, m/s.
pub fn speed_limit(scene: &Scene) -> f64 {
    scene
        .gripper
        .as_ref()
        .and_then(|g| g.speed_limit)
        .map(|s| s.0 as f64)
        .expect("a speed limit")
}
