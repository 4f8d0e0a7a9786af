//! The controlled grippers and the limits on their commands.

use super::{Aabb, Positive};
pub use crate::common::GripperKind;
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
    /// Lock the rotation about world x (a `SixDof` gripper).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub rx: bool,
    /// Lock the rotation about world y (a `SixDof` gripper).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub ry: bool,
    /// Lock the rotation about world z (a `SixDof` gripper).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub rz: bool,
}

impl LockedAxes {
    /// The locked flags of a gripper of `kind`'s command components, in command order.
    pub fn components(&self, kind: GripperKind) -> Vec<bool> {
        let mut locked = vec![self.x, self.y, self.z];
        if kind == GripperKind::SixDof {
            locked.extend([self.rx, self.ry, self.rz]);
        }
        locked
    }
}

/// A kinematic gripper holding one end; its velocity is the control input: linear (the
/// paper's `Translating` gripper) or linear and angular (`SixDof`, world frame).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GripperSpec {
    /// What the gripper commands.
    #[serde(skip_serializing_if = "is_translating")]
    pub kind: GripperKind,
    /// Largest command speed in m/s; commands are scaled down to it.
    pub speed_limit: Option<Positive>,
    /// Largest angular speed in rad/s of a `SixDof` gripper; angular commands are scaled down
    /// to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angular_speed_limit: Option<Positive>,
    /// Workspace the gripper may not leave; commands are clipped at its walls.
    pub workspace: Option<Aabb>,
    /// Command axes forced to zero.
    pub locked_axes: LockedAxes,
}

fn is_translating(kind: &GripperKind) -> bool {
    *kind == GripperKind::Translating
}

impl Default for GripperSpec {
    fn default() -> Self {
        GripperSpec {
            kind: GripperKind::Translating,
            speed_limit: Some(Positive::lit(0.1)),
            angular_speed_limit: None,
            workspace: None,
            locked_axes: LockedAxes::default(),
        }
    }
}
