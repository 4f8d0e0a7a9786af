//! Helpers shared by the behaviour tests.
#![allow(dead_code)]

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::control::{ControlError, Controller, Goal, Observation};
use rapier_dlo::learn::{Rbfn, train};
use rapier_dlo::scene::{Count, Positive};
use rapier_dlo_experiments::RunOptions;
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

/// A PNG's size and pixels as RGB triples.
pub fn read_png_rgb(path: &std::path::Path) -> (u32, u32, Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).expect("one frame");
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "colour image expected, got {:?}",
        info.color_type
    );
    let pixels = buffer[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

/// Hue in degrees and saturation of an RGB colour.
pub fn hue_saturation([r, g, b]: [u8; 3]) -> (f32, f32) {
    let (r, g, b) = (r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let chroma = max - min;
    if chroma < 1e-6 {
        return (0.0, 0.0);
    }
    let hue = if max == r {
        60.0 * ((g - b) / chroma).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / chroma + 2.0)
    } else {
        60.0 * ((r - g) / chroma + 4.0)
    };
    (hue, chroma / max)
}

/// How many of `pixels` are saturated (> 0.3) with a hue between `lo` and `hi` degrees (the
/// rope's blue is about 205, the obstacles' brown about 15).
pub fn pixels_of_hue(pixels: &[[u8; 3]], lo: f32, hi: f32) -> usize {
    pixels
        .iter()
        .filter(|&&p| {
            let (h, s) = hue_saturation(p);
            s > 0.3 && h >= lo && h <= hi
        })
        .count()
}

/// [`pixels_of_hue`] of a PNG file.
pub fn png_pixels_of_hue(path: &std::path::Path, lo: f32, hi: f32) -> usize {
    pixels_of_hue(&read_png_rgb(path).2, lo, hi)
}

/// The frames of a GIF (its graphic control extensions).
pub fn gif_frames(path: &std::path::Path) -> usize {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"GIF8"),
        "{} is not a GIF",
        path.display()
    );
    bytes
        .windows(3)
        .filter(|w| w == &[0x21, 0xF9, 0x04])
        .count()
}
