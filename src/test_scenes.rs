//! Scenes shared by the unit tests of the figures.

use rapier_dlo::scene::Scene;

/// One obstacle of every kind, one of them turned and one moving, the mesh the shipped clip.
pub(crate) fn every_obstacle_kind() -> Scene {
    let clip = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/meshes/clip.obj");
    let text = format!(
        "(obstacles: [
            Table(center: (0.2, 0.0), top: 0.0, size: (1.0, 1.0), thickness: 0.05, friction: 0.5),
            Cylinder(center: (0.2, -0.1), base: 0.0, radius: 0.03, height: 0.15, friction: 0.5,
                     rotation: (axis: (1, 0, 0), degrees: 30)),
            Ball(center: (0.3, 0.1, 0.1), radius: 0.02, friction: 0.5),
            Cuboid(center: (0.0, 0.0, 0.0), half_extents: (0.02, 0.03, 0.05), friction: 0.5,
                   motion: Velocities([(1.0, (0.1, 0.0, 0.0))])),
            Capsule(a: (0.3, -0.2, 0.05), b: (0.4, -0.2, 0.05), radius: 0.01, friction: 0.5),
            Mesh(file: {clip:?}, position: (0.0, 0.0, 0.0), scale: 0.002, friction: 0.5),
            Heightfield(center: (0.0, 0.0, 0.0), size: (0.2, 0.2), friction: 0.5,
                        heights: [[0.0, 0.01, 0.0], [0.01, 0.04, 0.01], [0.0, 0.01, 0.0]]),
        ])"
    );
    Scene::from_ron_str("every_obstacle_kind.ron", &text).expect("a valid scene")
}
