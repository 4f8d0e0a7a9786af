//! A headless Rapier world holding one DLO, its grippers and obstacles, stepped at the control
//! rate.
//!
//! Owns the Rapier pipeline and sets built from a [`Scene`]. Data flows one way through
//! [`DloWorld::step_control`]: gripper command in, physics steps, feature positions and
//! velocities out. Apps with their own Rapier world use [`crate::dlo::Dlo`], [`crate::plugin`] and
//! [`add_obstacle`] directly instead (see the `embed_in_rapier_app` example).

use crate::dlo::{Dlo, DloError, NailId, RapierSets};
use crate::features::{FeatureTracker, feature_arc_lengths};
use crate::gripper::CommandLimits;
use crate::scene::{Obstacle, PhysicsSpec, Scene};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

/// An error while stepping the simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A position became NaN or infinite: the simulation blew up.
    #[error("simulation produced a non-finite {what} at physics step {step} (t = {time:.3} s)")]
    NonFinite {
        /// What went non-finite.
        what: &'static str,
        /// Physics step count at detection.
        step: u64,
        /// Simulated time at detection, s.
        time: f64,
    },
    /// Building or changing the DLO failed.
    #[error(transparent)]
    Dlo(#[from] DloError),
    /// A feature index beyond the feature count.
    #[error("feature {index} does not exist (the scene has {count} features)")]
    NoSuchFeature {
        /// The index asked for (0-based).
        index: usize,
        /// The feature count m.
        count: usize,
    },
}

/// Adds a static obstacle to `colliders`. Usable on any Rapier world.
pub fn add_obstacle(colliders: &mut ColliderSet, obstacle: &Obstacle) -> ColliderHandle {
    let builder = match *obstacle {
        Obstacle::Table {
            center,
            top,
            size,
            thickness,
            friction,
        } => ColliderBuilder::cuboid(0.5 * size[0].0, 0.5 * size[1].0, 0.5 * thickness.0)
            .translation(Vector::new(center[0], center[1], top - 0.5 * thickness.0))
            .friction(friction.0),
        Obstacle::Cylinder {
            center,
            base,
            radius,
            height,
            friction,
        } => {
            // Parry cylinders stand along y: turn them upright along z.
            let upright = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
            ColliderBuilder::cylinder(0.5 * height.0, radius.0)
                .position(Pose::from_parts(
                    Vector::new(center[0], center[1], base + 0.5 * height.0),
                    upright,
                ))
                .friction(friction.0)
        }
        Obstacle::Ball {
            center,
            radius,
            friction,
        } => ColliderBuilder::ball(radius.0)
            .translation(Vector::from(center))
            .friction(friction.0),
        Obstacle::Cuboid {
            center,
            half_extents,
            friction,
        } => ColliderBuilder::cuboid(half_extents[0].0, half_extents[1].0, half_extents[2].0)
            .translation(Vector::from(center))
            .friction(friction.0),
        Obstacle::Capsule {
            a,
            b,
            radius,
            friction,
        } => ColliderBuilder::capsule_from_endpoints(Vector::from(a), Vector::from(b), radius.0)
            .friction(friction.0),
    };
    colliders.insert(builder.build())
}

/// Rapier's integration parameters for a scene's physics settings: its dt, substeps and joint
/// iterations, and a 10 cm length unit so contact tolerances suit a millimetre-thin DLO.
pub fn physics_parameters(physics: &PhysicsSpec) -> IntegrationParameters {
    IntegrationParameters {
        dt: physics.dt.0,
        num_solver_iterations: physics.substeps.0,
        num_internal_pgs_iterations: physics.joint_iterations.0,
        length_unit: 0.1,
        ..IntegrationParameters::default()
    }
}

/// A Rapier world with one DLO, stepped at the scene's control rate.
pub struct DloWorld {
    gravity: Vector,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    /// The world's rigid bodies.
    pub bodies: RigidBodySet,
    /// The world's colliders.
    pub colliders: ColliderSet,
    /// The world's impulse joints.
    pub impulse_joints: ImpulseJointSet,
    /// The world's multibody joints.
    pub multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    dlo: Dlo,
    limits: CommandLimits,
    features: FeatureTracker,
    steps_per_control: usize,
    control_period: f32,
    steps: u64,
    command: Vector,
}

impl DloWorld {
    /// Builds the world of `scene` and lets the DLO settle for `scene.settle_seconds` with the
    /// gripper still. Time starts at 0 after settling.
    pub fn new(scene: &Scene) -> Result<Self, SimError> {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let dlo = Dlo::build(
            &scene.dlo,
            scene.gripper.is_some(),
            RapierSets {
                bodies: &mut bodies,
                colliders: &mut colliders,
                impulse_joints: &mut impulse_joints,
                multibody_joints: &mut multibody_joints,
            },
        )?;
        for obstacle in &scene.obstacles {
            add_obstacle(&mut colliders, obstacle);
        }
        let params = physics_parameters(&scene.physics);
        let arc = feature_arc_lengths(&scene.features, dlo.constants().length);
        let mut world = DloWorld {
            gravity: Vector::from(scene.physics.gravity),
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            dlo,
            limits: scene
                .gripper
                .as_ref()
                .map(CommandLimits::from)
                .unwrap_or_default(),
            features: FeatureTracker::new(arc, scene.features.smoothing.0),
            steps_per_control: scene.steps_per_control(),
            control_period: scene.control_period(),
            steps: 0,
            command: Vector::ZERO,
        };
        let settle_steps = (scene.settle_seconds.0 / scene.physics.dt.0).round() as u64;
        for _ in 0..settle_steps {
            world.step_physics()?;
        }
        world.steps = 0;
        world.read_features();
        Ok(world)
    }

    /// One physics step of `dt`, holding the current command.
    pub fn step_physics(&mut self) -> Result<(), SimError> {
        self.dlo.prepare_step(&mut self.multibody_joints);
        self.pipeline.step(
            self.gravity,
            &self.params,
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
        self.steps += 1;
        let tip = self.dlo.point_at(&self.bodies, self.dlo.constants().length);
        if !tip.is_finite() {
            return Err(self.non_finite("DLO position"));
        }
        Ok(())
    }

    fn non_finite(&self, what: &'static str) -> SimError {
        SimError::NonFinite {
            what,
            step: self.steps,
            time: self.time(),
        }
    }

    /// One control period: applies `command` (after [`CommandLimits`]) to the gripper, steps the
    /// physics, then reads features and updates their velocities. Returns the command applied.
    pub fn step_control(&mut self, command: Vector) -> Result<Vector, SimError> {
        let r = self.gripper_position().unwrap_or(Vector::ZERO);
        let applied = self.limits.apply(r, command, self.control_period);
        self.command = applied;
        self.dlo.set_gripper_velocity(&mut self.bodies, applied);
        for _ in 0..self.steps_per_control {
            self.step_physics()?;
        }
        self.read_features();
        if self.features.positions().iter().any(|p| !p.is_finite()) {
            return Err(self.non_finite("feature position"));
        }
        Ok(applied)
    }

    fn read_features(&mut self) {
        let (dlo, bodies) = (&self.dlo, &self.bodies);
        self.features
            .update(self.control_period, |s, out| dlo.points_at(bodies, s, out));
    }

    /// Simulated time since the end of settling, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.dt as f64
    }

    /// Physics steps since the end of settling.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The control period, s.
    pub fn control_period(&self) -> f32 {
        self.control_period
    }

    /// The DLO.
    pub fn dlo(&self) -> &Dlo {
        &self.dlo
    }

    /// The command limits of the gripper.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// Feature positions at the last control step.
    pub fn features(&self) -> &[Vector] {
        self.features.positions()
    }

    /// Feature velocities at the last control step.
    pub fn feature_velocities(&self) -> &[Vector] {
        self.features.velocities()
    }

    /// Feature arc lengths.
    pub fn feature_arc_lengths(&self) -> &[f32] {
        self.features.arc_lengths()
    }

    /// Gripper position, if the far end is held.
    pub fn gripper_position(&self) -> Option<Vector> {
        self.dlo.gripper_position(&self.bodies)
    }

    /// The gripper velocity applied during the last control period.
    pub fn gripper_velocity(&self) -> Vector {
        self.command
    }

    /// Gap of the gripper weld, m.
    pub fn gripper_gap(&self) -> f32 {
        self.dlo.gripper_gap(&self.bodies)
    }

    /// Largest gap between consecutive links, m.
    pub fn max_joint_gap(&self) -> f32 {
        self.dlo.max_joint_gap(&self.bodies)
    }

    /// Nails feature `index` (0-based) where it is now.
    pub fn nail_feature(&mut self, index: usize) -> Result<NailId, SimError> {
        let count = self.features.arc_lengths().len();
        let s = *self
            .features
            .arc_lengths()
            .get(index)
            .ok_or(SimError::NoSuchFeature { index, count })?;
        self.nail_at(s)
    }

    /// Nails the point at arc length `s` where it is now.
    pub fn nail_at(&mut self, s: f32) -> Result<NailId, SimError> {
        Ok(self
            .dlo
            .nail(s, &mut self.bodies, &mut self.impulse_joints)?)
    }

    /// Removes a nail.
    pub fn release(&mut self, nail: NailId) -> Result<(), SimError> {
        Ok(self.dlo.release(nail, &mut self.impulse_joints)?)
    }

    /// How far a nailed point has moved since it was nailed, m.
    pub fn nail_drift(&self, nail: NailId) -> Result<f32, SimError> {
        Ok(self.dlo.nail_drift(nail, &self.bodies)?)
    }
}
