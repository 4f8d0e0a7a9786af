//! Trains the RBFN on one or more data sets with a scene's `training` settings.
//!
//! ```text
//! cargo run --release --example train -- scenes/free_motion.ron data/train5.csv --out models/m5.ron
//! ```

use clap::Parser;
mod support;

use rapier_dlo::Scene;
use rapier_dlo::learn::{Dataset, train};
use rapier_dlo::scene::Count;
use std::path::PathBuf;

/// Train the RBFN Jacobian model.
#[derive(Parser)]
struct Args {
    /// The scene file (RON) whose `training` section sets neurons, epochs, batch, rate, beta.
    scene: PathBuf,
    /// Data set CSV files (each with its `.meta.ron` sidecar).
    #[arg(required = true)]
    data: Vec<PathBuf>,
    /// Epochs (default: the scene's `training.epochs`).
    #[arg(long)]
    epochs: Option<usize>,
    /// Output model file.
    #[arg(long)]
    out: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let reporter = support::Reporter::new();
    let mut scene = Scene::load(&args.scene)?;
    if let Some(e) = args.epochs {
        scene.training.epochs = Count::new(e.max(1))?;
    }
    let sets = args
        .data
        .iter()
        .map(|p| Dataset::load(p))
        .collect::<Result<Vec<_>, _>>()?;
    let refs: Vec<&Dataset> = sets.iter().collect();
    let (model, report) = train(&refs, &scene.training, &|p| reporter.report(p))?;
    model.check_dimensions(scene.features.count.get(), 3, 3, "the scene")?;
    model.save(&args.out)?;
    println!(
        "trained on {} samples: k-means {:.1} s, {} epochs {:.1} s, final loss {:.5}; wrote {}",
        report.samples,
        report.kmeans_seconds,
        report.epoch_loss.len(),
        report.train_seconds,
        report.epoch_loss.last().copied().unwrap_or(f64::NAN),
        args.out.display()
    );
    Ok(())
}
