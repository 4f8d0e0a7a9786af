//! The scene's further rods ([`crate::scene::OtherRod`]): built beside the DLO, kept right
//! every step and checked as the DLO is.
//!
//! Owns those rods' [`Dlo`]s and nothing else. Each is a rod like the DLO, in a collision
//! group of its own (so that with `physics.self_collision` off a rod still touches the others),
//! held at its ends as the scene says and never commanded: a clamped far end is welded to a
//! kinematic body that stays where it starts or moves on its drive's keyframes (on a rail, if
//! the drive has one), a pinned one is nailed at its tip. Each rod's loads are held on it
//! every step.

use super::{Dlo, DloError, InvariantMonitor, RapierSets, SimError};
use crate::scene::{EndDrive, FarEnd, HeldEnd, Scene};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

/// The collision group of the scene's `index`-th other rod: the groups below the DLO's
/// default ([`super::DEFAULT_DLO_GROUP`], group 32), from group 31 down.
pub fn other_rod_group(index: usize) -> Group {
    Group::from_bits_truncate(super::DEFAULT_DLO_GROUP.bits() >> (index + 1))
}

/// The scene's `other_rods` in a world, in the scene's order.
#[derive(Clone, Debug, Default)]
pub struct OtherRods {
    rods: Vec<Dlo>,
    /// The driven clamps.
    drives: Vec<ClampDrive>,
    /// Each rod's loads: the rod, the end and the force (N, world axes).
    loads: Vec<(usize, HeldEnd, Vector)>,
}

/// A clamp moved by an [`EndDrive`]: its kinematic body, where it started and the keyframes.
#[derive(Clone, Debug)]
struct ClampDrive {
    body: RigidBodyHandle,
    start: Pose,
    /// `(time, displacement, rotation vector)`.
    keyframes: Vec<(f32, Vector, Vector)>,
}

impl ClampDrive {
    /// Takes over the clamp `body` (a velocity-based gripper as built) as a position-based
    /// kinematic body moved on `drive`.
    fn new(bodies: &mut RigidBodySet, body: RigidBodyHandle, drive: &EndDrive) -> ClampDrive {
        let clamp = &mut bodies[body];
        clamp.set_body_type(RigidBodyType::KinematicPositionBased, true);
        ClampDrive {
            body,
            start: *clamp.position(),
            keyframes: drive
                .keyframes
                .iter()
                .map(|&(t, d, r)| (t, Vector::from(d), Vector::from(r)))
                .collect(),
        }
    }

    /// The clamp's pose at `t` (s): the keyframes' displacement and rotation vector, straight
    /// between them, applied at its starting pose; the start before the first keyframe, the
    /// last keyframe after it.
    fn pose_at(&self, t: f32) -> Pose {
        let k = &self.keyframes;
        let i = k.partition_point(|(time, _, _)| *time <= t);
        let (displacement, rotation) = match i {
            0 => (Vector::ZERO, Vector::ZERO),
            i if i == k.len() => (k[i - 1].1, k[i - 1].2),
            i => {
                let ((t0, d0, r0), (t1, d1, r1)) = (k[i - 1], k[i]);
                let f = (t - t0) / (t1 - t0);
                (d0 + (d1 - d0) * f, r0 + (r1 - r0) * f)
            }
        };
        Pose::from_parts(
            self.start.translation + displacement,
            Rotation::from_scaled_axis(rotation) * self.start.rotation,
        )
    }
}

impl OtherRods {
    /// Builds the scene's other rods into `sets`, with the physics settings of the scene's DLO
    /// (solver, springs, pieces, self-collision).
    ///
    /// # Errors
    /// [`SimError::OtherRod`] naming the rod, around the [`DloError`] of its build.
    pub fn add(scene: &Scene, mut sets: RapierSets<'_>) -> Result<Self, SimError> {
        let physics = &scene.physics;
        let mut rods = Vec::with_capacity(scene.other_rods.len());
        let (mut drives, mut loads) = (Vec::new(), Vec::new());
        for (index, other) in scene.other_rods.iter().enumerate() {
            let in_rod = |e: DloError| SimError::OtherRod {
                rod: index,
                source: Box::new(e.into()),
            };
            let rail = other
                .drive
                .as_ref()
                .and_then(|d| d.slides_along)
                .map(Vector::from);
            let mut rod = Dlo::builder(&other.rod)
                .gripper(other.far_end == FarEnd::Clamped)
                .gripper_rail(HeldEnd::Far, rail)
                .collision_group(other_rod_group(index))
                .multibody_links(physics.multibody_links.get())
                .multibody_solver(physics.multibody_solver)
                .spring_integration(physics.spring_integration)
                .self_collision(physics.self_collision)
                .build(sets.reborrow())
                .map_err(in_rod)?;
            if other.far_end == FarEnd::Pinned {
                let tip = rod.constants().length;
                rod.nail(tip, sets.bodies, sets.impulse_joints)
                    .map_err(in_rod)?;
            }
            if let (Some(drive), Some(body)) = (&other.drive, rod.gripper_at(HeldEnd::Far)) {
                drives.push(ClampDrive::new(sets.bodies, body, drive));
            }
            loads.extend(
                other
                    .loads
                    .iter()
                    .map(|load| (index, load.at, Vector::from(load.force))),
            );
            rods.push(rod);
        }
        Ok(OtherRods {
            rods,
            drives,
            loads,
        })
    }

    /// Before a physics step that ends at time `t` (s): each driven clamp set to arrive at its
    /// pose then, and each rod's loads held on it for the step.
    pub fn drive(&self, bodies: &mut RigidBodySet, t: f32) {
        for drive in &self.drives {
            bodies[drive.body].set_next_kinematic_position(drive.pose_at(t));
        }
        for &(rod, end, force) in &self.loads {
            self.rods[rod].apply_end_force(bodies, end, force);
        }
    }

    /// The rods, in the scene's order.
    pub fn rods(&self) -> &[Dlo] {
        &self.rods
    }

    /// Each rod's centre line through its joints, from its near end: `links + 1` points per
    /// rod (what a picture draws).
    pub fn centre_lines(&self, bodies: &RigidBodySet) -> Vec<Vec<rapier3d::math::Vector>> {
        self.rods
            .iter()
            .map(|rod| {
                let c = rod.constants();
                (0..=c.links)
                    .map(|k| rod.point_at(bodies, k as f32 * c.link_length))
                    .collect()
            })
            .collect()
    }

    /// Before a physics step: each rod's springs re-centred, as [`Dlo::prepare_step`] does.
    pub fn prepare_step(
        &mut self,
        multibodies: &mut MultibodyJointSet,
        params: &IntegrationParameters,
    ) {
        for rod in &mut self.rods {
            rod.prepare_step(multibodies, params);
        }
    }

    /// After a physics step: every rod's bodies enabled and finite.
    ///
    /// # Errors
    /// [`SimError::OtherRod`] around [`SimError::NonFinite`] for the first rod that is not.
    pub fn check_health(
        &self,
        bodies: &RigidBodySet,
        step: i64,
        time: f64,
    ) -> Result<(), SimError> {
        match self.rods.iter().position(|rod| !rod.is_healthy(bodies)) {
            None => Ok(()),
            Some(rod) => Err(SimError::OtherRod {
                rod,
                source: Box::new(SimError::NonFinite {
                    what: "rod body state (quarantined by Rapier)",
                    step,
                    time,
                }),
            }),
        }
    }

    /// Measures every rod's invariants with `monitor` (its maxima then cover the other rods
    /// too).
    ///
    /// # Errors
    /// [`SimError::OtherRod`] around the [`SimError::Invariant`] of the first rod past a
    /// tolerance.
    pub fn check_invariants(
        &self,
        monitor: &mut InvariantMonitor,
        bodies: &RigidBodySet,
        step: i64,
        time: f64,
    ) -> Result<(), SimError> {
        for (rod, dlo) in self.rods.iter().enumerate() {
            monitor
                .check(dlo, bodies, step, time)
                .map_err(|e| SimError::OtherRod {
                    rod,
                    source: Box::new(e),
                })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rod_has_a_group_of_its_own_below_the_dlos() {
        let groups: Vec<Group> = (0..crate::scene::bounds::MAX_OTHER_RODS)
            .map(other_rod_group)
            .collect();
        for (i, g) in groups.iter().enumerate() {
            assert_eq!(g.bits().count_ones(), 1, "rod {i}");
            assert!(!g.intersects(super::super::DEFAULT_DLO_GROUP), "rod {i}");
            assert!(!groups[..i].contains(g), "rod {i} repeats a group");
        }
    }
}
