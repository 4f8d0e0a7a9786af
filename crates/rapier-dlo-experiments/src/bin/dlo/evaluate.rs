//! Evaluates a model on a data set of any features and grippers: relative RMS errors of predicted feature and gripper
//! velocities, next to a constant Jacobian fitted on the training data (`--train`) and scored
//! on the same held-out set: the baseline a learned model has to beat.
//!
//! ```text
//! cargo run --release --bin dlo -- evaluate models/m5.ron data/test1.csv --target 5 \
//!     --train data/train5.csv
//! ```
//! Without `--train` the constant Jacobian is fitted on the evaluated set itself, an in-sample
//! bound rather than a baseline, and labelled so.
//! Data from another rope or feature layout than the model's are refused unless
//! `--allow-mismatch` (a generalisation study), which is then printed with the results.

use rapier_dlo::Feature;
use rapier_dlo::learn::eval::{ConstantJacobian, evaluate};
use rapier_dlo::learn::{Dataset, Rbfn};
use std::path::PathBuf;

/// Evaluate an RBFN model on held-out data.
#[derive(clap::Args)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// The data set CSV.
    data: PathBuf,
    /// Target feature, 1-based as in the paper.
    #[arg(long, default_value_t = 5)]
    target: usize,
    /// Evaluate even when the data come from another rope or feature layout than the model's.
    #[arg(long)]
    allow_mismatch: bool,
    /// Training data sets (CSV) to fit the constant-Jacobian baseline on.
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = Rbfn::load(&args.model)?;
    let data = Dataset::load(&args.data)?;
    model.check_layout(&data.meta.layout(), &format!("{}", args.data.display()))?;
    if let Some(provenance) = data.meta.provenance() {
        match model.check_provenance(provenance, &args.data.display().to_string()) {
            Ok(()) => {}
            Err(e) if args.allow_mismatch => println!("note: {e} (allowed)"),
            Err(e) => return Err(e.into()),
        }
    }
    anyhow::ensure!(
        (1..=data.meta.m).contains(&args.target),
        "--target must be in 1..={}",
        data.meta.m
    );
    let target = Feature::new(args.target).expect("checked above");
    let (metrics, _) = evaluate(&model, &data, target)?;
    println!("model: {}", serde_json::to_string(&metrics)?);
    if args.train.is_empty() {
        let (in_sample, _) = evaluate(&ConstantJacobian::fit(&[&data]), &data, target)?;
        println!(
            "constant Jacobian fitted on this same set (in-sample, a bound and not a baseline; \
             give --train for one): {}",
            serde_json::to_string(&in_sample)?
        );
    } else {
        let train = args
            .train
            .iter()
            .map(|path| {
                let set = Dataset::load(path)?;
                Dataset::check_compatible(&[&set, &data]).map_err(|e| {
                    anyhow::anyhow!("{} and {}: {e}", path.display(), args.data.display())
                })?;
                Ok(set)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let sets: Vec<&Dataset> = train.iter().collect();
        let (baseline, _) = evaluate(&ConstantJacobian::fit(&sets), &data, target)?;
        println!(
            "constant Jacobian fitted on the training data: {}",
            serde_json::to_string(&baseline)?
        );
    }
    Ok(())
}
