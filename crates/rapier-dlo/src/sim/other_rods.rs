//! The scene's further rods ([`crate::scene::OtherRod`]): built beside the DLO, kept right
//! every step and checked as the DLO is.
//!
//! Owns those rods' [`Dlo`]s and nothing else. Each is a rod like the DLO, in a collision
//! group of its own (so that with `physics.self_collision` off a rod still touches the others),
//! held at its ends as the scene says and never commanded: a clamped far end is welded to a
//! kinematic body that never moves, a pinned one is nailed at its tip.

use super::{Dlo, DloError, InvariantMonitor, RapierSets, SimError};
use crate::scene::{FarEnd, Scene};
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
        for (index, other) in scene.other_rods.iter().enumerate() {
            let in_rod = |e: DloError| SimError::OtherRod {
                rod: index,
                source: Box::new(e.into()),
            };
            let mut rod = Dlo::builder(&other.rod)
                .gripper(other.far_end == FarEnd::Clamped)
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
            rods.push(rod);
        }
        Ok(OtherRods { rods })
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
