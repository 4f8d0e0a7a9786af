//! Reading the rod's shape: link poses, points along the centre line, joint gaps, elongation and
//! the closest approach of two links.

use super::*;

impl Dlo {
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

    pub(super) fn locate(&self, s: f32) -> (usize, Vector) {
        let c = &self.constants;
        let s = s.clamp(0.0, c.length);
        let link = ((s / c.link_length) as usize).min(c.links - 1);
        let x = s - (link as f32 + 0.5) * c.link_length;
        (link, Vector::new(x, 0.0, 0.0))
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

    /// The closest approach of two links that can touch: the pair `(i, j)` whose centrelines
    /// (each link's axis, a segment of the link's length) come closest, and that distance, over
    /// the links at least a hairpin (`pi r`) apart along the rope
    /// ([`crate::scene::curve::first_touching_apart`]; where links are at least `pi r` long,
    /// every pair that is not neighbours, `i + 1 < j`). With [`DloBuilder::self_collision`] on, it
    /// stays at or above the rope's diameter (less Rapier's contact tolerance) where the rope
    /// lies on itself. `None` for a rope too short for two links to touch.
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
        let apart = crate::scene::curve::first_touching_apart(
            self.constants.radius,
            self.constants.link_length,
        );
        crate::scene::curve::closest_segments_apart(&axes, apart)
    }
}
