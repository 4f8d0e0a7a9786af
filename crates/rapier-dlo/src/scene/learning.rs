//! Open-loop data collection and offline training settings.

use super::{Aabb, Count, Positive};
use serde::{Deserialize, Serialize};

/// Open-loop data collection: every `period` seconds the gripper gets a random target in
/// `workspace` and moves straight to it, arriving at the end of the period.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CollectSpec {
    /// Simulated minutes to collect (command-line tools may override it).
    pub minutes: Positive,
    /// The period ΔT between random targets, s.
    pub period: Positive,
    /// Where targets are drawn.
    pub workspace: Aabb,
    /// Largest gripper speed: a target further than `speed_limit * period` is pulled in along
    /// the way to it.
    pub speed_limit: Positive,
    /// Samples per second; also the control rate while collecting.
    pub sample_rate_hz: Positive,
    /// Seed of the random targets.
    pub seed: u64,
    /// Length of one episode, s. Long collections run as independent episodes in parallel,
    /// each from a freshly settled DLO and with a seed derived from `seed` and its index.
    pub episode_seconds: Positive,
    /// Where the near-end gripper's targets are drawn (needed when the scene has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub near_workspace: Option<Aabb>,
    /// Largest angular speed of a rotating gripper, rad/s: a target orientation further than
    /// `angular_speed_limit * period` is pulled in along the way to it.
    #[serde(skip_serializing_if = "is_default_angular_speed")]
    pub angular_speed_limit: Positive,
    /// A rotating gripper's target orientations are drawn within this angle of its starting
    /// orientation, degrees.
    #[serde(skip_serializing_if = "is_default_rotation")]
    pub max_rotation_deg: Positive,
}

const DEFAULT_ANGULAR_SPEED: f32 = 0.3;
const DEFAULT_ROTATION_DEG: f32 = 30.0;

fn is_default_angular_speed(v: &Positive) -> bool {
    v.get() == DEFAULT_ANGULAR_SPEED
}

fn is_default_rotation(v: &Positive) -> bool {
    v.get() == DEFAULT_ROTATION_DEG
}

impl Default for CollectSpec {
    fn default() -> Self {
        CollectSpec {
            minutes: Positive::lit(5.0),
            period: Positive::lit(2.0),
            // Within 91% of a 0.5 m rope's reach from a fixed end at (0, 0, 0.3): never taut.
            workspace: Aabb {
                min: [0.25, -0.12, 0.18],
                max: [0.42, 0.12, 0.40],
            },
            speed_limit: Positive::lit(0.05),
            sample_rate_hz: Positive::lit(10.0),
            seed: 0,
            episode_seconds: Positive::lit(60.0),
            near_workspace: None,
            angular_speed_limit: Positive::lit(DEFAULT_ANGULAR_SPEED),
            max_rotation_deg: Positive::lit(DEFAULT_ROTATION_DEG),
        }
    }
}

/// How an observation becomes the network input `phi`.
///
/// Both end with the orientations of the rotating grippers, 6 values each (the first two
/// columns of the rotation matrix: continuous, unlike a quaternion's sign).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
pub enum InputRepresentation {
    /// The paper's: the `3 m` world-frame feature positions.
    #[default]
    WorldPositions,
    /// The unit vectors between consecutive features (`3 (m - 1)` values) and the unit vector
    /// from the first feature to the last (3): the shape without its position or size, so a
    /// model can carry over to ropes of other lengths. Needs `m >= 2`.
    Relative,
}

/// What a model predicts its Jacobians on top of ([`crate::learn::prior`]): with a prior the
/// network learns only the residual, and far from its training data, where every Gaussian
/// neuron fades to zero, its prediction falls back to the prior's instead of to zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
pub enum PriorKind {
    /// No prior: the paper's network alone.
    #[default]
    None,
    /// The constant Jacobian fitted on the training data by least squares.
    Constant,
    /// Berenson's diminishing-rigidity Jacobian, its rigidity fitted on the training data.
    DiminishingRigidity,
}

/// Offline training of the RBFN (eqs. 3-10).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TrainSpec {
    /// Hidden neurons q.
    pub neurons: Count,
    /// Passes over the data.
    pub epochs: Count,
    /// Mini-batch size.
    pub batch: Count,
    /// Adam learning rate.
    pub learning_rate: Positive,
    /// Smooth-L1 threshold beta (eq. 10), on normalised velocities.
    pub beta: Positive,
    /// Seed of k-means and of the mini-batch order.
    pub seed: u64,
    /// Shapes drawn for k-means.
    pub kmeans_samples: Count,
    /// k-means restarts (the best inertia is kept).
    pub kmeans_restarts: Count,
    /// Largest number of Lloyd iterations per restart.
    pub kmeans_iterations: Count,
    /// Each neuron's initial width is this times its cluster's RMS member distance.
    pub width_scale: Positive,
    /// Worker threads (default: all cores). Results do not depend on it.
    pub threads: Option<Count>,
    /// Train on data sets from different ropes or feature layouts together (default: refused,
    /// as a mix-up is far likelier than intent). The model then records every source.
    pub mix_ropes: bool,
    /// What the network's input is made of (default: the paper's world positions).
    // Defaults are not written, so the settings text (and the model cache keyed by it) of
    // scenes that predate these fields stays the same.
    #[serde(skip_serializing_if = "is_default")]
    pub input: InputRepresentation,
    /// Predict angular Jacobian columns divided by the rope-length proxy (the length of the
    /// polyline through the features), so they carry over to ropes of other lengths.
    #[serde(skip_serializing_if = "is_default")]
    pub angular_by_length: bool,
    /// The physics prior the network learns the residual of (default: none, the paper's).
    #[serde(skip_serializing_if = "is_default")]
    pub prior: PriorKind,
}

impl Default for TrainSpec {
    fn default() -> Self {
        TrainSpec {
            neurons: Count::lit(256),
            epochs: Count::lit(100),
            batch: Count::lit(512),
            learning_rate: Positive::lit(0.01),
            beta: Positive::lit(1.0),
            seed: 0,
            kmeans_samples: Count::lit(36_000),
            kmeans_restarts: Count::lit(2),
            kmeans_iterations: Count::lit(100),
            // The authors widen by sqrt(2) x 10; on held-out data it generalises far better than
            // narrow neurons (5-min model, target error 7% at 14.1 against 30% at 2).
            width_scale: Positive::lit(14.142136),
            threads: None,
            mix_ropes: false,
            input: InputRepresentation::WorldPositions,
            angular_by_length: false,
            prior: PriorKind::None,
        }
    }
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}
