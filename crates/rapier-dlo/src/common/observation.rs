//! What a controller sees at a control step. The type lives in the bottom layer so the
//! simulation can build it from its own buffers ([`crate::sim::DloStepper::observation`]) and
//! the control layer can read it, without either importing the other.

use super::Feature;
use glam::Vec3;

/// What a controller sees at a control step.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Time, s.
    pub time: f64,
    /// Control period, s.
    pub period: f64,
    /// Feature positions, `3 m` values (x1, y1, z1, x2, ...): the shape vector phi.
    pub features: &'a [f32],
    /// Feature velocities over the last period, `3 m` values.
    pub feature_velocities: &'a [f32],
    /// The command applied over the last period, `n` values.
    pub last_command: &'a [f32],
    /// The grippers' poses now, in command order: a position per gripper, followed by its
    /// orientation quaternion (x, y, z, w) for a rotating one.
    pub gripper_poses: &'a [f32],
    /// Which of the `n` command components are locked at zero (they are zeroed after the
    /// controller in any case).
    pub locked: &'a [bool],
    /// What each gripper's weld transmitted to the rope in the last physics step: six values
    /// per gripper in command order, the force (N) then the torque (N m), world axes; the
    /// rope's tension where it is held. Empty where the source measures none.
    pub gripper_wrenches: &'a [f32],
}

impl Observation<'_> {
    /// The position of `feature`, if there is such a feature.
    pub fn feature(&self, feature: Feature) -> Option<Vec3> {
        let i = feature.index();
        self.features
            .get(3 * i..3 * i + 3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
    }
}
