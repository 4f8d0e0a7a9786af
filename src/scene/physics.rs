//! Solver settings.

use super::{Count, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// Solver settings.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Physics time step in seconds.
    pub dt: Positive,
    /// Solver substeps per step (Rapier's `num_solver_iterations`). Each substep rebuilds the
    /// multibody mass matrix, the dominant cost, so prefer more joint iterations to more substeps.
    pub substeps: Count,
    /// Constraint iterations per substep (Rapier's `num_internal_pgs_iterations`). These hold
    /// the gripper weld and the nails tight and cost little next to a substep.
    pub joint_iterations: Count,
    /// Gravity in m/s^2.
    pub gravity: Vec3,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        PhysicsSpec {
            dt: Positive::lit(1.0 / 60.0),
            substeps: Count::lit(1),
            joint_iterations: Count::lit(16),
            gravity: [0.0, 0.0, -9.81],
        }
    }
}
