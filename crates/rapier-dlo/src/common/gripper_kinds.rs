//! Sums over grippers in command order: one place for the arithmetic that layouts, models,
//! data sets and scenes share, on plain slices so that none of them allocates for it.

use super::gripper::GripperKind;

/// Command components of all of `grippers`.
pub fn command_dim(grippers: &[GripperKind]) -> usize {
    grippers.iter().map(|g| g.command_dim()).sum()
}

/// Pose components of all of `grippers`.
pub fn pose_dim(grippers: &[GripperKind]) -> usize {
    grippers.iter().map(|g| g.pose_dim()).sum()
}

/// How many of `grippers` rotate.
pub fn rotating(grippers: &[GripperKind]) -> usize {
    grippers
        .iter()
        .filter(|g| **g == GripperKind::SixDof)
        .count()
}

/// Whether command component `c` of `grippers` is an angular velocity (rad/s).
pub fn is_angular(grippers: &[GripperKind], c: usize) -> bool {
    let mut start = 0;
    for g in grippers {
        let end = start + g.command_dim();
        if c < end {
            return c - start >= 3;
        }
        start = end;
    }
    false
}

/// Whether `grippers` are the paper's: one translating gripper.
pub fn is_papers(grippers: &[GripperKind]) -> bool {
    grippers == [GripperKind::Translating]
}
