//! The simulation layer: the DLO as a Rapier multibody, its obstacles, features and gripper.
//!
//! Owns everything that touches Rapier. It reads [`crate::scene`] descriptions and never imports
//! the learning or control layers: what comes out is feature positions and velocities, what goes
//! in is a gripper velocity (a twist for a rotating gripper).
//!
//! - [`Dlo`] ([`rod`]): the rod's bodies and joints inside *your* sets; nails.
//! - [`add_obstacle`], [`SceneObstacles`]: scene obstacles as parry colliders in any world,
//!   fixed or on kinematic bodies driven along their scripts.
//! - [`FeatureTracker`]: feature arc lengths, positions, finite-difference velocities.
//! - [`CommandLimits`]: speed limits, workspace box and locked axes of a gripper's command,
//!   its force and torque limits ([`stall`]) and the taut-rope guard ([`TautGuard`]).
//! - [`grippers`]: the controlled grippers, and the flat command and pose vectors.
//! - [`DloStepper`]: the one stepping core (springs, features, limits, gripper velocity).
//! - [`InvariantMonitor`]: joint and weld gaps, weld angle, nail drift, link speeds.
//! - [`OtherRods`]: the scene's further rods beside the DLO, held at their ends.
//! - [`DloWorld`]: a headless world around the core, stepped at the control rate.
//! - [`Script`]: open-loop gripper scripts.
//! - [`oracle_jacobian`]: the simulation's own local Jacobian, by finite differences.

mod error;
mod features;
pub mod grippers;
mod invariants;
mod limits;
mod obstacles;
mod oracle;
mod other_rods;
pub mod rod;
mod script;
mod stepper;
mod world;

pub use error::SimError;
pub use features::{FeatureTracker, feature_arc_lengths};
pub use grippers::{ControlledGripper, GripperLoad, scene_grippers};
pub use invariants::{InvariantMonitor, InvariantReading};
pub use limits::{CommandLimits, STALL_HYSTERESIS, TautGuard, TautState, slip_stall, stall};
pub use obstacles::{
    ObstacleError, ObstacleHandle, SceneObstacles, add_obstacle, obstacle_collider, obstacle_frame,
    obstacle_shape, obstacle_surface, rotation_of,
};
pub use oracle::{PROBE_SPEED, PROBE_TURN_RATE, oracle_jacobian};
pub use other_rods::{OtherRods, other_rod_group};
pub use rod::{
    DEFAULT_DLO_GROUP, Dlo, DloBuilder, DloError, NailId, RapierSets, RodConstants, substep_length,
};
pub use script::Script;
pub use stepper::DloStepper;
pub use world::{DloWorld, RunOptions, WorldSetup, integration_parameters};
