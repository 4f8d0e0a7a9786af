//! A DLO and its controller as a plugin of someone else's Rapier world.
//!
//! The app owns the pipeline and the sets; [`Dlo::build`] adds the rod to them and
//! [`DloPlugin::pre_step`], called before every `PhysicsPipeline::step`, does the rest:
//! re-centres the rod's springs and, once per control period, reads the features, asks the
//! [`Controller`] for a command and sets the gripper's velocity. The plugin touches only the
//! bodies and joints of its DLO.
//!
//! ```no_run
//! # use rapier_dlo::{plugin::DloPlugin, control::Goal};
//! # fn app(mut plugin: DloPlugin, mut pipeline: rapier3d::prelude::PhysicsPipeline) {
//! // let mut plugin = DloPlugin::new(dlo, &scene.features, limits, controller, dt, 10.0);
//! // plugin.set_goal(Goal { feature: 4, position, velocity: Default::default() });
//! loop {
//!     // plugin.pre_step(&mut bodies, &mut multibody_joints)?;
//!     // pipeline.step(gravity, &params, &mut islands, ..., &mut bodies, ...);
//! #   break;
//! }
//! # }
//! ```

use crate::control::{ControlError, Controller, Goal, Observation};
use crate::dlo::Dlo;
use crate::features::{FeatureTracker, feature_arc_lengths};
use crate::gripper::CommandLimits;
use crate::scene::FeatureSpec;
use nalgebra::Vector3;
use rapier3d::math::Vector;
use rapier3d::prelude::{MultibodyJointSet, RigidBodySet};

/// A DLO, its feature tracker, command limits and controller, stepped inside an app's world.
pub struct DloPlugin {
    dlo: Dlo,
    tracker: FeatureTracker,
    limits: CommandLimits,
    controller: Box<dyn Controller + Send>,
    goal: Option<Goal>,
    steps_per_control: u64,
    dt: f32,
    period: f32,
    step: u64,
    last_command: Vector,
    features: Vec<f32>,
    velocities: Vec<f32>,
}

impl DloPlugin {
    /// A plugin for `dlo` with features laid out by `features`, commands bounded by `limits`,
    /// physics step `dt` and `control_rate_hz` control steps per second.
    pub fn new(
        dlo: Dlo,
        features: &FeatureSpec,
        limits: CommandLimits,
        controller: Box<dyn Controller + Send>,
        dt: f32,
        control_rate_hz: f32,
    ) -> Self {
        let arc = feature_arc_lengths(features, dlo.constants().length);
        let m = arc.len();
        let steps_per_control = ((1.0 / (control_rate_hz * dt)).round() as u64).max(1);
        DloPlugin {
            dlo,
            tracker: FeatureTracker::new(arc, features.smoothing.0),
            limits,
            controller,
            goal: None,
            steps_per_control,
            dt,
            period: steps_per_control as f32 * dt,
            step: 0,
            last_command: Vector::ZERO,
            features: vec![0.0; 3 * m],
            velocities: vec![0.0; 3 * m],
        }
    }

    /// Sets what the controller should achieve; without a goal the gripper stays still.
    pub fn set_goal(&mut self, goal: Goal) {
        self.goal = Some(goal);
    }

    /// Call before every physics step. On control steps returns the command it applied.
    pub fn pre_step(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
    ) -> Result<Option<Vector>, ControlError> {
        self.dlo.prepare_step(multibody_joints);
        let tick = self.step.is_multiple_of(self.steps_per_control);
        self.step += 1;
        if !tick {
            return Ok(None);
        }
        let dlo = &self.dlo;
        self.tracker
            .update(self.period, |s, out| dlo.points_at(bodies, s, out));
        for (dst, p) in self
            .features
            .chunks_exact_mut(3)
            .zip(self.tracker.positions())
        {
            dst.copy_from_slice(&[p.x, p.y, p.z]);
        }
        for (dst, v) in self
            .velocities
            .chunks_exact_mut(3)
            .zip(self.tracker.velocities())
        {
            dst.copy_from_slice(&[v.x, v.y, v.z]);
        }
        let u = match &self.goal {
            Some(goal) => {
                let l = self.last_command;
                let obs = Observation {
                    time: (self.step - 1) as f64 * self.dt as f64,
                    period: self.period as f64,
                    features: &self.features,
                    feature_velocities: &self.velocities,
                    last_command: Vector3::new(l.x as f64, l.y as f64, l.z as f64),
                };
                let u = self.controller.command(&obs, goal)?;
                Vector::new(u.x as f32, u.y as f32, u.z as f32)
            }
            None => Vector::ZERO,
        };
        let r = self.dlo.gripper_position(bodies).unwrap_or(Vector::ZERO);
        let applied = self.limits.apply(r, u, self.period);
        self.dlo.set_gripper_velocity(bodies, applied);
        self.last_command = applied;
        Ok(Some(applied))
    }

    /// Distance of the goal's feature from the goal position at the last control step.
    pub fn error(&self) -> Option<f64> {
        let goal = self.goal.as_ref()?;
        let p = self.tracker.positions().get(goal.feature)?;
        Some((Vector3::new(p.x as f64, p.y as f64, p.z as f64) - goal.position).norm())
    }

    /// The DLO (handles to its bodies, gripper and nails).
    pub fn dlo(&self) -> &Dlo {
        &self.dlo
    }

    /// The DLO, mutably (e.g. to nail it).
    pub fn dlo_mut(&mut self) -> &mut Dlo {
        &mut self.dlo
    }

    /// Feature positions at the last control step.
    pub fn features(&self) -> &[Vector] {
        self.tracker.positions()
    }
}
