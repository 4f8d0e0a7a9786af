//! The bottom layer: small pieces every other layer may use, importing nothing of the crate.
//!
//! - [`Feature`]: the one feature numbering (1-based, as in the paper) used everywhere.
//! - [`GripperKind`]: what a gripper commands (3 or 6 velocity components); [`gripper_kinds`]:
//!   the sums over a list of them.
//! - [`Observation`]: what a controller sees at a control step, as the simulation builds it.
//! - [`rng`]: the seeded generator behind every random choice, so runs are reproducible.
//! - [`steps_per_control`]: the one rule tying the control rate to the physics step.
//! - [`progress`]: how long computations report progress (the library never prints).
//! - [`fs`]: atomic file writes, so no reader ever sees a half-written output.
//! - [`hash`]: the stable content hash behind data-file checks and provenance fingerprints.
//! - [`UpdateLaw`] and [`adaptive_defaults`]: the adaptive controller's settings a scene states,
//!   shared by the scene and control layers.

mod feature;
pub mod fs;
mod gripper;
pub mod gripper_kinds;
pub mod hash;
mod observation;
pub mod progress;
pub mod rng;
mod timing;
mod update_law;

pub use feature::Feature;
pub use gripper::GripperKind;
pub use observation::Observation;
pub use timing::{ControlRateError, steps_per_control};
pub use update_law::{UpdateLaw, adaptive_defaults};
