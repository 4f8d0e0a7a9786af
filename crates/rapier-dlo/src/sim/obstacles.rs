//! Scene obstacles as parry colliders, in any Rapier world.

use crate::scene::Obstacle;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

/// Adds a static obstacle to `colliders`. Usable on any Rapier world.
pub fn add_obstacle(colliders: &mut ColliderSet, obstacle: &Obstacle) -> ColliderHandle {
    colliders.insert(obstacle_collider(obstacle))
}

/// The collider of a static obstacle, for apps that want to adjust it before inserting it.
pub fn obstacle_collider(obstacle: &Obstacle) -> Collider {
    let builder = match *obstacle {
        Obstacle::Table {
            center,
            top,
            size,
            thickness,
            friction,
        } => ColliderBuilder::cuboid(
            0.5 * size[0].get(),
            0.5 * size[1].get(),
            0.5 * thickness.get(),
        )
        .translation(Vector::new(
            center[0],
            center[1],
            top - 0.5 * thickness.get(),
        ))
        .friction(friction.get()),
        Obstacle::Cylinder {
            center,
            base,
            radius,
            height,
            friction,
        } => {
            // Parry cylinders stand along y: turn them upright along z.
            let upright = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
            ColliderBuilder::cylinder(0.5 * height.get(), radius.get())
                .position(Pose::from_parts(
                    Vector::new(center[0], center[1], base + 0.5 * height.get()),
                    upright,
                ))
                .friction(friction.get())
        }
        Obstacle::Ball {
            center,
            radius,
            friction,
        } => ColliderBuilder::ball(radius.get())
            .translation(Vector::from(center))
            .friction(friction.get()),
        Obstacle::Cuboid {
            center,
            half_extents,
            friction,
        } => ColliderBuilder::cuboid(
            half_extents[0].get(),
            half_extents[1].get(),
            half_extents[2].get(),
        )
        .translation(Vector::from(center))
        .friction(friction.get()),
        Obstacle::Capsule {
            a,
            b,
            radius,
            friction,
        } => {
            ColliderBuilder::capsule_from_endpoints(Vector::from(a), Vector::from(b), radius.get())
                .friction(friction.get())
        }
    };
    builder.build()
}
