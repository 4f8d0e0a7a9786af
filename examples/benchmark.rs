//! The unknown-DLO benchmark: the paper's adaptive controller against the classic Jacobian
//! estimators, on ropes its offline model was not trained on.
//!
//! ```text
//! cargo run --release --example benchmark -- --out out/benchmark           # full (~7 min)
//! cargo run --release --example benchmark -- --out out/quick --quick       # ~35 s
//! cargo run --release --example benchmark -- --out out/s1 --shard 1/4      # one slice
//! cargo run --release --example benchmark -- merge out/s1 out/s2 out/s3 out/s4 --out out/all
//! ```
//! Writes `runs.csv` (every run), `summary.json` (per controller and variant), and
//! `success_rate.png`, `time_to_goal.png`. Slices of a sharded run merge into the same files
//! as one unsharded run; with a batch scheduler's job array, pass `--shard $K/$N`.

mod support;

use anyhow::Context;
use clap::{Parser, Subcommand};
use rapier_dlo::Scene;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::benchmark::{
    BenchmarkSpec, Shard, merge, run_benchmark, summarise, write_outputs,
};
use std::path::PathBuf;

/// Run the unknown-DLO benchmark.
#[derive(Parser)]
#[command(args_conflicts_with_subcommands = true)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Output directory.
    #[arg(long, default_value = "out/benchmark")]
    out: PathBuf,
    /// 3 variants x 8 targets x every controller, in well under a minute.
    #[arg(long)]
    quick: bool,
    /// Run only slice K of N of the run list (e.g. 2/8).
    #[arg(long)]
    shard: Option<String>,
    /// Only these controllers (comma-separated names; default: all).
    #[arg(long, value_delimiter = ',')]
    controllers: Vec<String>,
    /// Only these variants (comma-separated names; default: all of the chosen size).
    #[arg(long, value_delimiter = ',')]
    variants: Vec<String>,
    /// Control periods between the oracle's finite-difference Jacobians (1: every period).
    #[arg(long)]
    oracle_refresh: Option<usize>,
    /// The base scene: the nominal rope the model is trained on.
    #[arg(long, default_value = "scenes/task1_fixed_target.ron")]
    scene: PathBuf,
}

#[derive(Subcommand)]
enum Command {
    /// Combine the `runs.csv` of shard directories into one set of outputs.
    Merge {
        /// The shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    if let Some(Command::Merge { dirs, out }) = &args.command {
        let records = merge(dirs)?;
        let files = write_outputs(out, &records)?;
        println!("merged {} runs from {} shards:", records.len(), dirs.len());
        for f in files {
            println!("  {}", f.display());
        }
        return support::ensure_no_failed_runs(records.iter().map(|r| r.blow_up.as_deref()));
    }
    let reporter = support::Reporter::new();
    let options = RunOptions {
        progress: &|p| reporter.report(p),
        ..RunOptions::default()
    };
    let scene = Scene::load(&args.scene)?;
    let spec = if args.quick {
        BenchmarkSpec::quick(scene)
    } else {
        BenchmarkSpec::full(scene)
    }
    .select(&args.controllers, &args.variants)?;
    let spec = BenchmarkSpec {
        oracle_refresh: args.oracle_refresh.unwrap_or(spec.oracle_refresh).max(1),
        ..spec
    };
    let shard = args
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::ALL);
    let clock = std::time::Instant::now();
    eprintln!(
        "benchmark: {} controllers x {} variants x {} targets (shard {}/{})",
        spec.controllers.len(),
        spec.variants.len(),
        spec.targets,
        shard.index,
        shard.count
    );
    let records = run_benchmark(&spec, shard, &options).context("running the benchmark")?;
    let files = write_outputs(&args.out, &records)?;
    let summary = summarise(&records);
    println!(
        "{:<26} {:<26} {:>5} {:>8} {:>9} {:>9} {:>10} {:>9}",
        "variant", "controller", "runs", "success", "median s", "p90 s", "final mm", "step us"
    );
    for c in summary.cells.iter().filter(|c| c.task != "path") {
        let t = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
        println!(
            "{:<26} {:<26} {:>5} {:>7.0}% {:>9} {:>9} {:>10.2} {:>9.1}",
            c.variant,
            c.controller,
            c.runs,
            100.0 * c.success_rate,
            t(c.median_time_s),
            t(c.p90_time_s),
            1e3 * c.median_final_error_m,
            c.step_us
        );
    }
    println!(
        "{} runs in {:.0} s; wrote:",
        records.len(),
        clock.elapsed().as_secs_f64()
    );
    for f in files {
        println!("  {}", f.display());
    }
    support::ensure_no_failed_runs(records.iter().map(|r| r.blow_up.as_deref()))
}
