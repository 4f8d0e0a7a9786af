//! Malformed scenes are refused with a typed error naming the file, position and field.

use rapier_dlo::{Scene, SceneError};

fn refuse(text: &str) -> SceneError {
    match Scene::from_ron_str("bad.ron", text) {
        Ok(_) => panic!("scene was accepted:\n{text}"),
        Err(e) => e,
    }
}

fn assert_names(err: &SceneError, field: &str, line: usize) {
    let msg = err.to_string();
    assert_eq!(err.field(), Some(field), "{msg}");
    assert!(msg.starts_with(&format!("bad.ron:{line}:")), "{msg}");
    assert!(msg.contains(field), "{msg}");
}

#[test]
fn syntax_error_names_position() {
    let err = refuse("(\n  dlo: (links: 20,, length: 0.5),\n)");
    assert!(matches!(err, SceneError::Parse { line: 2, .. }), "{err}");
    assert!(err.to_string().starts_with("bad.ron:2:"), "{err}");
}

#[test]
fn unknown_field_is_refused() {
    let err = refuse("(\n  dlo: (\n    links: 20,\n    lenght: 0.5,\n  ),\n)");
    let msg = err.to_string();
    assert!(msg.starts_with("bad.ron:4:"), "{msg}");
    assert!(msg.contains("lenght"), "{msg}");
}

#[test]
fn zero_links_is_refused() {
    let err = refuse("(\n  dlo: (\n    links: 0,\n  ),\n)");
    assert_names(&err, "dlo.links", 3);
    assert!(err.to_string().contains("at least 1"), "{err}");
}

#[test]
fn negative_length_is_refused() {
    let err = refuse("(\n  dlo: (\n    length: -0.5,\n  ),\n)");
    assert_names(&err, "dlo.length", 3);
    assert!(err.to_string().contains("positive"), "{err}");
}

#[test]
fn radius_longer_than_a_link_is_refused() {
    // 20 links over 0.5 m are 25 mm long; a 30 mm radius is longer.
    let err = refuse("(\n  dlo: (\n    links: 20,\n    length: 0.5,\n    radius: 0.03,\n  ),\n)");
    assert!(
        matches!(
            err,
            SceneError::Invalid {
                line: 5,
                column: 5,
                ..
            }
        ),
        "{err}"
    );
    assert_names(&err, "dlo.radius", 5);
}

#[test]
fn a_helix_whose_turns_overlap_is_refused() {
    // Turns 6 mm apart on a rope 10 mm thick would start inside each other.
    let err = refuse(
        "(dlo: (length: 1.0, links: 40, direction: (0, 0, 1),
                shape: Helix(radius: 0.08, pitch: 0.006, towards: (1, 0, 0))), gripper: None)",
    );
    assert_eq!(err.field(), Some("dlo.shape"), "{err}");
    assert!(err.to_string().contains("passes through itself"), "{err}");
    let err = refuse(
        "(dlo: (direction: (0, 0, 1),
                shape: Helix(radius: 0.08, pitch: 0.03, towards: (0, 0, 2))), gripper: None)",
    );
    assert_eq!(err.field(), Some("dlo.shape"), "{err}");
    assert!(err.to_string().contains("`towards`"), "{err}");
}

#[test]
fn a_polyline_without_points_or_with_a_repeated_one_is_refused() {
    for (shape, says) in [
        ("Polyline([])", "at least one point"),
        (
            "Polyline([(0.1, 0, 0.3), (0.1, 0, 0.3)])",
            "point 1 repeats",
        ),
        // Back over itself: the rope would start inside itself.
        (
            "Polyline([(0.2, 0, 0.3), (0.0, 0.002, 0.3)])",
            "passes through itself",
        ),
    ] {
        let err = refuse(&format!(
            "(dlo: (fixed_end: (0, 0, 0.3), shape: {shape}), gripper: None)"
        ));
        assert_eq!(err.field(), Some("dlo.shape"), "{err}");
        assert!(err.to_string().contains(says), "{shape}: {err}");
    }
    let points: Vec<String> = (1..=100_001).map(|i| format!("({i}e-3, 0, 0)")).collect();
    let err = refuse(&format!(
        "(dlo: (fixed_end: (0, 0, 0), shape: Polyline([{}])), gripper: None)",
        points.join(", ")
    ));
    assert_eq!(err.field(), Some("dlo.shape"), "{err}");
    assert!(err.to_string().contains("exceed the limit"), "{err}");
}

#[test]
fn a_free_near_end_held_by_a_near_gripper_is_refused() {
    let err = refuse("(dlo: (near_end: Free), near_gripper: ())");
    assert_eq!(err.field(), Some("dlo.near_end"), "{err}");
    assert!(err.to_string().contains("cannot also be free"), "{err}");
}

#[test]
fn second_order_springs_on_a_rope_in_pieces_are_refused() {
    let err = refuse(
        "(physics: (multibody_links: 10, spring_integration: SecondOrder), dlo: (links: 20))",
    );
    assert_eq!(err.field(), Some("physics.spring_integration"), "{err}");
    assert!(err.to_string().contains("2 pieces"), "{err}");
}

#[test]
fn a_pinned_near_end_held_by_a_near_gripper_is_refused() {
    let err = refuse("(dlo: (near_end: Pinned), near_gripper: ())");
    assert_eq!(err.field(), Some("dlo.near_end"), "{err}");
    assert!(err.to_string().contains("cannot also be pinned"), "{err}");
}

#[test]
fn a_rope_laid_stretched_is_refused_unless_it_can_stretch_and_every_point_has_an_arc() {
    let shape = "shape: Polyline([(0.3, 0, 0.3), (0.6, 0, 0.3)])";
    for (dlo, message) in [
        (
            format!("{shape}, rest_arc_length: [0.25]"),
            "1 arc lengths for 2",
        ),
        (
            format!("{shape}, rest_arc_length: [0.25, 0.2]"),
            "above the one before",
        ),
        (
            format!("{shape}, rest_arc_length: [0.25, 0.5]"),
            "inextensible",
        ),
        (
            "shape: Straight, stretch: Section, rest_arc_length: [0.5]".into(),
            "not one",
        ),
    ] {
        let err = refuse(&format!("(dlo: ({dlo}), gripper: None)"));
        assert_eq!(err.field(), Some("dlo.rest_arc_length"), "{err}");
        assert!(err.to_string().contains(message), "{err}");
    }
}

#[test]
fn a_load_on_a_held_end_is_refused_naming_it() {
    // The default scene clamps the near end and holds the far one.
    for (load, held) in [("Near", "dlo.near_end"), ("Far", "held by gripper")] {
        let err = refuse(&format!("(loads: [(at: {load}, force: (0, 0, -1))])"));
        assert_eq!(err.field(), Some("loads[0].at"), "{err}");
        assert!(err.to_string().contains(held), "{err}");
    }
    let err = refuse("(gripper: None, loads: [(at: Far, force: (0, NaN, 0))])");
    assert_eq!(err.field(), Some("loads[0].force"), "{err}");
}

#[test]
fn straight_rope_between_two_grippers_is_refused() {
    let err = refuse("(dlo: (shape: Straight))");
    assert_eq!(err.field(), Some("dlo.shape"), "{err}");
    assert!(err.to_string().contains("singular"), "{err}");
}

#[test]
fn missing_file_names_the_file() {
    let err = Scene::load("no/such/scene.ron").unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert!(err.to_string().contains("no/such/scene.ron"), "{err}");
}

#[test]
fn shipped_scenes_load() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn non_finite_vectors_are_refused_by_field() {
    for (text, field) in [
        ("(physics: (gravity: (0.0, 0.0, NaN)))", "physics.gravity"),
        ("(dlo: (fixed_end: (inf, 0.0, 0.3)))", "dlo.fixed_end"),
        ("(dlo: (direction: (1e30, 1e30, 0.0)))", "dlo.direction"),
        (
            "(gripper: (workspace: (min: (NaN, 0.0, 0.0), max: (1.0, 1.0, 1.0))))",
            "gripper.workspace",
        ),
        (
            "(obstacles: [Ball(center: (0.3, NaN, 0.1), radius: 0.02, friction: 0.5)])",
            "obstacles[0].center",
        ),
        ("(motion: Waypoints([(NaN, (0.3, 0.0, 0.2))]))", "motion[0]"),
        (
            "(motion: Waypoints([(1.0, (0.3, 0.0, 0.2)), (2.0, (0.3, NaN, 0.2))]))",
            "motion[1]",
        ),
    ] {
        let err = refuse(text);
        assert_eq!(err.field(), Some(field), "{text}: {err}");
        assert!(err.to_string().contains("finite"), "{err}");
    }
}

#[test]
fn absurd_sizes_are_refused_before_anything_is_built() {
    for (text, field) in [
        (
            "(dlo: (links: 100000, length: 1000.0, radius: 0.001))",
            "dlo.links",
        ),
        ("(features: (count: 100000000000))", "features.count"),
        ("(settle_seconds: 100000000)", "settle_seconds"),
        ("(physics: (dt: 1e-8))", "physics.dt"),
        // 16 iterations per piece, 500 pieces of one link each.
        (
            "(physics: (multibody_links: 1), dlo: (links: 500, length: 5.0, radius: 0.001))",
            "physics.joint_iterations",
        ),
    ] {
        let err = refuse(text);
        assert_eq!(err.field(), Some(field), "{text}: {err}");
        assert!(err.to_string().contains("limit"), "{err}");
    }
}

/// Every parse error names the field it is about, with its dotted path, at the right place.
#[test]
fn parse_errors_name_the_right_field_and_place() {
    let scene = include_str!("../../../../scenes/task1_fixed_target.ron");
    let cases: Vec<(String, &str, usize, &str)> = vec![
        // A misspelt field is named itself, not the field before it.
        (
            scene.replace("damping_time", "dampning_time"),
            "dlo.dampning_time",
            11,
            "Unexpected field",
        ),
        // A fraction where a count is needed says so, not "Expected comma".
        (
            scene.replace("links: 20,", "links: 20.5,"),
            "dlo.links",
            6,
            "whole number",
        ),
        (
            scene.replace("Rigidities(bending", "Rigidities(bendng"),
            "dlo.stiffness.bendng",
            10,
            "Unexpected field",
        ),
        (
            scene.replace("FixedTarget(", "FixedTarge("),
            "task.kind",
            27,
            "Unexpected variant",
        ),
        (
            "(\n  obstacles: [\n    Ball(center: (0.0, 0.0, 0.0), radius: 0.1, friction: 0.5),\n    \
             Ball(centre: (0.0, 0.0, 0.0), radius: 0.1, friction: 0.5),\n  ],\n)"
                .to_string(),
            "obstacles[1].centre",
            4,
            "Unexpected field",
        ),
        // Obstacles refuse unknown fields like every other section.
        (
            "(obstacles: [Ball(center: (0.0, 0.0, 0.0), radius: 0.1, friction: 0.5, color: \"red\")])"
                .to_string(),
            "obstacles[0].color",
            1,
            "Unexpected field",
        ),
        // A missing field is named, on the line of the struct that lacks it.
        (
            "(obstacles: [\n  Table(center: (0.0, 0.0), top: 0.0, size: (1.0, 1.0), thickness: 0.01),\n])"
                .to_string(),
            "obstacles[0].friction",
            2,
            "missing field",
        ),
    ];
    for (text, field, line, says) in cases {
        let err = refuse(&text);
        assert!(matches!(err, SceneError::Parse { .. }), "{err}");
        assert_names(&err, field, line);
        assert!(err.to_string().contains(says), "{err}");
    }
}

/// A mesh file that is missing, empty, not finite, absurdly large or of an unknown format is
/// refused when the scene is loaded, naming the obstacle's `file` field, its line, and the
/// mesh file; a mesh path is resolved against the scene file's directory.
#[test]
fn bad_mesh_files_are_refused_naming_the_field_and_the_file() {
    let dir = crate::common::tempdir("bad_meshes");
    let triangle = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";
    for (name, text) in [
        ("good.obj", triangle),
        ("empty.obj", "# nothing\n"),
        ("nan.obj", "v 0 0 0\nv 0.1 0 nan\nv 0 0.1 0\nf 1 2 3\n"),
        (
            "huge.stl",
            "solid h\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e7 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid h\n",
        ),
        (
            "garbled.stl",
            "solid g\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n",
        ),
        ("mesh.ply", triangle),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let scene_with = |mesh: &str| {
        let path = dir.join("scene.ron");
        let text = format!(
            "(\n  obstacles: [\n    Mesh(file: {mesh:?}, position: (0, 0, 0), friction: 0.5),\n  ],\n)"
        );
        std::fs::write(&path, text).unwrap();
        Scene::load(&path)
    };
    let good = scene_with("good.obj").unwrap_or_else(|e| panic!("{e}"));
    let rapier_dlo::scene::Obstacle::Mesh { file, .. } = &good.obstacles[0] else {
        panic!("a mesh")
    };
    assert_eq!(std::path::Path::new(file), dir.join("good.obj"));
    for (mesh, says) in [
        ("missing.obj", "cannot read mesh"),
        ("empty.obj", "no triangles"),
        ("nan.obj", "vertex 1 is not finite"),
        ("huge.stl", "beyond the limit"),
        ("garbled.stl", "not a valid STL file"),
        ("mesh.ply", "unknown mesh format"),
    ] {
        let err = scene_with(mesh).expect_err(mesh);
        let msg = err.to_string();
        assert_eq!(err.field(), Some("obstacles[0].file"), "{msg}");
        assert!(msg.contains("scene.ron:3:"), "{msg}");
        assert!(msg.contains(mesh) && msg.contains(says), "{msg}");
    }
}

/// A heightfield of one row or ragged rows, a rotation about a zero axis, and a moving
/// obstacle whose waypoints go back in time are refused naming the field.
#[test]
fn bad_heightfields_rotations_and_obstacle_scripts_are_refused_by_field() {
    for (obstacle, field, says) in [
        (
            "Heightfield(center: (0, 0, 0), size: (1, 1), friction: 0.5, heights: [[0, 0]])",
            "obstacles[0].heights",
            "at least 2 rows",
        ),
        (
            "Heightfield(center: (0, 0, 0), size: (1, 1), friction: 0.5, \
             heights: [[0, 0], [0, 0, 0]])",
            "obstacles[0].heights",
            "row 1 has 3 heights",
        ),
        (
            "Heightfield(center: (0, 0, 0), size: (1, 1), friction: 0.5, \
             heights: [[0, 0], [0, inf]])",
            "obstacles[0].heights",
            "finite",
        ),
        (
            "Ball(center: (0, 0, 0), radius: 0.1, friction: 0.5, \
             rotation: (axis: (0, 0, 0), degrees: 30))",
            "obstacles[0].rotation",
            "axis must not be zero",
        ),
        (
            "Ball(center: (0, 0, 0), radius: 0.1, friction: 0.5, \
             motion: Waypoints([(2, (0, 0, 0)), (1, (0, 0, 1))]))",
            "obstacles[0].motion",
            "increasing",
        ),
    ] {
        let err = refuse(&format!("(\n  obstacles: [\n    {obstacle},\n  ],\n)"));
        assert_names(&err, field, 3);
        assert!(err.to_string().contains(says), "{err}");
    }
}

/// A routing task's peg must be a cylinder of the scene: another obstacle or an index past
/// the list is refused naming `task.route[k].obstacle`.
#[test]
fn a_route_around_something_other_than_a_cylinder_is_refused() {
    let scene = std::fs::read_to_string(crate::common::scene_path("task_routing.ron")).unwrap();
    for (peg, says) in [
        ("obstacle: 0", "not a Cylinder"),
        ("obstacle: 7", "3 obstacles"),
    ] {
        let text = scene.replace(
            "(obstacle: 2, side: Right)",
            &format!("({peg}, side: Right)"),
        );
        let err = refuse(&text);
        assert_eq!(err.field(), Some("task.route[1].obstacle"), "{err}");
        assert!(err.to_string().contains(says), "{err}");
    }
}
