//! The unknown-DLO benchmark: the paper's adaptive controller against the classic Jacobian
//! estimators, on ropes its offline model was not trained on.
//!
//! ```text
//! cargo run --release --bin dlo -- benchmark --out out/benchmark           # full, 5 model draws
//! cargo run --release --bin dlo -- benchmark --out out/quick --quick       # 2 draws, ~1 min
//! cargo run --release --bin dlo -- benchmark --out out/b1 --seeds 1        # one model per budget
//! cargo run --release --bin dlo -- benchmark --out out/s1 --shard 1/4      # one slice
//! cargo run --release --bin dlo -- benchmark merge out/s1 out/s2 out/s3 out/s4 --out out/all
//! ```
//! Writes `runs.csv` (every run), `summary.json` (per controller and variant, with 95%
//! intervals over models and targets, and the adaptive controllers against their offline
//! models run for run), and `success_rate.png`, `time_to_goal.png`. Both files record the
//! code revision and the settings. Slices of a sharded run merge into the same files as one
//! unsharded run; with a batch scheduler's job array, pass `--shard $K/$N`. `merge` refuses
//! slices of another revision or other settings.
//!
//! A run the invariant monitor stops (a weld pulled open, a blow-up) is a result here: it is
//! recorded in `runs.csv` and counted in each cell's `blow_ups`, and the last line says how
//! many there were. The benchmark exits non-zero for them only with `--strict`; it always does
//! when it could not run (a model that failed to train, a bad scene, a refused shard).

use anyhow::Context;
use clap::Subcommand;
use rapier_dlo::Scene;
use rapier_dlo_experiments::benchmark::{
    BenchmarkSpec, RunRecord, Shard, merge, run_benchmark, summarise, write_outputs,
};
use rapier_dlo_experiments::terminal;
use std::path::PathBuf;

/// Run the unknown-DLO benchmark.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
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
    /// Models per data budget, from independent collection and training seeds (default: 5,
    /// quick 2).
    #[arg(long)]
    seeds: Option<usize>,
    /// The base scene: the nominal rope the model is trained on.
    #[arg(long, default_value = "scenes/task1_fixed_target.ron")]
    scene: PathBuf,
    /// Exit non-zero when any run was stopped by a broken invariant.
    #[arg(long)]
    strict: bool,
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
        /// Exit non-zero when any run was stopped by a broken invariant.
        #[arg(long)]
        strict: bool,
    },
}

/// Says how many runs the invariant monitor stopped; with `strict`, fails if any was.
fn report_stopped(records: &[RunRecord], strict: bool) -> anyhow::Result<()> {
    let stopped = records.iter().filter(|r| r.blow_up.is_some()).count();
    println!(
        "{stopped} of {} runs stopped by a broken invariant (recorded in runs.csv and the cells' \
         `blow_ups`)",
        records.len()
    );
    if strict {
        terminal::ensure_no_failed_runs(records.iter().map(|r| r.blow_up.as_deref()))?;
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(Command::Merge { dirs, out, strict }) = &args.command {
        let runs = merge(dirs)?;
        let files = write_outputs(out, &runs)?;
        println!(
            "merged {} runs from {} shards:",
            runs.records.len(),
            dirs.len()
        );
        for f in files {
            println!("  {}", f.display());
        }
        return report_stopped(&runs.records, *strict);
    }
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let scene = Scene::load(&args.scene)?;
    let spec = if args.quick {
        BenchmarkSpec::quick(scene)
    } else {
        BenchmarkSpec::full(scene)
    }
    .select(&args.controllers, &args.variants)?;
    let spec = BenchmarkSpec {
        oracle_refresh: args.oracle_refresh.unwrap_or(spec.oracle_refresh).max(1),
        seeds: args.seeds.unwrap_or(spec.seeds),
        revision: rapier_dlo_experiments::REVISION.into(),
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
        "benchmark: {} controllers x {} variants x {} targets x {} model draws (shard {}/{})",
        spec.controllers.len(),
        spec.variants.len(),
        spec.targets,
        spec.seeds,
        shard.index,
        shard.count
    );
    let runs = run_benchmark(&spec, shard, &options).context("running the benchmark")?;
    let files = write_outputs(&args.out, &runs)?;
    let summary = summarise(&runs.records);
    let pct = |v: f64| format!("{:.0}", 100.0 * v);
    let secs = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
    println!(
        "{:<26} {:<24} {:>5} {:>13} {:>16} {:>9} {:>8}",
        "variant", "controller", "runs", "success %", "median s", "final mm", "step us"
    );
    for c in summary.cells.iter().filter(|c| c.task != "path") {
        let [lo, hi] = c.success_rate_interval;
        let [tlo, thi] = c.median_time_interval_s;
        println!(
            "{:<26} {:<24} {:>5} {:>3} [{:>3},{:>3}] {:>4} [{:>4},{:>4}] {:>9.2} {:>8.1}",
            c.variant,
            c.controller,
            c.runs,
            pct(c.success_rate),
            pct(lo),
            pct(hi),
            secs(c.median_time_s),
            secs(tlo),
            secs(thi),
            1e3 * c.median_final_error_m,
            c.step_us
        );
    }
    println!("\nadaptive - offline, paired (same model, same goal):");
    for c in &summary.comparisons {
        let [lo, hi] = c.success_difference_interval;
        println!(
            "{:<26} {:<12} {:<24} success {:>+4.0} points [{:>+4.0},{:>+4.0}], McNemar p = {:.3}",
            c.variant,
            c.task,
            c.adaptive,
            100.0 * c.success_difference,
            100.0 * lo,
            100.0 * hi,
            c.mcnemar_p
        );
    }
    println!(
        "{} runs in {:.0} s (revision {}); wrote:",
        runs.records.len(),
        clock.elapsed().as_secs_f64(),
        runs.info.revision
    );
    for f in files {
        println!("  {}", f.display());
    }
    report_stopped(&runs.records, args.strict)
}
