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
