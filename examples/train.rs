//! Trains the RBFN on one or more data sets with a scene's `training` settings.
//!
//! ```text
//! cargo run --release --example train -- scenes/free_motion.ron data/train5.csv --out models/m5.ron
//! ```
//! Data sets of another rope or feature layout than the scene's are refused (`--allow-mismatch`
//! trains anyway, with a warning), and so is a mix of ropes (`--mix-ropes` trains one model on
//! all of them; the model records every source).

use clap::Parser;
mod support;

use rapier_dlo::Scene;
use rapier_dlo::learn::{Dataset, train};
use rapier_dlo::scene::{Count, Provenance};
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
    /// Also write the model as JSON to this file (for Python and other tools).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Train on data sets from different ropes or feature layouts together.
    #[arg(long)]
    mix_ropes: bool,
    /// Train even when the data come from another rope or feature layout than the scene's.
    #[arg(long)]
    allow_mismatch: bool,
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
    scene.training.mix_ropes |= args.mix_ropes;
    let expected = Provenance::of(&scene);
    for (set, path) in sets.iter().zip(&args.data) {
        let Some(difference) = set
            .meta
            .provenance
            .as_ref()
            .and_then(|p| p.difference(&expected))
        else {
            continue;
        };
        let message = format!(
            "{} differs from the scene {} in {difference}",
            path.display(),
            args.scene.display()
        );
        anyhow::ensure!(
            args.allow_mismatch,
            "{message}; pass --allow-mismatch to train anyway"
        );
        eprintln!("warning: {message} (allowed)");
    }
    let refs: Vec<&Dataset> = sets.iter().collect();
    let (model, report) = train(&refs, &scene.training, &|p| reporter.report(p))?;
    model.check_dimensions(scene.features.count.get(), 3, 3, "the scene")?;
    model.save(&args.out)?;
    if let Some(json) = &args.json {
        model.save_json(json)?;
    }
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
