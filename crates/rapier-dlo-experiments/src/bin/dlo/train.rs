//! Trains the RBFN on one or more data sets, of any features and grippers (the dimensions come
//! from their sidecars), with the default training settings or a scene's `training` section.
//!
//! ```text
//! cargo run --release --bin dlo -- train data/train5.csv --out models/m5.ron
//! cargo run --release --bin dlo -- train data/train5.csv --out models/m5.ron \
//!     --scene scenes/free_motion.ron --input relative --prior constant
//! ```
//! `--prior constant` (or `diminishing-rigidity`) makes the network learn the residual of a
//! Jacobian fitted on the same data, so that far from the data it predicts the prior's instead
//! of zero (docs/grippers_and_data.md, the generalisation study).
//! With `--scene`, data sets of another rope or feature layout than the scene's are refused
//! (`--allow-mismatch` trains anyway, with a warning). A mix of ropes is refused too
//! (`--mix-ropes` trains one model on all of them; the model records every source).

use clap::ValueEnum;
use rapier_dlo::Scene;
use rapier_dlo::learn::{Dataset, InputRepresentation, train};
use rapier_dlo::scene::{Count, PriorKind, Provenance, TrainSpec};
use rapier_dlo_experiments::terminal;
use std::path::PathBuf;

/// The network's input (see `TrainSpec::input`).
#[derive(Clone, Copy, ValueEnum)]
enum Input {
    /// The world-frame feature positions (the paper's).
    World,
    /// Unit vectors between consecutive features and from the first to the last.
    Relative,
}

/// The physics prior the network learns the residual of (see `TrainSpec::prior`).
#[derive(Clone, Copy, ValueEnum)]
enum Prior {
    /// None: the network alone (the paper's).
    None,
    /// The constant Jacobian fitted on the data.
    Constant,
    /// Berenson's diminishing rigidity, its rigidity fitted on the data.
    DiminishingRigidity,
}

/// Train the RBFN Jacobian model.
#[derive(clap::Args)]
pub struct Args {
    /// Data set CSV files (each with its `.meta.ron` sidecar).
    #[arg(required = true)]
    data: Vec<PathBuf>,
    /// A scene file (RON) whose `training` section sets neurons, epochs, batch, rate, beta,
    /// and whose rope the data must come from (default: the default settings, no check).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The network's input (default: the scene's `training.input`, else world positions).
    #[arg(long, value_enum)]
    input: Option<Input>,
    /// Predict angular Jacobian columns per unit rope length (rotating grippers).
    #[arg(long)]
    angular_by_length: bool,
    /// The prior the network learns the residual of (default: the scene's `training.prior`,
    /// else none).
    #[arg(long, value_enum)]
    prior: Option<Prior>,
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

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let scene = args.scene.as_ref().map(Scene::load).transpose()?;
    let mut spec = scene
        .as_ref()
        .map_or_else(TrainSpec::default, |s| s.training.clone());
    if let Some(e) = args.epochs {
        spec.epochs = Count::new(e.max(1))?;
    }
    match args.input {
        Some(Input::World) => spec.input = InputRepresentation::WorldPositions,
        Some(Input::Relative) => spec.input = InputRepresentation::Relative,
        None => {}
    }
    spec.angular_by_length |= args.angular_by_length;
    match args.prior {
        Some(Prior::None) => spec.prior = PriorKind::None,
        Some(Prior::Constant) => spec.prior = PriorKind::Constant,
        Some(Prior::DiminishingRigidity) => spec.prior = PriorKind::DiminishingRigidity,
        None => {}
    }
    spec.mix_ropes |= args.mix_ropes;
    let sets = args
        .data
        .iter()
        .map(|p| Dataset::load(p))
        .collect::<Result<Vec<_>, _>>()?;
    if let (Some(scene), Some(scene_path)) = (&scene, &args.scene) {
        let expected = Provenance::of(scene);
        for (set, path) in sets.iter().zip(&args.data) {
            let Some(difference) = set.meta.provenance().and_then(|p| p.difference(&expected))
            else {
                continue;
            };
            let message = format!(
                "{} differs from the scene {} in {difference}",
                path.display(),
                scene_path.display()
            );
            anyhow::ensure!(
                args.allow_mismatch,
                "{message}; pass --allow-mismatch to train anyway"
            );
            eprintln!("warning: {message} (allowed)");
        }
    }
    let refs: Vec<&Dataset> = sets.iter().collect();
    let (model, report) = train(&refs, &spec, &reporter)?;
    model.save(&args.out)?;
    if let Some(json) = &args.json {
        model.save_json(json)?;
    }
    println!(
        "trained a {:?} model on prior {:?} (m = {}, n = {}) on {} samples: k-means {:.1} s, {} epochs {:.1} s, final loss {:.5}; wrote {}",
        model.input,
        model.prior.kind(),
        model.m,
        model.n,
        report.samples,
        report.kmeans_seconds,
        report.epoch_loss.len(),
        report.train_seconds,
        report.epoch_loss.last().copied().unwrap_or(f64::NAN),
        args.out.display()
    );
    Ok(())
}
