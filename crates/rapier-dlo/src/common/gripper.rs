//! The kinds of gripper that can hold the DLO, shared by scenes, simulation, data and models.

use serde::{Deserialize, Serialize};

/// One gripper holding the DLO, by what it commands.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
pub enum GripperKind {
    /// Linear velocity only (the paper): 3 command components (m/s), a pose of 3 (position).
    #[default]
    Translating,
    /// Linear then angular velocity in the world frame: 6 components (m/s, then rad/s), a pose
    /// of 7 (position, then the orientation quaternion `qx, qy, qz, qw`).
    SixDof,
}

impl GripperKind {
    /// Command components.
    pub const fn command_dim(self) -> usize {
        match self {
            GripperKind::Translating => 3,
            GripperKind::SixDof => 6,
        }
    }

    /// Pose components.
    pub const fn pose_dim(self) -> usize {
        match self {
            GripperKind::Translating => 3,
            GripperKind::SixDof => 7,
        }
    }
}
