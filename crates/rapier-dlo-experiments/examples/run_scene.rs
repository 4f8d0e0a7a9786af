//! Runs a scene headless and writes its outputs.
//!
//! ```text
//! cargo run --release --example run_scene -- scenes/free_motion.ron --out out/free_motion
//! cargo run --release --example run_scene -- scenes/task1_fixed_target.ron --out out/task1
//! ```
//! A scene without a `task` runs its scripted gripper motion and writes `trajectory.csv` and
//! `summary.json`. A task scene runs the task twice, with and without the online update (making
//! and caching its model first if the file is missing), and writes per-run CSV logs, plots,
//! snapshots and `summary.json`. `--model FILE` runs the task with another model, refused when
//! it was trained on another rope unless `--allow-mismatch`. Exits non-zero when a run failed.

use anyhow::Context;
use clap::Parser;

use rapier_dlo::Scene;
use rapier_dlo_experiments::terminal;
use rapier_dlo_experiments::{model_cache, report, scripted, tasks};
use std::path::PathBuf;

/// Run a rapier-dlo scene headless.
#[derive(Parser)]
struct Args {
    /// The scene file (RON).
    scene: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Use this model file instead of the task's cached one (checked against the rope).
    #[arg(long)]
    model: Option<PathBuf>,
    /// With `--model`: use it even if it was trained on another rope or feature layout; the
    /// difference is recorded in `summary.json`.
    #[arg(long, requires = "model")]
    allow_mismatch: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let scene = Scene::load(&args.scene)?;
    let context = || format!("running {}", args.scene.display());
    if scene.task.is_none() {
        let summary = scripted::run_to_dir(&scene, &args.out, &options).with_context(context)?;
        println!("{}", serde_json::to_string_pretty(&summary)?);
        println!(
            "wrote {}/trajectory.csv, links.csv, summary.json and shape_sequence.png",
            args.out.display()
        );
        if let Some(failure) = &summary.blow_up {
            anyhow::bail!(
                "the run failed: {failure}; see {}/summary.json",
                args.out.display()
            );
        }
        return Ok(());
    }
    let (model, mismatch) = match &args.model {
        Some(path) => {
            let m =
                model_cache::load_model(&scene, path, args.allow_mismatch).with_context(context)?;
            (m.model, m.mismatch)
        }
        None => (
            model_cache::ensure_model(&scene, &options).with_context(context)?,
            None,
        ),
    };
    let mut runs = tasks::run_both(&scene, &model, &options).with_context(context)?;
    for run in &mut runs {
        run.summary.model_mismatch = mismatch.clone();
    }
    let files = report::write_task_outputs(&args.out, &scene, &runs)?;
    for run in &runs {
        println!("{}", serde_json::to_string_pretty(&run.summary)?);
    }
    println!("wrote {} files to {}:", files.len(), args.out.display());
    for f in files {
        println!("  {}", f.display());
    }
    Ok(terminal::ensure_no_failed_runs(
        runs.iter().map(|r| r.summary.blow_up.as_deref()),
    )?)
}
