//! How much the online update matters when the offline model is wrong: task 1 with the
//! offline model's Jacobians scaled by a factor (0.4: underestimates, 2.5: overestimates),
//! with and without the online update.
//!
//! ```text
//! cargo run --release --bin dlo -- perturbed-model
//! ```

use anyhow::Context;
use rapier_dlo::Scene;
use rapier_dlo_experiments::terminal;
use rapier_dlo_experiments::{model_cache, tasks};
use std::path::PathBuf;

/// Task 1 with deliberately wrong offline models.
#[derive(clap::Args)]
pub struct Args {
    /// The task scene (RON); a fixed-target task.
    #[arg(long, default_value = "scenes/task1_fixed_target.ron")]
    scene: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = Scene::load(&args.scene)?;
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let model = model_cache::ensure_model(&scene, &options)
        .with_context(|| format!("the model of {}", args.scene.display()))?;
    println!(
        "{:>6} {:>22} {:>16} {:>16} {:>18}",
        "scale", "controller", "time to goal s", "final error mm", "rms ||e_w|| mm/s"
    );
    let mut failures = Vec::new();
    for scale in [0.4f32, 1.0, 2.5] {
        let mut perturbed = model.clone();
        perturbed.w.iter_mut().for_each(|w| *w *= scale);
        for run in tasks::run_both(&scene, &perturbed, &options)? {
            let s = &run.summary;
            println!(
                "{scale:>6} {:>22} {:>16} {:>16.2} {:>18.2}",
                if s.online_update {
                    "online update"
                } else {
                    "offline model only"
                },
                s.time_to_goal_s
                    .map_or("never".into(), |t| format!("{t:.1}")),
                s.final_error_m * 1e3,
                s.rms_model_error_m_s * 1e3
            );
            failures.push(s.blow_up.clone());
        }
    }
    Ok(terminal::ensure_no_failed_runs(
        failures.iter().map(Option::as_deref),
    )?)
}
