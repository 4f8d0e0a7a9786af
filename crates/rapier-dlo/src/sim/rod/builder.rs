//! Building a DLO into a caller's sets: [`DloBuilder`], the links and their joints, the
//! pieces' junctions, the welded grippers and the self-collision filter.

use super::layout::{initial_layout, v};
use super::springs::set_joint_springs;
use super::*;

/// How a DLO is added to a Rapier world: made by [`Dlo::builder`], finished by
/// [`DloBuilder::build`].
#[derive(Clone, Debug)]
#[must_use = "a builder does nothing until `build` is called"]
pub struct DloBuilder {
    spec: DloSpec,
    gripper: bool,
    near_gripper: bool,
    /// Each gripper's rail in world axes, near end then far end (see [`DloBuilder::gripper_rail`]).
    rails: [Option<Vector>; 2],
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

    /// A direction (world axes, turning with the gripper) along which the gripper holding
    /// `end` lets its end slide freely, a carriage on a rail; `None` (the default) holds it
    /// every way. The weld then holds the end across the rail and in rotation only, and the
    /// weld checks ([`Dlo::gripper_gap`], [`Dlo::grip_offset`]) measure across it.
    pub fn gripper_rail(mut self, end: HeldEnd, direction: Option<Vector>) -> Self {
        self.rails[end_index(end)] = direction.map(Vector::normalize);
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
            self.rails,
            self.group,
            self.multibody_links,
            (self.solver, self.self_collision),
            sets,
        )?;
        dlo.springs = self.springs;
        Ok(dlo)
    }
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

/// Keeps links too close along the rope to touch
/// ([`crate::scene::curve::first_touching_apart`]: closer than a hairpin, `pi r`) from
/// touching. Neighbours (`k = 1`) are kept apart by their own joint; for the rest, where links
/// are short next to the rope's thickness, Rapier's only per-pair filter that needs no hooks
/// from the app is a joint with its contacts disabled: a free joint (no axis locked, no motor,
/// so no constraint rows) between the two links. Without it, thin links would press
/// speculative contacts on their nearest neighbours all the time. A link is at least as long
/// as the rope's radius (`r <= l`, checked on load), so `pi r < 4 l`: links up to four apart,
/// three free joints per link at most (none while `pi r <= l`, one while
/// `pi r <= 2 l`, which holds for links at least as long as the rope is thick).
fn ignore_close_neighbours(sets: &mut RapierSets<'_>, links: &[RigidBodyHandle], c: &RodConstants) {
    let touching = crate::scene::curve::first_touching_apart(c.radius, c.link_length);
    for k in 2..touching.min(links.len()) {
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

/// A kinematic gripper at `pose` (the held body's orientation), welded to `held` at
/// `held_anchor` along the link's axis; with a `rail` (a unit world direction) the weld leaves
/// the translation along it free. Returns the gripper, its weld and the rail in the gripper's
/// frame.
fn weld_gripper(
    sets: &mut RapierSets<'_>,
    pose: Pose,
    held: RigidBodyHandle,
    held_anchor: f32,
    rail: Option<Vector>,
) -> (RigidBodyHandle, ImpulseJointHandle, Option<Vector>) {
    let gripper = sets.bodies.insert(
        RigidBodyBuilder::kinematic_velocity_based()
            .pose(pose)
            .build(),
    );
    let anchor2 = Vector::new(held_anchor, 0.0, 0.0);
    let Some(rail) = rail else {
        let weld = FixedJointBuilder::new()
            .local_anchor1(Vector::ZERO)
            .local_anchor2(anchor2);
        return (
            gripper,
            sets.impulse_joints.insert(gripper, held, weld, true),
            None,
        );
    };
    // Both joint frames with their x along the rail (the gripper and the held body start at
    // one orientation, so one rotation serves both), x left free.
    let frame = Rotation::from_rotation_arc(Vector::X, pose.rotation.inverse() * rail);
    let slide = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES & !JointAxesMask::LIN_X)
        .local_frame1(Pose::from_parts(Vector::ZERO, frame))
        .local_frame2(Pose::from_parts(anchor2, frame));
    (
        gripper,
        sets.impulse_joints.insert(gripper, held, slide, true),
        // The axis the joint leaves free, exactly.
        Some(frame * Vector::X),
    )
}

/// The index of `end` in `[near, far]` pairs.
pub(super) fn end_index(end: HeldEnd) -> usize {
    match end {
        HeldEnd::Near => 0,
        HeldEnd::Far => 1,
    }
}

impl Dlo {
    /// A builder for the DLO of `spec`, held by a gripper at the far end, in
    /// [`DEFAULT_DLO_GROUP`].
    pub fn builder(spec: &DloSpec) -> DloBuilder {
        DloBuilder {
            spec: spec.clone(),
            gripper: true,
            near_gripper: false,
            rails: [None; 2],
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
        [near_rail, far_rail]: [Option<Vector>; 2],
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
            rails: [None; 2],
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
            let (g, weld, rail) =
                weld_gripper(&mut sets, tip, *dlo.links.last().unwrap(), h, far_rail);
            dlo.gripper = Some((g, weld));
            dlo.rails[1] = rail;
        }
        if with_near_gripper {
            let held = sets.bodies[anchor].position().to_owned();
            let (g, weld, rail) = weld_gripper(&mut sets, held, anchor, 0.0, near_rail);
            dlo.near_gripper = Some((g, weld));
            dlo.rails[0] = rail;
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
}
