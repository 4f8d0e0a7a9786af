//! Errors of the simulation layer.

use super::DloError;
use crate::common::{ControlRateError, Feature};
use crate::scene::SceneError;

/// An error while building or stepping the simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The DLO's state went NaN or infinite (Rapier then disables the body and rolls its pose
    /// back, so this is detected from the body's state, not only from positions).
    #[error("simulation produced a non-finite {what} {}", when(*.step, *.time))]
    NonFinite {
        /// What went non-finite.
        what: &'static str,
        /// Physics step count at detection (negative while settling, before time 0).
        step: i64,
        /// Simulated time at detection, s (negative while settling).
        time: f64,
    },
    /// A physical invariant was broken (see [`super::InvariantMonitor`]): the physics went wrong
    /// even though every number is finite.
    #[error(
        "broken physics: {invariant} {value:.4} exceeds its tolerance {tolerance} (scene field \
         `invariants.{invariant}`) {}",
        when(*.step, *.time)
    )]
    Invariant {
        /// The scene field of the tolerance, e.g. `weld_gap`.
        invariant: &'static str,
        /// The value measured (m, degrees or m/s as the field says).
        value: f32,
        /// The tolerance it exceeds.
        tolerance: f32,
        /// Physics step count at detection (negative while settling, before time 0).
        step: i64,
        /// Simulated time at detection, s (negative while settling).
        time: f64,
    },
    /// Rapier or parry panicked inside a physics step (a bug of the engine on some degenerate
    /// geometry); the world that raised it must not be stepped again.
    #[error("the physics engine failed: {message} {}", when(*.step, *.time))]
    Engine {
        /// The engine's panic message.
        message: String,
        /// Physics step count at the failure (negative while settling).
        step: i64,
        /// Simulated time at the failure, s (negative while settling).
        time: f64,
    },
    /// Building or changing the DLO failed.
    #[error(transparent)]
    Dlo(#[from] DloError),
    /// One of the scene's other rods failed to build or in a step (the scene's
    /// `other_rods[rod]`).
    #[error("other_rods[{rod}]: {source}")]
    OtherRod {
        /// The rod's index in the scene's `other_rods`.
        rod: usize,
        /// What went wrong with it.
        source: Box<SimError>,
    },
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
    /// A command of the wrong length for the controlled grippers.
    #[error("a command of {got} components was given to grippers that take {expected}")]
    CommandDimension {
        /// Components given.
        got: usize,
        /// Components the grippers take.
        expected: usize,
    },
    /// A controlled gripper at an end the DLO was not built to hold.
    #[error("the DLO was built without a gripper at its {end:?} end")]
    NotHeld {
        /// The end.
        end: crate::scene::HeldEnd,
    },
    /// The scene is invalid (it was built or changed in code).
    #[error(transparent)]
    Scene(#[from] Box<SceneError>),
    /// An obstacle could not be built (its mesh file was refused).
    #[error(transparent)]
    Obstacle(#[from] super::ObstacleError),
}

impl SimError {
    /// Whether this is the simulation failing during a run (non-finite state, a broken
    /// invariant or an engine panic), as opposed to a run that could not start.
    pub fn is_physics_failure(&self) -> bool {
        match self {
            SimError::NonFinite { .. } | SimError::Invariant { .. } | SimError::Engine { .. } => {
                true
            }
            SimError::OtherRod { source, .. } => source.is_physics_failure(),
            _ => false,
        }
    }
}

/// "at physics step N (t = T s)", or where a failure while settling happened.
fn when(step: i64, time: f64) -> String {
    if step < 0 {
        format!(
            "while settling, {} physics steps ({:.3} s) before time 0",
            -step, -time
        )
    } else {
        format!("at physics step {step} (t = {time:.3} s)")
    }
}
