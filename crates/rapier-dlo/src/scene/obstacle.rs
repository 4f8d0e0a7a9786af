//! Obstacles the DLO touches: primitives, triangle meshes and heightfields, each with an
//! orientation and, optionally, a scripted motion (a kinematic body).
//!
//! Every obstacle has a *reference point* its variant names (a table's top-face centre, a
//! cylinder's base centre, a mesh's origin...). The `rotation` turns the obstacle about that
//! point, and the `motion` moves that point over time, with the same scripts as a gripper's.

use super::{Motion, NonNegative, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// A rotation written as an axis and an angle in degrees (right-handed about the axis):
/// `rotation: (axis: (0, 1, 0), degrees: 15)` tilts an obstacle 15° about y. The axis need
/// not be unit length but must not be zero. The default is no rotation.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Orientation {
    /// The axis of rotation (any non-zero length).
    pub axis: Vec3,
    /// The angle, in degrees.
    pub degrees: f32,
}

impl Default for Orientation {
    fn default() -> Self {
        Orientation {
            axis: [0.0, 0.0, 1.0],
            degrees: 0.0,
        }
    }
}

impl Orientation {
    /// No rotation (an angle of zero, whatever the axis).
    pub fn is_identity(&self) -> bool {
        self.degrees == 0.0
    }
}

fn unit_scale() -> Positive {
    Positive::lit(1.0)
}

fn is_unit(scale: &Positive) -> bool {
    scale.get() == 1.0
}

/// An obstacle the DLO can touch. Each variant takes `rotation` ([`Orientation`], about its
/// reference point) and `motion` (a [`Motion`] of its reference point from time 0: waypoints of
/// its position, or velocities held for durations); both may be left out. A moving obstacle is
/// a kinematic body: it pushes the rope and nothing pushes it. It does not turn as it moves.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Obstacle {
    /// A table: a box whose top face is at `top` height, centred at `center` (x, y).
    /// Reference point: the top face's centre.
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
        /// Rotation about the top face's centre.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the top face's centre.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A cylinder standing on z = `base` (vertical until rotated). Reference point: the centre
    /// of its bottom face.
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
        /// Rotation about the bottom face's centre.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the bottom face's centre.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A ball. Reference point: its centre.
    Ball {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
        /// Rotation about the centre (it only matters for friction's direction, not shape).
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the centre.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A box given by its centre and half extents, axis-aligned until rotated. Reference
    /// point: its centre.
    Cuboid {
        /// Centre.
        center: Vec3,
        /// Half extents.
        half_extents: [Positive; 3],
        /// Friction coefficient.
        friction: NonNegative,
        /// Rotation about the centre.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the centre.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A capsule between two points. Reference point: the segment's midpoint.
    Capsule {
        /// First end of the segment.
        a: Vec3,
        /// Second end of the segment.
        b: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
        /// Rotation about the midpoint.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the midpoint.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A triangle mesh read from a Wavefront OBJ (`.obj`) or STL (`.stl`, binary or ASCII)
    /// file, in metres after `scale`. The mesh is a surface, not a solid: the rope touches its
    /// triangles from either side. Reference point: the file's origin, placed at `position`.
    Mesh {
        /// The mesh file; a relative path is resolved against the scene file's directory.
        file: String,
        /// Where the file's origin goes.
        position: Vec3,
        /// A factor applied to the file's coordinates (e.g. 0.001 for a file in mm).
        #[serde(default = "unit_scale", skip_serializing_if = "is_unit")]
        scale: Positive,
        /// Friction coefficient.
        friction: NonNegative,
        /// Rotation about the file's origin.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the file's origin.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A heightfield: a grid of heights over a rectangle, level until rotated. Reference point:
    /// the rectangle's centre at height 0.
    Heightfield {
        /// The rectangle's centre (heights are measured from its z).
        center: Vec3,
        /// Full size of the rectangle in x and y.
        size: [Positive; 2],
        /// Heights in metres, row by row: the first row at the rectangle's −y edge, the last
        /// at its +y edge, each row from −x to +x, evenly spaced; at least 2 × 2, every row of
        /// one length.
        heights: Vec<Vec<f32>>,
        /// Friction coefficient.
        friction: NonNegative,
        /// Rotation about the reference point.
        #[serde(default, skip_serializing_if = "Orientation::is_identity")]
        rotation: Orientation,
        /// Motion of the reference point.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
}

impl Obstacle {
    /// The kind's name as figures label it ("table", "mesh", ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Obstacle::Table { .. } => "table",
            Obstacle::Cylinder { .. } => "cylinder",
            Obstacle::Ball { .. } => "ball",
            Obstacle::Cuboid { .. } => "box",
            Obstacle::Capsule { .. } => "capsule",
            Obstacle::Mesh { .. } => "mesh",
            Obstacle::Heightfield { .. } => "heightfield",
        }
    }

    /// The reference point at time 0, which `rotation` turns about and `motion` moves.
    pub fn reference_point(&self) -> Vec3 {
        match self {
            Obstacle::Table { center, top, .. } => [center[0], center[1], *top],
            Obstacle::Cylinder { center, base, .. } => [center[0], center[1], *base],
            Obstacle::Ball { center, .. }
            | Obstacle::Cuboid { center, .. }
            | Obstacle::Heightfield { center, .. } => *center,
            Obstacle::Capsule { a, b, .. } => std::array::from_fn(|i| 0.5 * (a[i] + b[i])),
            Obstacle::Mesh { position, .. } => *position,
        }
    }

    /// The rotation about the reference point.
    pub fn rotation(&self) -> Orientation {
        self.placement().0
    }

    /// The scripted motion of the reference point, if the obstacle moves.
    pub fn motion(&self) -> Option<&Motion> {
        self.placement().1
    }

    /// The friction coefficient.
    pub fn friction(&self) -> f32 {
        match self {
            Obstacle::Table { friction, .. }
            | Obstacle::Cylinder { friction, .. }
            | Obstacle::Ball { friction, .. }
            | Obstacle::Cuboid { friction, .. }
            | Obstacle::Capsule { friction, .. }
            | Obstacle::Mesh { friction, .. }
            | Obstacle::Heightfield { friction, .. } => friction.get(),
        }
    }

    fn placement(&self) -> (Orientation, Option<&Motion>) {
        match self {
            Obstacle::Table {
                rotation, motion, ..
            }
            | Obstacle::Cylinder {
                rotation, motion, ..
            }
            | Obstacle::Ball {
                rotation, motion, ..
            }
            | Obstacle::Cuboid {
                rotation, motion, ..
            }
            | Obstacle::Capsule {
                rotation, motion, ..
            }
            | Obstacle::Mesh {
                rotation, motion, ..
            }
            | Obstacle::Heightfield {
                rotation, motion, ..
            } => (*rotation, motion.as_ref()),
        }
    }
}
