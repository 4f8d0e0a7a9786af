//! Tolerances of the physical invariants every run is checked against.

use super::Positive;
use serde::{Deserialize, Serialize};

/// What a healthy DLO simulation must keep, checked at every control step of every run
/// (scripted runs, tasks, data collection, the benchmark, the plugin). A run that breaks one
/// stops with [`crate::sim::SimError::Invariant`] instead of finishing "ok".
///
/// The defaults sit well above what the shipped scenes reach (joint gaps below 0.1 µm, weld
/// gaps up to 2.4 mm and weld angles up to 1.9° while the rope is dragged over a table or
/// around a cylinder, nail drift 0.6 mm, links under 0.5 m/s) and well below what broken
/// physics shows (gaps of centimetres, a weld twisted by tens of degrees).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct InvariantSpec {
    /// Largest distance between the end of a link and the start of the next (or between the
    /// fixed anchor and the first link), m.
    pub joint_gap: Positive,
    /// Largest distance between the gripper and the end of the DLO it holds, m.
    pub weld_gap: Positive,
    /// Largest rotation between the gripper and the link it holds, degrees.
    pub weld_angle_deg: Positive,
    /// Largest distance a nailed point may move from where it was nailed, m.
    pub nail_drift: Positive,
    /// Largest speed of a link's centre, m/s.
    pub link_speed: Positive,
}

impl Default for InvariantSpec {
    fn default() -> Self {
        InvariantSpec {
            joint_gap: Positive::lit(0.002),
            weld_gap: Positive::lit(0.01),
            weld_angle_deg: Positive::lit(10.0),
            nail_drift: Positive::lit(0.01),
            link_speed: Positive::lit(10.0),
        }
    }
}
