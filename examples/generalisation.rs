//! Trains on many ropes and tests on ropes none of them was: one model on world-frame feature
//! positions (the paper's input), one on relative unit vectors, and a constant Jacobian fitted
//! on the same data, scored by the relative RMS error of their predicted feature velocities on
//! a held-out rope length and a held-out stiffness (both inside the training range), and on a
//! length beyond it.
//!
//! ```text
//! cargo run --release --example generalisation -- --out out/generalisation
//! ```
//! Writes `DIR/metrics.json` and prints the table the README shows. `--quick` runs a small
//! version (fewer ropes, less data, smaller networks) in well under a minute.

use clap::Parser;
use rapier_dlo::Feature;
use rapier_dlo::Scene;
use rapier_dlo::common::fs::write_atomically;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::generalisation::{GeneralisationSpec, HeldOutScores, run};
use std::path::PathBuf;

mod support;

/// Train across ropes, test on unseen ones.
#[derive(Parser)]
struct Args {
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// The scene whose rope, collection and training settings the variants start from.
    #[arg(long, default_value = "scenes/free_motion.ron")]
    scene: PathBuf,
    /// A small, fast version.
    #[arg(long)]
    quick: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let reporter = support::Reporter::new();
    let base = Scene::load(&args.scene)?;
    let spec = if args.quick {
        GeneralisationSpec::quick()
    } else {
        GeneralisationSpec::default()
    };
    let options = RunOptions {
        progress: &|p| reporter.report(p),
        ..RunOptions::default()
    };
    let report = run(&base, &spec, Feature::new(5).expect("5 > 0"), &options)?;
    std::fs::create_dir_all(&args.out)?;
    let path = args.out.join("metrics.json");
    write_atomically(&path, serde_json::to_string_pretty(&report)?.as_bytes())?;
    println!(
        "{} training ropes, {} samples; relative RMS error of predicted feature velocities:",
        report.training_ropes.len(),
        report.training_samples
    );
    println!("| held out | world positions | relative | constant Jacobian |");
    println!("|---|---|---|---|");
    let row = |what: &str, s: &HeldOutScores| {
        println!(
            "| {what} ({} m, stiffness x{}) | {:.0}% | {:.0}% | {:.0}% |",
            s.length_m,
            s.stiffness_factor,
            100.0 * s.world_positions,
            100.0 * s.relative,
            100.0 * s.constant_jacobian
        )
    };
    row("length", &report.held_out_length);
    row("stiffness", &report.held_out_stiffness);
    row("length beyond the range", &report.extrapolated_length);
    println!("wrote {}", path.display());
    Ok(())
}
