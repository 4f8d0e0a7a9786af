//! The controlled grippers and the limits on their commands.

use super::{Aabb, NonNegative, Positive, Vec3};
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
    /// Largest force in N the gripper's arm exerts on the rope; pulled or pushed harder, the
    /// gripper stalls instead of following its command (`crate::sim::stall`). Default 30 N:
    /// about what a parallel gripper's fingers hold a cable with before it slips (a 70 N
    /// grip, as a Franka Hand's continuous force, at a friction coefficient of 0.4-0.5), and
    /// a fifth of a collaborative arm's usual force limit. `None`: unlimited, the gripper
    /// goes where its velocity takes it (a weld pulled past the rope's length opens).
    #[serde(skip_serializing_if = "is_default_max_force")]
    pub max_force: Option<Positive>,
    /// Largest torque in N m a `SixDof` gripper exerts on the rope; beyond it its rotation
    /// stalls. Default 1 N m, the slip torque of that grip across a 10 mm wide cable; a
    /// `Translating` gripper cannot turn, so this does not act on it.
    #[serde(skip_serializing_if = "is_default_max_torque")]
    pub max_torque: Option<Positive>,
    /// The taut-rope guard (off by default): the command's pull is removed while the rope is
    /// tense or straight, whatever the controller asks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub taut_guard: Option<TautGuardSpec>,
    /// A direction (world axes at the start, turning with the gripper) along which the
    /// gripper does not hold its end: the end slides freely along it, a carriage on a rail,
    /// under whatever pulls it (a load in the scene's `loads`, the rope's own tension). The
    /// gripper still holds it across the rail and in rotation, and its weld checks measure
    /// only across the rail. Default `None`: held every way.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slides_along: Option<Vec3>,
}

/// The taut-rope guard of a gripper (`crate::sim::TautGuard`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TautGuardSpec {
    /// Tension in N above which the pull along the gripper's force is removed.
    pub tension: Positive,
    /// The rope counts as straight when the chord from its nearest held point to the
    /// gripper is longer than `(1 - margin)` of the rope between them (a fraction below 1).
    pub straightness_margin: NonNegative,
}

/// The default force limit, N ([`GripperSpec::max_force`]).
pub const DEFAULT_MAX_FORCE: f32 = 30.0;
/// The default torque limit, N m ([`GripperSpec::max_torque`]).
pub const DEFAULT_MAX_TORQUE: f32 = 1.0;

// Defaults are left out when written, so the descriptions (and provenance fingerprints) of
// scenes written before the limits existed do not change.
fn is_default_max_force(f: &Option<Positive>) -> bool {
    f.map(Positive::get) == Some(DEFAULT_MAX_FORCE)
}

fn is_default_max_torque(t: &Option<Positive>) -> bool {
    t.map(Positive::get) == Some(DEFAULT_MAX_TORQUE)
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
            max_force: Some(Positive::lit(DEFAULT_MAX_FORCE)),
            max_torque: Some(Positive::lit(DEFAULT_MAX_TORQUE)),
            taut_guard: None,
            slides_along: None,
        }
    }
}
