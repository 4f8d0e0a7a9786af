//! A headless Rapier world holding one DLO, its gripper and obstacles, stepped at the control
//! rate.
//!
//! Owns a Rapier [`PhysicsWorld`] built from a [`Scene`] (public: it is Rapier's own world, to
//! read, draw or add to) and the DLO's stepper. Data flows one way through
//! [`DloWorld::step_command`]: gripper command in, physics steps, feature positions and
//! velocities out. The stepping itself is [`DloStepper`]'s, the same core the
//! [`crate::plugin::DloPlugin`] runs inside an app's own world; apps that want their own
//! bodies in a headless run add them with a [`WorldSetup`].

use super::{
    ControlledGripper, Dlo, DloStepper, GripperLoad, InvariantMonitor, NailId, OtherRods,
    RapierSets, SceneObstacles, SimError, scene_grippers,
};
use crate::common::progress::ProgressFn;
use crate::common::{Feature, Observation};
use crate::scene::{HeldEnd, Scene, multibody_pieces};
use rapier3d::math::Vector;
use rapier3d::prelude::*;

/// Adds an app's own bodies, colliders or joints to every world a run builds, after the DLO
/// and the scene's obstacles and before settling. Closures implement it, and `()` adds nothing:
///
/// ```
/// use rapier3d::prelude::*;
/// use rapier_dlo::sim::{DloWorld, RapierSets};
/// let post = |sets: &mut RapierSets<'_>| {
///     sets.colliders.insert(ColliderBuilder::ball(0.02).translation(Vector::new(0.3, 0.0, 0.1)));
/// };
/// let world = DloWorld::with_setup(&rapier_dlo::Scene::default(), &post)?;
/// # Ok::<(), rapier_dlo::sim::SimError>(())
/// ```
///
/// It must be `Sync` because data collection builds its episodes' worlds in parallel.
pub trait WorldSetup: Sync {
    /// Adds what the app needs to the world's sets.
    fn add_to(&self, sets: &mut RapierSets<'_>);
}

impl<F: Fn(&mut RapierSets<'_>) + Sync> WorldSetup for F {
    fn add_to(&self, sets: &mut RapierSets<'_>) {
        self(sets)
    }
}

impl WorldSetup for () {
    fn add_to(&self, _: &mut RapierSets<'_>) {}
}

/// What an app adds to a headless run (data collection, and the experiment harness's tasks and
/// benchmark): its own bodies and colliders in every world the run builds, and where progress
/// reports go.
///
/// ```
/// use rapier3d::prelude::*;
/// use rapier_dlo::sim::{RapierSets, RunOptions};
/// let table = |sets: &mut RapierSets<'_>| {
///     sets.colliders.insert(ColliderBuilder::cuboid(0.5, 0.5, 0.01).translation(Vector::new(0.3, 0.0, 0.05)));
/// };
/// let options = RunOptions { setup: &table, ..RunOptions::default() };
/// # let _ = options;
/// ```
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Adds the app's objects to each world, after the scene's own and before settling.
    pub setup: &'a dyn WorldSetup,
    /// Receives progress reports.
    pub progress: ProgressFn<'a>,
}

impl Default for RunOptions<'static> {
    fn default() -> Self {
        RunOptions {
            setup: &(),
            progress: &(),
        }
    }
}

/// Rapier's integration parameters for a scene's physics settings: its dt, substeps and joint
/// iterations (per multibody piece of the rope, see [`multibody_pieces`]), and a 10 cm length
/// unit so contact tolerances suit a millimetre-thin DLO.
pub fn integration_parameters(scene: &Scene) -> IntegrationParameters {
    let physics = &scene.physics;
    let pieces = multibody_pieces(scene.dlo.links.get(), physics.multibody_links.get());
    IntegrationParameters {
        dt: physics.dt.get(),
        num_solver_iterations: physics.substeps.get(),
        num_internal_pgs_iterations: physics.joint_iterations.get() * pieces,
        length_unit: 0.1,
        ..IntegrationParameters::default()
    }
}

/// A Rapier world with one DLO, stepped at the scene's control rate.
pub struct DloWorld {
    /// Rapier's own world: the sets, the pipeline and its parameters. Read it freely, and add
    /// bodies of your own; the DLO's bodies and joints are stepped and checked by this world.
    pub physics: PhysicsWorld,
    stepper: DloStepper,
    obstacles: SceneObstacles,
    other_rods: OtherRods,
    /// The scene's constant end loads.
    loads: Vec<(HeldEnd, Vector)>,
}

impl DloWorld {
    /// Builds the world of `scene` and lets the DLO settle for `scene.settle_seconds` with the
    /// gripper still. Time starts at 0 after settling.
    ///
    /// # Errors
    /// [`SimError::Scene`] for a scene that fails [`Scene::validate`] (one built or changed in
    /// code), [`SimError::NonFinite`] when settling blows up (the step and time are negative,
    /// counted back from time 0), [`SimError::Invariant`] when settling breaks an invariant.
    pub fn new(scene: &Scene) -> Result<Self, SimError> {
        DloWorld::with_setup(scene, &())
    }

    /// As [`DloWorld::new`], with the app's own objects added by `setup` before settling.
    ///
    /// # Errors
    /// As [`DloWorld::new`].
    pub fn with_setup(scene: &Scene, setup: &dyn WorldSetup) -> Result<Self, SimError> {
        scene.validate().map_err(Box::new)?;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let mut sets = RapierSets {
            bodies: &mut bodies,
            colliders: &mut colliders,
            impulse_joints: &mut impulse_joints,
            multibody_joints: &mut multibody_joints,
        };
        let rail = |g: &Option<crate::scene::GripperSpec>| {
            g.as_ref().and_then(|g| g.slides_along).map(Vector::from)
        };
        let dlo = Dlo::builder(&scene.dlo)
            .gripper(scene.gripper.is_some())
            .near_gripper(scene.near_gripper.is_some())
            .gripper_rail(HeldEnd::Far, rail(&scene.gripper))
            .gripper_rail(HeldEnd::Near, rail(&scene.near_gripper))
            .multibody_links(scene.physics.multibody_links.get())
            .multibody_solver(scene.physics.multibody_solver)
            .spring_integration(scene.physics.spring_integration)
            .self_collision(scene.physics.self_collision)
            .build(sets.reborrow())?;
        let other_rods = OtherRods::add(scene, sets.reborrow())?;
        let obstacles = SceneObstacles::add(sets.bodies, sets.colliders, &scene.obstacles)?;
        setup.add_to(&mut sets);
        let params = integration_parameters(scene);
        let stepper = DloStepper::new(
            dlo,
            &scene.features,
            scene_grippers(scene),
            &params,
            scene.control_rate_hz.get(),
        )?
        .with_invariants(scene.invariants.clone());
        let mut world = DloWorld {
            physics: PhysicsWorld {
                gravity: Vector::from(scene.physics.gravity),
                integration_parameters: params,
                bodies,
                colliders,
                impulse_joints,
                multibody_joints,
                ..PhysicsWorld::default()
            },
            stepper,
            obstacles,
            other_rods,
            loads: scene
                .loads
                .iter()
                .map(|load| (load.at, Vector::from(load.force)))
                .collect(),
        };
        let settle_steps = (scene.settle_seconds.get() / scene.physics.dt.get()).round() as i64;
        world.stepper.reset_clock(-settle_steps);
        let per_control = world.stepper.steps_per_control() as i64;
        for k in 1..=settle_steps {
            world.step_physics()?;
            if k % per_control == 0 {
                world.check_invariants()?;
            }
        }
        world.stepper.read_features(&world.physics.bodies)?;
        world.check_other_rods()?;
        Ok(world)
    }

    /// One physics step of `dt`, holding the current command.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when the DLO's state went non-finite in this step,
    /// [`SimError::Engine`] when Rapier or parry panicked (the world must not be stepped again).
    pub fn step_physics(&mut self) -> Result<(), SimError> {
        // A caller may change the step between steps (the rod's springs follow it).
        self.stepper
            .follow_integration_parameters(&self.physics.integration_parameters);
        self.stepper.prepare_step(
            &mut self.physics.bodies,
            &self.physics.impulse_joints,
            &mut self.physics.multibody_joints,
        );
        self.other_rods.prepare_step(
            &mut self.physics.multibody_joints,
            &self.physics.integration_parameters,
        );
        for &(end, force) in &self.loads {
            self.stepper
                .dlo()
                .apply_end_force(&mut self.physics.bodies, end, force);
        }
        // The stepper's clock now reads the step's end, where moving obstacles must arrive.
        self.obstacles
            .drive(&mut self.physics.bodies, self.stepper.time() as f32);
        self.other_rods
            .drive(&mut self.physics.bodies, self.stepper.time() as f32);
        // A panic inside the engine (e.g. a degenerate contact query) becomes an error of this
        // run rather than taking the caller's process down; the world is then unusable.
        let stepped =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.physics.step()));
        if let Err(panic) = stepped {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            return Err(self.stepper.engine_failure(message));
        }
        self.stepper.check_health(&self.physics.bodies)?;
        self.other_rods.check_health(
            &self.physics.bodies,
            self.stepper.steps(),
            self.stepper.time(),
        )
    }

    /// The invariants of the DLO, then of the other rods, with the one monitor.
    fn check_invariants(&mut self) -> Result<(), SimError> {
        self.stepper.check_invariants(&self.physics.bodies)?;
        self.check_other_rods()
    }

    /// The other rods' invariants, with the DLO's monitor.
    fn check_other_rods(&mut self) -> Result<(), SimError> {
        let (step, time) = (self.stepper.steps(), self.stepper.time());
        self.other_rods.check_invariants(
            self.stepper.invariants_mut(),
            &self.physics.bodies,
            step,
            time,
        )
    }

    /// One control period for any grippers: applies `command` (`n` values in the order of
    /// [`super::grippers`], after each gripper's limits), steps the physics, then reads
    /// features and updates their velocities. Returns the command applied.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] naming the physics step where the DLO blew up,
    /// [`SimError::Invariant`] when the physics broke an invariant by the end of the period,
    /// [`SimError::CommandDimension`] for a command of another
    /// length than `n`.
    pub fn step_command(&mut self, command: &[f32]) -> Result<&[f32], SimError> {
        self.stepper
            .apply_command(&mut self.physics.bodies, command)?;
        for _ in 0..self.stepper.steps_per_control() {
            self.step_physics()?;
        }
        self.stepper.read_features(&self.physics.bodies)?;
        self.check_other_rods()?;
        Ok(self.stepper.command())
    }

    /// Each gripper's load in the last physics step, in command order: the wrench on the rope
    /// and whether the gripper stalled (at its force or torque limit, or its grasp slipping).
    pub fn gripper_loads(&self) -> &[GripperLoad] {
        self.stepper.loads()
    }

    /// The grippers' wrenches on the rope as six values per gripper (force in N, torque in
    /// N m, world axes), in command order: the [`crate::control::Observation`] layout.
    pub fn gripper_wrenches(&self) -> Vec<f32> {
        let mut out = Vec::new();
        self.stepper.wrenches(&mut out);
        out
    }

    /// Seconds each gripper spent at its force or torque limit since time 0.
    pub fn time_at_limit(&self) -> Vec<f64> {
        self.stepper.time_at_limit()
    }

    /// The grippers' motion over the last control period (`n` values, as the command).
    pub fn achieved_command(&self) -> &[f32] {
        self.stepper.achieved()
    }

    /// Whether a gripper stalled during the last control period (the rope taut).
    pub fn stalled_in_period(&self) -> bool {
        self.stepper.stalled_in_period()
    }

    /// An independent copy of the world in its current state, to try a command on without
    /// touching this one (e.g. finite-difference Jacobians). The copy has a fresh pipeline,
    /// which holds only workspace; bodies, joints, contacts and islands are copied.
    pub fn fork(&self) -> DloWorld {
        let physics = &self.physics;
        DloWorld {
            physics: PhysicsWorld {
                gravity: physics.gravity,
                integration_parameters: physics.integration_parameters,
                islands: physics.islands.clone(),
                broad_phase: physics.broad_phase.clone(),
                narrow_phase: physics.narrow_phase.clone(),
                bodies: physics.bodies.clone(),
                colliders: physics.colliders.clone(),
                impulse_joints: physics.impulse_joints.clone(),
                multibody_joints: physics.multibody_joints.clone(),
                soft_bodies: physics.soft_bodies.clone(),
                ccd_solver: physics.ccd_solver.clone(),
                // Workspaces, rebuilt on the next step.
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
            },
            stepper: self.stepper.clone(),
            obstacles: self.obstacles.clone(),
            other_rods: self.other_rods.clone(),
            loads: self.loads.clone(),
        }
    }

    /// The scene's obstacles in this world, in the scene's order.
    pub fn obstacles(&self) -> &SceneObstacles {
        &self.obstacles
    }

    /// The scene's other rods in this world, in the scene's order.
    pub fn other_rods(&self) -> &OtherRods {
        &self.other_rods
    }

    /// The integration parameters the world steps with.
    pub fn integration_parameters(&self) -> &IntegrationParameters {
        &self.physics.integration_parameters
    }

    /// Simulated time since the end of settling, s.
    pub fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// Physics steps since the end of settling.
    pub fn steps(&self) -> u64 {
        self.stepper.steps().max(0) as u64
    }

    /// The control period, s.
    pub fn control_period(&self) -> f32 {
        self.stepper.control_period()
    }

    /// The DLO.
    pub fn dlo(&self) -> &Dlo {
        self.stepper.dlo()
    }

    /// The controlled grippers, in command order.
    pub fn grippers(&self) -> &[ControlledGripper] {
        self.stepper.grippers()
    }

    /// The locked flags of all `n` command components.
    pub fn locked(&self) -> Vec<bool> {
        self.stepper.locked().to_vec()
    }

    /// What a controller sees at the last control step ([`DloStepper::observation`]), at time
    /// `time`, with the loop's `last_command`.
    pub fn observation<'a>(&'a self, time: f64, last_command: &'a [f32]) -> Observation<'a> {
        self.stepper.observation(time, last_command)
    }

    /// The grippers' poses now, in the order of [`super::grippers`]: a position each, then a
    /// rotating gripper's orientation quaternion.
    pub fn gripper_poses(&self) -> Vec<f32> {
        let mut out = Vec::new();
        self.stepper.gripper_poses(&self.physics.bodies, &mut out);
        out
    }

    /// Feature positions at the last control step.
    pub fn features(&self) -> &[Vector] {
        self.stepper.features().positions()
    }

    /// Feature velocities at the last control step.
    pub fn feature_velocities(&self) -> &[Vector] {
        self.stepper.features().velocities()
    }

    /// Feature positions as one flat `3 m` array (the shape vector phi).
    pub fn flat_features(&self) -> &[f32] {
        self.stepper.features().flat_positions()
    }

    /// Every link's pose now, 7 numbers per link (see [`Dlo::link_poses`]).
    pub fn link_poses(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(7 * self.dlo().links().len());
        self.dlo().link_poses(&self.physics.bodies, &mut out);
        out
    }

    /// `points` points (at least 2) evenly spaced along the rod's centre line now, from its
    /// first end: what a task's route is checked on ([`crate::task::TaskRuntime::observe`]).
    pub fn centre_line(&self, points: usize) -> Vec<Vector> {
        let length = self.dlo().constants().length;
        let last = points.max(2) - 1;
        (0..=last)
            .map(|k| {
                self.dlo()
                    .point_at(&self.physics.bodies, length * k as f32 / last as f32)
            })
            .collect()
    }

    /// Feature velocities as one flat `3 m` array.
    pub fn flat_feature_velocities(&self) -> &[f32] {
        self.stepper.features().flat_velocities()
    }

    /// Feature arc lengths.
    pub fn feature_arc_lengths(&self) -> &[f32] {
        self.stepper.features().arc_lengths()
    }

    /// Gripper position, if the far end is held.
    pub fn gripper_position(&self) -> Option<Vector> {
        self.dlo().gripper_position(&self.physics.bodies)
    }

    /// The linear velocity of the first gripper during the last control period (zero
    /// without a gripper); [`DloWorld::command`] has every component.
    pub fn gripper_velocity(&self) -> Vector {
        match self.stepper.command() {
            [x, y, z, ..] => Vector::new(*x, *y, *z),
            _ => Vector::ZERO,
        }
    }

    /// The command applied during the last control period (`n` values).
    pub fn command(&self) -> &[f32] {
        self.stepper.command()
    }

    /// Gap of the gripper weld, m.
    pub fn gripper_gap(&self) -> f32 {
        self.dlo().gripper_gap(&self.physics.bodies)
    }

    /// Largest gap between consecutive links, m.
    pub fn max_joint_gap(&self) -> f32 {
        self.dlo().max_joint_gap(&self.physics.bodies)
    }

    /// The invariant monitor: its tolerances and the maxima seen since the world was built.
    pub fn invariants(&self) -> &InvariantMonitor {
        self.stepper.invariants()
    }

    /// The invariant monitor, mutably (to take a window's maxima).
    pub fn invariants_mut(&mut self) -> &mut InvariantMonitor {
        self.stepper.invariants_mut()
    }

    /// Nails `feature` where it is now.
    ///
    /// # Errors
    /// [`SimError::NoSuchFeature`] for a feature beyond the feature count.
    pub fn nail_feature(&mut self, feature: Feature) -> Result<NailId, SimError> {
        let arc = self.stepper.features().arc_lengths();
        let s = *arc.get(feature.index()).ok_or(SimError::NoSuchFeature {
            feature,
            count: arc.len(),
        })?;
        self.nail_at(s)
    }

    /// Nails the point at arc length `s` where it is now.
    ///
    /// # Errors
    /// [`SimError::Dlo`] when `s` is outside the DLO.
    pub fn nail_at(&mut self, s: f32) -> Result<NailId, SimError> {
        Ok(self.stepper.dlo_mut().nail(
            s,
            &mut self.physics.bodies,
            &mut self.physics.impulse_joints,
        )?)
    }

    /// Removes a nail.
    ///
    /// # Errors
    /// [`SimError::Dlo`] for a nail that is not in place.
    pub fn release(&mut self, nail: NailId) -> Result<(), SimError> {
        Ok(self
            .stepper
            .dlo_mut()
            .release(nail, &mut self.physics.impulse_joints)?)
    }

    /// How far a nailed point has moved since it was nailed, m.
    ///
    /// # Errors
    /// [`SimError::Dlo`] for a nail that is not in place.
    pub fn nail_drift(&self, nail: NailId) -> Result<f32, SimError> {
        Ok(self.dlo().nail_drift(nail, &self.physics.bodies)?)
    }
}
