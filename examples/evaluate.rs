//! Evaluates a model on a data set: relative RMS errors of predicted feature and gripper
//! velocities, next to the constant-Jacobian floor fitted on the same data.
//!
//! ```text
//! cargo run --release --example evaluate -- models/m5.ron data/test1.csv --target 5
//! ```
//! Data from another rope or feature layout than the model's are refused unless
//! `--allow-mismatch` (a generalisation study), which is then printed with the results.

use clap::Parser;
use rapier_dlo::Feature;
use rapier_dlo::learn::eval::{ConstantJacobian, evaluate};
use rapier_dlo::learn::{Dataset, Rbfn};
use std::path::PathBuf;

/// Evaluate an RBFN model on held-out data.
#[derive(Parser)]
struct Args {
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
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let model = Rbfn::load(&args.model)?;
    let data = Dataset::load(&args.data)?;
    model.check_dimensions(
        data.meta.m,
        data.meta.l,
        data.meta.n,
        &format!("{}", args.data.display()),
    )?;
    if let Some(provenance) = &data.meta.provenance {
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
    let (metrics, _) = evaluate(&model, &data, target);
    let (oracle, _) = evaluate(&ConstantJacobian::fit(&[&data]), &data, target);
    println!(
        "model:                               {}",
        serde_json::to_string(&metrics)?
    );
    println!(
        "constant Jacobian fitted on this set: {}",
        serde_json::to_string(&oracle)?
    );
    Ok(())
}
