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
//! is always `-k log(R)` of the actual relative rotation `R`, and renormalises `R`, whose norm
//! Rapier lets drift.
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

use crate::scene::{
    DEFAULT_MULTIBODY_LINKS, DloSpec, HeldEnd, InitialShape, Mass, MultibodySolver, NearEnd,
    SceneError, SpringIntegration, Stiffness, Stretch, Vec3, multibody_pieces,
};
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

/// Physical constants of the discretised rod, derived from a [`DloSpec`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodConstants {
    /// Number of links N.
    pub links: usize,
    /// Length of one link, m.
    pub link_length: f32,
    /// Total length, m.
    pub length: f32,
    /// Radius, m.
    pub radius: f32,
    /// Mass of one link, kg.
    pub link_mass: f32,
    /// Bending rigidity EI, N m^2.
    pub bending_rigidity: f32,
    /// Twisting rigidity GJ, N m^2.
    pub twisting_rigidity: f32,
    /// Axial rigidity EA, N; `None` for an inextensible rod.
    pub axial_rigidity: Option<f32>,
    /// Kelvin-Voigt relaxation time, s.
    pub damping_time: f32,
    /// Whether the near end is pinned ([`NearEnd::Pinned`]): the clamp's joint has no springs.
    pub pinned: bool,
}

impl RodConstants {
    /// A link's mass and its inertia as a solid cylinder about its own axis (x) and across it.
    pub fn link_mass_properties(&self) -> MassProperties {
        let (m, r, l) = (self.link_mass, self.radius, self.link_length);
        let inertia_axis = 0.5 * m * r * r;
        let inertia_perp = m * (3.0 * r * r + l * l) / 12.0;
        MassProperties::new(
            Vector::ZERO,
            m,
            Vector::new(inertia_axis, inertia_perp, inertia_perp),
        )
    }

    /// Derives the constants of the discretised rod.
    pub fn from_spec(spec: &DloSpec) -> Self {
        let links = spec.links.get();
        let length = spec.length.get();
        let radius = spec.radius.get();
        let total_mass = match spec.mass {
            Mass::LinearDensity(rho) => rho.get() * length,
            Mass::Total(m) => m.get(),
        };
        let (bending_rigidity, twisting_rigidity) = match spec.stiffness {
            Stiffness::Rigidities { bending, twisting } => (bending.get(), twisting.get()),
            Stiffness::Moduli { young, shear } => {
                let i = std::f32::consts::PI * radius.powi(4) / 4.0;
                (young.get() * i, shear.get() * 2.0 * i)
            }
        };
        let axial_rigidity = match spec.stretch {
            Stretch::Inextensible => None,
            // E A = E I (A / I) with A / I = 4 / r^2 for a solid round section.
            Stretch::Section => Some(4.0 * bending_rigidity / (radius * radius)),
            Stretch::AxialRigidity(ea) => Some(ea.get()),
        };
        RodConstants {
            links,
            link_length: length / links as f32,
            length,
            radius,
            link_mass: total_mass / links as f32,
            bending_rigidity,
            twisting_rigidity,
            axial_rigidity,
            damping_time: spec.damping_time.get(),
            pinned: spec.near_end == NearEnd::Pinned,
        }
    }

    /// Angular spring stiffness of joint `j` (0 = the clamp at the fixed end) as
    /// `(twist, bend)` in N m / rad; none at a pinned clamp.
    pub fn joint_stiffness(&self, j: usize) -> (f32, f32) {
        if j == 0 && self.pinned {
            return (0.0, 0.0);
        }
        let span = self.joint_span(j);
        (self.twisting_rigidity / span, self.bending_rigidity / span)
    }

    /// Axial spring stiffness of joint `j` in N/m, `EA / span` with the span of
    /// [`RodConstants::joint_stiffness`]: each joint stretches for the rod between the two
    /// lumped masses it joins, so a rod hanging under its own weight stretches exactly
    /// `W L / 2 EA`. `None` for an inextensible rod.
    pub fn joint_axial_stiffness(&self, j: usize) -> Option<f32> {
        self.axial_rigidity.map(|ea| ea / self.joint_span(j))
    }

    /// Whether the rod's joints stretch.
    pub fn is_extensible(&self) -> bool {
        self.axial_rigidity.is_some()
    }

    /// The length of rod joint `j` stands for: a link between two link centres, half a link
    /// from the clamp (the fixed end) to the first centre.
    fn joint_span(&self, j: usize) -> f32 {
        (if j == 0 { 0.5 } else { 1.0 }) * self.link_length
    }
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

/// Identifies a nail made by [`Dlo::nail`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NailId(pub usize);

#[derive(Clone, Copy, Debug)]
struct Nail {
    joint: ImpulseJointHandle,
    link: usize,
    local: Vector,
    world: Vector,
}

/// How a DLO is added to a Rapier world: made by [`Dlo::builder`], finished by
/// [`DloBuilder::build`].
#[derive(Clone, Debug)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct DloBuilder {
    spec: DloSpec,
    gripper: bool,
    near_gripper: bool,
    group: Group,
    multibody_links: usize,
    solver: MultibodySolver,
    springs: SpringIntegration,
    self_collision: bool,
}

impl DloBuilder {
    /// Whether the far end is welded to a velocity-based kinematic body, the controlled
    /// gripper (default), or left free (`false`, e.g. a cantilever).
    pub fn gripper(mut self, held: bool) -> Self {
        self.gripper = held;
        self
    }

    /// Whether the near end is held by a velocity-based kinematic body too (a second
    /// controlled gripper), or clamped in place (`false`, the default). Held, the clamp's body
    /// becomes a dynamic free root of the rod with a link's mass, welded to the gripper.
    pub fn near_gripper(mut self, held: bool) -> Self {
        self.near_gripper = held;
        self
    }

    /// The collision group the links belong to (default [`DEFAULT_DLO_GROUP`]). With
    /// [`DloBuilder::self_collision`] on, the links touch every collider (those of other DLOs in
    /// the group too); off, they touch every collider outside this group, so nothing in it,
    /// their own rope included: then pick a group your app does not use.
    pub fn collision_group(mut self, group: Group) -> Self {
        self.group = group;
        self
    }

    /// The most links one Rapier multibody holds (default [`crate::scene::DEFAULT_MULTIBODY_LINKS`]). A
    /// longer rod is cut into [`multibody_pieces`] multibodies, joined by spherical impulse
    /// joints whose angular motors are the same springs and dampers as the multibody joints:
    /// a multibody's step costs about the cube of its links, so a long rod in pieces costs
    /// far less. The joints between pieces are solved by Rapier's iterations: give the
    /// pipeline's `num_internal_pgs_iterations` a multiple of the pieces (the scenes use
    /// `16 x pieces`; see the README's speed section for what that holds).
    pub fn multibody_links(mut self, links: usize) -> Self {
        self.multibody_links = links.max(1);
        self
    }

    /// Whether links that are not neighbours collide with each other, with the rope's friction
    /// (default `true`, the scene's `physics.self_collision`). Neighbours share a joint and
    /// never touch.
    pub fn self_collision(mut self, enabled: bool) -> Self {
        self.self_collision = enabled;
        self
    }

    /// How each multibody's mass matrix is factorised (default [`MultibodySolver::Auto`]: the
    /// articulated solver where this build has it, whose cost is linear in the links instead
    /// of cubic; the dense one otherwise).
    pub fn multibody_solver(mut self, solver: MultibodySolver) -> Self {
        self.solver = solver;
        self
    }

    /// How the joint springs are integrated (default [`SpringIntegration::BackwardEuler`];
    /// `SecondOrder` keeps a free vibration's amplitude and needs the rope in one multibody).
    pub fn spring_integration(mut self, springs: SpringIntegration) -> Self {
        self.springs = springs;
        self
    }

    /// Adds the DLO to the given sets and returns the handles of what it created there.
    ///
    /// The DLO starts in the shape of its spec's `shape` with its joints at the corresponding
    /// angles (springs rest at a straight rod), so let it settle before measuring.
    ///
    /// # Errors
    /// [`DloError::Spec`] when the description is invalid (checked as on scene load: a radius
    /// that does not fit in a link, a zero direction, a straight rod held at both ends);
    /// [`DloError::JointRefused`] if Rapier refuses a joint;
    /// [`DloError::SecondOrderNeedsOneMultibody`] for second-order springs on a rope in pieces.
    pub fn build(self, sets: RapierSets<'_>) -> Result<Dlo, DloError> {
        self.spec
            .validate(self.gripper)
            .map_err(|e| DloError::Spec(Box::new(e)))?;
        let (links, pieces) = (
            self.spec.links.get(),
            multibody_pieces(self.spec.links.get(), self.multibody_links),
        );
        if self.springs == SpringIntegration::SecondOrder && pieces > 1 {
            return Err(DloError::SecondOrderNeedsOneMultibody { links, pieces });
        }
        let mut dlo = Dlo::build(
            &self.spec,
            (self.near_gripper, self.gripper),
            self.group,
            self.multibody_links,
            (self.solver, self.self_collision),
            sets,
        )?;
        dlo.springs = self.springs;
        Ok(dlo)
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
    /// A builder for the DLO of `spec`, held by a gripper at the far end, in
    /// [`DEFAULT_DLO_GROUP`].
    pub fn builder(spec: &DloSpec) -> DloBuilder {
        DloBuilder {
            spec: spec.clone(),
            gripper: true,
            near_gripper: false,
            group: DEFAULT_DLO_GROUP,
            multibody_links: DEFAULT_MULTIBODY_LINKS,
            solver: MultibodySolver::default(),
            springs: SpringIntegration::default(),
            self_collision: true,
        }
    }

    fn build(
        spec: &DloSpec,
        (with_near_gripper, with_gripper): (bool, bool),
        group: Group,
        multibody_links: usize,
        (solver, self_collision): (MultibodySolver, bool),
        mut sets: RapierSets<'_>,
    ) -> Result<Dlo, DloError> {
        let solver = solver.resolve();
        if solver == MultibodySolver::Articulated && !MultibodySolver::ARTICULATED_AVAILABLE {
            return Err(DloError::SolverUnavailable);
        }
        let c = RodConstants::from_spec(spec);
        let (root_rotation, joint_turns, joint_stretch) = initial_layout(spec);
        let mprops = c.link_mass_properties();
        // A held near end: the clamp's body is free, welded to a kinematic gripper (a
        // kinematic multibody root would move the rod without its velocity). A free near end:
        // the same body, unwelded.
        let root_pose = Pose::from_parts(v(spec.fixed_end), root_rotation);
        let free_root = with_near_gripper || spec.near_end == NearEnd::Free;
        let anchor = sets.bodies.insert(if free_root {
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .pose(root_pose)
                .build()
        } else {
            RigidBodyBuilder::fixed().pose(root_pose).build()
        });
        let segment_starts: Vec<usize> = (0..c.links).step_by(multibody_links.max(1)).collect();
        debug_assert_eq!(
            segment_starts.len(),
            multibody_pieces(c.links, multibody_links)
        );
        let filter = if self_collision { Group::ALL } else { !group };
        let groups = InteractionGroups::new(group, filter, InteractionTestMode::And);
        let links = insert_links(&mut sets, spec, &c, anchor, groups, &segment_starts)?;
        let mut dlo = Dlo {
            constants: c,
            anchor,
            links,
            gripper: None,
            near_gripper: None,
            nail_base: None,
            anchor_is_fixed: !free_root,
            nails: Vec::new(),
            segment_starts,
            springs: SpringIntegration::default(),
            previous_velocities: Vec::new(),
        };
        dlo.configure_multibodies(
            &mut *sets.multibody_joints,
            &mut *sets.bodies,
            (&joint_turns, &joint_stretch),
            (solver, self_collision),
        );
        if self_collision {
            ignore_close_neighbours(&mut sets, &dlo.links, &c);
        }
        if with_gripper {
            let last = &sets.bodies[*dlo.links.last().expect("at least one link")];
            let h = 0.5 * c.link_length;
            let tip = Pose::from_parts(
                *last.position() * Vector::new(h, 0.0, 0.0),
                last.position().rotation,
            );
            dlo.gripper = Some(weld_gripper(&mut sets, tip, *dlo.links.last().unwrap(), h));
        }
        if with_near_gripper {
            let held = sets.bodies[anchor].position().to_owned();
            dlo.near_gripper = Some(weld_gripper(&mut sets, held, anchor, 0.0));
        }
        Ok(dlo)
    }

    /// Sets the initial joint angles, springs and damping, and places the links, one
    /// multibody after the other so each starts where the one before it ends.
    fn configure_multibodies(
        &self,
        multibodies: &mut MultibodyJointSet,
        bodies: &mut RigidBodySet,
        (joint_turns, joint_stretch): (&[Vector], &[f32]),
        (solver, self_collision): (MultibodySolver, bool),
    ) {
        let c = self.constants;
        let h = 0.5 * c.link_length;
        for (k, range) in self.segments().enumerate() {
            if k > 0 {
                // The root continues the rod from the previous link's end, turned like a joint.
                let previous = *bodies[self.links[range.start - 1]].position();
                let root = previous
                    * Pose::from_translation(Vector::new(h, 0.0, 0.0))
                    * Pose::from_parts(
                        Vector::ZERO,
                        Rotation::from_scaled_axis(joint_turns[range.start]),
                    )
                    * Pose::from_translation(Vector::new(h, 0.0, 0.0));
                bodies[self.links[range.start]].set_position(root, true);
            }
            let Some((mb, _)) =
                multibodies.get_mut(MultibodyJointHandle(self.links[range.start].0))
            else {
                // A one-link piece is a free body, not a multibody.
                continue;
            };
            // Neighbours never touch: every joint of the rod has its contacts disabled.
            mb.set_self_contacts_enabled(self_collision);
            #[cfg(feature = "articulated-solver")]
            mb.set_articulated_solver(solver == MultibodySolver::Articulated);
            #[cfg(not(feature = "articulated-solver"))]
            let _ = solver; // checked in `build`: only `Dense` gets here
            // Collapses the fixed root's DoFs (or frees a dynamic one, placed where it now
            // is) so the generalised indices below are final.
            mb.forward_kinematics(bodies, true);
            let first_id = if k == 0 { 1 } else { 0 };
            let jointed = range.clone().skip(usize::from(k > 0));
            for j in jointed.clone() {
                let link = mb
                    .link_mut(j - range.start + first_id)
                    .expect("one multibody link per DLO link");
                // An extensible joint's free coordinates are its stretch, then its turn.
                let turn = joint_turns[j].to_array();
                let displacement = [joint_stretch[j], turn[0], turn[1], turn[2]];
                let axial = usize::from(!c.is_extensible());
                link.joint.apply_displacement(&displacement[axial..]);
                set_joint_springs(&mut link.joint, &c, j, [0.0; 3]);
            }
            mb.forward_kinematics(bodies, true);
            mb.update_rigid_bodies(bodies, true);
            let ids: Vec<usize> = jointed
                .clone()
                .map(|j| mb.link(j - range.start + first_id).unwrap().assembly_id())
                .collect();
            let damping = mb.damping_mut();
            // Rapier gives every new angular DoF a damping of 0.1 N m s/rad; on a piece's free
            // root that is a drag against the world that holds a light rope back.
            if k > 0 {
                damping.rows_mut(0, 6).fill(0.0);
            }
            for (j, &id) in jointed.zip(&ids) {
                let (k_twist, k_bend) = c.joint_stiffness(j);
                let mut id = id;
                if let Some(k_axial) = c.joint_axial_stiffness(j) {
                    damping[id] = c.damping_time * k_axial;
                    id += 1;
                }
                damping[id] = c.damping_time * k_twist;
                damping[id + 1] = c.damping_time * k_bend;
                damping[id + 2] = c.damping_time * k_bend;
            }
        }
    }

    /// The links of each multibody, from the fixed end.
    fn segments(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let n = self.links.len();
        self.segment_starts
            .iter()
            .enumerate()
            .map(move |(k, &start)| start..self.segment_starts.get(k + 1).copied().unwrap_or(n))
    }

    /// Call once before every physics step of the pipeline's `params`: re-centres the joint
    /// springs on the true relative rotations (see the module docs) and, with
    /// [`SpringIntegration::SecondOrder`], turns them into second-order springs for this
    /// step's substeps. Allocates nothing after the first step.
    pub fn prepare_step(
        &mut self,
        multibodies: &mut MultibodyJointSet,
        params: &IntegrationParameters,
    ) {
        let c = self.constants;
        for (k, range) in self.segments().enumerate() {
            let Some((mb, _)) =
                multibodies.get_mut(MultibodyJointHandle(self.links[range.start].0))
            else {
                continue;
            };
            let first_id = if k == 0 { 1 } else { 0 };
            if k > 0
                && let Some(root) = mb.link_mut(0)
            {
                renormalise_joint_rotation(&mut root.joint);
            }
            for j in range.clone().skip(usize::from(k > 0)) {
                let Some(link) = mb.link_mut(j - range.start + first_id) else {
                    return;
                };
                renormalise_joint_rotation(&mut link.joint);
                let q = link.joint.coords();
                let log = link.joint.joint_rot().to_scaled_axis();
                let rest = [q[3] - log.x, q[4] - log.y, q[5] - log.z];
                set_joint_springs(&mut link.joint, &c, j, rest);
            }
        }
        // One multibody (checked in `build`).
        if self.springs == SpringIntegration::SecondOrder
            && let Some((mb, _)) = multibodies.get_mut(MultibodyJointHandle(self.links[0].0))
        {
            make_springs_second_order(mb, &c, params, &mut self.previous_velocities);
        }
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

    /// The kinematic gripper body holding `end`, if it is held.
    pub fn gripper_at(&self, end: HeldEnd) -> Option<RigidBodyHandle> {
        match end {
            HeldEnd::Near => self.near_gripper.map(|g| g.0),
            HeldEnd::Far => self.gripper.map(|g| g.0),
        }
    }

    /// The pose of the gripper holding `end`, if it is held.
    pub fn gripper_pose(&self, bodies: &RigidBodySet, end: HeldEnd) -> Option<Pose> {
        self.gripper_at(end).map(|g| *bodies[g].position())
    }

    /// Sets the linear and angular velocity of the gripper holding `end` (world frame). Without
    /// that gripper, does nothing.
    pub fn set_gripper_twist(
        &self,
        bodies: &mut RigidBodySet,
        end: HeldEnd,
        linear: Vector,
        angular: Vector,
    ) {
        if let Some(g) = self.gripper_at(end) {
            let body = &mut bodies[g];
            body.set_linvel(linear, true);
            body.set_angvel(angular, true);
        }
    }

    /// Holds `force` (N, world axes) on the DLO's `end` for the next physics step: on the body
    /// that carries it, at the end point (the last link's tip, or a free near end's root
    /// body). Call it before every step the load should act in; it replaces that body's other
    /// user forces and torques. A clamped or pinned near end carries the load into its fixed body, where
    /// it does nothing.
    pub fn apply_end_force(&self, bodies: &mut RigidBodySet, end: HeldEnd, force: Vector) {
        let (body, point) = match end {
            HeldEnd::Near => (self.anchor, bodies[self.anchor].translation()),
            HeldEnd::Far => (
                *self.links.last().expect("at least one link"),
                self.point_at(bodies, self.constants.length),
            ),
        };
        let body = &mut bodies[body];
        // Rapier keeps user forces and torques from step to step, and clears them apart.
        body.reset_forces(false);
        body.reset_torques(false);
        body.add_force_at_point(force, point, true);
    }

    /// The force, in N and world axes, that the gripper holding `end` exerted on the rope through
    /// its weld in the last step (`None` without that gripper): the rope's tension where the
    /// gripper holds it, as a force sensor in the gripper would read it. Read from the weld's
    /// impulse in the last substep of `params`, so call it after a step.
    pub fn gripper_force(
        &self,
        bodies: &RigidBodySet,
        impulse_joints: &ImpulseJointSet,
        end: HeldEnd,
        params: &IntegrationParameters,
    ) -> Option<Vector> {
        self.gripper_wrench(bodies, impulse_joints, end, substep_length(params))
            .map(|(force, _)| force)
    }

    /// The wrench the gripper holding `end` exerted on the rope through its weld in the last
    /// physics step, each substep `substep` seconds long (`None` without that gripper): the
    /// force in N and the torque about the gripper's origin in N m, world axes. What a
    /// force-torque sensor between the gripper and the rope reads; see
    /// [`Dlo::gripper_force`].
    pub fn gripper_wrench(
        &self,
        bodies: &RigidBodySet,
        impulse_joints: &ImpulseJointSet,
        end: HeldEnd,
        substep: f32,
    ) -> Option<(Vector, Vector)> {
        let (gripper, weld) = match end {
            HeldEnd::Near => self.near_gripper?,
            HeldEnd::Far => self.gripper?,
        };
        let impulses = impulse_joints.get(weld)?.impulses;
        let rotation = bodies[gripper].rotation();
        let linear = Vector::new(impulses[0], impulses[1], impulses[2]);
        let angular = Vector::new(impulses[3], impulses[4], impulses[5]);
        Some((
            -(rotation * linear) / substep,
            -(rotation * angular) / substep,
        ))
    }

    /// The arc length of the nearest point held in place along the rope from `end` (a nail,
    /// the clamp, the other end's gripper), m; `None` when nothing else holds it.
    pub fn nearest_held(&self, end: HeldEnd) -> Option<f32> {
        let c = &self.constants;
        let nails = self
            .nails
            .iter()
            .flatten()
            .map(|n| (n.link as f32 + 0.5) * c.link_length + n.local.x);
        match end {
            HeldEnd::Far => {
                let near_held = self.near_gripper.is_some() || self.anchor_is_fixed;
                nails.chain(near_held.then_some(0.0)).reduce(f32::max)
            }
            HeldEnd::Near => nails
                .chain(self.gripper.is_some().then_some(c.length))
                .reduce(f32::min),
        }
    }

    /// The length of rope between `end` and [`Dlo::nearest_held`], m; the whole rope when
    /// nothing else holds it. The span whose stiffness resists the gripper at `end` when the
    /// rope is pulled taut.
    pub fn free_span(&self, end: HeldEnd) -> f32 {
        let length = self.constants.length;
        match (end, self.nearest_held(end)) {
            (_, None) => length,
            (HeldEnd::Far, Some(s)) => length - s,
            (HeldEnd::Near, Some(s)) => s,
        }
    }

    /// Every link's pose, from the fixed end, appended to `out` as 7 numbers per link: the
    /// position of its centre and its orientation as a unit quaternion `x, y, z, w` (the link's
    /// local x axis runs along the rope).
    pub fn link_poses(&self, bodies: &RigidBodySet, out: &mut Vec<f32>) {
        for h in &self.links {
            let pose = bodies[*h].position();
            let (t, q) = (pose.translation, pose.rotation);
            out.extend_from_slice(&[t.x, t.y, t.z, q.x, q.y, q.z, q.w]);
        }
    }

    /// World position of the point at arc length `s` (clamped to the DLO).
    pub fn point_at(&self, bodies: &RigidBodySet, s: f32) -> Vector {
        let (link, local) = self.locate(s);
        *bodies[self.links[link]].position() * local
    }

    /// World positions of the points at the given arc lengths, written into `out`.
    pub fn points_at(&self, bodies: &RigidBodySet, arc_lengths: &[f32], out: &mut [Vector]) {
        for (o, &s) in out.iter_mut().zip(arc_lengths) {
            *o = self.point_at(bodies, s);
        }
    }

    fn locate(&self, s: f32) -> (usize, Vector) {
        let c = &self.constants;
        let s = s.clamp(0.0, c.length);
        let link = ((s / c.link_length) as usize).min(c.links - 1);
        let x = s - (link as f32 + 0.5) * c.link_length;
        (link, Vector::new(x, 0.0, 0.0))
    }

    /// The gripper's position, if held.
    pub fn gripper_position(&self, bodies: &RigidBodySet) -> Option<Vector> {
        self.gripper.map(|(g, _)| bodies[g].translation())
    }

    /// Distance between a gripper and the end of the DLO it holds, the larger of the two
    /// with two grippers (0 without a gripper).
    pub fn gripper_gap(&self, bodies: &RigidBodySet) -> f32 {
        let far = self.gripper.map_or(0.0, |(g, _)| {
            let end = self.point_at(bodies, self.constants.length);
            (bodies[g].translation() - end).length()
        });
        let near = self.near_gripper.map_or(0.0, |(g, _)| {
            (bodies[g].translation() - bodies[self.anchor].translation()).length()
        });
        far.max(near)
    }

    /// How far the grasp of the gripper holding `end` has given (`None` without that gripper):
    /// from the point of the rope it holds to the gripper, m, and the rotation vector from
    /// the held body's orientation to the gripper's, rad, world axes. Zero for a weld that
    /// holds exactly; Rapier's iterative solve leaves a residual that grows with the load.
    pub fn grip_offset(&self, bodies: &RigidBodySet, end: HeldEnd) -> Option<(Vector, Vector)> {
        let (gripper, held, held_point) = match end {
            HeldEnd::Near => {
                let (g, _) = self.near_gripper?;
                (g, self.anchor, bodies[self.anchor].translation())
            }
            HeldEnd::Far => {
                let (g, _) = self.gripper?;
                let last = *self.links.last().expect("at least one link");
                (g, last, self.point_at(bodies, self.constants.length))
            }
        };
        let gripper = &bodies[gripper];
        let turn = (*gripper.rotation() * bodies[held].rotation().inverse()).normalize();
        Some((gripper.translation() - held_point, turn.to_scaled_axis()))
    }

    /// Rotation between a gripper and the body it holds, radians, the larger of the two with
    /// two grippers (0 without a gripper). Each weld was made with both at the same
    /// orientation, so any angle is the weld giving way.
    pub fn gripper_angle(&self, bodies: &RigidBodySet) -> f32 {
        let angle = |g: RigidBodyHandle, held: RigidBodyHandle| {
            let relative = (bodies[g].rotation().inverse() * *bodies[held].rotation()).normalize();
            // atan2 keeps small angles exact where acos of a dot product near 1 rounds them to 0.
            2.0 * relative.xyz().length().atan2(relative.w.abs())
        };
        let last = *self.links.last().expect("at least one link");
        let far = self.gripper.map_or(0.0, |(g, _)| angle(g, last));
        let near = self
            .near_gripper
            .map_or(0.0, |(g, _)| angle(g, self.anchor));
        far.max(near)
    }

    /// Largest distance between the end of a link and the start of the next one that the rod
    /// does not model: the whole gap for an inextensible rod; for an extensible one, the part
    /// across the previous link's axis (its stretch runs along that axis, see
    /// [`Dlo::elongation`]).
    pub fn max_joint_gap(&self, bodies: &RigidBodySet) -> f32 {
        let extensible = self.constants.is_extensible();
        let mut gap: f32 = 0.0;
        self.for_each_joint_gap(bodies, |gap_vector, axis| {
            let unmodelled = if extensible {
                gap_vector - axis * gap_vector.dot(axis)
            } else {
                gap_vector
            };
            gap = gap.max(unmodelled.length());
        });
        gap
    }

    /// How much longer the rod is than at rest, m: the sum of its joints' stretch along the
    /// links (0 for an inextensible rod, up to the joint gaps Rapier leaves open).
    pub fn elongation(&self, bodies: &RigidBodySet) -> f32 {
        let mut stretch = 0.0;
        self.for_each_joint_gap(bodies, |gap_vector, axis| {
            stretch += gap_vector.dot(axis);
        });
        stretch
    }

    /// Calls `f(gap, axis)` for each joint, from the fixed end: the vector from the end of the
    /// body before it (the anchor for the first) to the start of the link after it, and the
    /// unit axis of the body before it.
    fn for_each_joint_gap(&self, bodies: &RigidBodySet, mut f: impl FnMut(Vector, Vector)) {
        let h = 0.5 * self.constants.link_length;
        let start_of = |link: RigidBodyHandle| *bodies[link].position() * Vector::new(-h, 0.0, 0.0);
        let anchor = bodies[self.anchor].position();
        f(
            start_of(self.links[0]) - anchor.translation,
            anchor.rotation * Vector::X,
        );
        for pair in self.links.windows(2) {
            let before = bodies[pair[0]].position();
            let end = *before * Vector::new(h, 0.0, 0.0);
            f(start_of(pair[1]) - end, before.rotation * Vector::X);
        }
    }

    /// The closest approach of two links that are not neighbours: the pair `(i, j)`, `i + 1 <
    /// j`, whose centrelines (each link's axis, a segment of the link's length) come closest,
    /// and that distance. With [`DloBuilder::self_collision`] on, it stays at or above the rope's
    /// diameter (less Rapier's contact tolerance) where the rope lies on itself. `None` for a
    /// rope of fewer than three links.
    ///
    /// Every pair is measured: the cost is quadratic in the links (5,000 pairs at 100 links),
    /// for checks and tests, not for every step of a long run.
    pub fn closest_self_approach(&self, bodies: &RigidBodySet) -> Option<(usize, usize, f32)> {
        let h = 0.5 * self.constants.link_length;
        let axes: Vec<(Vector, Vector)> = self
            .links
            .iter()
            .map(|l| {
                let pose = bodies[*l].position();
                (
                    *pose * Vector::new(-h, 0.0, 0.0),
                    *pose * Vector::new(h, 0.0, 0.0),
                )
            })
            .collect();
        crate::scene::curve::closest_non_neighbours(&axes)
    }

    /// Nails the point at arc length `s` to the world where it is now.
    pub fn nail(
        &mut self,
        s: f32,
        bodies: &mut RigidBodySet,
        impulse_joints: &mut ImpulseJointSet,
    ) -> Result<NailId, DloError> {
        if !(0.0..=self.constants.length).contains(&s) {
            return Err(DloError::OutOfRange {
                s,
                length: self.constants.length,
            });
        }
        let (link, local) = self.locate(s);
        let world = *bodies[self.links[link]].position() * local;
        let joint = SphericalJointBuilder::new()
            .local_anchor1(world)
            .local_anchor2(local)
            .contacts_enabled(false);
        let base = *self
            .nail_base
            .get_or_insert_with(|| bodies.insert(RigidBodyBuilder::fixed()));
        let joint = impulse_joints.insert(base, self.links[link], joint, true);
        self.nails.push(Some(Nail {
            joint,
            link,
            local,
            world,
        }));
        Ok(NailId(self.nails.len() - 1))
    }

    /// Removes a nail.
    pub fn release(
        &mut self,
        nail: NailId,
        impulse_joints: &mut ImpulseJointSet,
    ) -> Result<(), DloError> {
        let n = self
            .nails
            .get_mut(nail.0)
            .and_then(Option::take)
            .ok_or(DloError::UnknownNail(nail.0))?;
        impulse_joints.remove(n.joint, true);
        Ok(())
    }

    /// How far a nailed point has moved from where it was nailed.
    pub fn nail_drift(&self, nail: NailId, bodies: &RigidBodySet) -> Result<f32, DloError> {
        let n = self
            .nails
            .get(nail.0)
            .copied()
            .flatten()
            .ok_or(DloError::UnknownNail(nail.0))?;
        let now = *bodies[self.links[n.link]].position() * n.local;
        Ok((now - n.world).length())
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

    /// Ids of the nails currently in place.
    pub fn active_nails(&self) -> impl Iterator<Item = NailId> + '_ {
        self.nails
            .iter()
            .enumerate()
            .filter_map(|(i, n)| n.map(|_| NailId(i)))
    }
}

/// Rapier 0.36 integrates a spherical joint's rotation as `exp(w dt) * R` in `f32` and never
/// renormalises it, so the quaternion's norm drifts (by about 1e-4 per simulated minute here)
/// and every link pose computed from it is scaled by the square of that norm: over an hour the
/// gripper weld gap triples. The joint's rotation has no public setter, so the joint is rebuilt
/// from the normalised rotation (its accumulated coordinates restart at `log R`, which the
/// springs are re-centred on anyway). Velocities live in the multibody, not the joint, and are
/// untouched.
/// Sets rod joint `j`'s springs: bending and twisting about `rest` (the spring coordinates of
/// a straight rod, see [`Dlo::prepare_step`]), and an extensible rod's axial spring at zero
/// stretch.
fn set_joint_springs(joint: &mut MultibodyJoint, c: &RodConstants, j: usize, rest: [f32; 3]) {
    let (k_twist, k_bend) = c.joint_stiffness(j);
    joint.set_spring(3, k_twist, rest[0]);
    joint.set_spring(4, k_bend, rest[1]);
    joint.set_spring(5, k_bend, rest[2]);
    if let Some(k_axial) = c.joint_axial_stiffness(j) {
        joint.set_spring(0, k_axial, 0.0);
    }
}

/// The length of one of Rapier's substeps under `params`, s: its `dt` split over its
/// `num_solver_iterations`.
pub fn substep_length(params: &IntegrationParameters) -> f32 {
    params.dt / params.num_solver_iterations.max(1) as f32
}

/// Turns the backward-Euler joint springs of the rod's one multibody, just re-centred, into
/// [`SpringIntegration::SecondOrder`] ones for the substeps of `params`.
///
/// Rapier solves `M Δv = h (f − k (q − rest) − k h v − d v⁺) − a Δv` for a DoF with spring
/// `k`, damping `d` and armature `a` over a substep `h`, with `v⁺ = v + Δv` (the `k h²`, `d h`
/// and `a` of the augmented mass). A damping of `c − k h` (`c` the rod's Kelvin-Voigt damping)
/// cancels the spring's `k h v⁺`; an armature of `α k h²` puts back `α k h Δv`; and the rest
/// moved by `−μ h δv`, with `δv` the last substep's velocity change, adds the memory. That
/// leaves `M Δv = h (f − k (q − rest + α h Δv + μ h δv) − c v⁺)`. Written every step, so a
/// change of `dt` between steps is followed; with several substeps `δv` is the last step's
/// change shared evenly between them.
fn make_springs_second_order(
    mb: &mut Multibody,
    c: &RodConstants,
    params: &IntegrationParameters,
    previous_velocities: &mut Vec<f32>,
) {
    let h = substep_length(params);
    let substeps = params.num_solver_iterations.max(1) as f32;
    let alpha = SpringIntegration::SECOND_ORDER_IMPLICIT_SHARE;
    let mu = SpringIntegration::SECOND_ORDER_MEMORY;
    if previous_velocities.len() != mb.ndofs() {
        // The first step (or a multibody rebuilt): no memory yet.
        previous_velocities.clear();
        previous_velocities.extend(mb.generalized_velocity().iter());
    }
    for j in 0..c.links {
        // Link 0 is the root; rod joint `j` moves link `j + 1`.
        let Some(link) = mb.link(j + 1) else {
            return;
        };
        let first_dof = link.assembly_id();
        let (k_twist, k_bend) = c.joint_stiffness(j);
        // An extensible joint's free coordinates are its stretch (axis 0), then its turn.
        let axial = c.joint_axial_stiffness(j).map(|k| (0, k));
        let springs = axial
            .into_iter()
            .chain([(3, k_twist), (4, k_bend), (5, k_bend)]);
        for (dof, (axis, k)) in (first_dof..).zip(springs) {
            let v = mb.generalized_velocity()[dof];
            let last_change = (v - previous_velocities[dof]) / substeps;
            previous_velocities[dof] = v;
            mb.damping_mut()[dof] = c.damping_time * k - k * h;
            mb.armature_mut()[dof] = alpha * k * h * h;
            let joint = &mut mb.link_mut(j + 1).expect("the link read above").joint;
            let (_, rest) = joint.spring(axis);
            joint.set_spring(axis, k, rest - mu * h * last_change);
        }
    }
}

fn renormalise_joint_rotation(joint: &mut MultibodyJoint) {
    let rotation = joint.joint_rot();
    if (rotation.length_squared() - 1.0).abs() <= 1e-6 {
        return;
    }
    // Free linear coordinates (a free root's position) are kept; locked ones are not coordinates.
    let locked = joint.data.locked_axes.bits();
    let mut displacement = [0.0; 6];
    let mut n = 0;
    for axis in 0..3 {
        if locked & (1 << axis) == 0 {
            displacement[n] = joint.coords()[axis];
            n += 1;
        }
    }
    let rotation = rotation.normalize().to_scaled_axis();
    displacement[n..n + 3].copy_from_slice(&rotation.to_array());
    let mut fresh = MultibodyJoint::new(joint.data, joint.kinematic);
    fresh.apply_displacement(&displacement[..n + 3]);
    *joint = fresh;
}

fn v(a: Vec3) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// The root frame (local x along the DLO's first tangent), each joint's initial rotation (a
/// rotation vector in its parent's frame; joint 0's parent is the root), and how far each
/// joint starts stretched, m (zero but for a rope laid stretched, `dlo.rest_arc_length`: see
/// [`stretched_layout`]).
fn initial_layout(spec: &DloSpec) -> (Rotation, Vec<Vector>, Vec<f32>) {
    let unstretched = vec![0.0; spec.links.get()];
    if let Some(points) = crate::scene::curve::joint_points(spec) {
        let (tangents, stretch) = match spec.rest_arc_length.is_empty() {
            true => (chord_tangents(&points), unstretched),
            false => stretched_layout(spec, &points),
        };
        let (root, turns) = frames_along(&tangents);
        return (root, turns, stretch);
    }
    let chord = v(spec.direction).normalize();
    let (tangent, turn_towards, bend) = match &spec.shape {
        &InitialShape::Arc { bend_deg, bulge } => {
            let bend = bend_deg.get().to_radians();
            let side = v(bulge) - chord * v(bulge).dot(chord);
            let side = side.normalize();
            // Leave towards the bulge by half the bend, then turn back across the chord.
            let tangent = chord * (0.5 * bend).cos() + side * (0.5 * bend).sin();
            let across = side * (0.5 * bend).cos() - chord * (0.5 * bend).sin();
            (tangent, -across, bend)
        }
        // (Curves returned above.)
        InitialShape::Straight | InitialShape::Helix { .. } | InitialShape::Polyline(_) => {
            (chord, chord.any_orthonormal_vector(), 0.0)
        }
    };
    let x = tangent;
    let y = (turn_towards - x * turn_towards.dot(x)).normalize();
    let z = x.cross(y);
    let rotation = Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(x, y, z));
    // A planar arc: every joint turns about its local z, the clamp (half a link) by half.
    let turn = bend / spec.links.get() as f32;
    let turns = (0..spec.links.get())
        .map(|j| Vector::new(0.0, 0.0, if j == 0 { 0.5 } else { 1.0 } * turn))
        .collect();
    (rotation, turns, unstretched)
}

/// Each link's axis and each joint's stretch for a rope laid stretched through the joint
/// positions `points` (`dlo.rest_arc_length`).
///
/// A joint slides along its parent's axis, so the link after it starts `stretch` beyond the
/// parent's end, on the parent's line. Laid link by link from the fixed end, each joint's
/// midpoint (halfway across its stretch) lands exactly on its point: link `k` points from its
/// start to point `k + 1`, and joint `k + 1`'s stretch is twice what is left of that span past
/// the link. Pointing each link along its chord instead, with each joint's stretch between
/// link centres, pulls a bent rope inwards by about half its strain times each joint's turn,
/// summed along the curve (0.9 mm over a half-turn of a 50-link cable at 1.3% strain).
fn stretched_layout(spec: &DloSpec, points: &[Vector]) -> (Vec<Vector>, Vec<f32>) {
    let links = spec.links.get();
    let link = spec.length.get() / links as f32;
    let span = |k: usize| points[k + 1].distance(points[k]);
    // Joint 1 stretched by its two spans' mean strain, which the rest follow: each later
    // joint's stretch is fixed by where its midpoint must land, and an error in one comes back
    // with its sign turned in the next, not grown. The clamp takes what joint 1 leaves of the
    // first span.
    let second = if links > 1 {
        0.5 * (span(0) + span(1)) - link
    } else {
        span(0) - link
    };
    let mut stretch = vec![span(0) - link - 0.5 * second];
    let mut tangents = Vec::with_capacity(links);
    let mut start = points[0] + (points[1] - points[0]).normalize() * stretch[0];
    for k in 0..links {
        let tangent = (points[k + 1] - start).normalize();
        tangents.push(tangent);
        if k + 1 < links {
            let joint = 2.0 * (points[k + 1].distance(start) - link);
            stretch.push(joint);
            start = points[k + 1] + tangent * (0.5 * joint);
        }
    }
    (tangents, stretch)
}

/// The unit tangent of each link laid from joint point to joint point.
fn chord_tangents(points: &[Vector]) -> Vec<Vector> {
    points
        .windows(2)
        .map(|p| (p[1] - p[0]).normalize())
        .collect()
}

/// The frames of links with unit axes `tangents`: the root along the first link, then each
/// link's frame carried to the next by the smallest rotation between their tangents (parallel
/// transport, so the rope starts without twist).
fn frames_along(tangents: &[Vector]) -> (Rotation, Vec<Vector>) {
    let x = tangents[0];
    let y = x.any_orthonormal_vector();
    let root = Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(x, y, x.cross(y)));
    let mut frame = root;
    let mut turns = vec![Vector::ZERO];
    for pair in tangents.windows(2) {
        let next = (smallest_rotation(pair[0], pair[1]) * frame).normalize();
        turns.push((frame.inverse() * next).to_scaled_axis());
        frame = next;
    }
    (root, turns)
}

/// The smallest rotation taking unit vector `from` to `to`. glam's `from_rotation_arc` returns
/// the identity below about 7e-4 rad (its `dot > 1 − 2ε` test), which drops the turns of a
/// gentle curve cut into many links; the angle from the cross product keeps them.
fn smallest_rotation(from: Vector, to: Vector) -> Rotation {
    let axis = from.cross(to);
    let sin = axis.length();
    // Above glam's threshold its answer stands (and the shapes of before keep their bits);
    // below `NOISE` the turn is the rounding of two tangents of one straight piece.
    const NOISE: f32 = 2e-5;
    if from.dot(to) <= 1.0 - 2.0 * f32::EPSILON || sin <= NOISE {
        return Rotation::from_rotation_arc(from, to);
    }
    Rotation::from_axis_angle(axis / sin, sin.atan2(from.dot(to)))
}

/// Inserts the links (capsules of the rope's friction in `groups`) and their joints, from the
/// anchor on: a multibody joint within a piece, and between pieces a spherical impulse joint
/// whose angular motors are the rod's spring and damper.
fn insert_links(
    sets: &mut RapierSets<'_>,
    spec: &DloSpec,
    c: &RodConstants,
    anchor: RigidBodyHandle,
    groups: InteractionGroups,
    segment_starts: &[usize],
) -> Result<Vec<RigidBodyHandle>, DloError> {
    let h = 0.5 * c.link_length;
    let mprops = c.link_mass_properties();
    let mut links = Vec::with_capacity(c.links);
    let mut parent = anchor;
    for i in 0..c.links {
        // Poses are overwritten by forward kinematics later; only the topology matters here.
        let body = sets.bodies.insert(
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .build(),
        );
        sets.colliders.insert_with_parent(
            ColliderBuilder::capsule_x(h, c.radius)
                .density(0.0)
                .friction(spec.friction.get())
                .collision_groups(groups)
                .build(),
            body,
            sets.bodies,
        );
        let anchor1 = if i == 0 {
            Vector::ZERO
        } else {
            Vector::new(h, 0.0, 0.0)
        };
        // Spherical, and sliding along the parent's axis where the rod stretches.
        let locked = if c.is_extensible() {
            JointAxesMask::LIN_Y | JointAxesMask::LIN_Z
        } else {
            JointAxesMask::LIN_AXES
        };
        let joint = GenericJointBuilder::new(locked)
            .local_anchor1(anchor1)
            .local_anchor2(Vector::new(-h, 0.0, 0.0))
            .contacts_enabled(false);
        if let Some(piece) = segment_starts.iter().position(|&s| s == i && i > 0) {
            let junction = junction_between_pieces(joint, c, segment_starts, piece, i);
            sets.impulse_joints.insert(parent, body, junction, true);
        } else {
            sets.multibody_joints
                .insert(parent, body, joint, true)
                .ok_or(DloError::JointRefused { link: i })?;
        }
        links.push(body);
        parent = body;
    }
    Ok(links)
}

/// Keeps links that are close along the rope from touching: two points of a rope of radius `r`
/// can only touch when the rope between them is at least a hairpin, `pi r` long, so links `i`
/// and `i + k` whose facing ends are closer than that along the rope (`(k - 1) l < pi r`) never
/// touch. Neighbours (`k = 1`) are kept apart by their own joint; for the rest, where links
/// are short next to the rope's thickness, Rapier's only per-pair filter that needs no hooks
/// from the app is a joint with its contacts disabled: a free joint (no axis locked, no motor,
/// so no constraint rows) between the two links. Without it, thin links would press
/// speculative contacts on their second neighbours all the time. Since a link is longer than
/// the rope is thick (`2 r < l`, checked on load), `pi r < 1.6 l`: only second neighbours are
/// ever this close, one free joint per link at most.
fn ignore_close_neighbours(sets: &mut RapierSets<'_>, links: &[RigidBodyHandle], c: &RodConstants) {
    let hairpin = std::f32::consts::PI * c.radius;
    for k in (2..links.len()).take_while(|&k| (k - 1) as f32 * c.link_length < hairpin) {
        for pair in links.windows(k + 1) {
            let free = GenericJointBuilder::new(JointAxesMask::empty()).contacts_enabled(false);
            sets.impulse_joints.insert(pair[0], pair[k], free, false);
        }
    }
}

/// The joint at link `i` where piece `piece` starts: its angular motors are the rod's springs
/// and dampers. Rapier's motors on a joint that touches a multibody measure each angle as the
/// quaternion component sin(angle / 2) (the rigid-body path uses the angle itself), so there
/// twice the stiffness gives the rod's torque `k * angle`. A piece is a multibody unless it is
/// one link after the first piece.
fn junction_between_pieces(
    joint: GenericJointBuilder,
    c: &RodConstants,
    segment_starts: &[usize],
    piece: usize,
    i: usize,
) -> GenericJoint {
    let piece_len =
        |k: usize| segment_starts.get(k + 1).copied().unwrap_or(c.links) - segment_starts[k];
    let multibody = |k: usize| k == 0 || piece_len(k) > 1;
    let scale = if multibody(piece - 1) || multibody(piece) {
        2.0
    } else {
        1.0
    };
    let (k_twist, k_bend) = c.joint_stiffness(i);
    let (k_twist, k_bend) = (scale * k_twist, scale * k_bend);
    let mut junction = joint.build();
    for (axis, k) in [
        (JointAxis::AngX, k_twist),
        (JointAxis::AngY, k_bend),
        (JointAxis::AngZ, k_bend),
    ] {
        junction
            .set_motor_model(axis, MotorModel::ForceBased)
            .set_motor_position(axis, 0.0, k, c.damping_time * k / scale);
    }
    if let Some(k_axial) = c.joint_axial_stiffness(i) {
        junction
            .set_motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .set_motor_position(JointAxis::LinX, 0.0, k_axial, c.damping_time * k_axial);
    }
    junction
}

/// A kinematic gripper at `pose`, welded to `held` at `held_anchor` along the link's axis.
fn weld_gripper(
    sets: &mut RapierSets<'_>,
    pose: Pose,
    held: RigidBodyHandle,
    held_anchor: f32,
) -> (RigidBodyHandle, ImpulseJointHandle) {
    let gripper = sets.bodies.insert(
        RigidBodyBuilder::kinematic_velocity_based()
            .pose(pose)
            .build(),
    );
    let weld = FixedJointBuilder::new()
        .local_anchor1(Vector::ZERO)
        .local_anchor2(Vector::new(held_anchor, 0.0, 0.0));
    (
        gripper,
        sets.impulse_joints.insert(gripper, held, weld, true),
    )
}

#[cfg(test)]
mod tests {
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
