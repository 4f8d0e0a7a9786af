//! The top layer: experiments built from the layers below. Nothing in the library imports it.
//!
//! - [`benchmark`]: the paper's controller against the classic Jacobian estimators on ropes
//!   the model has not seen.
//! - [`collect`]: open-loop data collection in simulation.
//! - [`generalisation`]: training across ropes, scored on a held-out length and stiffness.
//! - [`model_cache`]: a task's model, loaded or made and cached on first use.
//! - [`tasks`]: the paper's three tasks, run with any controller.
//! - [`task_log`]: the CSV log of a task run.
//! - [`scripted`]: scripted (open-loop) runs with a trajectory CSV and a summary.
//! - [`report`], [`plot`], [`render3d`]: task summaries, error and path plots, snapshots,
//!   perspective 3D pictures and animations.
//!
//! Every run takes [`RunOptions`]: the app's own objects to add to each world it builds, and
//! where progress goes.

pub mod benchmark;
pub mod collect;
pub mod generalisation;
pub mod model_cache;
pub mod plot;
pub mod render3d;
pub mod report;
pub mod scripted;
pub mod task_log;
pub mod tasks;

use crate::common::progress::{NO_PROGRESS, ProgressFn};
use crate::sim::{NO_SETUP, WorldSetup};

/// What an app adds to a run: its own bodies and colliders in every world the run builds, and
/// where progress reports go.
///
/// ```
/// use rapier3d::prelude::*;
/// use rapier_dlo::experiments::RunOptions;
/// use rapier_dlo::sim::RapierSets;
/// let table = |sets: &mut RapierSets<'_>| {
///     sets.colliders.insert(ColliderBuilder::cuboid(0.5, 0.5, 0.01).translation(Vector::new(0.3, 0.0, 0.05)));
/// };
/// let options = RunOptions { setup: &table, ..RunOptions::default() };
/// # let _ = options;
/// ```
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Adds the app's objects to each world, after the scene's own and before settling.
    pub setup: &'a dyn WorldSetup,
    /// Receives progress reports.
    pub progress: ProgressFn<'a>,
}

impl Default for RunOptions<'static> {
    fn default() -> Self {
        RunOptions {
            setup: NO_SETUP,
            progress: NO_PROGRESS,
        }
    }
}
