//! Static obstacles the DLO touches.

use super::{NonNegative, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// A static obstacle the DLO can touch.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Obstacle {
    /// A table: a box whose top face is at `top` height, centred at `center` (x, y).
    Table {
        /// Centre of the top face in x, y.
        center: [f32; 2],
        /// Height of the top face.
        top: f32,
        /// Full size in x and y.
        size: [Positive; 2],
        /// Thickness below the top face.
        thickness: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A vertical cylinder standing on z = `base`.
    Cylinder {
        /// Axis position in x, y.
        center: [f32; 2],
        /// Height of the bottom face.
        base: f32,
        /// Radius.
        radius: Positive,
        /// Height.
        height: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A ball.
    Ball {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// An axis-aligned box given by its centre and half extents.
    Cuboid {
        /// Centre.
        center: Vec3,
        /// Half extents.
        half_extents: [Positive; 3],
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A capsule between two points.
    Capsule {
        /// First end of the segment.
        a: Vec3,
        /// Second end of the segment.
        b: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
}
