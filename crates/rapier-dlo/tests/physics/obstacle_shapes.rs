//! Obstacles of any pose and shape: a triangle mesh holds the rope as the primitive it copies,
//! a heightfield carries it on its surface with its rows the right way round, and a moving
//! obstacle follows its script exactly while it pushes the rope.

use crate::common;

use rapier_dlo::sim::{DloWorld, obstacle_frame};
use rapier3d::math::Vector;

const R: f32 = 0.005;

/// An OBJ file of the box with half extents `h` about the origin (8 vertices, 6 quads).
fn box_obj(dir: &std::path::Path, h: [f32; 3]) -> String {
    let mut text = String::new();
    for z in [-h[2], h[2]] {
        for y in [-h[1], h[1]] {
            for x in [-h[0], h[0]] {
                text += &format!("v {x} {y} {z}\n");
            }
        }
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        text += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    let path = dir.join("box.obj");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// The top face's normal of a box tilted 10° about y (sloping down towards +x).
fn tilted_normal() -> Vector {
    let a = 10f32.to_radians();
    Vector::new(a.sin(), 0.0, a.cos())
}

/// A 0.4 m rope with a free near end lying down the top of a box 10 cm thick centred at the
/// origin, tilted 10° about y, friction 0.8 (it holds: atan 0.8 is 39°), settled for 2 s.
/// `shape` opens the obstacle with its shape's fields; returns the features.
fn rest_on_tilted_box(shape: &str) -> Vec<Vector> {
    let a = 10f32.to_radians();
    let down = Vector::new(a.cos(), 0.0, -a.sin());
    // Start 1 mm above the top face.
    let start = -0.2 * down + (0.05 + R + 0.001) * tilted_normal();
    let scene = common::inline_scene(&format!(
        "(
            dlo: (links: 16, length: 0.4, radius: {R}, friction: 0.8, near_end: Free,
                  fixed_end: ({}, 0, {}), direction: ({}, 0, {}), shape: Straight),
            gripper: None,
            obstacles: [{shape}, friction: 0.8, rotation: (axis: (0, 1, 0), degrees: 10))],
            control_rate_hz: 20,
            settle_seconds: 2,
        )",
        start.x, start.z, down.x, down.z
    ));
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    world.features().to_vec()
}

/// The same tilted box as a mesh read from an OBJ file and as a primitive: the rope comes to
/// rest on both in the same place (within 0.5 mm), lying on the turned top face (its centre
/// line a radius from the face's plane, within 1 mm).
#[test]
fn a_mesh_holds_the_rope_where_the_box_it_copies_does() {
    let dir = common::tempdir("mesh_box");
    let obj = box_obj(&dir, [0.3, 0.1, 0.05]);
    let on_box = rest_on_tilted_box("Cuboid(center: (0, 0, 0), half_extents: (0.3, 0.1, 0.05)");
    let on_mesh = rest_on_tilted_box(&format!("Mesh(file: {obj:?}, position: (0, 0, 0)"));
    assert_eq!(on_box.len(), on_mesh.len());
    for (k, (b, m)) in on_box.iter().zip(&on_mesh).enumerate() {
        assert!(
            (*b - *m).length() < 5e-4,
            "feature {k}: {b} on the box, {m} on the mesh"
        );
        let above = m.dot(tilted_normal()) - 0.05;
        assert!(
            (above - R).abs() < 1e-3,
            "feature {k} is {above} m from the face"
        );
    }
}

/// A rope lying up a heightfield ramp (rows from -y to +y rising 5°, friction 0.8) rests on
/// its surface: every feature a radius above the plane the heights describe, within 1 mm. A
/// heightfield read with its rows reversed would slope the other way and fail this.
#[test]
fn a_heightfield_carries_the_rope_on_its_surface() {
    let slope = 5f32.to_radians().tan();
    // A 1 m square: its first row at y = -0.5 at height 0, its last at y = +0.5.
    let rise = slope;
    let surface = |y: f32| (y + 0.5) * slope;
    let cos = 1.0 / (1.0 + slope * slope).sqrt();
    let lift = R / cos + 0.001;
    let scene = common::inline_scene(&format!(
        "(
            dlo: (links: 16, length: 0.4, radius: {R}, friction: 0.8, near_end: Free,
                  fixed_end: (0, -0.2, {}), direction: (0, {cos}, {}), shape: Straight),
            gripper: None,
            obstacles: [Heightfield(center: (0, 0, 0), size: (1, 1), friction: 0.8,
                                    heights: [[0, 0, 0], [{rise}, {rise}, {rise}]])],
            control_rate_hz: 20,
            settle_seconds: 2,
        )",
        surface(-0.2) + lift,
        slope * cos
    ));
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    for (k, f) in world.features().iter().enumerate() {
        // Distance from the plane z = surface(y), along its normal.
        let above = (f.z - surface(f.y)) * cos;
        assert!(
            (above - R).abs() < 1e-3,
            "feature {k} at {f} is {above} m above the ramp"
        );
    }
}

/// A rope hanging from a clamp, and a box that sweeps through its lower half at 10 cm/s for
/// 2 s: the box is exactly where its script has it at every control step (the rope does not
/// push it back), and it carries the rope's bottom along by at least 5 cm. The same box left
/// where it starts does not touch the rope.
#[test]
fn a_moving_obstacle_follows_its_script_and_pushes_the_rope() {
    let hanging = |motion: &str| {
        common::inline_scene(&format!(
            "(
                dlo: (links: 16, length: 0.4, radius: {R}, fixed_end: (0, 0, 0.5),
                      direction: (0, 0, -1), shape: Straight),
                gripper: None,
                obstacles: [Cuboid(center: (-0.1, 0, 0.2), half_extents: (0.02, 0.05, 0.05),
                                   friction: 0.5{motion})],
                control_rate_hz: 20,
                settle_seconds: 1,
            )"
        ))
    };
    let run = |scene: &rapier_dlo::Scene, check_path: bool| {
        let mut world = DloWorld::new(scene).unwrap_or_else(|e| panic!("{e}"));
        let start = world.features().to_vec();
        for _ in 0..40 {
            world.step_command(&[]).unwrap_or_else(|e| panic!("{e}"));
            if check_path {
                let handle = &world.obstacles().handles()[0];
                let body = &world.physics.bodies[handle.body.expect("a kinematic body")];
                let scripted = obstacle_frame(&scene.obstacles[0], world.time() as f32);
                let off = (body.translation() - scripted.translation).length();
                assert!(
                    off < 1e-6,
                    "t = {:.2} s: the box is {off} m off its script",
                    world.time()
                );
            }
        }
        let bottom = |f: &[Vector]| f.last().copied().unwrap();
        bottom(world.features()).x - bottom(&start).x
    };
    let pushed = run(&hanging(", motion: Velocities([(2.0, (0.1, 0, 0))])"), true);
    assert!(pushed > 0.05, "the rope's bottom moved {pushed} m");
    let left = run(&hanging(""), false);
    assert!(
        left.abs() < 1e-3,
        "untouched, the rope's bottom moved {left} m"
    );
}
