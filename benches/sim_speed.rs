//! Simulation speed: simulated seconds per wall second for the shipped rope scenes at 20 and
//! 50 links, with and without obstacles, against the first prototype's solver settings
//! (dt 1/60 s, 4 substeps, 1 joint iteration) run in the same process.
//!
//! `cargo bench --bench sim_speed` (add `-- --quick` for a shorter run).

use rapier_dlo::Scene;
use rapier_dlo::runner::run_scripted;
use std::path::Path;

struct Measured {
    real_time_factor: f64,
    max_gripper_gap_mm: f32,
    us_per_step: f64,
}

fn measure(scene: &Scene, repeats: usize) -> Measured {
    // Best of several runs: the machine is shared, the minimum is the least disturbed.
    let mut best: Option<Measured> = None;
    for _ in 0..repeats {
        let s = run_scripted(scene, |_| {}).expect("scene runs");
        assert!(!s.nan_detected, "scene blew up");
        let m = Measured {
            real_time_factor: s.real_time_factor,
            max_gripper_gap_mm: s.max_gripper_gap_m * 1e3,
            us_per_step: s.wall_seconds * 1e6 / s.steps as f64,
        };
        if best
            .as_ref()
            .is_none_or(|b| m.real_time_factor > b.real_time_factor)
        {
            best = Some(m);
        }
    }
    best.unwrap()
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let (duration, repeats) = if quick { (10.0, 1) } else { (30.0, 3) };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    println!(
        "{:<12} {:>5} {:<26} {:>9} {:>9} {:>11}",
        "scene", "links", "solver", "x realtime", "us/step", "weld gap mm"
    );
    for name in ["free_motion", "obstacles"] {
        for links in [20, 50] {
            let mut scene = Scene::load(dir.join(format!("{name}.ron"))).expect("shipped scene");
            scene.duration.0 = duration;
            scene.dlo.links.0 = links;
            let ours = measure(&scene, repeats);
            let mut prototype = scene.clone();
            prototype.physics.substeps.0 = 4;
            prototype.physics.joint_iterations.0 = 1;
            let base = measure(&prototype, repeats);
            for (label, m) in [
                ("dt 1/60, 1 substep, 16 it", &ours),
                ("prototype: 4 substeps, 1 it", &base),
            ] {
                println!(
                    "{:<12} {:>5} {:<26} {:>9.1} {:>9.0} {:>11.3}",
                    name, links, label, m.real_time_factor, m.us_per_step, m.max_gripper_gap_mm
                );
            }
            println!(
                "{:<12} {:>5} speed-up vs prototype: {:.2}x",
                "",
                links,
                ours.real_time_factor / base.real_time_factor
            );
        }
    }
}
