//! A DLO and its controller as a plugin of someone else's Rapier world.
//!
//! The app owns the pipeline and the sets; [`crate::sim::Dlo::builder`] adds the rod to them and
//! [`DloPlugin::pre_step`], called before every `PhysicsPipeline::step`, does the rest through
//! the same [`DloStepper`] core as the headless [`crate::sim::DloWorld`]: it re-centres the
//! rod's springs and, once per control period, reads the features, asks the [`Controller`] for
//! a command and sets the gripper's velocity. The plugin touches only the bodies and joints of
//! its DLO.
//!
//! This module sits above the simulation and control layers and joins them; the experiment
//! harness may use it, nothing below imports it.
//!
//! ```
//! use rapier3d::prelude::*;
//! use rapier_dlo::control::{Controller, ControlError, Goal, Observation};
//! use rapier_dlo::plugin::DloPlugin;
//! use rapier_dlo::sim::{Dlo, RapierSets, integration_parameters};
//! use rapier_dlo::{Feature, Scene};
//!
//! # struct Still;
//! # impl Controller for Still {
//! #     fn command(&mut self, _: &Observation<'_>, _: &Goal, u: &mut [f32]) -> Result<(), ControlError> {
//! #         u.fill(0.0);
//! #         Ok(())
//! #     }
//! #     fn name(&self) -> &str { "still" }
//! # }
//! let scene = Scene::default();
//! let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
//! let (mut impulse_joints, mut multibody_joints) = (ImpulseJointSet::new(), MultibodyJointSet::new());
//! let dlo = Dlo::builder(&scene.dlo).build(RapierSets {
//!     bodies: &mut bodies,
//!     colliders: &mut colliders,
//!     impulse_joints: &mut impulse_joints,
//!     multibody_joints: &mut multibody_joints,
//! })?;
//! let params = integration_parameters(&scene);
//! let mut plugin = DloPlugin::builder(dlo, Still).scene(&scene).build(&params)?;
//! plugin.set_goal(Goal::point(Feature::new(5).unwrap(), Vector::new(0.2, 0.0, 0.25)));
//!
//! let (mut pipeline, mut islands) = (PhysicsPipeline::new(), IslandManager::new());
//! let (mut broad_phase, mut narrow_phase) = (BroadPhaseBvh::new(), NarrowPhase::new());
//! let (mut soft_bodies, mut ccd) = (SoftBodySet::new(), CCDSolver::new());
//! for _ in 0..12 {
//!     plugin.pre_step(&mut bodies, &impulse_joints, &mut multibody_joints)?;
//!     pipeline.step(
//!         Vector::new(0.0, 0.0, -9.81), &params, &mut islands, &mut broad_phase,
//!         &mut narrow_phase, &mut bodies, &mut colliders, &mut impulse_joints,
//!         &mut multibody_joints, &mut soft_bodies, &mut ccd, &(), &(),
//!     );
//! }
//! assert!(plugin.error().is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::common::Feature;
use crate::control::{ControlError, Controller, Goal, Objective, ShapeGoal};
use crate::scene::{FeatureSpec, InvariantSpec, Scene};
use crate::sim::{
    CommandLimits, ControlledGripper, Dlo, DloStepper, InvariantMonitor, SimError, scene_grippers,
};
use rapier3d::math::Vector;
use rapier3d::prelude::{ImpulseJointSet, IntegrationParameters, MultibodyJointSet, RigidBodySet};

/// An error of a plugin step.
#[derive(Debug, thiserror::Error)]
pub enum PluginError {
    /// The simulation of the DLO failed (e.g. it blew up and Rapier quarantined a link).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The controller failed.
    #[error(transparent)]
    Control(#[from] ControlError),
}

/// How a [`DloPlugin`] is set up: made by [`DloPlugin::builder`], finished by
/// [`DloPluginBuilder::build`].
#[must_use = "a builder does nothing until `build` is called"]
pub struct DloPluginBuilder<C> {
    dlo: Dlo,
    controller: C,
    features: FeatureSpec,
    grippers: Vec<ControlledGripper>,
    control_rate_hz: f32,
    invariants: InvariantSpec,
}

impl<C: Controller> DloPluginBuilder<C> {
    /// The feature layout (default: [`FeatureSpec::default`], the paper's 10 features).
    pub fn features(mut self, features: &FeatureSpec) -> Self {
        self.features = features.clone();
        self
    }

    /// The paper's one translating gripper at the far end, with `limits` on its command (the
    /// default, with no limits).
    pub fn limits(mut self, limits: CommandLimits) -> Self {
        self.grippers = vec![ControlledGripper::paper(limits)];
        self
    }

    /// The controlled grippers, in command order (each must hold an end the DLO was built to
    /// hold, see [`crate::sim::DloBuilder::near_gripper`]).
    pub fn grippers(mut self, grippers: Vec<ControlledGripper>) -> Self {
        self.grippers = grippers;
        self
    }

    /// Control steps per second (default 10 Hz, the paper's); one period must be a whole
    /// number of physics steps.
    pub fn control_rate_hz(mut self, rate: f32) -> Self {
        self.control_rate_hz = rate;
        self
    }

    /// Tolerances of the physical invariants checked every control step (default:
    /// [`InvariantSpec::default`]); a violation makes [`DloPlugin::pre_step`] fail.
    pub fn invariants(mut self, tolerances: InvariantSpec) -> Self {
        self.invariants = tolerances;
        self
    }

    /// Features, command limits, control rate and invariant tolerances as a scene file gives
    /// them.
    pub fn scene(self, scene: &Scene) -> Self {
        self.features(&scene.features)
            .grippers(scene_grippers(scene))
            .control_rate_hz(scene.control_rate_hz.get())
            .invariants(scene.invariants.clone())
    }

    /// The plugin for a world stepped with `params` (its `dt` sets the control clock).
    ///
    /// # Errors
    /// [`SimError::ControlRate`] unless a control period is a whole number of `params.dt`,
    /// [`SimError::NotHeld`] for a gripper at an end the DLO does not hold.
    pub fn build(self, params: &IntegrationParameters) -> Result<DloPlugin<C>, SimError> {
        let stepper = DloStepper::new(
            self.dlo,
            &self.features,
            self.grippers,
            params,
            self.control_rate_hz,
        )?
        .with_invariants(self.invariants);
        Ok(DloPlugin {
            stepper,
            controller: self.controller,
            goal: None,
        })
    }
}

/// A DLO, its features, command limits and controller, stepped inside an app's world.
pub struct DloPlugin<C> {
    stepper: DloStepper,
    controller: C,
    goal: Option<Objective>,
}

impl<C: Controller> DloPlugin<C> {
    /// A builder for the plugin of `dlo` driven by `controller`.
    pub fn builder(dlo: Dlo, controller: C) -> DloPluginBuilder<C> {
        DloPluginBuilder {
            dlo,
            controller,
            features: FeatureSpec::default(),
            grippers: vec![ControlledGripper::paper(CommandLimits::default())],
            control_rate_hz: 10.0,
            invariants: InvariantSpec::default(),
        }
    }

    /// Sets what the controller should achieve; without a goal the gripper stays still.
    pub fn set_goal(&mut self, goal: Goal) {
        self.goal = Some(Objective::Point(goal));
    }

    /// Sets a desired shape (several features at once) for the controller to achieve.
    pub fn set_shape_goal(&mut self, goal: ShapeGoal) {
        self.goal = Some(Objective::Shape(goal));
    }

    /// Sets what the controller should achieve, of either kind (e.g. a task runtime's
    /// [`crate::task::TaskRuntime::objective`]).
    pub fn set_objective(&mut self, objective: Objective) {
        self.goal = Some(objective);
    }

    /// The current objective, of either kind.
    pub fn objective(&self) -> Option<&Objective> {
        self.goal.as_ref()
    }

    /// Drops the goal: the gripper stops at the next control step.
    pub fn clear_goal(&mut self) {
        self.goal = None;
    }

    /// The current goal, if it is one feature's.
    pub fn goal(&self) -> Option<&Goal> {
        match &self.goal {
            Some(Objective::Point(goal)) => Some(goal),
            _ => None,
        }
    }

    /// The current goal, if it is a shape.
    pub fn shape_goal(&self) -> Option<&ShapeGoal> {
        match &self.goal {
            Some(Objective::Shape(goal)) => Some(goal),
            _ => None,
        }
    }

    /// Call before every physics step. Every step it reads the wrench on each gripper from
    /// its weld in `impulse_joints` and holds the grippers to their force limits; on control
    /// steps it returns the command it applied (`n` values, see [`crate::sim::grippers`]).
    ///
    /// # Errors
    /// [`PluginError::Sim`] when the DLO blew up (a body quarantined by Rapier or a
    /// non-finite feature) or broke an invariant, [`PluginError::Control`] when the controller
    /// refuses the step.
    pub fn pre_step(
        &mut self,
        bodies: &mut RigidBodySet,
        impulse_joints: &ImpulseJointSet,
        multibody_joints: &mut MultibodyJointSet,
    ) -> Result<Option<Vec<f32>>, PluginError> {
        let Some(time) = self
            .stepper
            .prepare_step(bodies, impulse_joints, multibody_joints)
        else {
            return Ok(None);
        };
        self.stepper.read_features(bodies)?;
        let mut u = vec![0.0f32; self.stepper.command().len()];
        if let Some(goal) = &self.goal {
            let obs = self.stepper.observation(time, self.stepper.command());
            self.controller.pursue(&obs, goal, &mut u)?;
        }
        Ok(Some(self.stepper.apply_command(bodies, &u)?.to_vec()))
    }

    /// Distance of the goal's feature from the goal position at the last control step (for
    /// a shape, the largest of its features'), m.
    pub fn error(&self) -> Option<f32> {
        let features = self.stepper.features().flat_positions();
        Some(self.goal.as_ref()?.error(features)? as f32)
    }

    /// The position of `feature` at the last control step.
    pub fn feature(&self, feature: Feature) -> Option<Vector> {
        self.features().get(feature.index()).copied()
    }

    /// Feature positions at the last control step, from the fixed end.
    pub fn features(&self) -> &[Vector] {
        self.stepper.features().positions()
    }

    /// The controller (e.g. to read its update count or model error).
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, mutably.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The DLO (handles to its bodies, gripper and nails).
    pub fn dlo(&self) -> &Dlo {
        self.stepper.dlo()
    }

    /// The DLO, mutably (e.g. to nail it).
    pub fn dlo_mut(&mut self) -> &mut Dlo {
        self.stepper.dlo_mut()
    }

    /// The invariant monitor: tolerances and the worst values seen so far.
    pub fn invariants(&self) -> &InvariantMonitor {
        self.stepper.invariants()
    }

    /// The stepping core (clock, limits, features).
    pub fn stepper(&self) -> &DloStepper {
        &self.stepper
    }

    /// The DLO and the controller, given back (e.g. to [`Dlo::remove`] the DLO).
    pub fn into_parts(self) -> (Dlo, C) {
        (self.stepper.into_dlo(), self.controller)
    }
}
