//! Errors of the simulation layer.

use super::DloError;
use crate::common::{ControlRateError, Feature};
use crate::scene::SceneError;

/// An error while building or stepping the simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The DLO's state went NaN or infinite (Rapier then disables the body and rolls its pose
    /// back, so this is detected from the body's state, not only from positions).
    #[error("simulation produced a non-finite {what} at physics step {step} (t = {time:.3} s)")]
    NonFinite {
        /// What went non-finite.
        what: &'static str,
        /// Physics step count at detection (negative while settling, before time 0).
        step: i64,
        /// Simulated time at detection, s (negative while settling).
        time: f64,
    },
    /// Building or changing the DLO failed.
    #[error(transparent)]
    Dlo(#[from] DloError),
    /// A feature beyond the feature count.
    #[error("{feature} does not exist (there are {count} features)")]
    NoSuchFeature {
        /// The feature asked for.
        feature: Feature,
        /// The feature count m.
        count: usize,
    },
    /// The control rate is not a whole number of physics steps.
    #[error(transparent)]
    ControlRate(#[from] ControlRateError),
    /// The scene is invalid (it was built or changed in code).
    #[error(transparent)]
    Scene(#[from] Box<SceneError>),
}
