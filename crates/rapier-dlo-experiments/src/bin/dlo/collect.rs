//! Collects an open-loop data set from a scene's `collect` settings.
//!
//! ```text
//! cargo run --release --bin dlo -- collect scenes/free_motion.ron --minutes 5 --out data/train5.csv
//! ```
//! writes the CSV and its `.meta.ron` sidecar.

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo_experiments::terminal;
use std::path::PathBuf;

/// Collect random open-loop gripper motion data.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (RON); its `collect` section sets the workspace, period and speed.
    scene: PathBuf,
    /// Simulated minutes (default: the scene's `collect.minutes`).
    #[arg(long)]
    minutes: Option<f64>,
    /// Seed (default: the scene's `collect.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut scene = Scene::load(&args.scene)?;
    if let Some(seed) = args.seed {
        scene.collect.seed = seed;
    }
    let minutes = args.minutes.unwrap_or(scene.collect.minutes.get() as f64);
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let clock = std::time::Instant::now();
    let data = collect(&scene, minutes, &options)?;
    data.save(&args.out)?;
    println!(
        "wrote {} samples ({:.1} simulated min, {} episodes) to {} in {:.1} s",
        data.len(),
        data.seconds() / 60.0,
        data.meta.episodes,
        args.out.display(),
        clock.elapsed().as_secs_f64()
    );
    Ok(terminal::ensure_no_dropped_episodes(&data)?)
}
