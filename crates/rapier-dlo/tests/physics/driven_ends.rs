//! Ends on rails and clamps on scripts: a gripper's `slides_along` lets a load pull its end
//! along the rail as far as the rod stretches, and holds it across; an other rod's `drive`
//! turns its clamped end as the keyframes say while the end slides under its load; a bad
//! rail or drive is refused naming its field.

use crate::common;

use rapier_dlo::scene::{HeldEnd, Scene};
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;

const LENGTH: f32 = 0.5;
/// The axial rigidity `E A`, N: soft enough that the stretch is millimetres.
const AXIAL: f32 = 100.0;
/// The load, N.
const LOAD: f32 = 1.0;

/// A straight rod along x in free space (no gravity), clamped at its near end, its far end as
/// `far` says (`gripper` and `loads` fields).
fn straight_rod(far: &str) -> Scene {
    common::inline_scene(&format!(
        "(
            physics: (gravity: (0, 0, 0)),
            dlo: (links: 20, length: {LENGTH}, radius: 0.005, fixed_end: (0, 0, 0.3),
                  direction: (1, 0, 0), shape: Straight, stretch: AxialRigidity({AXIAL})),
            {far},
            settle_seconds: 3,
        )"
    ))
}

/// A pull `LOAD` on the far end stretches the rod by `LOAD` times the joints' spans over `E A`:
/// every link but the last half, which no joint follows (the clamp's spring spans half a
/// link; docs/physics.md, "Stretch").
fn lumped_stretch() -> f32 {
    LOAD * (LENGTH - 0.5 * LENGTH / 20.0) / AXIAL
}

/// The far end's position after settling.
fn settled_tip(scene: &Scene) -> (DloWorld, Vector) {
    let world = DloWorld::new(scene).unwrap_or_else(|e| panic!("{e}"));
    let tip = world
        .dlo()
        .point_at(&world.physics.bodies, world.dlo().constants().length);
    (world, tip)
}

const UNLIMITED: &str = "kind: SixDof, speed_limit: None, max_force: None, max_torque: None";

#[test]
fn a_load_pulls_an_end_along_its_grippers_rail_as_far_as_the_rod_stretches() {
    let expected = lumped_stretch();
    let load = format!("loads: [(at: Far, force: ({LOAD}, 0, 0))]");
    let (_, free) = settled_tip(&straight_rod(&format!("gripper: None, {load}")));
    let (world, on_rail) = settled_tip(&straight_rod(&format!(
        "gripper: Some(({UNLIMITED}, slides_along: Some((2, 0, 0)))), {load}"
    )));
    println!(
        "stretch {:.4} mm free, {:.4} mm on the rail; the lumped rod's {:.4} mm",
        1e3 * (free.x - LENGTH),
        1e3 * (on_rail.x - LENGTH),
        1e3 * expected
    );
    for (end, x) in [("free", free.x), ("on the rail", on_rail.x)] {
        assert!(
            ((x - LENGTH) / expected - 1.0).abs() < 0.005,
            "the {end} end stretched {:.4} mm, not {:.4}",
            1e3 * (x - LENGTH),
            1e3 * expected
        );
    }
    // The gripper stayed where it started and holds the end across its rail.
    let gripper = world.dlo().gripper_position(&world.physics.bodies).unwrap();
    assert!(
        (gripper - Vector::new(LENGTH, 0.0, 0.3)).length() < 1e-6,
        "{gripper}"
    );
    assert!(
        world.gripper_gap() < 1e-5,
        "{} m across the rail",
        world.gripper_gap()
    );
    // Along its rail it carries nothing: the load goes into the clamp.
    let force = &world.gripper_wrenches()[..3];
    assert!(force[0].abs() < 1e-3 * LOAD, "{force:?}");
}

#[test]
fn a_gripper_holds_a_load_across_its_rail_and_reads_it_in_world_axes() {
    // The rail along y, the load along the rod: the gripper takes the load.
    let (world, tip) = settled_tip(&straight_rod(&format!(
        "gripper: Some(({UNLIMITED}, slides_along: Some((0, 1, 0)))),
         loads: [(at: Far, force: ({LOAD}, 0, 0))]"
    )));
    assert!(
        (tip.x - LENGTH).abs() < 1e-5,
        "the end moved {} m along the rod",
        tip.x - LENGTH
    );
    let force = &world.gripper_wrenches()[..3];
    println!("the gripper's force on the rope: {force:?} N");
    assert!(
        (force[0] + LOAD).abs() < 0.02 * LOAD && force[1].abs() < 1e-3 && force[2].abs() < 1e-3,
        "the gripper holds the load back along -x: {force:?}"
    );
}

/// The turn a driven clamp gives its rod's end, rad.
const TURN: f32 = 1.0;

#[test]
fn a_driven_clamp_turns_its_rods_end_while_the_end_slides_under_its_load() {
    let scene = common::inline_scene(&format!(
        "(
            physics: (gravity: (0, 0, 0)),
            other_rods: [(
                rod: (links: 20, length: {LENGTH}, radius: 0.005, fixed_end: (0, 0.3, 0.3),
                      direction: (1, 0, 0), shape: Straight, stretch: AxialRigidity({AXIAL})),
                far_end: Clamped,
                drive: Some((
                    keyframes: [(0, (0, 0, 0), (0, 0, 0)), (1, (0, 0, 0), ({TURN}, 0, 0))],
                    slides_along: Some((1, 0, 0)),
                )),
                loads: [(at: Far, force: ({LOAD}, 0, 0))],
            )],
            settle_seconds: 2,
        )"
    ));
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let rod = |world: &DloWorld| world.other_rods().rods()[0].clone();
    let last = *rod(&world).links().last().unwrap();
    let start = *world.physics.bodies[last].rotation();
    let steps = (2.0 / scene.physics.dt.get()).round() as usize;
    for _ in 0..steps {
        world.step_physics().unwrap_or_else(|e| panic!("{e}"));
    }
    let turned = (*world.physics.bodies[last].rotation() * start.inverse()).to_scaled_axis();
    let tip = rod(&world).point_at(&world.physics.bodies, LENGTH);
    println!(
        "the end turned {turned} rad; it slid {:.4} mm (the lumped rod's {:.4} mm)",
        1e3 * (tip.x - LENGTH),
        1e3 * lumped_stretch()
    );
    assert!(
        (turned - Vector::new(TURN, 0.0, 0.0)).length() < 0.01,
        "the end turned {turned}, not {TURN} rad about x"
    );
    assert!(
        ((tip.x - LENGTH) / lumped_stretch() - 1.0).abs() < 0.005,
        "the end slid {} m",
        tip.x - LENGTH
    );
    assert!(
        (tip.y - 0.3).abs() < 1e-5 && (tip.z - 0.3).abs() < 1e-5,
        "the rail holds the end across: {tip}"
    );
    let clamp = rod(&world).gripper_at(HeldEnd::Far).unwrap();
    let clamp_at = world.physics.bodies[clamp].translation();
    assert!(
        (clamp_at - Vector::new(LENGTH, 0.3, 0.3)).length() < 1e-6,
        "a drive that only turns leaves the clamp in place: {clamp_at}"
    );
}

#[test]
fn a_bad_rail_or_drive_is_refused_naming_its_field() {
    let refused = |text: &str, field: &str| {
        let err = Scene::from_ron_str("driven.ron", text).unwrap_err();
        assert_eq!(err.field(), Some(field), "{err}");
    };
    refused(
        "(gripper: Some((slides_along: Some((0, 0, 0)))))",
        "gripper.slides_along",
    );
    refused(
        "(gripper: Some((slides_along: Some((0, NaN, 0)))))",
        "gripper.slides_along",
    );
    let rod = "rod: (fixed_end: (0, 0.3, 0.3))";
    let start = "(0, (0, 0, 0), (0, 0, 0))";
    refused(
        &format!("(other_rods: [({rod}, drive: Some((keyframes: [{start}])))])"),
        "other_rods[0].drive",
    );
    refused(
        &format!(
            "(other_rods: [({rod}, far_end: Clamped,
              drive: Some((keyframes: [(0.5, (0, 0, 0), (0, 0, 0))])))])"
        ),
        "other_rods[0].drive.keyframes",
    );
    refused(
        &format!(
            "(other_rods: [({rod}, far_end: Clamped,
              drive: Some((keyframes: [{start}, (1, (0, 0, 0), (0, 0, 1)), (1, (0, 0, 0), (0, 0, 2))])))])"
        ),
        "other_rods[0].drive.keyframes",
    );
    // On a rail along x the end may turn about x only, and not be driven along it.
    for bad in ["(0, 0, 0), (0, 1, 0)", "(0.1, 0, 0), (0, 0, 0)"] {
        refused(
            &format!(
                "(other_rods: [({rod}, far_end: Clamped,
                  drive: Some((keyframes: [{start}, (1, {bad})], slides_along: Some((1, 0, 0)))))])"
            ),
            "other_rods[0].drive.keyframes[1]",
        );
    }
    refused(
        &format!(
            "(other_rods: [({rod}, far_end: Clamped,
              loads: [(at: Far, force: (1, 0, 0))])])"
        ),
        "other_rods[0].loads[0].at",
    );
    refused(
        &format!(
            "(other_rods: [({rod}, far_end: Clamped,
              drive: Some((keyframes: [(0, (0, 0, 0), (0, 0, 0)), (1, (0, 0, NaN), (0, 0, 0))])))])"
        ),
        "other_rods[0].drive.keyframes[1]",
    );
}
