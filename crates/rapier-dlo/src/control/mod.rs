//! The control layer: what turns the observed shape and a goal into a gripper command.
//!
//! [`Controller`] is the interface every controller implements, so tasks, logs and the
//! [`crate::plugin::DloPlugin`] work with any of them. [`AdaptiveController`] is the paper's.
//! Controllers read an [`Observation`] (flat arrays, so any number of features and any command
//! dimension fit the same signature) and write a command; they never import Rapier or the
//! simulation layer. Limits on the command (speed, workspace, locked axes) are applied after
//! the controller, once, by [`crate::sim::CommandLimits`]; the locked axes are in the
//! observation so a controller can leave them out of its pseudo-inverse.
//!
//! ```
//! use rapier_dlo::control::{Controller, ControlError, Goal, Observation};
//!
//! /// Moves the gripper straight towards the goal: a (bad) controller with no model.
//! struct Straight;
//!
//! impl Controller for Straight {
//!     fn command(&mut self, obs: &Observation<'_>, goal: &Goal, u: &mut [f32]) -> Result<(), ControlError> {
//!         let y = obs.feature(goal.feature).ok_or(ControlError::NoSuchFeature {
//!             feature: goal.feature,
//!             count: obs.features.len() / 3,
//!         })?;
//!         u.copy_from_slice(&(0.5 * (goal.position - y)).to_array());
//!         Ok(())
//!     }
//!     fn name(&self) -> &str {
//!         "straight"
//!     }
//! }
//! ```

mod adaptive;
mod baselines;
mod servo;

pub use adaptive::{AdaptiveController, AdaptiveParams, UpdateLaw};
pub use baselines::{Broyden, DiminishingRigidity, GivenJacobian, WindowedLeastSquares};
pub use servo::{ServoGains, masked_pinv, masked_pinv_any, servo_command, servo_command_stacked};

/// What a controller sees at a control step (defined in [`crate::common`]).
pub use crate::common::Observation;

use crate::common::Feature;
use crate::learn::rbfn::ModelError;
use glam::Vec3;

/// What a controller checks of an [`Observation`] (the type is the bottom layer's, so the
/// simulation can build one without importing this layer).
impl Observation<'_> {
    /// Checks the observation and command buffer as [`Observation::check`] does, and that the
    /// goal's feature is one of the `m`; returns the feature's array index.
    ///
    /// # Errors
    /// [`ControlError::Dimension`] or [`ControlError::NoSuchFeature`].
    pub fn target_index(
        &self,
        goal: &Goal,
        m: usize,
        n: usize,
        command: &[f32],
    ) -> Result<usize, ControlError> {
        self.check(m, n, command)?;
        let i = goal.feature.index();
        if i >= m {
            return Err(ControlError::NoSuchFeature {
                feature: goal.feature,
                count: m,
            });
        }
        Ok(i)
    }

    /// Checks the observation and the command buffer against a controller's `m` features and
    /// `n` command components.
    ///
    /// # Errors
    /// [`ControlError::Dimension`] naming the array of the wrong length.
    pub fn check(&self, m: usize, n: usize, command: &[f32]) -> Result<(), ControlError> {
        for (what, got, expected) in [
            ("feature positions", self.features.len(), 3 * m),
            ("feature velocities", self.feature_velocities.len(), 3 * m),
            ("last command", self.last_command.len(), n),
            ("locked axes", self.locked.len(), n),
            ("command", command.len(), n),
        ] {
            if got != expected {
                return Err(ControlError::Dimension {
                    what,
                    got,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// What the controller should achieve now: a feature at a desired position, moving with a
/// desired velocity (zero for a fixed point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goal {
    /// The target feature.
    pub feature: Feature,
    /// Desired position y_d, m.
    pub position: Vec3,
    /// Desired velocity y_dot_d, m/s.
    pub velocity: Vec3,
}

impl Goal {
    /// `feature` held at `position`.
    pub fn point(feature: Feature, position: Vec3) -> Goal {
        Goal {
            feature,
            position,
            velocity: Vec3::ZERO,
        }
    }
}

/// What the controller should achieve now: several features at desired positions at once
/// (a desired shape); their Jacobians are stacked.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeGoal {
    /// The target features, each at most once.
    pub features: Vec<Feature>,
    /// Their desired positions, m.
    pub positions: Vec<Vec3>,
}

impl ShapeGoal {
    /// The goal of `features` at `positions`.
    ///
    /// # Errors
    /// [`ControlError::Dimension`] when the lengths differ or there is no feature,
    /// [`ControlError::RepeatedFeature`] for a feature listed twice.
    pub fn new(features: Vec<Feature>, positions: Vec<Vec3>) -> Result<ShapeGoal, ControlError> {
        if features.len() != positions.len() || features.is_empty() {
            return Err(ControlError::Dimension {
                what: "shape goal positions",
                got: positions.len(),
                expected: features.len().max(1),
            });
        }
        for (k, f) in features.iter().enumerate() {
            if features[..k].contains(f) {
                return Err(ControlError::RepeatedFeature { feature: *f });
            }
        }
        Ok(ShapeGoal {
            features,
            positions,
        })
    }

    /// The largest distance of a target feature from its desired position in `features`
    /// (`3 m` positions), m; `None` if a target feature is missing.
    pub fn error(&self, features: &[f32]) -> Option<f32> {
        let mut worst: f32 = 0.0;
        for (f, p) in self.features.iter().zip(&self.positions) {
            let y = features.get(3 * f.index()..3 * f.index() + 3)?;
            worst = worst.max((Vec3::new(y[0], y[1], y[2]) - *p).length());
        }
        Some(worst)
    }
}

/// What a controller pursues at a control step: one feature's [`Goal`] or a [`ShapeGoal`].
/// The one goal type of a task ([`crate::task::TaskRuntime::objective`]) and of the plugin.
#[derive(Clone, Debug, PartialEq)]
pub enum Objective {
    /// One feature at a (possibly moving) point.
    Point(Goal),
    /// Several features at their points at once.
    Shape(ShapeGoal),
}

impl Objective {
    /// The error of `features` (`3 m` positions) against the objective: the distance of the
    /// goal's feature from its point, or for a shape the largest of its features', m, computed
    /// in `f64` from the `f32` difference; `None` if a feature is missing.
    pub fn error(&self, features: &[f32]) -> Option<f64> {
        let distance = |f: Feature, p: Vec3| {
            let y = features.get(3 * f.index()..3 * f.index() + 3)?;
            Some((Vec3::new(y[0], y[1], y[2]) - p).as_dvec3().length())
        };
        match self {
            Objective::Point(goal) => distance(goal.feature, goal.position),
            Objective::Shape(shape) => {
                let mut worst = 0.0f64;
                for (f, p) in shape.features.iter().zip(&shape.positions) {
                    worst = worst.max(distance(*f, *p)?);
                }
                Some(worst)
            }
        }
    }

    /// The features the objective is about, in its order.
    pub fn features(&self) -> Vec<Feature> {
        match self {
            Objective::Point(goal) => vec![goal.feature],
            Objective::Shape(shape) => shape.features.clone(),
        }
    }

    /// The objective's points now, in the order of [`Objective::features`].
    pub fn positions(&self) -> Vec<Vec3> {
        match self {
            Objective::Point(goal) => vec![goal.position],
            Objective::Shape(shape) => shape.positions.clone(),
        }
    }

    /// The desired velocity of a point goal (a path's); zero for a shape.
    pub fn velocity(&self) -> Vec3 {
        match self {
            Objective::Point(goal) => goal.velocity,
            Objective::Shape(_) => Vec3::ZERO,
        }
    }
}

/// An error of a controller.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The goal names a feature the controller does not have.
    #[error("target {feature} does not exist (the controller has {count} features)")]
    NoSuchFeature {
        /// Requested feature.
        feature: Feature,
        /// Features available.
        count: usize,
    },
    /// An array of the observation or the command has the wrong length.
    #[error("{what}: {got} values, the controller expects {expected}")]
    Dimension {
        /// Which array.
        what: &'static str,
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// The model could not be used.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A shape goal lists a feature twice.
    #[error("the shape goal lists {feature} twice")]
    RepeatedFeature {
        /// The feature.
        feature: Feature,
    },
    /// The controller cannot pursue this kind of goal or command these grippers.
    #[error("the {controller} controller does not support {what}")]
    Unsupported {
        /// The controller's name.
        controller: String,
        /// What it does not support.
        what: &'static str,
    },
}

/// Anything that computes a gripper command each control step.
pub trait Controller {
    /// Writes this step's command (`n` values, e.g. a linear velocity in m/s for n = 3) into
    /// `command`. Must write finite values.
    ///
    /// # Errors
    /// [`ControlError`] when the observation, goal or command buffer does not fit the
    /// controller.
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError>;

    /// Writes this step's command for a shape goal (several features at once).
    ///
    /// # Errors
    /// As [`Controller::command`]; controllers without shape goals (the default) return
    /// [`ControlError::Unsupported`].
    fn command_shape(
        &mut self,
        obs: &Observation<'_>,
        goal: &ShapeGoal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let _ = (obs, goal, command);
        Err(ControlError::Unsupported {
            controller: self.name().to_string(),
            what: "shape goals",
        })
    }

    /// Writes the command for `objective`: [`Controller::command`] for a point goal,
    /// [`Controller::command_shape`] for a shape.
    ///
    /// # Errors
    /// As the method it calls.
    fn pursue(
        &mut self,
        obs: &Observation<'_>,
        objective: &Objective,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        match objective {
            Objective::Point(goal) => self.command(obs, goal, command),
            Objective::Shape(goal) => self.command_shape(obs, goal, command),
        }
    }

    /// The norm of the last model error `e_w = y_dot - J_hat r_dot` (eq. 8), if the controller
    /// has a model.
    fn model_error(&self) -> Option<f64> {
        None
    }

    /// A short name for logs.
    fn name(&self) -> &str;
}
