//! Runs a task scene on several model draws, with and without the online update.
//!
//! ```text
//! cargo run --release --bin dlo -- task-draws scenes/task_routing.ron --draws 5
//! ```
//! Draw `k` collects its data and trains its network with the scene's `collect.seed` and
//! `training.seed` plus `k` (draw 0 is the scene's own model), each model made once and cached
//! like a task's. Prints, per draw and run, whether it succeeded (the task's verdict,
//! `rapier_dlo::task`: for a routing task, routed around every peg once the path has ended),
//! the final and RMS tracking errors and the first time within tolerance, then the successes
//! out of the draws; `--json FILE` writes every run's summary.

use anyhow::Context;

use rapier_dlo::Scene;
use rapier_dlo_experiments::terminal;
use rapier_dlo_experiments::{model_cache, tasks};
use std::path::PathBuf;

/// Run a task scene on several model draws.
#[derive(clap::Args)]
pub struct Args {
    /// The task scene file (RON).
    scene: PathBuf,
    /// How many model draws.
    #[arg(long, default_value_t = 5)]
    draws: u64,
    /// Write every run's summary here.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let base = Scene::load(&args.scene)?;
    let task = tasks::task_of(&base)?;
    let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1}", 1e3 * v));
    println!(
        "{}: {} draws\n{:>4} {:<8} {:>9} {:>9} {:>9} {:>9}  failure",
        task.name, args.draws, "draw", "update", "success", "final mm", "RMS mm", "reach s"
    );
    let mut successes = [0usize; 2];
    let mut all = Vec::new();
    for draw in 0..args.draws {
        let mut scene = base.clone();
        scene.collect.seed += draw;
        scene.training.seed += draw;
        let context = || format!("draw {draw} of {}", args.scene.display());
        let model = model_cache::ensure_model(&scene, &options).with_context(context)?;
        let runs = tasks::run_both(&scene, &model, &options).with_context(context)?;
        for (k, run) in runs.iter().enumerate() {
            let s = &run.summary;
            let ok = s.succeeded();
            successes[k] += ok as usize;
            println!(
                "{draw:>4} {:<8} {:>9} {:>9} {:>9} {:>9}  {}",
                if s.online_update { "on" } else { "off" },
                if ok { "yes" } else { "no" },
                mm(Some(s.final_error_m)),
                mm(s.rms_tracking_error_m),
                s.time_to_goal_s.map_or("-".into(), |t| format!("{t:.1}")),
                s.blow_up.as_deref().unwrap_or("")
            );
            all.push(serde_json::json!({ "draw": draw, "summary": s }));
        }
    }
    println!(
        "succeeded: with the update {} of {}, without {} of {}",
        successes[0], args.draws, successes[1], args.draws
    );
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&all)?)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
