//! Several rods in one scene (`other_rods`): a rope hanging across a rod rests on it, with or
//! without self-collision; a rod pinned at both ends keeps its ends where they started; a bad
//! rod is refused naming its field. And, ignored until it passes, a rope sliding along a rod
//! over its joints.

use crate::common;

use rapier_dlo::scene::Scene;
use rapier_dlo::sim::DloWorld;
use rapier3d::math::Vector;

const RADIUS: f32 = 0.005;

/// A soft 0.5 m rope clamped at (0, -0.2, 0.3) and held still by its gripper at the far end of a
/// 60° arc bulging up (its middle starts about 6 cm above its ends) that falls through and
/// hangs, with `rods` as the scene's `other_rods`.
fn hanging_rope(rods: &str, self_collision: bool) -> Scene {
    common::inline_scene(&format!(
        "(
            physics: (self_collision: {self_collision}),
            dlo: (fixed_end: (0, -0.2, 0.3), direction: (0, 1, 0), radius: {RADIUS},
                  stiffness: Rigidities(bending: 1e-4, twisting: 1e-4),
                  shape: Arc(bend_deg: 60, bulge: (0, 0, 1))),
            other_rods: [{rods}],
            settle_seconds: 3,
        )"
    ))
}

/// A stiff 0.3 m bar along x, clamped at one end, passing under the rope's middle with its
/// axis at `height`.
fn bar_at(height: f32) -> String {
    format!(
        "(rod: (links: 15, length: 0.3, radius: {RADIUS}, mass: Total(0.03),
                stiffness: Rigidities(bending: 10.0, twisting: 10.0),
                fixed_end: (-0.15, {BAR_Y}, {height}), direction: (1, 0, 0), shape: Straight))"
    )
}

/// Where the bar's axis runs, across the rope's plane (y, z).
const BAR_Y: f32 = 0.0385;

/// The rope's point nearest the line along x through (`BAR_Y`, `height`), and its distance
/// from that line.
fn nearest_to_bar(world: &DloWorld, height: f32) -> (Vector, f32) {
    let dlo = world.dlo();
    let length = dlo.constants().length;
    (0..=200)
        .map(|k| dlo.point_at(&world.physics.bodies, length * k as f32 / 200.0))
        .map(|p| (p, (p.y - BAR_Y).hypot(p.z - height)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn a_rope_hanging_across_a_rod_rests_on_it() {
    // The bar 4 cm below the rope's ends, across the rope's fall.
    let bar = 0.26;
    let free = DloWorld::new(&hanging_rope("", true)).unwrap_or_else(|e| panic!("{e}"));
    let (through, _) = nearest_to_bar(&free, bar);
    assert!(
        through.z < bar - 2.0 * RADIUS,
        "on its own the rope hangs at {} m where the bar would be: the bar at {bar} m would \
         not hold it",
        through.z
    );
    for self_collision in [true, false] {
        let world = DloWorld::new(&hanging_rope(&bar_at(bar), self_collision))
            .unwrap_or_else(|e| panic!("{e}"));
        let (rests, apart) = nearest_to_bar(&world, bar);
        println!(
            "self-collision {self_collision}: the rope crosses the bar {:.2} mm from its axis, \
             at height {:.2} mm; alone it hangs at {:.2} mm there",
            1e3 * apart,
            1e3 * rests.z,
            1e3 * through.z
        );
        // Resting on top: one diameter from the bar's axis, to the contact's tolerance.
        assert!(
            (apart - 2.0 * RADIUS).abs() < 1.0e-3,
            "the rope is {:.2} mm from the bar's axis, not {:.1}",
            1e3 * apart,
            2e3 * RADIUS
        );
        assert!(
            rests.z > bar,
            "it rests on the bar, not under it: z = {}",
            rests.z
        );
    }
}

#[test]
fn a_rod_pinned_at_both_ends_keeps_its_ends_and_sags() {
    let rod = "(rod: (links: 20, length: 0.4, near_end: Pinned, fixed_end: (-0.18, 0.3, 0.2),
                      direction: (1, 0, 0), shape: Arc(bend_deg: 40, bulge: (0, 0, -1))),
                far_end: Pinned)";
    let scene = hanging_rope(rod, true);
    let start = {
        let mut unsettled = scene.clone();
        unsettled.settle_seconds = rapier_dlo::scene::NonNegative::new(0.0).unwrap();
        let world = DloWorld::new(&unsettled).unwrap_or_else(|e| panic!("{e}"));
        let rod = &world.other_rods().rods()[0];
        [0.0, 0.2, 0.4].map(|s| rod.point_at(&world.physics.bodies, s))
    };
    let world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let rod = &world.other_rods().rods()[0];
    let now = [0.0, 0.2, 0.4].map(|s| rod.point_at(&world.physics.bodies, s));
    for (end, k) in [("near", 0), ("far", 2)] {
        let moved = (now[k] - start[k]).length();
        assert!(moved < 2e-4, "the {end} pin moved {:.3} mm", 1e3 * moved);
    }
    let sag = start[1].z - now[1].z;
    println!("the pinned rod's middle sagged {:.2} mm", 1e3 * sag);
    assert!(
        sag > 1e-3,
        "a pinned rod's middle falls under gravity: {sag} m"
    );
}

#[test]
fn a_bad_other_rod_is_refused_naming_its_field() {
    let text = "(other_rods: [(), (rod: (links: 10, length: 0.1, radius: 0.02))])";
    let err = Scene::from_ron_str("two_rods.ron", text).unwrap_err();
    assert_eq!(err.field(), Some("other_rods[1].rod.radius"), "{err}");
    let text = "(other_rods: [(rod: (fixed_end: (0, 0, NaN)))])";
    let err = Scene::from_ron_str("two_rods.ron", text).unwrap_err();
    assert_eq!(err.field(), Some("other_rods[0].rod.fixed_end"), "{err}");
    let many = vec!["()"; rapier_dlo::scene::bounds::MAX_OTHER_RODS + 1].join(", ");
    let err = Scene::from_ron_str("many.ron", &format!("(other_rods: [{many}])")).unwrap_err();
    assert_eq!(err.field(), Some("other_rods"), "{err}");
}

/// The bar's tilt along its length.
const TILT_DEG: f32 = 10.0;

/// A 0.4 m rope of friction `friction`, draped as an upside-down U over a stiff 0.6 m bar of
/// the same friction, 24 links of 2.5 cm, clamped at its upper end and tilted `TILT_DEG`
/// along its length; the rope hangs 0.15 m from the bar's middle, uphill.
fn draped_over_a_tilted_bar(friction: f32) -> Scene {
    let (sin, cos) = TILT_DEG.to_radians().sin_cos();
    // The bar's axis crosses the plane x = 0.15 cos at height 0.15 sin; the U's top is a
    // half circle 1 mm clear of the bar's surface there (the plane is 10° off the bar's
    // cross-section, which only widens the clearance along the rope's legs).
    let (x, z0, wrap) = (0.15 * cos, 0.15 * sin, 2.0 * RADIUS + 0.001);
    let leg = 0.5 * (0.4 - std::f32::consts::PI * wrap);
    let mut points = Vec::new();
    for k in 1..=5 {
        points.push([x, -wrap, z0 - leg + leg * k as f32 / 5.0]);
    }
    for k in 1..=8 {
        let a = std::f32::consts::PI * (1.0 - k as f32 / 8.0);
        points.push([x, wrap * a.cos(), z0 + wrap * a.sin()]);
    }
    for k in 1..=5 {
        points.push([x, wrap, z0 - leg * k as f32 / 5.0]);
    }
    let points: Vec<String> = points
        .iter()
        .map(|p| format!("({}, {}, {})", p[0], p[1], p[2]))
        .collect();
    common::inline_scene(&format!(
        "(
            physics: (dt: {dt}),
            dlo: (links: 30, length: 0.4, radius: {RADIUS}, mass: Total(0.02),
                  stiffness: Rigidities(bending: 1e-4, twisting: 1e-4), friction: {friction},
                  near_end: Free, fixed_end: ({x}, {y0}, {z1}), direction: (0, 0, 1),
                  shape: Polyline([{points}])),
            gripper: None,
            other_rods: [(rod: (links: 24, length: 0.6, radius: {RADIUS}, mass: Total(0.05),
                                stiffness: Rigidities(bending: 50.0, twisting: 50.0),
                                friction: {friction}, fixed_end: ({bx}, 0, {bz}),
                                direction: ({dx}, 0, {dz}), shape: Straight))],
            settle_seconds: 0,
        )",
        dt = 1.0 / 240.0,
        y0 = -wrap,
        z1 = z0 - leg,
        points = points.join(", "),
        bx = 0.3 * cos,
        bz = 0.3 * sin,
        dx = -cos,
        dz = -sin,
    ))
}

/// How far the draped rope's centre of mass moves along the bar, downhill, in `seconds`.
fn slide_down_the_bar(friction: f32, seconds: f32) -> f32 {
    let mut world =
        DloWorld::new(&draped_over_a_tilted_bar(friction)).unwrap_or_else(|e| panic!("{e}"));
    // Its links weigh the same: the mean of their centres.
    let middle = |world: &DloWorld| {
        let links = world.dlo().links();
        let sum: Vector = links
            .iter()
            .map(|l| world.physics.bodies[*l].translation())
            .sum();
        sum / links.len() as f32
    };
    let start = middle(&world);
    let periods = (seconds / world.control_period()).round() as usize;
    for _ in 0..periods {
        world.step_command(&[]).unwrap_or_else(|e| panic!("{e}"));
    }
    let (sin, cos) = TILT_DEG.to_radians().sin_cos();
    (start - middle(&world)).dot(Vector::new(cos, 0.0, sin))
}

/// What a rope sliding along a rod should do, and does not yet: the end cap of each of the
/// bar's links, which lies inside the next link, catches it at the first joint (it slides 25
/// mm, not 213; over a smooth cylinder it slides the full distance). Run with `--ignored`;
/// docs/scenes.md, "other_rods".
#[test]
#[ignore = "a rod's joints catch a rope sliding along it (docs/scenes.md)"]
fn a_frictionless_rope_slides_over_a_rods_joints_as_down_a_smooth_slope() {
    let seconds = 0.5;
    let slid = slide_down_the_bar(0.0, seconds);
    // Frictionless on a 10° slope: the centre of mass moves g sin 10° t² / 2 along it, 0.21 m,
    // over eight of the bar's joints.
    let expected = 0.5 * 9.81 * TILT_DEG.to_radians().sin() * seconds * seconds;
    println!(
        "frictionless: slid {:.1} mm in {seconds} s, g sin 10° t² / 2 = {:.1} mm",
        1e3 * slid,
        1e3 * expected
    );
    assert!(
        (slid - expected).abs() < 0.05 * expected,
        "slid {slid} m, not {expected} m: the joints caught it"
    );
}
