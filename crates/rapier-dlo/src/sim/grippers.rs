//! The controlled grippers of a DLO: which end each holds, what it commands, its limits.
//!
//! Owns the one map from a flat command vector (the controller's `u`, `n` values) to the
//! kinematic gripper bodies, and from their poses back to the flat pose vector the controller
//! and the data sets see. Command order: the near end's gripper first, then the far end's;
//! each gripper's linear velocity (m/s), then, for a rotating one, its angular velocity (rad/s,
//! world frame). Touches only the gripper bodies of its [`Dlo`]. What each gripper felt in a
//! step is a [`GripperLoad`].

use super::{CommandLimits, Dlo, TautState};
use crate::common::GripperKind;
use crate::scene::{HeldEnd, Scene};
use rapier3d::math::Vector;
use rapier3d::prelude::RigidBodySet;

/// One controlled gripper: the end it holds, what it commands and the limits on its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlledGripper {
    /// The end it holds.
    pub end: HeldEnd,
    /// What it commands.
    pub kind: GripperKind,
    /// The limits on its command.
    pub limits: CommandLimits,
}

impl ControlledGripper {
    /// The paper's gripper: translating, at the far end.
    pub fn paper(limits: CommandLimits) -> ControlledGripper {
        ControlledGripper {
            end: HeldEnd::Far,
            kind: GripperKind::Translating,
            limits,
        }
    }

    /// The locked flags of its command components.
    pub fn locked(&self) -> Vec<bool> {
        let mut locked = self.limits.locked.to_vec();
        if self.kind == GripperKind::SixDof {
            locked.extend(self.limits.locked_angular);
        }
        locked
    }
}

/// The controlled grippers of `scene`, in command order.
pub fn scene_grippers(scene: &Scene) -> Vec<ControlledGripper> {
    scene
        .grippers()
        .into_iter()
        .map(|(end, spec)| ControlledGripper {
            end,
            kind: spec.kind,
            limits: CommandLimits::from(spec),
        })
        .collect()
}

/// Command components of `grippers`.
pub fn command_dim(grippers: &[ControlledGripper]) -> usize {
    grippers.iter().map(|g| g.kind.command_dim()).sum()
}

/// Pose components of `grippers`.
pub fn pose_dim(grippers: &[ControlledGripper]) -> usize {
    grippers.iter().map(|g| g.kind.pose_dim()).sum()
}

/// What one gripper felt in a physics step: the wrench its weld transmitted to the rope, and
/// whether it stalled (at its force or torque limit, or with its grasp slipping).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GripperLoad {
    /// Force on the rope, N, world axes: the rope's tension where the gripper holds it.
    pub force: Vector,
    /// Torque on the rope about the gripper's origin, N m, world axes.
    pub torque: Vector,
    /// Whether the gripper stalled: its force or torque at the limit, or its grasp slipping
    /// past half the weld's tolerance (see [`crate::sim::stall`]).
    pub stalled: bool,
}

/// Limits `command` (`n` values) with each gripper's [`CommandLimits`] over a period of
/// `horizon` seconds, the taut-rope guard seeing the grippers' last `loads`; writes what
/// the grippers are to follow into `limited`.
pub(crate) fn limit(
    grippers: &[ControlledGripper],
    dlo: &Dlo,
    bodies: &RigidBodySet,
    loads: &[GripperLoad],
    command: &[f32],
    horizon: f32,
    limited: &mut Vec<f32>,
) {
    limited.clear();
    let mut at = 0;
    for (g, load) in grippers.iter().zip(loads) {
        let position = dlo
            .gripper_pose(bodies, g.end)
            .map_or(Vector::ZERO, |p| p.translation);
        let mut linear = g.limits.apply(
            position,
            Vector::new(command[at], command[at + 1], command[at + 2]),
            horizon,
        );
        if let Some(guard) = &g.limits.taut_guard {
            let held = dlo.nearest_held(g.end).map(|s| dlo.point_at(bodies, s));
            let state = TautState {
                force: load.force,
                chord: held.map_or(Vector::ZERO, |h| position - h),
                span: dlo.free_span(g.end),
            };
            linear = guard.apply(linear, &state, horizon);
        }
        limited.extend(linear.to_array());
        if g.kind == GripperKind::SixDof {
            let w = g.limits.apply_angular(Vector::new(
                command[at + 3],
                command[at + 4],
                command[at + 5],
            ));
            limited.extend(w.to_array());
        }
        at += g.kind.command_dim();
    }
}

/// Appends the grippers' poses to `out`: each position, then a rotating gripper's orientation
/// quaternion `qx, qy, qz, qw`.
pub(crate) fn poses(
    grippers: &[ControlledGripper],
    dlo: &Dlo,
    bodies: &RigidBodySet,
    out: &mut Vec<f32>,
) {
    for g in grippers {
        let pose = dlo.gripper_pose(bodies, g.end).unwrap_or_default();
        out.extend(pose.translation.to_array());
        if g.kind == GripperKind::SixDof {
            let q = pose.rotation;
            out.extend([q.x, q.y, q.z, q.w]);
        }
    }
}
