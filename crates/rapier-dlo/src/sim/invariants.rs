//! The invariant monitor: what a healthy DLO simulation keeps, measured every control step.
//!
//! A multibody chain has no joint gaps by construction and the gripper weld is an impulse joint
//! the solver holds to within a fraction of a millimetre, so a gap, a twisted weld, a drifting
//! nail or a link flying off are signs of broken physics (a too-large step, a deep contact, an
//! over-constrained rope) even while every number stays finite. [`InvariantMonitor`] turns them
//! into [`SimError::Invariant`] and keeps the worst values seen.

use super::{Dlo, SimError};
use crate::scene::InvariantSpec;
use rapier3d::prelude::RigidBodySet;
use serde::Serialize;

/// One measurement (or the running maxima) of the invariants, in SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct InvariantReading {
    /// Largest gap between consecutive links (and anchor to first link), m.
    pub joint_gap_m: f32,
    /// Gap of the gripper weld, m (0 without a gripper).
    pub weld_gap_m: f32,
    /// Rotation of the gripper weld, degrees (0 without a gripper).
    pub weld_angle_deg: f32,
    /// Largest drift of a nailed point, m (0 without nails).
    pub nail_drift_m: f32,
    /// Largest speed of a link's centre, m/s.
    pub link_speed_m_s: f32,
}

impl InvariantReading {
    /// Measures the invariants of `dlo` now.
    pub fn measure(dlo: &Dlo, bodies: &RigidBodySet) -> Self {
        let nail_drift_m = dlo
            .active_nails()
            .filter_map(|n| dlo.nail_drift(n, bodies).ok())
            .fold(0.0, f32::max);
        let link_speed_m_s = dlo
            .links()
            .iter()
            .map(|&h| bodies[h].linvel().length())
            .fold(0.0, f32::max);
        InvariantReading {
            joint_gap_m: dlo.max_joint_gap(bodies),
            weld_gap_m: dlo.gripper_gap(bodies),
            weld_angle_deg: dlo.gripper_angle(bodies).to_degrees(),
            nail_drift_m,
            link_speed_m_s,
        }
    }

    /// The larger of each value.
    pub fn max(self, other: Self) -> Self {
        InvariantReading {
            joint_gap_m: self.joint_gap_m.max(other.joint_gap_m),
            weld_gap_m: self.weld_gap_m.max(other.weld_gap_m),
            weld_angle_deg: self.weld_angle_deg.max(other.weld_angle_deg),
            nail_drift_m: self.nail_drift_m.max(other.nail_drift_m),
            link_speed_m_s: self.link_speed_m_s.max(other.link_speed_m_s),
        }
    }

    /// The first value beyond its tolerance, as (scene field name, value, tolerance).
    /// A NaN counts as beyond.
    pub fn violation(&self, tolerances: &InvariantSpec) -> Option<(&'static str, f32, f32)> {
        [
            ("joint_gap", self.joint_gap_m, tolerances.joint_gap.get()),
            ("weld_gap", self.weld_gap_m, tolerances.weld_gap.get()),
            (
                "weld_angle_deg",
                self.weld_angle_deg,
                tolerances.weld_angle_deg.get(),
            ),
            ("nail_drift", self.nail_drift_m, tolerances.nail_drift.get()),
            (
                "link_speed",
                self.link_speed_m_s,
                tolerances.link_speed.get(),
            ),
        ]
        .into_iter()
        .find(|&(_, value, tolerance)| value.is_nan() || value > tolerance)
    }
}

/// Checks the invariants against their tolerances and keeps the maxima seen, over the whole
/// run and since the last [`InvariantMonitor::take_window`].
#[derive(Clone, Debug, Default)]
pub struct InvariantMonitor {
    tolerances: InvariantSpec,
    run: InvariantReading,
    window: InvariantReading,
}

impl InvariantMonitor {
    /// A monitor with the given tolerances.
    pub fn new(tolerances: InvariantSpec) -> Self {
        InvariantMonitor {
            tolerances,
            ..Default::default()
        }
    }

    /// Measures `dlo`, folds the values into the maxima, and refuses a value beyond tolerance.
    ///
    /// # Errors
    /// [`SimError::Invariant`] naming the invariant, its value and tolerance, and the physics
    /// `step` and `time` given (negative while settling).
    pub fn check(
        &mut self,
        dlo: &Dlo,
        bodies: &RigidBodySet,
        step: i64,
        time: f64,
    ) -> Result<InvariantReading, SimError> {
        let now = InvariantReading::measure(dlo, bodies);
        self.run = self.run.max(now);
        self.window = self.window.max(now);
        match now.violation(&self.tolerances) {
            None => Ok(now),
            Some((invariant, value, tolerance)) => Err(SimError::Invariant {
                invariant,
                value,
                tolerance,
                step,
                time,
            }),
        }
    }

    /// The tolerances.
    pub fn tolerances(&self) -> &InvariantSpec {
        &self.tolerances
    }

    /// The maxima over the run so far.
    pub fn run_maxima(&self) -> InvariantReading {
        self.run
    }

    /// The maxima since the last call, and starts a new window.
    pub fn take_window(&mut self) -> InvariantReading {
        std::mem::take(&mut self.window)
    }
}
