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

/// How the rod's joint springs (bending, twisting and, on an extensible rod, stretching) are
/// integrated over a substep of length `h`.
///
/// Both schemes move the links with the new velocity (`q⁺ = q + h v⁺`) and take the springs
/// implicitly, so a stiff rod is stable at any step; they differ in where the spring force is
/// taken. For one mode of angular frequency `ω`, with `s = (ω h)²`:
///
/// | scheme | amplitude kept per cycle | period |
/// |---|---|---|
/// | `BackwardEuler` | about `exp(−π ω h)` | longer by about `s / 3` |
/// | `SecondOrder` | about `1 − (ω h)³ / 8` | longer by about `s / 8` |
///
/// At dt 1/60 a stiff 0.5 m rod (3.9 Hz) keeps 30% of its amplitude per cycle with the first
/// and over 99% with the second. Kelvin-Voigt damping (`dlo.damping_time`) is physical and
/// applies to both.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum SpringIntegration {
    /// Rapier's own implicit joint springs: the force is taken at the end of the substep,
    /// `-k (q + h v⁺)`. It damps every vibration, fast ones most, which keeps a rope calm at
    /// large steps; the project's models and figures were made with it.
    #[default]
    BackwardEuler,
    /// The force at the start of the substep, an implicit share of its change and a little
    /// of the last substep's change: `-k (q + α h (v⁺ − v) + μ h (v − v⁻))`, with
    /// `α` = [`SpringIntegration::SECOND_ORDER_IMPLICIT_SHARE`] and `μ` =
    /// [`SpringIntegration::SECOND_ORDER_MEMORY`]. Without the memory (`μ = 0`) the
    /// amplification matrix has determinant 1: every mode keeps its energy. The memory damps
    /// what the step cannot resolve (a mode with `ω h ≫ 1` keeps 0.67 of its amplitude per
    /// step) and costs a resolved one a loss third order in `ω h`, so a vibration the step
    /// follows keeps its amplitude. Needs the rope in one multibody (`multibody_links` ≥
    /// `dlo.links`): the joints between pieces are Rapier motors, which stay backward Euler.
    SecondOrder,
}

impl SpringIntegration {
    /// `α` of [`SpringIntegration::SecondOrder`]: the share of the force's change over the
    /// substep taken implicitly. At least 1/4 keeps every stiffness stable; 1/4 itself leaves
    /// the stiffest modes ringing undamped at the step's Nyquist rate, and more lengthens the
    /// period by `(α/2 − 1/24) s`.
    pub const SECOND_ORDER_IMPLICIT_SHARE: f32 = 0.3;
    /// `μ` of [`SpringIntegration::SecondOrder`]: the share of the last substep's velocity
    /// change in the force, which damps the unresolved modes.
    pub const SECOND_ORDER_MEMORY: f32 = 0.04;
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
    /// How the joint springs are integrated (default `BackwardEuler`, which damps vibration;
    /// `SecondOrder` keeps a free vibration's amplitude at the steps the scenes use).
    pub spring_integration: SpringIntegration,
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
            spring_integration: SpringIntegration::BackwardEuler,
            self_collision: true,
            gravity: [0.0, 0.0, -9.81],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::SpringIntegration;
    use nalgebra::Matrix3;

    /// One substep of `SecondOrder` on a spring of `s = (ω h)²`, acting on (q, h v, h δv):
    /// `h Δv (1 + α s) = −s (q + μ h δv)`, then `h v⁺ = h v + h Δv`, `q⁺ = q + h v⁺`.
    fn amplification(s: f64) -> Matrix3<f64> {
        let alpha = SpringIntegration::SECOND_ORDER_IMPLICIT_SHARE as f64;
        let mu = SpringIntegration::SECOND_ORDER_MEMORY as f64;
        let (dq, dd) = (-s / (1.0 + alpha * s), -s * mu / (1.0 + alpha * s));
        Matrix3::new(1.0 + dq, 1.0, dd, dq, 1.0, dd, dq, 0.0, dd)
    }

    fn spectral_radius(s: f64) -> f64 {
        amplification(s)
            .complex_eigenvalues()
            .iter()
            .map(|e| e.norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn second_order_springs_are_stable_for_every_stiffness() {
        for k in -60..=100 {
            let s = 10f64.powf(k as f64 / 10.0);
            let radius = spectral_radius(s);
            assert!(radius <= 1.0 + 1e-9, "s = {s:e}: spectral radius {radius}");
        }
        // What the step cannot resolve is damped, not left ringing.
        assert!(spectral_radius(1e12) < 0.7);
    }

    #[test]
    fn second_order_springs_keep_a_resolved_vibration() {
        // ω h = 0.1: ~63 steps a cycle.
        let e = amplification(0.01).complex_eigenvalues();
        let mode = e
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        let steps_per_cycle = 2.0 * std::f64::consts::PI / mode.arg().abs();
        let kept = mode.norm().powf(steps_per_cycle);
        assert!(1.0 - kept < 2e-4, "kept {kept} per cycle");
        assert!((0.1 / mode.arg().abs() - 1.0).abs() < 2e-3);
    }
}
