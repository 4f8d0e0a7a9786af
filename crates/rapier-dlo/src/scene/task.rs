//! Manipulation tasks and the controller settings they run with.

use super::{NonNegative, Positive, Vec3};
use crate::common::adaptive_defaults as defaults;
use crate::common::{Feature, UpdateLaw};
use serde::{Deserialize, Serialize};

/// What the controlled feature(s) must do. Feature numbers are 1-based, as in the paper.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum TaskKind {
    /// Move `feature` to a fixed `position` (task 1).
    FixedTarget {
        /// The target feature (numbered from 1).
        feature: Feature,
        /// The desired position.
        position: Vec3,
    },
    /// Make `feature` follow a time-parameterised path (task 2): before the first waypoint's
    /// time it is driven to the first waypoint; then along straight segments, with the
    /// desired velocity the segment's; after the last, it holds the end.
    Path {
        /// The target feature (numbered from 1).
        feature: Feature,
        /// `(time s, position)` pairs, times increasing.
        waypoints: Vec<(f32, Vec3)>,
    },
    /// Move several features in turn to their points (task 3); each is nailed where it is once
    /// it has stayed within tolerance for `hold_seconds`, then the next starts.
    Sequence {
        /// `(feature, position)` pairs, in order.
        targets: Vec<(Feature, Vec3)>,
        /// Seconds within tolerance before nailing.
        hold_seconds: NonNegative,
    },
    /// Bring several features to their points at once, a desired shape: the controller stacks
    /// their Jacobians. The goal is reached when every one is within tolerance.
    Shape {
        /// `(feature, position)` pairs, each feature at most once.
        targets: Vec<(Feature, Vec3)>,
    },
}

impl TaskKind {
    /// Moves every goal point by `offset`: the fixed target, each of a path's waypoints (its
    /// times kept), each target of a sequence or a shape. A shape or a path keeps its form,
    /// so what was reachable stays so wherever the rope can follow. Obstacles and a route's
    /// pegs stay where they are.
    pub fn translate(&mut self, offset: Vec3) {
        let moved = |p: &mut Vec3| {
            for (x, d) in p.iter_mut().zip(offset) {
                *x += d;
            }
        };
        match self {
            TaskKind::FixedTarget { position, .. } => moved(position),
            TaskKind::Path { waypoints, .. } => waypoints.iter_mut().for_each(|w| moved(&mut w.1)),
            TaskKind::Sequence { targets, .. } | TaskKind::Shape { targets } => {
                targets.iter_mut().for_each(|t| moved(&mut t.1))
            }
        }
    }
}

/// The adaptive controller's parameters (eqs. 11-12 and the paper's remarks).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// Position gain K_p.
    pub kp: Positive,
    /// Update gain L_i.
    pub l_gain: Positive,
    /// Model-error weight lambda.
    pub lambda: Positive,
    /// Relative singular-value truncation of the pseudo-inverse.
    pub truncation: NonNegative,
    /// Feature speed (m/s) at and above which the online update is skipped.
    pub max_feature_speed: Positive,
    /// The units eq. 12 runs in.
    pub update_law: UpdateLaw,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        // The one set of defaults, also `control::AdaptiveParams::default()`'s.
        ControllerSpec {
            kp: Positive::lit(defaults::KP as f32),
            l_gain: Positive::lit(defaults::L_GAIN as f32),
            lambda: Positive::lit(defaults::LAMBDA as f32),
            truncation: NonNegative::lit(defaults::TRUNCATION as f32),
            max_feature_speed: Positive::lit(defaults::MAX_FEATURE_SPEED as f32),
            update_law: UpdateLaw::default(),
        }
    }
}

/// A manipulation task, run twice: with and without the online update.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Name used in outputs.
    pub name: String,
    /// What to achieve.
    pub kind: TaskKind,
    /// Where the offline model is cached, relative to the scene file. The file used is this
    /// name with two keys inserted, of the rope and features the model is made for and of how
    /// it is made (`task1_5min.ron` becomes `task1_5min-1a2b3c4d-5e6f7a8b.ron`), so a changed
    /// rope or recipe never reuses a stale model. When that file is missing, it is made:
    /// `model_minutes` of data collected with the `collect` settings of this scene (or of
    /// `model_from`), trained with its `training` settings, and cached there.
    pub model: String,
    /// Another scene file (relative to this one) whose rope the model is made on: a model
    /// trained on rope A deployed on this scene's rope B. Default: this scene.
    #[serde(default)]
    pub model_from: Option<String>,
    /// Minutes of data for a missing model.
    #[serde(default = "default_model_minutes")]
    pub model_minutes: Positive,
    /// Controller parameters.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Length of each run, s.
    pub duration: Positive,
    /// Distance within which a target counts as reached, m.
    #[serde(default = "default_tolerance")]
    pub tolerance: Positive,
    /// Times (s) at which to draw snapshots of the scene.
    #[serde(default)]
    pub snapshots: Vec<f32>,
    /// Pegs the rope must end up routed around (a routing task): each a `Cylinder` of the
    /// scene's obstacles and the side of the rope it must lie on. Empty: no routing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub route: Vec<RouteSpec>,
}

/// Which side of the rope a peg lies on, seen from above, walking along the rope from its
/// first (clamped) end.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
pub enum Side {
    /// The peg is on the rope's left: the rope turns around it anticlockwise seen from above.
    Left,
    /// The peg is on the rope's right: the rope turns around it clockwise seen from above.
    Right,
}

/// One peg of a routing task: the rope counts as routed around it when, at the end of the
/// run, the rope's centre line passes the peg's axis (seen from above) within the peg's
/// radius, the rope's radius and `slack`, with the peg on `side`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RouteSpec {
    /// Index of a `Cylinder` in the scene's `obstacles` (from 0).
    pub obstacle: usize,
    /// The side of the rope the peg must be on.
    pub side: Side,
    /// How far the rope may stand off the peg and still count as routed around it, m.
    #[serde(default = "default_slack")]
    pub slack: NonNegative,
}

fn default_slack() -> NonNegative {
    NonNegative::lit(0.01)
}

fn default_model_minutes() -> Positive {
    Positive::lit(5.0)
}

fn default_tolerance() -> Positive {
    Positive::lit(0.005)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translating_a_task_moves_every_goal_point_and_keeps_the_times() {
        let f = Feature::new(3).unwrap();
        let mut path = TaskKind::Path {
            feature: f,
            waypoints: vec![(0.0, [0.1, 0.2, 0.3]), (2.5, [0.4, 0.5, 0.6])],
        };
        path.translate([0.01, -0.02, 0.5]);
        let TaskKind::Path { waypoints, .. } = &path else {
            unreachable!()
        };
        assert_eq!(waypoints[1].0, 2.5);
        assert_eq!(waypoints[0].1, [0.1 + 0.01, 0.2 - 0.02, 0.3 + 0.5]);
        assert_eq!(waypoints[1].1, [0.4 + 0.01, 0.5 - 0.02, 0.6 + 0.5]);

        let mut shape = TaskKind::Shape {
            targets: vec![(f, [0.0; 3]), (Feature::new(4).unwrap(), [1.0; 3])],
        };
        shape.translate([0.0, 0.0, -1.0]);
        assert_eq!(
            shape,
            TaskKind::Shape {
                targets: vec![
                    (f, [0.0, 0.0, -1.0]),
                    (Feature::new(4).unwrap(), [1.0, 1.0, 0.0])
                ],
            }
        );
    }
}
