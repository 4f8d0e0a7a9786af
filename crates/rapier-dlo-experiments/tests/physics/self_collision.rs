//! The rope collides with itself: a coil dropped on a table piles up instead of sinking into
//! itself (a rope thicker than its links too), and a rope dragged across itself rides over
//! instead of passing through.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::scene::curve::segment_distance;
use rapier_dlo::scene::{InitialShape, Positive};
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;

/// How far two links may sink into each other, m (15% of the diameter). The coil's turns come
/// to rest 0.9 mm inside each other: Rapier lets a contact penetrate by its allowed linear
/// error (0.5 mm at the scenes' length unit) before pushing back, and its soft contacts give a
/// little more under the weight of the turns above.
const TOLERANCE: f32 = 1.5e-3;

/// The shipped coil scene (a soft 1 m rope that starts as a helix of two turns standing on
/// a table), with self-collision on or off.
fn coil_scene(self_collision: bool) -> Scene {
    let mut scene = common::shipped_scene("coil.ron");
    scene.physics.self_collision = self_collision;
    scene
}

/// Drops the coil and lets it come to rest; returns the closest approach of two links that can
/// touch at rest, the largest link speed then, and how far the lowest link centre sits above
/// the table.
fn drop_coil(scene: &Scene) -> (f32, f32, f32) {
    let mut world = DloWorld::new(scene).unwrap();
    for _ in 0..100 {
        world.step_command(&[]).unwrap();
    }
    let bodies = &world.physics.bodies;
    let links = world.dlo().links();
    let speed = links
        .iter()
        .map(|h| bodies[*h].linvel().length())
        .fold(0.0, f32::max);
    let lowest = links
        .iter()
        .map(|h| bodies[*h].translation().z)
        .fold(f32::MAX, f32::min);
    let (_, _, closest) = world.dlo().closest_self_approach(bodies).unwrap();
    (closest, speed, lowest)
}

/// Drops the coil of `scene` and checks that it comes to rest on the table and on itself: still,
/// no link sunk into the table, and no two links that can touch inside each other.
fn assert_rests_on_itself(scene: &Scene, label: &str) {
    let radius = scene.dlo.radius.get();
    let (closest, speed, lowest) = drop_coil(scene);
    println!("{label}: closest {closest:.5} m, speed {speed:.4} m/s, lowest {lowest:.5}");
    assert!(
        speed < 0.01,
        "{label}: the coil is still moving at {speed} m/s"
    );
    assert!(
        lowest > radius - TOLERANCE,
        "{label}: a link sank into the table ({lowest} m)"
    );
    assert!(
        closest >= 2.0 * radius - TOLERANCE,
        "{label}: two links came to rest {closest} m apart, inside each other \
         (diameter {} m)",
        2.0 * radius
    );
}

#[test]
fn a_coil_dropped_on_a_table_rests_on_itself() {
    assert_rests_on_itself(&coil_scene(true), "self-collision on");
    // The same drop without self-collision sinks through itself: the check above can fail.
    let diameter = 2.0 * coil_scene(true).dlo.radius.get();
    let (through, _, _) = drop_coil(&coil_scene(false));
    println!("self-collision off: closest {through:.5} m");
    assert!(
        through < diameter - TOLERANCE,
        "without self-collision the coil should pass through itself ({through} m)"
    );
}

#[test]
fn a_coil_of_a_rope_thicker_than_its_links_rests_on_itself() {
    // The coil's 25 mm links on a rope 35 mm thick, in turns 5 cm apart: links up to three
    // apart along the rope (closer than a hairpin) never touch each other, the turns do.
    let mut scene = coil_scene(true);
    let radius = 0.0175;
    scene.dlo.radius = Positive::new(radius).unwrap();
    if let InitialShape::Helix { pitch, .. } = &mut scene.dlo.shape {
        *pitch = Positive::new(0.05).unwrap();
    }
    scene.dlo.fixed_end[2] = radius + 0.0005;
    assert_rests_on_itself(&scene, "a rope thicker than its links");
}

/// A soft rope lying on the table, nearly straight; its gripper, 3 cm above the table, drags
/// the far end round in a loop and across the near part, close to the clamp, and on: the
/// links behind the gripper must cross the near part where it lies.
fn drag_scene(self_collision: bool) -> rapier_dlo::Scene {
    common::inline_scene(&format!(
        "(
            physics: (self_collision: {self_collision}),
            dlo: (links: 20, length: 0.5, radius: 0.005, mass: Total(0.047),
                  stiffness: Rigidities(bending: 0.0002, twisting: 0.0002), damping_time: 0.1,
                  friction: 0.5, fixed_end: (0, 0, 0.0055), direction: (1, 0, 0),
                  shape: Arc(bend_deg: 20, bulge: (0, 1, 0))),
            gripper: (speed_limit: 0.1),
            obstacles: [Table(center: (0, 0), top: 0, size: (1.5, 1.5), thickness: 0.05,
                              friction: 0.4)],
            control_rate_hz: 10,
            settle_seconds: 1,
            duration: 12,
            motion: Waypoints([(1, (0.49, 0.0, 0.03)), (4, (0.25, 0.22, 0.03)),
                               (7, (0.08, 0.12, 0.03)), (10, (0.08, -0.12, 0.03)),
                               (12, (0.15, -0.2, 0.03))]),
        )"
    ))
}

/// The link axes of a world, as segments.
fn axes(world: &DloWorld) -> Vec<(Vector, Vector)> {
    let h = 0.5 * world.dlo().constants().link_length;
    world
        .dlo()
        .links()
        .iter()
        .map(|l| {
            let pose = world.physics.bodies[*l].position();
            (
                *pose * Vector::new(-h, 0.0, 0.0),
                *pose * Vector::new(h, 0.0, 0.0),
            )
        })
        .collect()
}

/// Whether two segments cross in the table's plane (their xy projections intersect).
fn cross_in_plane((a0, a1): (Vector, Vector), (b0, b1): (Vector, Vector)) -> bool {
    let side =
        |p: Vector, q: Vector, r: Vector| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    side(a0, a1, b0) * side(a0, a1, b1) < 0.0 && side(b0, b1, a0) * side(b0, b1, a1) < 0.0
}

/// Drags the rope across itself; returns, over every sample, how many samples had a crossing
/// (two links that are not neighbours crossing in the table's plane), the smallest 3D gap
/// between the axes of two crossing links, and whether the rope still crossed itself at the
/// end.
fn drag_across(self_collision: bool) -> (usize, f32, bool) {
    let scene = drag_scene(self_collision);
    let (mut crossed, mut smallest, mut at_end) = (0, f32::MAX, false);
    rapier_dlo_experiments::scripted::run_scripted(&scene, &Default::default(), |world| {
        let axes = axes(world);
        let mut crossing = false;
        for (i, a) in axes.iter().enumerate() {
            for b in axes.iter().skip(i + 2) {
                if cross_in_plane(*a, *b) {
                    crossing = true;
                    smallest = smallest.min(segment_distance(*a, *b));
                }
            }
        }
        crossed += usize::from(crossing);
        at_end = crossing;
    })
    .unwrap();
    (crossed, smallest, at_end)
}

#[test]
fn a_rope_dragged_across_itself_rides_over_it() {
    let diameter = 0.01;
    let (crossed, smallest, at_end) = drag_across(true);
    println!(
        "self-collision on: {crossed} samples crossing, smallest gap {smallest:.5} m, crossing at the end: {at_end}"
    );
    assert!(
        crossed > 10,
        "the drag should bring the rope across itself ({crossed} samples)"
    );
    assert!(
        at_end,
        "the crossing was lost: the rope passed through itself or slid off"
    );
    assert!(
        smallest >= diameter - TOLERANCE,
        "crossing links came {smallest} m apart, inside each other (diameter {diameter} m)"
    );
    // Without self-collision the dragged links pass through the near half.
    let (_, through, _) = drag_across(false);
    println!("self-collision off: smallest gap {through:.5} m");
    assert!(
        through < diameter - TOLERANCE,
        "without self-collision the rope should pass through itself ({through} m)"
    );
}
