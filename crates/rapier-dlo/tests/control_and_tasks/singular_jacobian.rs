//! The controller survives singular Jacobians: zero, rank one, and a straight, taut DLO.
//! Every command is finite, every applied command within the speed limit, and the simulation
//! stays finite.

use crate::common;

use rapier_dlo::Feature;
use rapier_dlo::control::{AdaptiveController, AdaptiveParams, Controller, Goal, Observation};
use rapier_dlo::experiments::tasks;
use rapier_dlo::learn::{Normalisation, Rbfn};
use rapier_dlo::sim::{CommandLimits, DloWorld, SimError};
use rapier3d::math::Vector;

fn tiny_model(w: impl Fn(usize) -> f32) -> Rbfn {
    let (m, q) = (10, 4);
    let nrm = Normalisation {
        phi_mean: vec![0.0; 3 * m],
        phi_scale: 1.0,
        phi_scale_orientation: 1.0,
        xdot_scale: 1.0,
        rdot_scale: 1.0,
        rdot_scale_angular: 1.0,
    };
    let mut model = Rbfn::new(
        &rapier_dlo::learn::Layout::paper(m),
        nrm,
        vec![0.0; q * 3 * m],
        vec![10.0; q],
    );
    for (i, v) in model.w.iter_mut().enumerate() {
        *v = w(i);
    }
    model
}

#[test]
fn zero_and_rank_one_jacobians_give_finite_bounded_commands() {
    let q = 4;
    let goal = Goal {
        feature: Feature::new(5).unwrap(),
        position: Vector::new(0.1, 0.2, 0.3),
        velocity: Vector::new(0.01, 0.0, 0.0),
    };
    let limits = CommandLimits {
        speed_limit: Some(0.1),
        ..CommandLimits::default()
    };
    let features = vec![0.05f32; 30];
    let velocities = vec![0.01f32; 30];
    // Zero model; a model whose feature-5 Jacobian has only its (x, x) entry.
    for model in [
        tiny_model(|_| 0.0),
        tiny_model(|i| if i / q == 4 * 9 { 1.0 } else { 0.0 }),
    ] {
        for online_update in [false, true] {
            let params = AdaptiveParams {
                online_update,
                ..AdaptiveParams::default()
            };
            let mut controller = AdaptiveController::new(model.clone(), params);
            for k in 0..50 {
                let obs = Observation {
                    time: k as f64 * 0.1,
                    period: 0.1,
                    features: &features,
                    feature_velocities: &velocities,
                    last_command: &[0.02, -0.01, 0.0],
                    gripper_poses: &[0.0; 3],
                    locked: &[false; 3],
                    gripper_wrenches: &[],
                };
                let mut u = [0.0f32; 3];
                controller.command(&obs, &goal, &mut u).unwrap();
                assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
                let applied = limits.apply(Vector::ZERO, Vector::from_array(u), 0.1);
                assert!(applied.length() <= 0.1 + 1e-6, "{applied:?}");
            }
        }
    }
}

#[test]
fn straight_taut_rope_keeps_commands_bounded_and_simulation_finite() {
    let (scene, model) = common::task_with_model("task1_fixed_target.ron", 3.0, 10.0);
    let limit = common::speed_limit(&scene);
    let mut world = DloWorld::new(&scene).unwrap();
    // Pull the DLO straight: the gripper to 99.8% of its length from the fixed end.
    for _ in 0..30 {
        let r = world.gripper_position().unwrap();
        let target = Vector::new(0.499, 0.0, 0.3);
        world
            .step_command(&((target - r) / 0.3).to_array())
            .unwrap();
    }
    let straight = world.features()[4];
    assert!(
        (straight.z - 0.3).abs() < 0.03,
        "the DLO should be nearly straight: {straight}"
    );
    let mut controller =
        AdaptiveController::new(model, tasks::adaptive_params(&scene, true).unwrap());
    // A goal beyond reach along the taut direction: the Jacobian is singular there.
    let goal = Goal::point(Feature::new(5).unwrap(), Vector::new(0.35, 0.0, 0.3));
    let mut last = Vector::ZERO;
    for k in 0..100 {
        let obs = Observation {
            time: k as f64 * 0.1,
            period: 0.1,
            features: world.flat_features(),
            feature_velocities: world.flat_feature_velocities(),
            last_command: &last.to_array(),
            gripper_poses: &[0.0; 3],
            locked: &[false; 3],
            gripper_wrenches: &[],
        };
        let mut u = [0.0f32; 3];
        controller.command(&obs, &goal, &mut u).unwrap();
        assert!(u.iter().all(|v| v.is_finite()), "step {k}: {u:?}");
        let applied = match world.step_command(&u) {
            Ok(applied) => Vector::from_slice(applied),
            // Pulling a taut rope further stretches the weld: the monitor stops the run with
            // the invariant named instead of letting it go on with broken physics.
            Err(SimError::Invariant { invariant, .. }) => {
                assert_eq!(invariant, "weld_gap", "step {k}");
                break;
            }
            Err(e) => panic!("step {k}: {e}"),
        };
        assert!(
            applied.length() as f64 <= limit + 1e-6,
            "step {k}: {applied:?}"
        );
        last = applied;
        assert!(world.features().iter().all(|p| p.is_finite()));
    }
}
