//! The paper's three task loops with the dense and the articulated multibody solver, in one
//! process: each task's cached model (made on first use), the online and the offline run,
//! the solvers interleaved round by round. Prints each run's median loop time, the ratio
//! articulated / dense, how far the articulated runs' results are from the dense ones, and
//! whether the invariant monitor stopped a run (it is then timed up to the stop).
//!
//! `cargo bench --bench task_loop` (about 30 s once the models are cached; the first run
//! makes them); `-- --rounds N` (default 5).

use rapier_dlo::Scene;
use rapier_dlo::control::AdaptiveController;
use rapier_dlo::learn::Rbfn;
use rapier_dlo::scene::MultibodySolver;
use rapier_dlo_experiments::intervals::median;
use rapier_dlo_experiments::tasks::{TaskRunSummary, adaptive_params, run_task};
use rapier_dlo_experiments::{RunOptions, model_cache};
use std::path::Path;

const SCENES: [&str; 3] = [
    "task1_fixed_target.ron",
    "task2_cylinder_path.ron",
    "task3_u_shape.ron",
];
const SOLVERS: [MultibodySolver; 2] = [MultibodySolver::Dense, MultibodySolver::Articulated];

fn run(scene: &Scene, solver: MultibodySolver, online: bool, model: &Rbfn) -> TaskRunSummary {
    let mut scene = scene.clone();
    scene.physics.multibody_solver = solver;
    let params = adaptive_params(&scene, online).expect("a task scene");
    let mut controller = AdaptiveController::new(model.clone(), params);
    run_task(&scene, &mut controller, online, &RunOptions::default())
        .expect("the task runs")
        .summary
}

fn main() {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    let args: Vec<String> = std::env::args().collect();
    let rounds: usize = args
        .iter()
        .position(|a| a == "--rounds")
        .and_then(|i| args.get(i + 1))
        .map(|n| n.parse().expect("--rounds N"))
        .unwrap_or(5);
    let dir = Path::new("scenes");
    println!(
        "task loop wall time, median of {rounds} rounds (solvers interleaved), and the \
         articulated runs' results against the dense ones"
    );
    println!(
        "{:<22} {:>7} {:>9} {:>9} {:>7} {:>14} {:>16}  run stopped (dense / articulated)",
        "task", "update", "dense s", "artic. s", "ratio", "goal time Δ s", "final error Δ mm"
    );
    let mut totals = [0.0f64; 2];
    for name in SCENES {
        let scene = Scene::load(dir.join(name)).expect("shipped scene");
        let model = model_cache::ensure_model(&scene, &RunOptions::default()).expect("the model");
        for online in [true, false] {
            let mut walls = [Vec::new(), Vec::new()];
            let mut summaries = [None, None];
            for _ in 0..rounds {
                for (s, solver) in SOLVERS.into_iter().enumerate() {
                    let summary = run(&scene, solver, online, &model);
                    walls[s].push(summary.wall_seconds);
                    summaries[s] = Some(summary);
                }
            }
            let [dense, articulated] = summaries.map(|s| s.expect("at least one round"));
            let medians = walls.map(|mut w| median(&mut w));
            totals[0] += medians[0];
            totals[1] += medians[1];
            let goal_gap = match (dense.time_to_goal_s, articulated.time_to_goal_s) {
                (Some(a), Some(b)) => format!("{:.3}", b - a),
                (a, b) => format!("{a:?}/{b:?}"),
            };
            // A run the invariant monitor stopped is timed up to the stop, and says where.
            let stopped = |s: &TaskRunSummary| match s.blow_up {
                Some(_) => format!("at {:.1} s", s.sim_seconds),
                None => "no".into(),
            };
            println!(
                "{:<22} {:>7} {:>9.3} {:>9.3} {:>7.2} {:>14} {:>16.3}  {} / {}",
                name.trim_end_matches(".ron"),
                if online { "on" } else { "off" },
                medians[0],
                medians[1],
                medians[1] / medians[0],
                goal_gap,
                1e3 * (articulated.final_error_m - dense.final_error_m),
                stopped(&dense),
                stopped(&articulated),
            );
        }
    }
    println!(
        "{:<22} {:>7} {:>9.3} {:>9.3} {:>7.2}",
        "all six runs",
        "",
        totals[0],
        totals[1],
        totals[1] / totals[0]
    );
}
