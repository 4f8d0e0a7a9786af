//! Simulation speed: simulated seconds per wall second for the shipped rope scenes at 20 and
//! 50 links, with and without obstacles, against the first prototype's solver settings
//! (dt 1/60 s, 4 substeps, 1 joint iteration) run in the same process.
//!
//! `cargo bench --bench sim_speed` (add `-- --quick` for a shorter run). With
//! `-- --mujoco PYTHON` (a Python with `mujoco<4`), it also runs the same 60 s free-motion scene
//! in MuJoCo's cable model (`benches/reference/mujoco_cable.py`, dt 1/500) and prints the ratio.

use rapier_dlo::Scene;
use rapier_dlo::experiments::scripted::run_scripted;
use rapier_dlo::scene::{Count, NonNegative, Positive};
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
        let s = run_scripted(scene, &Default::default(), |_| {}).expect("scene runs");
        assert!(!s.nan_detected, "scene blew up");
        let m = Measured {
            real_time_factor: s.real_time_factor,
            max_gripper_gap_mm: s.invariants.weld_gap_m * 1e3,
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

fn compare_with_mujoco(python: &str, dir: &Path) {
    let script = dir.join("../benches/reference/mujoco_cable.py");
    let out = std::process::Command::new(python)
        .arg(&script)
        .args(["--seconds", "60"])
        .output();
    let parsed = out
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| serde_json::from_slice::<serde_json::Value>(&o.stdout).ok());
    let Some(mj) = parsed else {
        println!("MuJoCo reference did not run (needs `pip install \"mujoco<4\"` for {python})");
        return;
    };
    let scene = Scene::load(dir.join("free_motion.ron")).expect("shipped scene");
    let ours = measure(&scene, 1);
    let mj_rtf = mj["real_time_factor"].as_f64().unwrap_or(f64::NAN);
    println!(
        "\n60 s free motion, 20 links: rapier-dlo {:.1}x real time (weld gap {:.3} mm); \
         MuJoCo {} cable {:.1}x (weld gap {:.3} mm, dt 1/500, weld solref 2 dt); ratio {:.2}x",
        ours.real_time_factor,
        ours.max_gripper_gap_mm,
        mj["mujoco"].as_str().unwrap_or("?"),
        mj_rtf,
        mj["max_weld_gap_m"].as_f64().unwrap_or(f64::NAN) * 1e3,
        ours.real_time_factor / mj_rtf
    );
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
            scene.duration = NonNegative::new(duration).expect("a duration");
            scene.dlo.links = Count::new(links).expect("links");
            // A link must be longer than the rope is thick: 50 links of 10 mm take a 4 mm radius.
            let fits = 0.4 * scene.dlo.length.get() / links as f32;
            if scene.dlo.radius.get() > fits {
                scene.dlo.radius = Positive::new(fits).expect("a radius");
            }
            let ours = measure(&scene, repeats);
            let mut prototype = scene.clone();
            prototype.physics.substeps = Count::new(4).expect("4");
            prototype.physics.joint_iterations = Count::new(1).expect("1");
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
    let args: Vec<String> = std::env::args().collect();
    if let Some(python) = args
        .iter()
        .position(|a| a == "--mujoco")
        .and_then(|i| args.get(i + 1))
    {
        compare_with_mujoco(python, &dir);
    }
}
