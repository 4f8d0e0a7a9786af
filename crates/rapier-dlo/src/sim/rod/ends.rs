//! The held ends: the grippers' bodies, poses and twists, the loads their welds carry, and how
//! far the rope is free between what holds it.

use super::*;

impl Dlo {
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
        let joint = impulse_joints.get(weld)?;
        let impulses = joint.impulses;
        // The impulses are in the weld's frame on the gripper (the gripper's own, turned onto
        // a rail).
        let rotation = bodies[gripper].rotation() * joint.data.local_frame1.rotation;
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

    /// The gripper's position, if held.
    pub fn gripper_position(&self, bodies: &RigidBodySet) -> Option<Vector> {
        self.gripper.map(|(g, _)| bodies[g].translation())
    }

    /// The rail of the gripper holding `end` in world axes (see
    /// [`DloBuilder::gripper_rail`]); `None` without that gripper or when it holds its end
    /// every way.
    pub fn gripper_rail(&self, bodies: &RigidBodySet, end: HeldEnd) -> Option<Vector> {
        let local = self.rails[super::builder::end_index(end)]?;
        Some(bodies[self.gripper_at(end)?].rotation() * local)
    }

    /// `offset` from the gripper holding `end` without its part along the gripper's rail
    /// (all of it for a gripper without one): what its weld holds.
    fn across_rail(&self, bodies: &RigidBodySet, end: HeldEnd, offset: Vector) -> Vector {
        match self.gripper_rail(bodies, end) {
            Some(rail) => offset - rail * rail.dot(offset),
            None => offset,
        }
    }

    /// Distance between a gripper and the end of the DLO it holds (across its rail, for a
    /// gripper on one), the larger of the two with two grippers (0 without a gripper).
    pub fn gripper_gap(&self, bodies: &RigidBodySet) -> f32 {
        let far = self.gripper.map_or(0.0, |(g, _)| {
            let end = self.point_at(bodies, self.constants.length);
            self.across_rail(bodies, HeldEnd::Far, bodies[g].translation() - end)
                .length()
        });
        let near = self.near_gripper.map_or(0.0, |(g, _)| {
            let offset = bodies[g].translation() - bodies[self.anchor].translation();
            self.across_rail(bodies, HeldEnd::Near, offset).length()
        });
        far.max(near)
    }

    /// How far the grasp of the gripper holding `end` has given (`None` without that gripper):
    /// from the point of the rope it holds to the gripper (across its rail), m, and the
    /// rotation vector from the held body's orientation to the gripper's, rad, world axes. Zero for a weld that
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
        let offset = self.across_rail(bodies, end, gripper.translation() - held_point);
        Some((offset, turn.to_scaled_axis()))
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
}
