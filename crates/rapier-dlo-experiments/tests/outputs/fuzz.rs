//! A bounded, seeded fuzz test: thirty thousand mutated scenes, data sets and models, each
//! loaded (and, when accepted, used) in a child process with a 4 GiB address-space cap. Every
//! input must give Ok or a typed error: no panic, no abort, no runaway allocation.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::learn::{Dataset, Rbfn, train};
use rapier_dlo::scene::{Count, NonNegative};
use rapier_dlo::sim::DloWorld;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::translating_command;
use std::process::Command;

const CHILD: &str = "RAPIER_DLO_FUZZ_CHILD";
const SCENES: usize = 20_000;
const DATA_SETS: usize = 5_000;
const MODELS: usize = 5_000;

#[test]
fn fuzzed_inputs_are_ok_or_typed_errors_under_a_memory_cap() {
    if std::env::var_os(CHILD).is_some() {
        fuzz();
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let status = Command::new("sh")
        .arg("-c")
        .arg(
            "ulimit -v 4194304 && exec \"$0\" fuzz::fuzzed_inputs_are_ok_or_typed_errors_under_a_memory_cap \
             --exact --nocapture --test-threads 1",
        )
        .arg(&exe)
        .env(CHILD, "1")
        .status()
        .unwrap();
    assert!(
        status.success(),
        "the fuzz run panicked, aborted or ran out of memory: {status}"
    );
}

fn fuzz() {
    let mut rng = Rng::new(2026);
    let shipped = [
        include_str!("../../../../scenes/free_motion.ron"),
        include_str!("../../../../scenes/obstacles.ron"),
        include_str!("../../../../scenes/task1_fixed_target.ron"),
        include_str!("../../../../scenes/task1_unseen_rope.ron"),
        include_str!("../../../../scenes/task2_cylinder_path.ron"),
        include_str!("../../../../scenes/task3_u_shape.ron"),
    ];
    let (mut accepted, mut stepped) = (0, 0);
    for i in 0..SCENES {
        let text = mutate(&mut rng, shipped[i % shipped.len()]);
        match Scene::from_ron_str("fuzz.ron", &text) {
            Ok(scene) => {
                accepted += 1;
                if accepted % 5 == 0 && try_world(scene) {
                    stepped += 1;
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }

    let dir = common::tempdir("fuzz");
    let mut scene = common::learning_scene();
    scene.training.neurons = Count::new(4).unwrap();
    scene.training.epochs = Count::new(1).unwrap();
    scene.training.kmeans_samples = Count::new(20).unwrap();
    scene.training.threads = Some(Count::new(1).unwrap());
    let data = collect(&scene, 0.05, &RunOptions::default()).unwrap();
    let csv_path = dir.join("base.csv");
    data.save(&csv_path).unwrap();
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let sidecar = std::fs::read_to_string(Dataset::meta_path(&csv_path)).unwrap();
    let mut loaded = 0;
    for i in 0..DATA_SETS {
        let (c, s) = if i % 2 == 0 {
            (mutate(&mut rng, &csv), sidecar.clone())
        } else {
            (csv.clone(), mutate(&mut rng, &sidecar))
        };
        let path = dir.join("d.csv");
        std::fs::write(&path, c).unwrap();
        std::fs::write(Dataset::meta_path(&path), s).unwrap();
        match Dataset::load(&path) {
            Ok(d) => {
                loaded += 1;
                if loaded % 25 == 0 {
                    let _ = train(&[&d], &scene.training, &());
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }

    let (model, _) = train(&[&data], &scene.training, &()).unwrap();
    let model_path = dir.join("base.ron");
    model.save(&model_path).unwrap();
    let model_text = std::fs::read_to_string(&model_path).unwrap();
    let mut used = 0;
    for _ in 0..MODELS {
        let path = dir.join("m.ron");
        std::fs::write(&path, mutate(&mut rng, &model_text)).unwrap();
        match Rbfn::load(&path) {
            Ok(m) => {
                used += 1;
                use_model(&m);
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    println!(
        "{SCENES} scenes ({accepted} accepted, {stepped} stepped), {DATA_SETS} data sets \
         ({loaded} loaded), {MODELS} models ({used} loaded)"
    );
    // Mutations must leave some inputs valid, or the "accepted" branches are never tried.
    assert!(accepted > 100 && stepped > 10 && loaded > 100 && used > 100);
}

/// Builds and steps the world of an accepted scene when it is small enough to do quickly.
/// Returns whether it was tried.
fn try_world(mut scene: Scene) -> bool {
    if scene.dlo.links.get() > 60 || scene.steps_per_control() > 20 {
        return false;
    }
    scene.settle_seconds = NonNegative::new(0.0).unwrap();
    match DloWorld::new(&scene) {
        Ok(mut world) => {
            let command = translating_command(&world, rapier3d::math::Vector::new(0.01, 0.0, 0.0));
            let _ = world.step_command(&command);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    true
}

/// Predicts with a loaded model, as a controller would: an accepted model predicts finite
/// Jacobians.
fn use_model(m: &Rbfn) {
    let mut out = vec![0.0f32; m.output_dim()];
    m.jacobians(&vec![0.1; 3 * m.m], &[0.0; 3], &mut out);
    assert!(
        out.iter().all(|v| v.is_finite()),
        "an accepted model predicts non-finite Jacobians"
    );
}

/// One to three random edits: a number replaced by an extreme one, a span deleted, a
/// character inserted, a line duplicated, or two neighbouring characters swapped.
fn mutate(rng: &mut Rng, text: &str) -> String {
    const EXTREME: [&str; 16] = [
        "0",
        "-1",
        "1e30",
        "-1e30",
        "NaN",
        "inf",
        "1e-30",
        "18446744073709551615",
        "9223372036854775808",
        "100000000",
        "20.5",
        "-7.9",
        "()",
        "\"\"",
        "1e8",
        "0.0",
    ];
    const CHARS: &[u8] = b"(),:[]\"0123456789.-eNa_ \n";
    let mut s: Vec<u8> = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(3) {
        if s.is_empty() {
            break;
        }
        let at = rng.below(s.len());
        match rng.below(5) {
            0 => {
                let numbers = number_spans(&s);
                if let Some(&(a, b)) = numbers.get(rng.below(numbers.len().max(1))) {
                    let new = EXTREME[rng.below(EXTREME.len())].as_bytes();
                    s.splice(a..b, new.iter().copied());
                }
            }
            1 => {
                let end = (at + 1 + rng.below(20)).min(s.len());
                s.drain(at..end);
            }
            2 => s.insert(at, CHARS[rng.below(CHARS.len())]),
            3 => {
                let start = s[..at]
                    .iter()
                    .rposition(|&c| c == b'\n')
                    .map_or(0, |i| i + 1);
                let end = s[at..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(s.len(), |i| at + i);
                let line: Vec<u8> = s[start..end].to_vec();
                s.splice(end..end, [b'\n'].into_iter().chain(line));
            }
            _ => {
                if at + 1 < s.len() {
                    s.swap(at, at + 1);
                }
            }
        }
    }
    // Edits may split a multi-byte character; the loaders take text, so keep it text.
    String::from_utf8_lossy(&s).into_owned()
}

/// Byte spans of the numbers in `s`.
fn number_spans(s: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let starts =
            s[i].is_ascii_digit() || (s[i] == b'-' && s.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_');
        if starts && !inside_word {
            let start = i;
            i += 1;
            while i < s.len() && (s[i].is_ascii_digit() || b".eE+-".contains(&s[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}
