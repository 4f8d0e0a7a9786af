//! The deformable linear object as a Rapier multibody: capsules joined by spherical joints with
//! implicit bending and twisting springs.
//!
//! This module owns the Rapier objects of one DLO (its links, the fixed anchor, the kinematic
//! gripper and its weld, the nails) and nothing else: it is given the caller's body, collider and
//! joint sets and only touches the handles it created there. That is what lets a DLO live inside
//! someone else's Rapier app (see [`Dlo::builder`]).
//!
//! # Discretisation
//! A rod of length `L`, bending rigidity `EI` and twisting rigidity `GJ` is cut into `N` links
//! of length `l = L / N`. Each joint stands for a length `l` of rod, so its angular spring has
//! stiffness `EI / l` (bending axes) and `GJ / l` (twist, the link axis). The clamp at the fixed
//! end stands for half a link and gets `2 EI / l`: with the links' masses lumped at their centres
//! this makes the static tip deflection of a cantilever the trapezoidal rule of the beam integral,
//! exact as `N` grows and within a few percent at `N = 20`. Damping is Kelvin-Voigt:
//! each joint's damping is `damping_time` times its stiffness.
//!
//! Rapier integrates the joint springs on the joint's accumulated angular coordinates, which
//! drift away from the true relative rotation once a joint has turned about several axes.
//! [`Dlo::prepare_step`] re-centres each spring's rest value every step so the restoring torque
//! is always that of the springs' energy `½ θᵀ K θ` at the actual relative rotation `R`
//! (`θ = log R`: `-K θ`, and the terms a spherical joint's angular-velocity coordinates add
//! where a joint is both twisted and bent), and renormalises `R`, whose norm Rapier lets drift.
//!
//! # Pieces
//! A rod may be cut into several multibodies ([`DloBuilder::multibody_links`]): each piece
//! after the first has a free root, joined to the previous piece's last link by a spherical
//! impulse joint whose angular motors are the joint's spring and damper. Off by default: the
//! joints between pieces are solved iteratively and hold a stiff rod less well than one
//! multibody does (the README's speed section has the measurements).
//!
//! # Self-collision
//! On by default ([`DloBuilder::self_collision`]): links that are not neighbours collide with
//! the rope's friction. Neighbours share a joint with contacts off, and links closer along the
//! rope than a hairpin (`pi r`) are kept out of contact by a free joint (see
//! `ignore_close_neighbours`).
//!
//! # Solvers
//! Each multibody's mass matrix is factorised densely (Rapier's own path, `O(N³)`) or by the
//! articulated-body recursion of the patched Rapier (`O(N)`, [`DloBuilder::multibody_solver`]);
//! the second is what makes ropes of a hundred links and more run faster than real time, and
//! the default wherever the build has it ([`MultibodySolver::Auto`]).
//!
//! # Files
//! `constants` derives the rod's physical constants, `builder` and `layout` put its links into
//! a world, `springs` keeps its joint springs right every step, `ends` reads and drives what
//! holds its ends, `geometry` reads its shape and `nails` pins it mid-run.

use crate::scene::{
    DEFAULT_MULTIBODY_LINKS, DloSpec, HeldEnd, InitialShape, Mass, MultibodySolver, NearEnd,
    SceneError, SpringIntegration, Stiffness, Stretch, Vec3, multibody_pieces,
};

mod builder;
mod constants;
mod ends;
mod geometry;
mod layout;
mod nails;
mod springs;

pub use builder::DloBuilder;
pub use constants::RodConstants;
use nails::Nail;
pub use nails::NailId;
pub use springs::substep_length;

use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

/// The default collision group of a DLO's links ([`DloBuilder::collision_group`]).
pub const DEFAULT_DLO_GROUP: Group = Group::GROUP_32;

/// An error while building or changing a DLO.
#[derive(Debug, thiserror::Error)]
pub enum DloError {
    /// Rapier refused a multibody joint (e.g. a body already in another multibody).
    #[error("rapier refused the multibody joint of link {link}")]
    JointRefused {
        /// The link index.
        link: usize,
    },
    /// An arc-length position outside the DLO.
    #[error("arc length {s} m is outside the DLO (0..={length} m)")]
    OutOfRange {
        /// The requested arc length.
        s: f32,
        /// The DLO's length.
        length: f32,
    },
    /// A nail handle that is not (or no longer) nailed.
    #[error("nail {0} is not active")]
    UnknownNail(usize),
    /// The rod's description is invalid (it was built in code and never validated).
    #[error("invalid DLO description: {0}")]
    Spec(#[source] Box<SceneError>),
    /// The articulated multibody solver was asked for, but this build of the crate has no
    /// access to it: it lives in the patched rapier3d of rapier-dlo's `vendor/rapier3d`.
    #[error(
        "physics.multibody_solver: `Articulated` needs rapier-dlo's cargo feature \
         `articulated-solver` and the patched rapier3d it calls: add \
         `features = [\"articulated-solver\"]` to your `rapier-dlo` dependency and \
         `[patch.crates-io] rapier3d = {{ path = \"RAPIER_DLO/vendor/rapier3d\" }}` to your \
         workspace's Cargo.toml, or use `Dense`"
    )]
    SolverUnavailable,
    /// Second-order springs were asked for on a rope cut into several multibodies: the joints
    /// between pieces are Rapier motors, which only integrate backward Euler.
    #[error(
        "physics.spring_integration: `SecondOrder` needs the rope in one multibody, but its \
         {links} links are cut into {pieces} pieces: raise physics.multibody_links to at least \
         {links}, or use `BackwardEuler`"
    )]
    SecondOrderNeedsOneMultibody {
        /// The rope's links.
        links: usize,
        /// The multibodies it is cut into.
        pieces: usize,
    },
}

/// The sets of the Rapier world a DLO is added to.
pub struct RapierSets<'a> {
    /// Rigid bodies.
    pub bodies: &'a mut RigidBodySet,
    /// Colliders.
    pub colliders: &'a mut ColliderSet,
    /// Impulse joints (the gripper weld and nails live here).
    pub impulse_joints: &'a mut ImpulseJointSet,
    /// Multibody joints (the rod itself lives here).
    pub multibody_joints: &'a mut MultibodyJointSet,
}

impl RapierSets<'_> {
    /// The same sets, borrowed again for a shorter time (to pass them on and keep them).
    pub fn reborrow(&mut self) -> RapierSets<'_> {
        RapierSets {
            bodies: self.bodies,
            colliders: self.colliders,
            impulse_joints: self.impulse_joints,
            multibody_joints: self.multibody_joints,
        }
    }
}

/// One DLO inside a Rapier world: handles to what it created there.
///
/// ```
/// use rapier3d::prelude::*;
/// use rapier_dlo::scene::{DloSpec, HeldEnd};
/// use rapier_dlo::sim::{Dlo, RapierSets};
///
/// let (mut bodies, mut colliders) = (RigidBodySet::new(), ColliderSet::new());
/// let (mut impulse_joints, mut multibody_joints) = (ImpulseJointSet::new(), MultibodyJointSet::new());
/// let dlo = Dlo::builder(&DloSpec::default())
///     .collision_group(Group::GROUP_8)
///     .build(RapierSets {
///         bodies: &mut bodies,
///         colliders: &mut colliders,
///         impulse_joints: &mut impulse_joints,
///         multibody_joints: &mut multibody_joints,
///     })?;
/// assert_eq!(dlo.links().len(), 20);
/// assert!(dlo.gripper_at(HeldEnd::Far).is_some());
/// # Ok::<(), rapier_dlo::sim::DloError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Dlo {
    constants: RodConstants,
    anchor: RigidBodyHandle,
    links: Vec<RigidBodyHandle>,
    gripper: Option<(RigidBodyHandle, ImpulseJointHandle)>,
    /// The kinematic gripper holding the near end and its weld to the anchor, if held.
    near_gripper: Option<(RigidBodyHandle, ImpulseJointHandle)>,
    /// The rail of each gripper (near, far) in the gripper's frame, where it has one.
    rails: [Option<Vector>; 2],
    /// The fixed body nails attach to, made on the first nail.
    nail_base: Option<RigidBodyHandle>,
    /// Whether the anchor is a fixed body (the clamp), not a free root.
    anchor_is_fixed: bool,
    nails: Vec<Option<Nail>>,
    /// First link of each multibody, from the fixed end; the first is 0.
    segment_starts: Vec<usize>,
    springs: SpringIntegration,
    /// The one multibody's generalised velocities at the last step (second-order springs).
    previous_velocities: Vec<f32>,
}

impl Dlo {
    /// The links of each multibody, from the fixed end.
    pub(super) fn segments(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let n = self.links.len();
        self.segment_starts
            .iter()
            .enumerate()
            .map(move |(k, &start)| start..self.segment_starts.get(k + 1).copied().unwrap_or(n))
    }

    /// The rod constants.
    pub fn constants(&self) -> &RodConstants {
        &self.constants
    }

    /// How many Rapier multibodies the rod is cut into (see [`DloBuilder::multibody_links`]).
    pub fn multibody_pieces(&self) -> usize {
        self.segment_starts.len()
    }

    /// Handles of the links, from the fixed end to the gripper.
    pub fn links(&self) -> &[RigidBodyHandle] {
        &self.links
    }

    /// The body holding the first end (the multibody root): fixed, or a free body welded to
    /// the near gripper when that end is held.
    pub fn anchor(&self) -> RigidBodyHandle {
        self.anchor
    }

    /// Takes the DLO out of the world: its links, anchor, gripper, nail base, their colliders
    /// and joints. Nothing else in the sets is touched.
    pub fn remove(
        self,
        sets: RapierSets<'_>,
        islands: &mut IslandManager,
        soft_bodies: &mut SoftBodySet,
    ) {
        let bodies = self
            .links
            .iter()
            .rev()
            .copied()
            .chain(self.gripper.map(|g| g.0))
            .chain(self.near_gripper.map(|g| g.0))
            .chain(self.nail_base)
            .chain([self.anchor]);
        for body in bodies {
            sets.bodies.remove(
                body,
                islands,
                sets.colliders,
                sets.impulse_joints,
                sets.multibody_joints,
                soft_bodies,
                true,
            );
        }
    }

    /// Whether every body of the DLO is still enabled and finite. Rapier disables a body whose
    /// state went non-finite (and rolls its pose back), so a blow-up shows here even though
    /// every position stays finite.
    pub fn is_healthy(&self, bodies: &RigidBodySet) -> bool {
        self.links
            .iter()
            .chain(self.gripper.as_ref().map(|g| &g.0))
            .chain(self.near_gripper.as_ref().map(|g| &g.0))
            .chain([&self.anchor])
            .all(|h| {
                bodies
                    .get(*h)
                    .is_some_and(|b| b.is_enabled() && b.position().is_finite())
            })
    }
}

#[cfg(test)]
mod tests {
    use super::layout::smallest_rotation;
    use super::*;

    /// A gentle curve in many links turns each joint by less than glam's `from_rotation_arc`
    /// resolves: the links must still follow it (a hanging cable's first mode in 50 links was
    /// laid 7 mm off at its tip before).
    #[test]
    fn a_gentle_curve_keeps_the_turns_of_its_joints() {
        let from = Vector::X;
        for angle in [5e-5f32, 3e-4, 0.01, 1.0] {
            let to = Rotation::from_axis_angle(Vector::Y, angle) * from;
            let turned = smallest_rotation(from, to) * from;
            assert!(
                (turned - to).length() < 1e-6,
                "{angle} rad: {turned:?} vs {to:?}"
            );
        }
        assert_eq!(
            Rotation::from_rotation_arc(from, Rotation::from_axis_angle(Vector::Y, 3e-4) * from),
            Rotation::IDENTITY
        );
    }

    /// An app on the published rapier3d gets a typed error that says what to add; this
    /// workspace, which turns the feature on, gets the solver.
    #[test]
    fn the_articulated_solver_needs_its_feature() {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let built = Dlo::builder(&DloSpec::default())
            .multibody_solver(MultibodySolver::Articulated)
            .build(RapierSets {
                bodies: &mut bodies,
                colliders: &mut colliders,
                impulse_joints: &mut impulse_joints,
                multibody_joints: &mut multibody_joints,
            });
        if cfg!(feature = "articulated-solver") {
            assert!(built.is_ok(), "{:?}", built.err());
        } else {
            let Err(error) = built else {
                panic!("the articulated solver was built without its feature")
            };
            assert!(matches!(error, DloError::SolverUnavailable));
            let message = error.to_string();
            for needed in ["articulated-solver", "[patch.crates-io]", "vendor/rapier3d"] {
                assert!(message.contains(needed), "{message}");
            }
            assert!(bodies.is_empty(), "nothing is added to the app's world");
        }
    }
}
