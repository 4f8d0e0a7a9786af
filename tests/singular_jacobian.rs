//! The controller survives singular Jacobians: zero, rank one, and a straight, taut DLO.
//! Every command is finite and within the speed limit, and the simulation stays finite.

mod common;

use nalgebra::Vector3;
use rapier_dlo::control::{AdaptiveController, AdaptiveParams, Controller, Goal, Observation};
use rapier_dlo::rbfn::{Normalisation, Rbfn};
use rapier_dlo::{DloWorld, tasks};
use rapier3d::math::Vector;

fn tiny_model(w: impl Fn(usize) -> f32) -> Rbfn {
    let (m, q) = (10, 4);
    let nrm = Normalisation {
        phi_mean: vec![0.0; 3 * m],
        phi_scale: 1.0,
        xdot_scale: 1.0,
        rdot_scale: 1.0,
    };
    let mut model = Rbfn::new(m, 3, 3, nrm, vec![0.0; q * 3 * m], vec![10.0; q]);
    for (i, v) in model.w.iter_mut().enumerate() {
        *v = w(i);
    }
    model
}

#[test]
fn zero_and_rank_one_jacobians_give_finite_bounded_commands() {
    let q = 4;
    let goal = Goal {
        feature: 4,
        position: Vector3::new(0.1, 0.2, 0.3),
        velocity: Vector3::new(0.01, 0.0, 0.0),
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
                speed_limit: 0.1,
                ..AdaptiveParams::default()
            };
            let mut controller = AdaptiveController::new(model.clone(), params);
            for k in 0..50 {
                let obs = Observation {
                    time: k as f64 * 0.1,
                    period: 0.1,
                    features: &features,
                    feature_velocities: &velocities,
                    last_command: Vector3::new(0.02, -0.01, 0.0),
                };
                let u = controller.command(&obs, &goal).unwrap();
                assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
                assert!(u.norm() <= 0.1 + 1e-12, "{u:?}");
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
        world.step_control((target - r) / 0.3).unwrap();
    }
    let straight = world.features()[4];
    assert!(
        (straight.z - 0.3).abs() < 0.03,
        "the DLO should be nearly straight: {straight}"
    );
    let mut controller =
        AdaptiveController::new(model, tasks::controller_params(&scene, true).unwrap());
    // A goal beyond reach along the taut direction: the Jacobian is singular there.
    let goal = Goal {
        feature: 4,
        position: Vector3::new(0.35, 0.0, 0.3),
        velocity: Vector3::zeros(),
    };
    let mut last = Vector3::zeros();
    for k in 0..100 {
        let flat: Vec<f32> = world
            .features()
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect();
        let vel: Vec<f32> = world
            .feature_velocities()
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect();
        let obs = Observation {
            time: k as f64 * 0.1,
            period: 0.1,
            features: &flat,
            feature_velocities: &vel,
            last_command: last,
        };
        let u = controller.command(&obs, &goal).unwrap();
        assert!(
            u.iter().all(|v| v.is_finite()) && u.norm() <= limit + 1e-9,
            "step {k}: {u:?}"
        );
        let applied = world
            .step_control(Vector::new(u.x as f32, u.y as f32, u.z as f32))
            .unwrap();
        last = Vector3::new(applied.x as f64, applied.y as f64, applied.z as f64);
        assert!(world.features().iter().all(|p| p.is_finite()));
    }
}
