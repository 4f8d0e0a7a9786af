//! The controlled gripper and the limits on its command.

use super::{Aabb, Positive};
use serde::{Deserialize, Serialize};

/// Which axes of the gripper command are forced to zero.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields, default)]
pub struct LockedAxes {
    /// Lock x.
    pub x: bool,
    /// Lock y.
    pub y: bool,
    /// Lock z (e.g. a DLO lying on a table).
    pub z: bool,
}

/// The kinematic gripper holding the free end; its linear velocity is the control input.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GripperSpec {
    /// Largest command speed in m/s; commands are scaled down to it.
    pub speed_limit: Option<Positive>,
    /// Workspace the gripper may not leave; commands are clipped at its walls.
    pub workspace: Option<Aabb>,
    /// Command axes forced to zero.
    pub locked_axes: LockedAxes,
}

impl Default for GripperSpec {
    fn default() -> Self {
        GripperSpec {
            speed_limit: Some(Positive::lit(0.1)),
            workspace: None,
            locked_axes: LockedAxes::default(),
        }
    }
}
