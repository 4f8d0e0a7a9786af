//! Extreme but well-formed scenes: each is refused with a typed error naming the field, or it
//! runs and either keeps every physical invariant or stops with the broken one named. None
//! ends "ok" with broken physics.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::sim::SimError;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::{RunSummary, run_scripted};

/// What a row of the table must do.
#[derive(Debug, PartialEq)]
enum Expect {
    /// Refused while loading, naming this field.
    Refused(String),
    /// Runs to the end with every invariant within tolerance.
    Holds,
    /// Stops with this invariant (or `non-finite`) named, in settling or in the run.
    Breaks(&'static str),
}

const BASE: &str = include_str!("../../../../scenes/free_motion.ron");
const TABLE_SCENE: &str = include_str!("../../../../scenes/obstacles.ron");

/// The base scene shortened to 3 s, with `(from, to)` text replacements.
fn variant(base: &str, edits: &[(&str, &str)]) -> String {
    let mut text = base
        .replace("duration: 60.0", "duration: 3.0")
        .replace("duration: 40.0", "duration: 3.0");
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "edit target `{from}` not in the base scene"
        );
        text = text.replacen(from, to, 1);
    }
    text
}

fn outcome(text: &str) -> (Expect, Option<RunSummary>) {
    let scene = match Scene::from_ron_str("extreme.ron", text) {
        Ok(s) => s,
        Err(e) => {
            return (Expect::Refused(e.field().unwrap_or("?").to_string()), None);
        }
    };
    match run_scripted(&scene, &RunOptions::default(), |_| {}) {
        Ok(summary) => {
            let tol = &scene.invariants;
            let r = summary.invariants;
            match &summary.blow_up {
                None => {
                    assert!(
                        r.joint_gap_m <= tol.joint_gap.get()
                            && r.weld_gap_m <= tol.weld_gap.get()
                            && r.weld_angle_deg <= tol.weld_angle_deg.get()
                            && r.nail_drift_m <= tol.nail_drift.get()
                            && r.link_speed_m_s <= tol.link_speed.get(),
                        "an ok run beyond tolerance: {r:?}"
                    );
                    (Expect::Holds, Some(summary))
                }
                Some(msg) => (Expect::Breaks(broken_name(msg)), Some(summary)),
            }
        }
        Err(SimError::Invariant { invariant, .. }) => (Expect::Breaks(invariant), None),
        Err(SimError::NonFinite { .. }) => (Expect::Breaks("non-finite"), None),
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

fn broken_name(msg: &str) -> &'static str {
    for name in [
        "joint_gap",
        "weld_gap",
        "weld_angle_deg",
        "nail_drift",
        "link_speed",
    ] {
        if msg.contains(&format!("`invariants.{name}`")) {
            return name;
        }
    }
    assert!(msg.contains("non-finite"), "{msg}");
    "non-finite"
}

#[test]
fn extreme_scenes_are_refused_or_hold_their_invariants() {
    let light = ("mass: Total(0.047)", "mass: Total(0.002)");
    let rows: Vec<(&str, String, Expect)> = vec![
        ("shipped", variant(BASE, &[]), Expect::Holds),
        (
            "one link held at both ends",
            variant(
                BASE,
                &[
                    ("links: 20", "links: 1"),
                    ("bend_deg: 60.0", "bend_deg: 1.0"),
                ],
            ),
            // The gripper stalls where it would pull the link out of its clamp (before the
            // force-limited gripper, the weld opened).
            Expect::Holds,
        ),
        (
            "two links",
            variant(BASE, &[("links: 20", "links: 2")]),
            Expect::Breaks("weld_angle_deg"),
        ),
        (
            "dt 0.5 s",
            variant(
                BASE,
                &[
                    ("dt: 0.016666668", "dt: 0.5"),
                    ("control_rate_hz: 10.0", "control_rate_hz: 2.0"),
                ],
            ),
            // Each step moves the gripper 5 cm: it stalls where its grasp slips (the weld
            // opened before).
            Expect::Holds,
        ),
        (
            "light rope on a table at dt 0.1",
            variant(TABLE_SCENE, &[light, ("dt: 0.016666668", "dt: 0.1")]),
            Expect::Holds,
        ),
        (
            "light rope on a table at dt 0.05",
            variant(
                TABLE_SCENE,
                &[
                    light,
                    ("dt: 0.016666668", "dt: 0.05"),
                    ("control_rate_hz: 10.0", "control_rate_hz: 20.0"),
                ],
            ),
            Expect::Holds,
        ),
        (
            "waypoints outside the workspace",
            variant(
                BASE,
                &[("(6.0,  (0.40,  0.10, 0.35))", "(1.0,  (3.0,  2.0, -4.0))")],
            ),
            // Dragged towards a point 5 m away, the rope goes taut and its grasp slips: the
            // gripper stops (the weld opened before the slip stopped every gripper).
            Expect::Holds,
        ),
        (
            "1000 m/s velocity segments",
            variant(
                BASE,
                &[
                    (
                        "motion: Waypoints([",
                        "motion: Velocities([(1.0, (1000.0, 0.0, 0.0)), (1.0, (0.0, -1000.0, 0.0))]),\n/*",
                    ),
                    ("]),\n)", "]),*/\n)"),
                ],
            ),
            // Limited to 0.1 m/s, the gripper runs out of rope and stalls (the weld opened
            // before).
            Expect::Holds,
        ),
        (
            "a 1 mm rope",
            variant(
                BASE,
                &[
                    ("length: 0.5", "length: 0.001"),
                    ("radius: 0.005", "radius: 0.00002"),
                ],
            ),
            // Stalled, the gripper no longer opens the weld's gap; its angle still goes.
            Expect::Breaks("weld_angle_deg"),
        ),
        (
            "100 million seconds of settling",
            variant(
                BASE,
                &[("settle_seconds: 2.0", "settle_seconds: 100000000.0")],
            ),
            Expect::Refused("settle_seconds".into()),
        ),
        (
            "dt 1e-8 at 10 Hz control",
            variant(BASE, &[("dt: 0.016666668", "dt: 0.00000001")]),
            Expect::Refused("physics.dt".into()),
        ),
        (
            "10^11 features",
            variant(BASE, &[("count: 10", "count: 100000000000")]),
            Expect::Refused("features.count".into()),
        ),
    ];
    let mut wrong = String::new();
    for (name, text, expect) in rows {
        let (got, _) = outcome(&text);
        if got != expect {
            wrong.push_str(&format!("{name}: expected {expect:?}, got {got:?}\n"));
        }
    }
    assert!(wrong.is_empty(), "{wrong}");
}

/// Random valid scenes (rope size, mass, stiffness, step, a ball in the way, random waypoints)
/// run for 2 s: every run that ends without a failure kept every invariant within tolerance,
/// and every failure is a typed error naming the invariant or the non-finite state.
#[test]
fn random_scenes_never_end_ok_with_broken_physics() {
    use rapier_dlo::common::rng::Rng;
    use rapier_dlo::scene::{Count, Mass, Motion, NonNegative, Obstacle, Positive, Stiffness};
    let mut rng = Rng::new(7);
    let (mut held, mut broke) = (0, 0);
    for i in 0..24 {
        let mut scene = common::shipped_scene("free_motion.ron");
        let links = 2 + rng.below(30);
        let length = rng.range(0.1, 0.8) as f32;
        scene.dlo.links = Count::new(links).unwrap();
        scene.dlo.length = Positive::new(length).unwrap();
        scene.dlo.radius = Positive::new(0.2 * length / links as f32).unwrap();
        scene.dlo.mass = Mass::Total(Positive::new(rng.range(0.002, 0.2) as f32).unwrap());
        let bending = 10f64.powf(rng.range(-4.0, 0.0)) as f32;
        scene.dlo.stiffness = Stiffness::Rigidities {
            bending: Positive::new(bending).unwrap(),
            twisting: Positive::new(0.8 * bending).unwrap(),
        };
        let dt = [1.0 / 120.0, 1.0 / 60.0, 1.0 / 30.0, 0.05, 0.1][rng.below(5)];
        scene.physics.dt = Positive::new(dt).unwrap();
        scene.settle_seconds = NonNegative::new(1.0).unwrap();
        scene.duration = NonNegative::new(2.0).unwrap();
        scene.dlo.shape = rapier_dlo::scene::InitialShape::Arc {
            bend_deg: Positive::new(60.0).unwrap(),
            bulge: [0.0, 0.0, -1.0],
        };
        scene.obstacles = vec![Obstacle::Ball {
            center: [
                rng.range(0.0, length as f64) as f32,
                rng.range(-0.05, 0.05) as f32,
                rng.range(0.15, 0.3) as f32,
            ],
            radius: Positive::new(rng.range(0.01, 0.08) as f32).unwrap(),
            friction: NonNegative::new(0.5).unwrap(),
            rotation: Default::default(),
            motion: None,
        }];
        let mut point = || {
            [
                rng.range(0.0, 0.6) as f32,
                rng.range(-0.3, 0.3) as f32,
                rng.range(0.0, 0.6) as f32,
            ]
        };
        scene.motion = Some(Motion::Waypoints(vec![
            (0.5, point()),
            (1.2, point()),
            (2.0, point()),
        ]));
        let text = ron::to_string(&scene).unwrap();
        match outcome(&text).0 {
            Expect::Refused(field) => {
                // Only a rope too short for its arc between the ends may be refused.
                assert!(field.starts_with("dlo"), "scene {i} refused at {field}");
            }
            Expect::Holds => held += 1,
            Expect::Breaks(_) => broke += 1,
        }
    }
    // Both outcomes occur, so the check is not vacuous.
    assert!(held > 0 && broke > 0, "held {held}, broke {broke}");
}
