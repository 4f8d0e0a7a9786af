//! `dlo`: the experiment harness's studies and tools, one subcommand each.
//!
//! ```text
//! cargo run --release --bin dlo -- collect scenes/free_motion.ron --minutes 5 --out data/train5.csv
//! cargo run --release --bin dlo -- train data/train5.csv --out models/m5.ron
//! cargo run --release --bin dlo -- benchmark --quick --out out/quick
//! cargo run --release --bin dlo -- help benchmark
//! ```
//! The scene runner, the tour, the embedding example and the viewer stay examples
//! (`cargo run --release --example run_scene -- SCENE`): running a scene file that way is
//! what a newcomer is shown first. Each subcommand's module says what it writes.

mod benchmark;
mod collect;
mod evaluate;
mod generalisation;
mod offline_study;
mod perturbed_model;
mod soak;
mod task_draws;
mod train;
mod update_law_study;

use clap::{Parser, Subcommand};

/// The studies and tools of rapier-dlo's experiment harness.
#[derive(Parser)]
#[command(name = "dlo", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Collect an open-loop data set from a scene's `collect` settings.
    Collect(collect::Args),
    /// Train the RBFN on data sets of any features and grippers.
    Train(train::Args),
    /// Evaluate a model on held-out data beside a constant Jacobian.
    Evaluate(evaluate::Args),
    /// The paper's offline study: 5- against 60-minute models on test data.
    OfflineStudy(offline_study::Args),
    /// Train across ropes and test on ropes none of them was.
    Generalisation(generalisation::Args),
    /// The unknown-rope benchmark: the adaptive controller against the classic estimators.
    Benchmark(benchmark::Args),
    /// A task scene on several model draws, with and without the online update.
    TaskDraws(task_draws::Args),
    /// Task 1 with deliberately wrong offline models.
    PerturbedModel(perturbed_model::Args),
    /// Task 1 with each update law and lambda, against the simulation's own Jacobian.
    UpdateLawStudy(update_law_study::Args),
    /// One world in random motion for a long time: the worst invariants per window.
    Soak(soak::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Collect(args) => collect::run(args),
        Command::Train(args) => train::run(args),
        Command::Evaluate(args) => evaluate::run(args),
        Command::OfflineStudy(args) => offline_study::run(args),
        Command::Generalisation(args) => generalisation::run(args),
        Command::Benchmark(args) => benchmark::run(args),
        Command::TaskDraws(args) => task_draws::run(args),
        Command::PerturbedModel(args) => perturbed_model::run(args),
        Command::UpdateLawStudy(args) => update_law_study::run(args),
        Command::Soak(args) => soak::run(args),
    }
}
