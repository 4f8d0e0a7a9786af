//! The DLO and the adaptive controller work inside an app's own Rapier world, next to the app's
//! own bodies, driven by the app's own stepping loop; the DLO can be taken out again.

use crate::common;

use rapier_dlo::Feature;
use rapier_dlo::control::{AdaptiveController, Goal};
use rapier_dlo::experiments::tasks;
use rapier_dlo::plugin::{DloPlugin, PluginError};
use rapier_dlo::scene::{HeldEnd, TaskKind};
use rapier_dlo::sim::{Dlo, RapierSets, SimError, integration_parameters};
use rapier3d::prelude::*;

/// The app's own world: the sets, the pipeline and its workspaces.
struct App {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
}

impl App {
    fn new() -> App {
        App {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        }
    }

    fn sets(&mut self) -> RapierSets<'_> {
        RapierSets {
            bodies: &mut self.bodies,
            colliders: &mut self.colliders,
            impulse_joints: &mut self.impulse_joints,
            multibody_joints: &mut self.multibody_joints,
        }
    }

    fn step(&mut self, params: &IntegrationParameters) {
        self.pipeline.step(
            Vector::new(0.0, 0.0, -9.81),
            params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

#[test]
fn plugin_reaches_the_goal_in_a_foreign_world() {
    let (scene, model) = common::task_with_model("task1_fixed_target.ron", 3.0, 30.0);
    let TaskKind::FixedTarget { feature, position } = tasks::task_of(&scene).unwrap().kind.clone()
    else {
        panic!("task 1 is a fixed-target task");
    };
    let mut app = App::new();
    // The app's own floor and ball, away from the DLO.
    app.colliders
        .insert(ColliderBuilder::cuboid(1.0, 1.0, 0.01).translation(Vector::new(0.0, 0.0, -0.01)));
    let ball = app
        .bodies
        .insert(RigidBodyBuilder::dynamic().translation(Vector::new(0.7, 0.5, 0.5)));
    app.colliders
        .insert_with_parent(ColliderBuilder::ball(0.03), ball, &mut app.bodies);

    let dlo = Dlo::builder(&scene.dlo).build(app.sets()).unwrap();
    let links = dlo.links().to_vec();
    let controller = AdaptiveController::new(model, tasks::adaptive_params(&scene, true).unwrap());
    let params = integration_parameters(&scene);
    let mut plugin = DloPlugin::builder(dlo, controller)
        .scene(&scene)
        .build(&params)
        .unwrap();

    let dt = params.dt;
    let settle = (scene.settle_seconds.get() / dt).round() as usize;
    let mut commands = Vec::new();
    let total = settle + (30.0 / dt).round() as usize;
    for step in 0..total {
        if step == settle {
            plugin.set_goal(Goal::point(feature, Vector::from(position)));
        }
        if let Some(u) = plugin
            .pre_step(
                &mut app.bodies,
                &app.impulse_joints,
                &mut app.multibody_joints,
            )
            .unwrap()
        {
            commands.push(u);
        }
        app.step(&params);
    }
    let error = plugin.error().unwrap();
    assert!(
        error < 5e-3,
        "the embedded controller ends {error} m from the goal"
    );
    assert!(
        plugin.controller().updates() > 10,
        "the controller's online updates are readable through the plugin"
    );
    let limit = common::speed_limit(&scene) as f32;
    assert!(
        commands
            .iter()
            .all(|u| u.iter().all(|v| v.is_finite())
                && Vector::from_slice(u).length() <= limit + 1e-6)
    );
    // One command per control period, from the first step on.
    assert_eq!(commands.len(), total.div_ceil(scene.steps_per_control()));
    // The app's ball fell and rests on its floor; the DLO's links are where the plugin says.
    let z = app.bodies[ball].translation().z;
    assert!(
        (z - 0.03).abs() < 2e-3,
        "the app's ball should rest on its floor, z = {z}"
    );
    let tip = plugin
        .dlo()
        .point_at(&app.bodies, plugin.dlo().constants().length);
    assert!((tip - plugin.feature(Feature::new(10).unwrap()).unwrap()).length() < 0.02);
    assert_eq!(plugin.dlo().links(), links.as_slice());

    // Taking the DLO out leaves exactly the app's own objects.
    let (dlo, _) = plugin.into_parts();
    let sets = RapierSets {
        bodies: &mut app.bodies,
        colliders: &mut app.colliders,
        impulse_joints: &mut app.impulse_joints,
        multibody_joints: &mut app.multibody_joints,
    };
    dlo.remove(sets, &mut app.islands, &mut app.soft_bodies);
    assert_eq!(app.bodies.len(), 1, "only the app's ball is left");
    assert_eq!(
        app.colliders.len(),
        2,
        "only the app's floor and ball are left"
    );
    assert_eq!(app.impulse_joints.len(), 0);
    assert_eq!(app.multibody_joints.iter().count(), 0);
    app.step(&params);
}

#[test]
fn plugin_refuses_a_control_rate_that_is_not_a_whole_number_of_steps() {
    let scene = common::shipped_scene("task1_fixed_target.ron");
    let mut app = App::new();
    let dlo = Dlo::builder(&scene.dlo).build(app.sets()).unwrap();
    let params = integration_parameters(&scene); // dt = 1/60 s
    let controller = common::still_controller();
    let err = DloPlugin::builder(dlo, controller)
        .control_rate_hz(7.0)
        .build(&params)
        .err()
        .expect("7 Hz is not a whole number of 1/60 s steps");
    assert!(matches!(err, SimError::ControlRate(_)), "{err}");
    assert!(err.to_string().contains("whole number"), "{err}");
}

#[test]
fn the_collision_group_is_the_apps_choice() {
    let scene = common::shipped_scene("task1_fixed_target.ron");
    // Colliding with itself, the rope touches its own group; not, it touches none of it.
    for (self_collision, filter) in [(true, Group::ALL), (false, !Group::GROUP_3)] {
        let mut app = App::new();
        let dlo = Dlo::builder(&scene.dlo)
            .collision_group(Group::GROUP_3)
            .self_collision(self_collision)
            .build(app.sets())
            .unwrap();
        for &link in dlo.links() {
            for &c in app.bodies[link].colliders() {
                let groups = app.colliders[c].collision_groups();
                assert_eq!(groups.memberships, Group::GROUP_3);
                assert_eq!(groups.filter, filter, "self-collision {self_collision}");
            }
        }
    }
}

/// Steps a still plugin in the app's world for `steps` physics steps, calling `meddle` at
/// `at` (what the app does behind the solver's back); returns the first plugin error, or the
/// last outcome, and the plugin.
fn run_still_plugin(
    steps: usize,
    at: usize,
    meddle: impl FnOnce(&mut App, &Dlo),
) -> (
    Result<Option<Vec<f32>>, PluginError>,
    DloPlugin<impl rapier_dlo::control::Controller>,
) {
    let scene = common::shipped_scene("task1_fixed_target.ron");
    let mut app = App::new();
    let dlo = Dlo::builder(&scene.dlo).build(app.sets()).unwrap();
    let params = integration_parameters(&scene);
    let mut plugin = DloPlugin::builder(dlo, common::still_controller())
        .scene(&scene)
        .build(&params)
        .unwrap();
    let mut meddle = Some(meddle);
    let mut outcome = Ok(None);
    for step in 0..steps {
        if step == at
            && let Some(meddle) = meddle.take()
        {
            meddle(&mut app, plugin.dlo());
        }
        outcome = plugin.pre_step(
            &mut app.bodies,
            &app.impulse_joints,
            &mut app.multibody_joints,
        );
        if outcome.is_err() {
            break;
        }
        app.step(&params);
    }
    (outcome, plugin)
}

#[test]
fn a_blow_up_in_the_apps_world_is_an_error_naming_the_step() {
    // Poison one link, as a broken force or joint would.
    let (outcome, _) = run_still_plugin(60, 20, |app, dlo| {
        app.bodies[dlo.links()[7]].set_linvel(Vector::new(f32::NAN, 0.0, 0.0), true);
    });
    match outcome {
        Err(PluginError::Sim(e @ SimError::NonFinite { .. })) => {
            assert!(e.to_string().contains("physics step"), "{e}")
        }
        other => panic!("the blow-up went unnoticed: {other:?}"),
    }
}

#[test]
fn the_plugin_checks_the_invariants_in_the_apps_world() {
    // The app moves the gripper 5 cm away from the rope's end, behind the solver's back.
    let (outcome, plugin) = run_still_plugin(120, 60, |app, dlo| {
        let gripper = dlo.gripper_at(HeldEnd::Far).unwrap();
        let at = app.bodies[gripper].translation() + Vector::new(0.05, 0.0, 0.0);
        app.bodies[gripper].set_translation(at, true);
    });
    match outcome {
        Err(PluginError::Sim(SimError::Invariant {
            invariant, step, ..
        })) => {
            assert_eq!(invariant, "weld_gap");
            assert!(step > 60, "step {step}");
        }
        other => panic!("the torn weld went unnoticed: {other:?}"),
    }
    assert!(plugin.invariants().run_maxima().weld_gap_m > 0.01);
}

#[test]
fn a_dual_arm_plugin_brings_the_rope_to_a_shape_in_a_foreign_world() {
    let (scene, model) = common::task_with_model("dual_arm_shape.ron", 5.0, 30.0);
    let TaskKind::Shape { targets } = tasks::task_of(&scene).unwrap().kind.clone() else {
        panic!("the dual-arm task is a shape");
    };
    let mut app = App::new();
    let dlo = Dlo::builder(&scene.dlo)
        .near_gripper(true)
        .build(app.sets())
        .unwrap();
    assert!(dlo.gripper_at(rapier_dlo::scene::HeldEnd::Near).is_some());
    let controller = AdaptiveController::new(model, tasks::adaptive_params(&scene, true).unwrap());
    let params = integration_parameters(&scene);
    let mut plugin = DloPlugin::builder(dlo, controller)
        .scene(&scene)
        .build(&params)
        .unwrap();
    let goal = rapier_dlo::control::ShapeGoal::new(
        targets.iter().map(|t| t.0).collect(),
        targets.iter().map(|t| Vector::from(t.1)).collect(),
    )
    .unwrap();
    let dt = params.dt;
    let settle = (scene.settle_seconds.get() / dt).round() as usize;
    let mut commands = Vec::new();
    for step in 0..settle + (25.0 / dt).round() as usize {
        if step == settle {
            plugin.set_shape_goal(goal.clone());
        }
        if let Some(u) = plugin
            .pre_step(
                &mut app.bodies,
                &app.impulse_joints,
                &mut app.multibody_joints,
            )
            .unwrap()
        {
            commands.push(u);
        }
        app.step(&params);
    }
    let error = plugin.error().unwrap();
    assert!(error < 5e-3, "the shape is {error} m off");
    assert!(commands.iter().all(|u| u.len() == 12));
    assert!(
        commands
            .iter()
            .any(|u| u[3..6].iter().any(|w| w.abs() > 1e-4))
    );

    // A plugin for a near gripper the rope was not built with is refused.
    let mut other = App::new();
    let clamped = Dlo::builder(&scene.dlo).build(other.sets()).unwrap();
    let err = DloPlugin::builder(clamped, common::still_controller())
        .scene(&scene)
        .build(&params)
        .err()
        .expect("refused");
    assert!(matches!(err, SimError::NotHeld { .. }), "{err}");
}
