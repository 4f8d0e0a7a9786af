//! A rod twisted past Greenhill's critical twist buckles, and held short of it stays straight,
//! at the critical twist of the continuous rod and not at one the discretisation moves.

use crate::common;

use rapier_dlo::sim::DloWorld;

const LENGTH: f32 = 1.0;
/// Bending rigidity `E I`, N m²: the suite's twist rod (E = 1 MPa, r = 1 cm).
const BENDING: f32 = 7.854e-3;
/// Twisting rigidity `G J` with `G = E / 3`, `J = 2 I`: two thirds of `E I`, so the springs
/// are not isotropic (for `G J = E I` the twisting and bending torques never mix).
const TWISTING: f32 = BENDING * 2.0 / 3.0;
/// Greenhill's critical moment of a rod clamped at both ends, without tension:
/// `M L / B = 2.861 pi`.
const GREENHILL: f32 = 2.861 * std::f32::consts::PI;
/// The control rate, Hz, and the seconds of the ramp to the held twist and of the hold.
const RATE: f32 = 60.0;
const RAMP: f32 = 3.0;
const HOLD: f32 = 5.0;

/// The largest distance of a link centre from the rod's straight axis, m.
fn sideways(world: &DloWorld) -> f32 {
    let bodies = &world.physics.bodies;
    world
        .dlo()
        .links()
        .iter()
        .map(|h| {
            let p = bodies[*h].translation();
            (p.y * p.y + p.z * p.z).sqrt()
        })
        .fold(0.0, f32::max)
}

/// Twists a rod of `links` links, clamped at its near end and held at its far end by a gripper
/// on a rail along the rod (so the end may draw in as it buckles), to `level` times the critical
/// twist `M L / G J`, easing in over `RAMP` s, and holds it `HOLD` s. Returns its sideways offset
/// halfway through the hold and at its end, m.
fn sideways_held_at(level: f32, links: usize) -> (f32, f32) {
    let twist = level * GREENHILL * BENDING / TWISTING;
    let scene = common::inline_scene(&format!(
        "(
            physics: (dt: {dt}, gravity: (0, 0, 0)),
            dlo: (links: {links}, length: {LENGTH}, radius: 0.01, mass: Total(0.0314),
                  stiffness: Rigidities(bending: {BENDING}, twisting: {TWISTING}),
                  damping_time: 0, velocity_damping: 0.5,
                  fixed_end: (0, 0, 0), direction: (1, 0, 0),
                  shape: Arc(bend_deg: 0.05, bulge: (0, 0, 1))),
            gripper: Some((kind: SixDof, speed_limit: None, max_force: None, max_torque: None,
                           slides_along: Some((1, 0, 0)))),
            control_rate_hz: {RATE}, settle_seconds: 0,
        )",
        dt = 1.0 / (4.0 * RATE),
    ));
    let mut world = DloWorld::new(&scene).unwrap_or_else(|e| panic!("{e}"));
    let ramp_steps = (RAMP * RATE) as usize;
    for i in 0..ramp_steps {
        // The twist's rate on a smooth ramp, 1 - cos: it starts and ends at rest.
        let phase = std::f32::consts::TAU * (i as f32 + 0.5) / ramp_steps as f32;
        let rate = twist / RAMP * (1.0 - phase.cos());
        world
            .step_command(&[0.0, 0.0, 0.0, rate, 0.0, 0.0])
            .unwrap_or_else(|e| panic!("{e}"));
    }
    let hold_steps = (HOLD * RATE) as usize;
    let mut halfway = 0.0;
    for i in 0..hold_steps {
        world
            .step_command(&[0.0; 6])
            .unwrap_or_else(|e| panic!("{e}"));
        if i + 1 == hold_steps / 2 {
            halfway = sideways(&world);
        }
    }
    let end = sideways(&world);
    println!(
        "{links} links at {level:.2} of the critical twist: sideways {:.3e} m halfway, {:.3e} m at the end",
        halfway, end
    );
    (halfway, end)
}

#[test]
fn a_rod_buckles_past_greenhills_twist_and_not_short_of_it() {
    // The rod starts bent by 1e-4 of its length. Before the joint springs exerted their
    // energy's torque (`Dlo::prepare_step`), the 25-link rod buckled at 0.96 of the
    // critical twist and the 50-link one at 0.96 and 0.98: the error is first order in the
    // link length.
    for links in [25, 50] {
        for level in [0.96, 0.98] {
            let (halfway, end) = sideways_held_at(level, links);
            assert!(
                end < 2e-3 && end < 1.1 * halfway,
                "{links} links held at {level} of the critical twist buckled: \
                 {halfway:.2e} m sideways, then {end:.2e} m"
            );
        }
        for level in [1.02, 1.04] {
            let (_, end) = sideways_held_at(level, links);
            assert!(
                end > 0.05,
                "{links} links held at {level} of the critical twist stayed straight ({end:.2e} m)"
            );
        }
    }
}
