//! Nails: a point of the rod held to the world mid-run, released, and how far it drifted.

use super::*;

/// Identifies a nail made by [`Dlo::nail`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NailId(pub usize);

#[derive(Clone, Copy, Debug)]
pub(super) struct Nail {
    pub(super) joint: ImpulseJointHandle,
    pub(super) link: usize,
    pub(super) local: Vector,
    pub(super) world: Vector,
}

impl Dlo {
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

    /// Ids of the nails currently in place.
    pub fn active_nails(&self) -> impl Iterator<Item = NailId> + '_ {
        self.nails
            .iter()
            .enumerate()
            .filter_map(|(i, n)| n.map(|_| NailId(i)))
    }
}
