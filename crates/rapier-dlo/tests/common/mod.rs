//! Helpers shared by the behaviour tests (the harness's tests use them too).
#![allow(dead_code)]

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::control::{ControlError, Controller, Goal, Observation};
use rapier_dlo::learn::{Rbfn, train};
use rapier_dlo::scene::{Count, Positive};
use rapier_dlo::sim::RunOptions;
use std::path::PathBuf;

/// Path of a file in the repository's `scenes/` directory (cargo runs the tests in the
/// crate's own directory, two below the root).
pub fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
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
    scene.training.neurons = Count::new(64).unwrap();
    scene.training.epochs = Count::new(60).unwrap();
    scene
}

/// A task scene with a model trained in the test from `minutes` of its own collection
/// settings (never the on-disk cache), and the task shortened to `duration` seconds.
pub fn task_with_model(name: &str, minutes: f64, duration: f32) -> (Scene, Rbfn) {
    let mut scene = shipped_scene(name);
    let data = collect(&scene, minutes, &RunOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let (model, _) = train(&[&data], &scene.training, &()).unwrap_or_else(|e| panic!("{e}"));
    let task = scene.task.as_mut().expect("a task scene");
    task.duration = Positive::new(duration).unwrap();
    task.model = "<trained in the test>".into();
    (scene, model)
}

/// The speed limit of a scene's gripper, m/s.
pub fn speed_limit(scene: &Scene) -> f64 {
    scene
        .gripper
        .as_ref()
        .and_then(|g| g.speed_limit)
        .map(|s| s.get() as f64)
        .expect("a speed limit")
}

/// A controller that never moves the gripper.
pub fn still_controller() -> impl Controller {
    struct Still;
    impl Controller for Still {
        fn command(
            &mut self,
            _: &Observation<'_>,
            _: &Goal,
            command: &mut [f32],
        ) -> Result<(), ControlError> {
            command.fill(0.0);
            Ok(())
        }
        fn name(&self) -> &str {
            "still"
        }
    }
    Still
}

/// A fresh directory for one test's files, under the system's temporary directory.
pub fn tempdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rapier-dlo-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
