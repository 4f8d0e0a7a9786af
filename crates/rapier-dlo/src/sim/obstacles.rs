//! Scene obstacles as parry colliders in any Rapier world: a fixed collider for an obstacle
//! that stays put, a collider on a kinematic body for one that follows a script.
//!
//! An obstacle lives in its *reference frame*: its reference point (moved by its motion) and
//! its rotation (see [`Obstacle`]). [`obstacle_shape`] gives the parry shape and where it sits
//! in that frame, [`obstacle_frame`] the frame at a time; colliders, figures and the viewer
//! are all made from these two.

use super::script::Script;
use crate::scene::mesh::{MeshError, TriangleMesh, load_mesh};
use crate::scene::{Obstacle, Orientation};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::parry::utils::Array2;
use rapier3d::prelude::*;
use std::path::Path;

/// Why an obstacle could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ObstacleError {
    /// The mesh file of `obstacles[index]` was refused.
    #[error("obstacles[{index}].file: {source}")]
    Mesh {
        /// Index of the obstacle in the scene.
        index: usize,
        /// Why the mesh was refused.
        source: MeshError,
    },
}

/// Subdivisions of round surfaces when an obstacle is turned into triangles for drawing.
const ROUND_SUBDIVISIONS: u32 = 48;

/// The obstacle's shape and the pose of the shape in the obstacle's reference frame. Reads the
/// mesh file of a [`Obstacle::Mesh`].
///
/// # Errors
/// The [`MeshError`] of a mesh file that cannot be read or is refused.
pub fn obstacle_shape(obstacle: &Obstacle) -> Result<(SharedShape, Pose), MeshError> {
    Ok(match obstacle {
        Obstacle::Table {
            size, thickness, ..
        } => (
            SharedShape::cuboid(
                0.5 * size[0].get(),
                0.5 * size[1].get(),
                0.5 * thickness.get(),
            ),
            Pose::from_translation(Vector::new(0.0, 0.0, -0.5 * thickness.get())),
        ),
        Obstacle::Cylinder { radius, height, .. } => (
            SharedShape::cylinder(0.5 * height.get(), radius.get()),
            // Parry cylinders stand along y: turn them upright along z.
            Pose::from_parts(
                Vector::new(0.0, 0.0, 0.5 * height.get()),
                Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
            ),
        ),
        Obstacle::Ball { radius, .. } => (SharedShape::ball(radius.get()), Pose::IDENTITY),
        Obstacle::Cuboid { half_extents, .. } => (
            SharedShape::cuboid(
                half_extents[0].get(),
                half_extents[1].get(),
                half_extents[2].get(),
            ),
            Pose::IDENTITY,
        ),
        Obstacle::Capsule { a, b, radius, .. } => {
            let middle = (Vector::from(*a) + Vector::from(*b)) * 0.5;
            (
                SharedShape::capsule(
                    Vector::from(*a) - middle,
                    Vector::from(*b) - middle,
                    radius.get(),
                ),
                Pose::IDENTITY,
            )
        }
        Obstacle::Mesh { file, scale, .. } => {
            let mesh = load_mesh(Path::new(file), scale.get())?;
            let vertices = mesh.vertices.into_iter().map(Vector::from).collect();
            // A checked mesh has triangles and in-range indices: parry's only refusals.
            let shape = SharedShape::trimesh(vertices, mesh.triangles)
                .expect("a checked mesh is a valid trimesh");
            (shape, Pose::IDENTITY)
        }
        Obstacle::Heightfield { size, heights, .. } => {
            // Parry's heightfield lies in its x-z plane with heights along y and rows along z;
            // turned +90° about x its heights point up z and its rows run along -y, so the
            // scene's rows (from -y) are laid in reverse.
            let (rows, columns) = (heights.len(), heights[0].len());
            let mut data = vec![0.0; rows * columns];
            for (r, row) in heights.iter().rev().enumerate() {
                for (c, h) in row.iter().enumerate() {
                    data[r + c * rows] = *h;
                }
            }
            (
                SharedShape::heightfield(
                    Array2::new(rows, columns, data),
                    Vector::new(size[0].get(), 1.0, size[1].get()),
                ),
                Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)),
            )
        }
    })
}

/// The rotation of an [`Orientation`].
pub fn rotation_of(orientation: Orientation) -> Rotation {
    if orientation.is_identity() {
        return Rotation::IDENTITY;
    }
    let axis = Vector::from(orientation.axis).normalize();
    Rotation::from_axis_angle(axis, orientation.degrees.to_radians())
}

/// The obstacle's reference frame at time `t` (s; before 0 it is where it starts): its
/// reference point moved along its motion, turned by its rotation.
pub fn obstacle_frame(obstacle: &Obstacle, t: f32) -> Pose {
    frame_at(obstacle, script_of(obstacle).as_ref(), t)
}

fn script_of(obstacle: &Obstacle) -> Option<Script> {
    let start = Vector::from(obstacle.reference_point());
    obstacle.motion().map(|m| Script::new(m.clone(), start))
}

fn frame_at(obstacle: &Obstacle, script: Option<&Script>, t: f32) -> Pose {
    let position = match script {
        Some(script) => script.scripted_position(t.max(0.0)),
        None => Vector::from(obstacle.reference_point()),
    };
    Pose::from_parts(position, rotation_of(obstacle.rotation()))
}

/// The obstacle's surface as triangles in its reference frame, for drawing (round surfaces
/// subdivided finely enough for a figure); place them with [`obstacle_frame`].
///
/// # Errors
/// The [`MeshError`] of a mesh file that cannot be read or is refused.
pub fn obstacle_surface(obstacle: &Obstacle) -> Result<TriangleMesh, MeshError> {
    let (shape, local) = obstacle_shape(obstacle)?;
    let n = ROUND_SUBDIVISIONS;
    let (vertices, triangles) = match shape.as_typed_shape() {
        TypedShape::Cuboid(c) => c.to_trimesh(),
        TypedShape::Cylinder(c) => c.to_trimesh(n),
        TypedShape::Ball(b) => b.to_trimesh(n, n / 2),
        TypedShape::Capsule(c) => c.to_trimesh(n, n / 2),
        TypedShape::TriMesh(m) => (m.vertices().to_vec(), m.indices().to_vec()),
        TypedShape::HeightField(h) => h.to_trimesh(),
        _ => unreachable!("obstacle_shape makes no other shape"),
    };
    Ok(TriangleMesh {
        vertices: vertices
            .into_iter()
            .map(|v| local.transform_point(v).to_array())
            .collect(),
        triangles,
    })
}

/// The collider of an obstacle where it starts, for apps that want to adjust it before
/// inserting it (a moving obstacle's collider belongs on a kinematic body: see
/// [`add_obstacle`]).
///
/// # Errors
/// The [`MeshError`] of a mesh file that cannot be read or is refused.
pub fn obstacle_collider(obstacle: &Obstacle) -> Result<Collider, MeshError> {
    let (shape, local) = obstacle_shape(obstacle)?;
    Ok(ColliderBuilder::new(shape)
        .position(obstacle_frame(obstacle, 0.0) * local)
        .friction(obstacle.friction())
        .build())
}

/// An obstacle in a Rapier world.
#[derive(Clone, Debug)]
pub struct ObstacleHandle {
    /// Its collider.
    pub collider: ColliderHandle,
    /// The kinematic body carrying the collider of a moving obstacle.
    pub body: Option<RigidBodyHandle>,
    obstacle: Obstacle,
    /// The moving obstacle's script, made once.
    script: Option<Script>,
}

/// Adds an obstacle to a Rapier world: a fixed collider, or for an obstacle with a motion a
/// kinematic body with the collider, to be moved by [`SceneObstacles::drive`].
///
/// # Errors
/// The [`MeshError`] of a mesh file that cannot be read or is refused.
pub fn add_obstacle(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    obstacle: &Obstacle,
) -> Result<ObstacleHandle, MeshError> {
    let (collider, body) = if obstacle.motion().is_none() {
        (colliders.insert(obstacle_collider(obstacle)?), None)
    } else {
        let (shape, local) = obstacle_shape(obstacle)?;
        let body = bodies.insert(
            RigidBodyBuilder::kinematic_position_based().pose(obstacle_frame(obstacle, 0.0)),
        );
        let collider = ColliderBuilder::new(shape)
            .position(local)
            .friction(obstacle.friction());
        (
            colliders.insert_with_parent(collider, body, bodies),
            Some(body),
        )
    };
    Ok(ObstacleHandle {
        collider,
        body,
        obstacle: obstacle.clone(),
        script: script_of(obstacle),
    })
}

/// A scene's obstacles in a Rapier world, the moving ones driven along their scripts.
///
/// ```
/// use rapier_dlo::scene::Scene;
/// use rapier_dlo::sim::SceneObstacles;
/// use rapier3d::prelude::*;
/// let scene = Scene::from_ron_str("inline.ron", "(obstacles: [Ball(center: (0, 0, 0), \
///     radius: 0.05, friction: 0.5, motion: Velocities([(1.0, (0.1, 0, 0))]))])").unwrap();
/// let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
/// let obstacles = SceneObstacles::add(&mut bodies, &mut colliders, &scene.obstacles).unwrap();
/// // Before each physics step, where the obstacles must be at its end (here t = 0.5 s):
/// obstacles.drive(&mut bodies, 0.5);
/// let ball = obstacles.handles()[0].body.unwrap();
/// assert!((bodies[ball].next_position().translation.x - 0.05).abs() < 1e-6);
/// ```
#[derive(Clone, Debug, Default)]
pub struct SceneObstacles {
    handles: Vec<ObstacleHandle>,
}

impl SceneObstacles {
    /// Adds every obstacle with [`add_obstacle`].
    ///
    /// # Errors
    /// [`ObstacleError::Mesh`] naming the obstacle whose mesh file is refused.
    pub fn add(
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        obstacles: &[Obstacle],
    ) -> Result<SceneObstacles, ObstacleError> {
        let handles = obstacles
            .iter()
            .enumerate()
            .map(|(index, o)| {
                add_obstacle(bodies, colliders, o)
                    .map_err(|source| ObstacleError::Mesh { index, source })
            })
            .collect::<Result<_, _>>()?;
        Ok(SceneObstacles { handles })
    }

    /// The obstacles, in the scene's order.
    pub fn handles(&self) -> &[ObstacleHandle] {
        &self.handles
    }

    /// Whether any obstacle moves.
    pub fn any_moving(&self) -> bool {
        self.handles.iter().any(|h| h.body.is_some())
    }

    /// Sets each moving obstacle's next kinematic position to where its script has it at
    /// time `t`: call it before each physics step with the time at the step's end.
    pub fn drive(&self, bodies: &mut RigidBodySet, t: f32) {
        for handle in &self.handles {
            if let Some(body) = handle.body.and_then(|b| bodies.get_mut(b)) {
                let frame = frame_at(&handle.obstacle, handle.script.as_ref(), t);
                body.set_next_kinematic_position(frame);
            }
        }
    }
}
