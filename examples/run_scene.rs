//! Runs a scene headless and writes its outputs.
//!
//! ```text
//! cargo run --release --example run_scene -- scenes/free_motion.ron --out out/free_motion
//! ```
//! writes `trajectory.csv` (time, gripper position, every feature position) and `summary.json`.

use anyhow::Context;
use clap::Parser;
use rapier_dlo::Scene;
use std::path::PathBuf;

/// Run a rapier-dlo scene headless.
#[derive(Parser)]
struct Args {
    /// The scene file (RON).
    scene: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let scene = Scene::load(&args.scene)?;
    let summary = rapier_dlo::runner::run_to_dir(&scene, &args.out)
        .with_context(|| format!("running {}", args.scene.display()))?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    println!(
        "wrote {}/trajectory.csv and summary.json",
        args.out.display()
    );
    if summary.nan_detected {
        anyhow::bail!(
            "the simulation blew up (NaN); see {}/summary.json",
            args.out.display()
        );
    }
    Ok(())
}
