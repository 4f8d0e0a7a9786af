//! Trajectory convergence: the shipped 60 s free-motion scene at several time steps, each
//! compared with a fine run (dt 1/600 s, 4 substeps) by the RMS distance of every feature at
//! every control step. `cargo bench --bench convergence` (about 2 minutes).

use rapier_dlo::Scene;
use rapier_dlo::scene::{Count, Positive};
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::{feature_rms_distance, run_scripted};
use std::path::Path;

/// Feature positions at every control step of the scene at `dt` with `substeps`.
fn trajectory(scene: &Scene, dt: f32, substeps: usize) -> Vec<Vec<f32>> {
    let mut scene = scene.clone();
    scene.physics.dt = Positive::new(dt).expect("a step");
    scene.physics.substeps = Count::new(substeps).expect("substeps");
    let mut features = Vec::new();
    run_scripted(&scene, &RunOptions::default(), |w| {
        features.push(w.flat_features().to_vec())
    })
    .expect("the scene runs");
    features
}

fn main() {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    let dir = Path::new("scenes");
    let scene = Scene::load(dir.join("free_motion.ron")).expect("shipped scene");
    let reference = trajectory(&scene, 1.0 / 600.0, 4);
    println!("free_motion, 60 s: feature RMS distance from dt 1/600 s x 4 substeps");
    println!("{:>10} {:>9} {:>12}", "dt", "substeps", "RMS mm");
    for (steps_per_second, substeps) in [(30, 1), (60, 1), (120, 1), (600, 1), (2000, 1), (2000, 2)]
    {
        let run = trajectory(&scene, 1.0 / steps_per_second as f32, substeps);
        println!(
            "{:>10} {:>9} {:>12.3}",
            format!("1/{steps_per_second}"),
            substeps,
            1e3 * feature_rms_distance(&run, &reference).expect("same control periods")
        );
    }
}
