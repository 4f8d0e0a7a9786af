//! The feature points read along the DLO.

use super::{Count, Positive};
use serde::{Deserialize, Serialize};

/// Feature points read along the DLO.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FeatureSpec {
    /// Number of features m.
    pub count: Count,
    /// Whether the two held ends are features (as in the paper's scenes) or the features sit
    /// strictly between them.
    pub include_ends: bool,
    /// Weight of the newest finite difference in the exponential smoothing of velocities
    /// (1 = no smoothing; the authors used 0.3).
    pub smoothing: Positive,
}

impl Default for FeatureSpec {
    fn default() -> Self {
        FeatureSpec {
            count: Count::lit(10),
            include_ends: true,
            smoothing: Positive::lit(1.0),
        }
    }
}
