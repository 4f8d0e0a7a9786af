//! A blow-up is caught where it happens. Rapier 0.36 quarantines a body whose state goes
//! non-finite: it rolls the pose back to the last finite one and disables the body. Positions
//! therefore stay finite, and a check of positions alone would let the run go on "ok" with a
//! frozen link; the simulation layer checks the bodies' state instead.

use crate::common;

use rapier_dlo::sim::{DloWorld, SimError};
use rapier3d::math::Vector;

#[test]
fn a_poisoned_link_stops_the_run_at_that_step() {
    let scene = common::shipped_scene("free_motion.ron");
    let mut world = DloWorld::new(&scene).unwrap();
    for _ in 0..5 {
        world.step_command(&[0.0; 3]).unwrap();
    }
    let link = world.dlo().links()[7];
    let before = world.steps();
    world.physics.bodies[link].set_linvel(Vector::new(f32::NAN, 0.0, 0.0), true);
    let err = world.step_physics().unwrap_err();
    let SimError::NonFinite { step, what, .. } = &err else {
        panic!("expected a non-finite error, got {err}");
    };
    assert_eq!(*step as u64, before + 1, "{err}");
    assert!(what.contains("quarantined"), "{err}");
    // What a position-only check would have seen: every position still finite, the link
    // disabled by Rapier.
    assert!(!world.physics.bodies[link].is_enabled());
    let length = world.dlo().constants().length;
    assert!(
        world
            .dlo()
            .point_at(&world.physics.bodies, length)
            .is_finite()
    );
    assert!(world.features().iter().all(|p| p.is_finite()));
}

#[test]
fn a_failure_while_settling_says_so_and_is_counted_back_from_time_zero() {
    let mut scene = common::shipped_scene("free_motion.ron");
    // An absurd gravity (the largest a scene accepts) tears the rod within the first steps.
    scene.physics.gravity = [0.0, 0.0, -1e5];
    match DloWorld::new(&scene) {
        Err(
            e @ (SimError::NonFinite { step, time, .. } | SimError::Invariant { step, time, .. }),
        ) => {
            assert!(step < 0 && time < 0.0, "step {step}, t = {time}");
            assert!(e.to_string().contains("while settling"), "{e}");
        }
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => panic!("a gravity of 1e5 m/s^2 should tear the rod"),
    }
}

#[test]
fn a_panic_inside_the_engine_is_an_error_of_the_run() {
    use rapier_dlo::scene::{NonNegative, Obstacle, Positive};
    use rapier_dlo::sim::{RapierSets, obstacle_collider};
    // An app's own collider far beyond what a scene may describe (a table 1e30 m long, found by
    // the fuzz test): parry's contact query panics on it (index out of bounds in its EPA).
    let mut scene = common::shipped_scene("task3_u_shape.ron");
    scene.obstacles.clear();
    scene.settle_seconds = NonNegative::new(0.0).unwrap();
    let table = Obstacle::Table {
        center: [0.2, 0.0],
        top: 0.0,
        size: [Positive::new(1e30).unwrap(), Positive::new(1.0).unwrap()],
        thickness: Positive::new(0.05).unwrap(),
        friction: NonNegative::new(0.4).unwrap(),
        rotation: Default::default(),
        motion: None,
    };
    let huge = move |sets: &mut RapierSets<'_>| {
        sets.colliders.insert(obstacle_collider(&table).unwrap());
    };
    let err = match DloWorld::with_setup(&scene, &huge) {
        Err(e) => e,
        Ok(mut world) => loop {
            if let Err(e) = world.step_command(&[0.01, 0.0, 0.0]) {
                break e;
            }
            assert!(world.time() < 5.0, "no failure within 5 s");
        },
    };
    assert!(matches!(err, SimError::Engine { .. }), "{err}");
    assert!(err.is_physics_failure());
}
