//! Trains on many ropes and tests on ropes none of them was: networks on world-frame feature
//! positions (the paper's input) and on relative unit vectors, with and without a physics prior,
//! beside the constant and diminishing-rigidity Jacobians fitted on the same data. Scored by the
//! relative RMS error of their predicted feature velocities on held-out ropes inside, just
//! beyond and far outside the training range, over several seeds with 95% intervals.
//!
//! ```text
//! cargo run --release --bin dlo -- generalisation --out out/generalisation
//! cargo run --release --bin dlo -- generalisation --scene scenes/dual_arm_shape.ron --short 0.2 --out out/generalisation_dual_arm
//! ```
//! Writes `DIR/metrics.json` and `DIR/tables.md` and prints the tables the docs show.
//! `--quick` runs a small version (fewer ropes, less data, smaller networks, two seeds).

use rapier_dlo::Feature;
use rapier_dlo::Scene;
use rapier_dlo::common::fs::write_atomically;
use rapier_dlo_experiments::generalisation::{self, GeneralisationSpec};
use rapier_dlo_experiments::terminal;
use std::path::PathBuf;

/// Train across ropes, test on unseen ones.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// The scene whose rope, grippers, collection and training settings the variants start
    /// from.
    #[arg(long, default_value = "scenes/free_motion.ron")]
    scene: PathBuf,
    /// A small, fast version.
    #[arg(long)]
    quick: bool,
    /// Independent collection and training seeds (default: 5, or 2 with `--quick`).
    #[arg(long)]
    seeds: Option<usize>,
    /// The short far test rope, m (default 0.15; the short validation rope is then midway to
    /// the shortest training rope).
    #[arg(long)]
    short: Option<f32>,
    /// Also train every candidate on a constant prior with these neuron width factors
    /// (`training.width_scale`; comma-separated), to choose the widths on the validation ropes.
    #[arg(long, value_delimiter = ',')]
    widths: Vec<f32>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let base = Scene::load(&args.scene)?;
    let mut spec = if args.quick {
        GeneralisationSpec::quick()
    } else {
        GeneralisationSpec::default()
    };
    if let Some(seeds) = args.seeds {
        spec.seeds = seeds;
    }
    if !args.widths.is_empty() {
        let priors: Vec<_> = spec
            .candidates
            .iter()
            .filter(|c| c.prior == rapier_dlo::scene::PriorKind::Constant)
            .copied()
            .collect();
        for c in priors {
            for w in &args.widths {
                spec.candidates
                    .push(rapier_dlo_experiments::generalisation::Candidate {
                        width_scale: Some(*w),
                        ..c
                    });
            }
        }
    }
    if let Some(length) = args.short {
        spec = spec.with_short_far_rope(length);
    }
    let options = reporter.options();
    let report = generalisation::run(&base, &spec, Feature::new(5).expect("5 > 0"), &options)?;
    std::fs::create_dir_all(&args.out)?;
    let path = args.out.join("metrics.json");
    write_atomically(&path, serde_json::to_string_pretty(&report)?.as_bytes())?;
    let tables = report.markdown();
    write_atomically(&args.out.join("tables.md"), tables.as_bytes())?;
    println!("{tables}");
    println!("wrote {} and tables.md", path.display());
    Ok(())
}
