//! The DLO and the adaptive controller work inside an app's own Rapier world, next to the app's
//! own bodies, driven by the app's own stepping loop.

mod common;

use nalgebra::Vector3;
use rapier_dlo::control::{AdaptiveController, Goal};
use rapier_dlo::gripper::CommandLimits;
use rapier_dlo::plugin::DloPlugin;
use rapier_dlo::scene::TaskKind;
use rapier_dlo::world::physics_parameters;
use rapier_dlo::{Dlo, RapierSets, tasks};
use rapier3d::prelude::*;

#[test]
fn plugin_reaches_the_goal_in_a_foreign_world() {
    let (scene, model) = common::task_with_model("task1_fixed_target.ron", 3.0, 30.0);
    let TaskKind::FixedTarget { feature, position } = tasks::task_of(&scene).unwrap().kind.clone()
    else {
        panic!("task 1 is a fixed-target task");
    };
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    // The app's own floor and ball, away from the DLO.
    colliders
        .insert(ColliderBuilder::cuboid(1.0, 1.0, 0.01).translation(Vector::new(0.0, 0.0, -0.01)));
    let ball = bodies.insert(RigidBodyBuilder::dynamic().translation(Vector::new(0.7, 0.5, 0.5)));
    colliders.insert_with_parent(ColliderBuilder::ball(0.03), ball, &mut bodies);

    let dlo = Dlo::build(
        &scene.dlo,
        true,
        RapierSets {
            bodies: &mut bodies,
            colliders: &mut colliders,
            impulse_joints: &mut impulse_joints,
            multibody_joints: &mut multibody_joints,
        },
    )
    .unwrap();
    let links = dlo.links().to_vec();
    let limits = CommandLimits::from(scene.gripper.as_ref().unwrap());
    let controller =
        AdaptiveController::new(model, tasks::controller_params(&scene, true).unwrap());
    let dt = scene.physics.dt.0;
    let mut plugin = DloPlugin::new(
        dlo,
        &scene.features,
        limits,
        Box::new(controller),
        dt,
        scene.control_rate_hz.0,
    );

    let params = physics_parameters(&scene.physics);
    let (mut pipeline, mut islands, mut broad_phase, mut narrow_phase) = (
        PhysicsPipeline::new(),
        IslandManager::new(),
        BroadPhaseBvh::new(),
        NarrowPhase::new(),
    );
    let (mut soft_bodies, mut ccd) = (SoftBodySet::new(), CCDSolver::new());
    let settle = (scene.settle_seconds.0 / dt).round() as usize;
    let mut commands = Vec::new();
    let total = settle + (30.0 / dt).round() as usize;
    for step in 0..total {
        if step == settle {
            plugin.set_goal(Goal {
                feature: feature - 1,
                position: Vector3::new(position[0] as f64, position[1] as f64, position[2] as f64),
                velocity: Vector3::zeros(),
            });
        }
        if let Some(u) = plugin.pre_step(&mut bodies, &mut multibody_joints).unwrap() {
            commands.push(u);
        }
        pipeline.step(
            Vector::new(0.0, 0.0, -9.81),
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut soft_bodies,
            &mut ccd,
            &(),
            &(),
        );
    }
    let error = plugin.error().unwrap();
    assert!(
        error < 5e-3,
        "the embedded controller ends {error} m from the goal"
    );
    let limit = common::speed_limit(&scene) as f32;
    assert!(
        commands
            .iter()
            .all(|u| u.is_finite() && u.length() <= limit + 1e-6)
    );
    // One command per control period, from the first step on.
    assert_eq!(commands.len(), total.div_ceil(scene.steps_per_control()));
    // The app's ball fell and rests on its floor; the DLO's links are where the plugin says.
    let z = bodies[ball].translation().z;
    assert!(
        (z - 0.03).abs() < 2e-3,
        "the app's ball should rest on its floor, z = {z}"
    );
    let tip = plugin
        .dlo()
        .point_at(&bodies, plugin.dlo().constants().length);
    assert!((tip - plugin.features()[9]).length() < 0.02);
    assert_eq!(plugin.dlo().links(), links.as_slice());
}
