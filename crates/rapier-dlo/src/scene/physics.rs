//! Solver settings.

use super::{Count, Positive, Vec3};
use serde::{Deserialize, Serialize};

/// The default of `multibody_links`: the whole rope is one multibody (as many links as a rope
/// may have, `bounds::MAX_LINKS`).
pub const DEFAULT_MULTIBODY_LINKS: usize = 1_000;

/// How many multibodies a rope of `links` links is cut into with at most `multibody_links`
/// links each.
///
/// ```
/// use rapier_dlo::scene::multibody_pieces;
/// assert_eq!(multibody_pieces(20, 20), 1);
/// assert_eq!(multibody_pieces(50, 20), 3);
/// ```
pub fn multibody_pieces(links: usize, multibody_links: usize) -> usize {
    links.div_ceil(multibody_links.max(1)).max(1)
}

/// How a multibody's joint-space mass matrix is factorised each substep.
///
/// The default, `Auto`, is the articulated solver where this build of the crate has it (the
/// `articulated-solver` cargo feature, on in rapier-dlo's own workspace and its Python
/// package) and the dense one otherwise, so a scene runs in an app on the published rapier3d
/// as well as here; [`MultibodySolver::resolve`] says which.
///
/// ```
/// use rapier_dlo::scene::MultibodySolver;
/// let chosen = MultibodySolver::Auto.resolve();
/// assert_eq!(chosen == MultibodySolver::Articulated, MultibodySolver::ARTICULATED_AVAILABLE);
/// assert_eq!(MultibodySolver::Dense.resolve(), MultibodySolver::Dense);
/// ```
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum MultibodySolver {
    /// `Articulated` where this build has it, `Dense` otherwise.
    #[default]
    Auto,
    /// Rapier's own path: assemble the dense matrix and LU-factorise it, `O(links³)`, with
    /// semi-implicit Coriolis and gyroscopic terms.
    Dense,
    /// Featherstone's articulated-body recursion on the same matrix, `O(links)` (the patched
    /// Rapier's `Multibody::set_articulated_solver`); velocity-product forces are explicit.
    Articulated,
}

impl MultibodySolver {
    /// Whether this build has the articulated solver (rapier-dlo's `articulated-solver`
    /// feature, which needs the patched rapier3d).
    pub const ARTICULATED_AVAILABLE: bool = cfg!(feature = "articulated-solver");

    /// The solver that runs: `Auto` resolved for this build, any other choice as it is.
    pub fn resolve(self) -> MultibodySolver {
        match self {
            MultibodySolver::Auto if Self::ARTICULATED_AVAILABLE => MultibodySolver::Articulated,
            MultibodySolver::Auto => MultibodySolver::Dense,
            chosen => chosen,
        }
    }
}

/// Solver settings.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Physics time step in seconds.
    pub dt: Positive,
    /// Solver substeps per step (Rapier's `num_solver_iterations`). Each substep refactorises
    /// the multibody mass matrix, the dominant cost, so prefer more joint iterations to more
    /// substeps.
    pub substeps: Count,
    /// Constraint iterations per substep and per multibody piece of the rope (Rapier's
    /// `num_internal_pgs_iterations` is this times the number of pieces). These hold the
    /// gripper weld, the nails and the joints between pieces tight and cost little next to a
    /// substep.
    pub joint_iterations: Count,
    /// The most links one Rapier multibody holds (default: all, one multibody). A longer
    /// rope is cut into pieces of at most this many links, joined by impulse joints with the
    /// same springs. A dense multibody's step costs about the cube of its links, so pieces
    /// make a long rope's cost linear in its length, at a cost in accuracy the README's speed
    /// section states (the joints between pieces are softer than the springs inside a
    /// multibody). [`MultibodySolver::Articulated`] is cheaper still and keeps one multibody's
    /// accuracy: prefer it.
    pub multibody_links: Count,
    /// How each multibody's mass matrix is factorised (default `Auto`: `Articulated` where the
    /// build has it, 26-37x real time at 100 links instead of the dense solver's 0.9x; `Dense`
    /// otherwise).
    pub multibody_solver: MultibodySolver,
    /// Whether the rope collides with itself (default `true`): every two links that are not
    /// neighbours touch, with the rope's friction, so a rope laid on itself, coiled or knotted
    /// does not pass through itself; neighbours share a joint and never touch. `false` lets
    /// the rope pass through itself, as it did before this switch existed. With no
    /// link near another the trajectories are the same either way, unless the rope touches an
    /// obstacle: Rapier then solves the obstacle's contacts in another order, which moves
    /// results in the last digits.
    pub self_collision: bool,
    /// Gravity in m/s^2.
    pub gravity: Vec3,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        PhysicsSpec {
            dt: Positive::lit(1.0 / 60.0),
            substeps: Count::lit(1),
            joint_iterations: Count::lit(16),
            multibody_links: Count::lit(DEFAULT_MULTIBODY_LINKS),
            multibody_solver: MultibodySolver::Auto,
            self_collision: true,
            gravity: [0.0, 0.0, -9.81],
        }
    }
}
