//! Open-loop gripper scripts.

use super::{Positive, Vec3};
use serde::{Deserialize, Serialize};

/// An open-loop gripper script.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub enum Motion {
    /// Gripper positions at given times (s, m), reached by straight segments. The first
    /// waypoint's time must be >= 0; before it the gripper stays where it is.
    Waypoints(Vec<(f32, Vec3)>),
    /// Constant velocities (m/s) held for given durations (s), one after another.
    Velocities(Vec<(Positive, Vec3)>),
}
