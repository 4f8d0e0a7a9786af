//! A DLO and the adaptive controller inside an app's own Rapier world, with nothing but the
//! library: this file builds as a stand-alone app that depends on `rapier3d = "0.36"` and
//! `rapier-dlo` alone (CI builds it so, outside this workspace, on the published rapier3d).
//!
//! The app builds its own pipeline and sets with bodies of its own (a floor and a few balls
//! dropping on it), adds a DLO to them with `Dlo::builder`, wraps it in a `DloPlugin` with the
//! paper's controller, and runs task 1 (5th feature to a point) in its own stepping loop.
//!
//! ```text
//! cargo run --release --example embed_in_rapier_app [-- MODEL.ron]
//! ```
//! The rope, its features, the goal and the controller's gains come from task 1's scene
//! (`scenes/task1_fixed_target.ron`). The model is `MODEL.ron` when given (e.g. written by
//! `cargo run --release --bin dlo -- train`); otherwise the app collects the task's minutes of
//! open-loop data and trains one itself, a few seconds.

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::control::{AdaptiveController, AdaptiveParams, Goal};
use rapier_dlo::learn::{Rbfn, train};
use rapier_dlo::plugin::DloPlugin;
use rapier_dlo::scene::TaskKind;
use rapier_dlo::sim::{Dlo, RapierSets, RunOptions, integration_parameters};
use rapier3d::prelude::*;
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    // What the DLO is and which model drives it come from task 1's scene; everything else
    // below is the app's.
    let scene = Scene::load("scenes/task1_fixed_target.ron")?;
    let task = scene.task.as_ref().ok_or("task 1's scene has a task")?;
    let TaskKind::FixedTarget { feature, position } = task.kind.clone() else {
        return Err("task 1 is a fixed-target task".into());
    };
    let model = match std::env::args_os().nth(1) {
        Some(path) => Rbfn::load(path.as_ref())?,
        None => {
            let minutes = task.model_minutes.get();
            println!("collecting {minutes} simulated minutes of data and training the RBFN");
            let data = collect(&scene, minutes as f64, &RunOptions::default())?;
            train(&[&data], &scene.training, &|_| {})?.0
        }
    };

    // The app's own world.
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    colliders
        .insert(ColliderBuilder::cuboid(1.0, 1.0, 0.01).translation(Vector::new(0.2, 0.0, -0.01)));
    let balls: Vec<RigidBodyHandle> = (0..3)
        .map(|i| {
            let body = bodies.insert(RigidBodyBuilder::dynamic().translation(Vector::new(
                0.6 + 0.1 * i as f32,
                0.3,
                0.2 + 0.1 * i as f32,
            )));
            colliders.insert_with_parent(
                ColliderBuilder::ball(0.03).restitution(0.5),
                body,
                &mut bodies,
            );
            body
        })
        .collect();

    // Add the DLO to the app's sets and wrap it with the controller. The plugin reads dt from
    // the app's integration parameters.
    let dlo = Dlo::builder(&scene.dlo).build(RapierSets {
        bodies: &mut bodies,
        colliders: &mut colliders,
        impulse_joints: &mut impulse_joints,
        multibody_joints: &mut multibody_joints,
    })?;
    let params = integration_parameters(&scene);
    let controller =
        AdaptiveController::new(model, AdaptiveParams::from_spec(&task.controller, true));
    let mut plugin = DloPlugin::builder(dlo, controller)
        .scene(&scene)
        .build(&params)?;

    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad_phase = BroadPhaseBvh::new();
    let mut narrow_phase = NarrowPhase::new();
    let mut soft_bodies = SoftBodySet::new();
    let mut ccd = CCDSolver::new();
    let gravity = Vector::new(0.0, 0.0, -9.81);
    let dt = params.dt;
    let settle_steps = (scene.settle_seconds.get() / dt).round() as usize;
    let run_steps = (40.0 / dt).round() as usize;
    for step in 0..settle_steps + run_steps {
        if step == settle_steps {
            plugin.set_goal(Goal::point(feature, Vector::from(position)));
        }
        plugin.pre_step(&mut bodies, &impulse_joints, &mut multibody_joints)?;
        pipeline.step(
            gravity,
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
        let t = (step as f32 - settle_steps as f32) * dt;
        if step >= settle_steps && (step - settle_steps).is_multiple_of((5.0 / dt).round() as usize)
        {
            println!(
                "t = {t:5.1} s  {feature} is {:.1} mm from its goal; the app's first ball is at z = {:.3} m",
                plugin.error().unwrap_or(f32::NAN) * 1e3,
                bodies[balls[0]].translation().z
            );
        }
    }
    let error = plugin.error().unwrap_or(f32::NAN);
    println!(
        "after 40 s: {:.2} mm from the goal, {} online updates",
        error * 1e3,
        plugin.controller().updates()
    );
    if error.is_nan() || error >= 5e-3 {
        return Err(format!(
            "the embedded controller did not reach the goal: {:.2} mm away after 40 s",
            error * 1e3
        )
        .into());
    }
    Ok(())
}
