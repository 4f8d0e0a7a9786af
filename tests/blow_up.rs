//! A blow-up is caught where it happens. Rapier 0.36 quarantines a body whose state goes
//! non-finite: it rolls the pose back to the last finite one and disables the body. Positions
//! therefore stay finite, and a check of positions alone would let the run go on "ok" with a
//! frozen link; the simulation layer checks the bodies' state instead.

mod common;

use rapier_dlo::sim::{DloWorld, SimError};
use rapier3d::math::Vector;

#[test]
fn a_poisoned_link_stops_the_run_at_that_step() {
    let scene = common::shipped_scene("free_motion.ron");
    let mut world = DloWorld::new(&scene).unwrap();
    for _ in 0..5 {
        world.step_control(Vector::ZERO).unwrap();
    }
    let link = world.dlo().links()[7];
    let before = world.steps();
    world.bodies[link].set_linvel(Vector::new(f32::NAN, 0.0, 0.0), true);
    let err = world.step_physics().unwrap_err();
    let SimError::NonFinite { step, what, .. } = &err else {
        panic!("expected a non-finite error, got {err}");
    };
    assert_eq!(*step as u64, before + 1, "{err}");
    assert!(what.contains("quarantined"), "{err}");
    // What a position-only check would have seen: every position still finite, the link
    // disabled by Rapier.
    assert!(!world.bodies[link].is_enabled());
    let length = world.dlo().constants().length;
    assert!(world.dlo().point_at(&world.bodies, length).is_finite());
    assert!(world.features().iter().all(|p| p.is_finite()));
}

#[test]
fn a_blow_up_while_settling_is_counted_back_from_time_zero() {
    let mut scene = common::shipped_scene("free_motion.ron");
    // An absurd gravity blows the rod up within the first steps of settling.
    scene.physics.gravity = [0.0, 0.0, -1e30];
    match DloWorld::new(&scene) {
        Err(SimError::NonFinite { step, time, .. }) => {
            assert!(step < 0 && time < 0.0, "step {step}, t = {time}");
        }
        Err(e) => panic!("unexpected error: {e}"),
        Ok(_) => panic!("a gravity of 1e30 m/s^2 should blow the rod up"),
    }
}
