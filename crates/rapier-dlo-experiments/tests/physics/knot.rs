//! A rope tied in a loose overhand knot and pulled tight holds its knot: its strands press on
//! each other instead of passing through, the knot's loop shrinks, and the physics holds.

use crate::common;

/// How far two strands may sink into each other, m: half the 6 mm rope. Pulled tight, the
/// knot's strands press 1-2.4 mm into each other (Rapier's soft contacts under the pull; see
/// docs/physics.md); a strand passing through another takes the gap to 0.
const TOLERANCE: f32 = 3e-3;

/// What a pull measured: the closest two links that are not neighbours came over the whole
/// run, and the rope between the two strands that come closest (the knot's loop, in links) at
/// the start and at the end.
struct Pull {
    closest: f32,
    loop_at_start: usize,
    loop_at_end: usize,
}

fn pull(self_collision: bool) -> Result<Pull, rapier_dlo::sim::SimError> {
    let mut scene = common::shipped_scene("overhand_knot.ron");
    scene.physics.self_collision = self_collision;
    let mut closest = f32::MAX;
    let mut loops = Vec::new();
    let summary =
        rapier_dlo_experiments::scripted::run_scripted(&scene, &Default::default(), |w| {
            let (i, j, d) = w
                .dlo()
                .closest_self_approach(&w.physics.bodies)
                .expect("100 links");
            closest = closest.min(d);
            loops.push(j - i);
        })?;
    if let Some(why) = summary.blow_up {
        panic!("the pull was stopped: {why}");
    }
    Ok(Pull {
        closest,
        loop_at_start: loops[0],
        loop_at_end: *loops.last().expect("samples"),
    })
}

#[test]
fn an_overhand_knot_pulled_tight_holds() {
    let diameter = 2.0 * common::shipped_scene("overhand_knot.ron").dlo.radius.get();
    let knot = pull(true).unwrap_or_else(|e| panic!("the physics broke: {e}"));
    println!(
        "closest strands {:.2} mm (rope {:.0} mm); loop {} -> {} links",
        knot.closest * 1e3,
        diameter * 1e3,
        knot.loop_at_start,
        knot.loop_at_end
    );
    assert!(
        knot.closest >= diameter - TOLERANCE,
        "two strands came {} m apart: the knot passed through itself",
        knot.closest
    );
    // Measured: 31 links to 24.
    assert!(
        100 * knot.loop_at_end <= 85 * knot.loop_at_start,
        "the knot did not tighten: its loop went from {} to {} links",
        knot.loop_at_start,
        knot.loop_at_end
    );
    // Without self-collision nothing holds the knot's elastic strands: it springs open through
    // itself while settling and the invariant monitor stops it.
    assert!(
        pull(false).is_err(),
        "without self-collision the knot should not hold"
    );
}
