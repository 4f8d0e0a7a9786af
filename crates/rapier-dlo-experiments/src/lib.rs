//! # rapier-dlo-experiments
//!
//! The experiment harness of [rapier-dlo](rapier_dlo): the paper's studies and tasks, the
//! unknown-rope benchmark, scripted runs, their logs, reports, plots, perspective pictures and
//! animations. It is built from the library's public API only (cargo enforces that: the library
//! is another crate), and nothing in the library imports it; an app that embeds the rope does
//! not compile it.
//!
//! - [`beam`]: the clamped rod against beam theory (static drop, first frequency, damping).
//! - [`benchmark`]: the paper's controller against the classic Jacobian estimators on ropes
//!   the model has not seen (the library's runs and tables, with this crate's heat maps).
//! - [`generalisation`]: training across ropes, scored on held-out ropes near and far from
//!   them, against the constant and diminishing-rigidity Jacobians, over several seeds.
//! - [`task_log`]: the CSV log of a task run.
//! - [`scripted`]: scripted (open-loop) runs with a trajectory CSV and a summary.
//! - [`report`], [`plot`], [`render3d`]: task summaries, error and path plots, snapshots,
//!   perspective 3D pictures and animations.
//! - [`terminal`] (feature `cli`): progress and failures on the terminal, for the `dlo`
//!   binary and the examples.
//!
//! Task runs, the model cache, the benchmark's runs and the bootstrap intervals are the
//! library's `experiments` layer ([`tasks`], [`model_cache`], [`intervals`], re-exported here
//! under their old paths), so the Python package runs them without this crate.
//!
//! Every run takes [`RunOptions`] (the library's): the app's own objects to add to each world
//! it builds, and where progress goes. Data collection is the library's
//! ([`rapier_dlo::collect`]).
#![warn(missing_docs)]

pub mod beam;
pub mod benchmark;
pub mod generalisation;
pub mod plot;
pub mod render3d;
pub mod report;
pub mod scripted;
pub mod task_log;
#[cfg(feature = "cli")]
pub mod terminal;
#[cfg(test)]
mod test_scenes;

pub use rapier_dlo::experiments::{intervals, model_cache, tasks};
pub use rapier_dlo::sim::RunOptions;

/// The repository's root, as this crate was built: the scene files, models and docs are there,
/// and the command line and the examples are run from it. Cargo runs tests and benches in
/// this crate's own directory, so they find the shipped files here.
pub const REPOSITORY_ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Makes [`REPOSITORY_ROOT`] the working directory, so that a bench's relative paths (scenes,
/// `--out`, `--json`) are the repository's, as the docs give them: cargo starts a bench in this
/// crate's directory.
///
/// # Errors
/// The I/O error of `std::env::set_current_dir`.
pub fn run_from_repository_root() -> std::io::Result<()> {
    std::env::set_current_dir(REPOSITORY_ROOT)
}

/// The code revision this harness was built from: the git commit, with `-modified` when
/// tracked files differed from it; `RAPIER_DLO_REVISION` at build time overrides it, and a
/// build outside git without it says `unknown`. Outputs record it so a result can be traced.
pub const REVISION: &str = env!("RAPIER_DLO_REVISION");

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
