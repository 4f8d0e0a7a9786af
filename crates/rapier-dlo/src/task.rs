//! The task runtime: the one definition of what a task asks, when it is done and why it ends.
//!
//! A [`TaskRuntime`] owns a task's goal (a scene's [`TaskKind`] with its tolerance, duration
//! and route), the targets in turn and the nails they ask for, the verdict and its per-step
//! record ([`TraceRow`]). It is fed what the loop observed at each control step
//! ([`TaskRuntime::observe`]) and answers with the [`Objective`] the controller pursues next
//! and the features to nail now. Every loop that runs a task is a thin shell around it: the
//! harness's task runs and benchmark runs, the gymnasium environments ([`crate::episode`]),
//! a viewer. So a verdict from any of them is the same measurement.
//!
//! The rule, per kind of task, with `e` the error at an observation (the distance of the
//! target feature from its point, or a shape's largest):
//! - `FixedTarget`, `Shape`: done once `e < tolerance`;
//! - `Path`: done once `e < tolerance` at or after the last waypoint's time;
//! - `Sequence`: each target is nailed where it is once it has stayed within tolerance for
//!   `hold_seconds`; done when the last is nailed;
//! - a task with a `route`: done once the rope is routed around every peg (the goal's points
//!   guide the rope there; their error does not count), for a path at or after its end;
//! - it ends unsuccessfully when `duration` passes first ([`TaskEnd::TimeUp`]), when the loop
//!   reports a physics failure ([`TaskRuntime::fail`]), or under optional give-up rules
//!   ([`GiveUp`], the benchmark's, off by default).
//!
//! A loop may keep observing after the end (the harness records a whole run's duration); the
//! verdict does not change.
//!
//! This module reads the scene and the control layer's goal types; it never imports Rapier or
//! the simulation: the loop passes it positions.
//!
//! ```
//! use glam::Vec3;
//! use rapier_dlo::scene::TaskKind;
//! use rapier_dlo::task::{TaskEnd, TaskRuntime};
//! use rapier_dlo::Feature;
//!
//! let kind = TaskKind::FixedTarget { feature: Feature::new(1).unwrap(), position: [0.1, 0.0, 0.0] };
//! let mut task = TaskRuntime::new(kind, 0.01, 10)?;
//! task.observe(0.0, &[Vec3::ZERO], &[0.0; 3], Vec::new);
//! assert!(task.end().is_none());
//! task.observe(0.1, &[Vec3::new(0.095, 0.0, 0.0)], &[0.05, 0.0, 0.0], Vec::new);
//! assert_eq!(task.end(), Some(&TaskEnd::Succeeded));
//! assert_eq!(task.trace().len(), 2);
//! # Ok::<(), rapier_dlo::task::TaskError>(())
//! ```

use crate::common::Feature;
use crate::control::{ControlError, Goal, Objective, ShapeGoal};
use crate::scene::curve::pass_by;
use crate::scene::{Obstacle, RouteSpec, Scene, Side, TaskKind, Vec3 as SceneVec3};
use glam::{DVec3, Vec3};
use serde::Serialize;

/// A task that cannot run.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The scene has no `task` section.
    #[error("the scene has no `task` section")]
    NoTask,
    /// The task has no target or no waypoint.
    #[error("task.kind: the task has no {0}")]
    Empty(&'static str),
    /// A shape's targets do not make a goal (a feature listed twice).
    #[error("task.kind: {0}")]
    Goal(#[from] ControlError),
    /// A route's peg is not a cylinder of the scene.
    #[error("task.route[{index}]: obstacle {obstacle} is not a cylinder of the scene")]
    Peg {
        /// The peg's index in the route.
        index: usize,
        /// The obstacle it names.
        obstacle: usize,
    },
}

/// Why a task ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum TaskEnd {
    /// The goal was reached (see the module's rule).
    Succeeded,
    /// The duration passed first.
    TimeUp,
    /// Given up: the target drifted [`GiveUp::lost_by_m`] further from its point than at
    /// the start.
    Lost,
    /// Given up: the command was zero for [`GiveUp::stalled_s`] away from the goal.
    Stalled,
    /// The physics failed, or a nail could not be placed: the loop's reason.
    Failed(String),
}

/// Rules that give up a point or shape task early, when no controller recovers within the
/// time left (the benchmark's, to spend no time on hopeless runs). Off unless set
/// ([`TaskRuntime::with_give_up`]); never applied to paths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GiveUp {
    /// Given up once the error exceeds the first observation's by this much, m.
    pub lost_by_m: f64,
    /// Given up after the last command has been all zeros for this long while the goal is not
    /// reached, s (a quasi-static rope does not move by itself).
    pub stalled_s: f64,
}

/// One observation of a task: the time, the active target (its index among the task's
/// targets; for a shape, the target furthest from its point) and the error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TraceRow {
    /// Time, s.
    pub t: f64,
    /// The active target's index.
    pub target: usize,
    /// The error, m (see the module's rule).
    pub error: f64,
}

/// A target nailed by a sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NailRecord {
    /// The target's index in the sequence.
    pub target: usize,
    /// Its feature.
    pub feature: Feature,
    /// Where it was nailed.
    pub point: Vec3,
    /// When, s.
    pub time: f64,
    /// Its error then, m.
    pub error: f64,
}

/// Where the rope is against one peg of a routing task ([`RouteSpec`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PegCheck {
    /// The peg's index among the scene's obstacles.
    pub obstacle: usize,
    /// The side of the rope the peg had to be on.
    pub wanted: Side,
    /// The side it is on.
    pub side: Side,
    /// The gap between the rope's surface and the peg's, seen from above, m (negative: the
    /// rope presses into the peg's outline, e.g. where it is on top of it).
    pub standoff_m: f64,
    /// On the wanted side, and no farther off than the task's `slack`.
    pub routed: bool,
}

/// A peg of a routing task: its axis (x, y), what the rope's centre line may stand off its
/// axis and still touch it (peg radius plus rope radius), the slack and the side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peg {
    obstacle: usize,
    axis: [f32; 2],
    contact: f32,
    slack: f32,
    side: Side,
}

impl Peg {
    /// The peg of `route` in `scene`; `None` if its obstacle is not a cylinder.
    pub fn of(scene: &Scene, route: &RouteSpec) -> Option<Peg> {
        let Some(Obstacle::Cylinder { center, radius, .. }) = scene.obstacles.get(route.obstacle)
        else {
            return None;
        };
        Some(Peg {
            obstacle: route.obstacle,
            axis: *center,
            contact: radius.get() + scene.dlo.radius.get(),
            slack: route.slack.get(),
            side: route.side,
        })
    }

    /// Where the rope whose centre line is `centre_line` (from its first end) is against the
    /// peg; `None` if the line does not pass it.
    pub fn check(&self, centre_line: &[Vec3]) -> Option<PegCheck> {
        let (distance, side) = pass_by(centre_line, self.axis)?;
        let standoff = distance - self.contact;
        Some(PegCheck {
            obstacle: self.obstacle,
            wanted: self.side,
            side,
            standoff_m: standoff as f64,
            routed: side == self.side && standoff <= self.slack,
        })
    }
}

fn dvec(a: SceneVec3) -> DVec3 {
    DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64)
}

/// The desired position and velocity of a path at time `t` (see [`TaskKind::Path`]); the
/// origin for an empty path.
pub fn path_goal(waypoints: &[(f32, SceneVec3)], t: f64) -> (Vec3, Vec3) {
    let Some(first) = waypoints.first() else {
        return (Vec3::ZERO, Vec3::ZERO);
    };
    if t <= first.0 as f64 {
        return (Vec3::from(first.1), Vec3::ZERO);
    }
    for pair in waypoints.windows(2) {
        let ((t0, p0), (t1, p1)) = (pair[0], pair[1]);
        if t <= t1 as f64 {
            let velocity = (dvec(p1) - dvec(p0)) / (t1 - t0) as f64;
            let position = dvec(p0) + velocity * (t - t0 as f64);
            return (position.as_vec3(), velocity.as_vec3());
        }
    }
    (Vec3::from(waypoints[waypoints.len() - 1].1), Vec3::ZERO)
}

/// The target features of a task and their points: the fixed point, a path's first waypoint,
/// a sequence's targets in order, or a shape's targets.
pub fn task_targets(kind: &TaskKind) -> Vec<(Feature, Vec3)> {
    match kind {
        TaskKind::FixedTarget { feature, position } => vec![(*feature, Vec3::from(*position))],
        TaskKind::Path { feature, waypoints } => waypoints
            .first()
            .map(|w| (*feature, Vec3::from(w.1)))
            .into_iter()
            .collect(),
        TaskKind::Sequence { targets, .. } | TaskKind::Shape { targets } => {
            targets.iter().map(|(f, p)| (*f, Vec3::from(*p))).collect()
        }
    }
}

/// A task being run: its goal, verdict and record. See the module's documentation.
#[derive(Clone, Debug)]
pub struct TaskRuntime {
    kind: TaskKind,
    tolerance: f64,
    max_steps: usize,
    targets: Vec<(Feature, Vec3)>,
    /// Seconds within tolerance before a sequence's target is nailed.
    hold: Option<f64>,
    /// The time from which a path counts as due: its last waypoint's.
    due_from: f64,
    pegs: Vec<Peg>,
    give_up: Option<GiveUp>,
    active: usize,
    within_since: Option<f64>,
    idle_since: Option<f64>,
    first_within: Option<f64>,
    objective: Option<Objective>,
    trace: Vec<TraceRow>,
    nails: Vec<NailRecord>,
    end: Option<(TaskEnd, f64)>,
    /// The route at the last check, in the route's order.
    route: Vec<PegCheck>,
}

impl TaskRuntime {
    /// The task `kind`, reached within `tolerance` m, with `max_steps` control steps before
    /// its time is up; no route, no give-up rules.
    ///
    /// # Errors
    /// [`TaskError::Empty`] for a task without a target or waypoint, [`TaskError::Goal`] for
    /// a shape listing a feature twice.
    pub fn new(kind: TaskKind, tolerance: f64, max_steps: usize) -> Result<TaskRuntime, TaskError> {
        let targets = task_targets(&kind);
        if targets.is_empty() {
            return Err(TaskError::Empty(match kind {
                TaskKind::Path { .. } => "waypoint",
                _ => "target",
            }));
        }
        if let TaskKind::Shape { .. } = kind {
            ShapeGoal::new(
                targets.iter().map(|t| t.0).collect(),
                targets.iter().map(|t| t.1).collect(),
            )?;
        }
        let hold = match &kind {
            TaskKind::Sequence { hold_seconds, .. } => Some(hold_seconds.get() as f64),
            _ => None,
        };
        let due_from = match &kind {
            TaskKind::Path { waypoints, .. } => waypoints.last().map_or(0.0, |w| w.0 as f64),
            _ => f64::NEG_INFINITY,
        };
        Ok(TaskRuntime {
            kind,
            tolerance,
            max_steps,
            targets,
            hold,
            due_from,
            pegs: Vec::new(),
            give_up: None,
            active: 0,
            within_since: None,
            idle_since: None,
            first_within: None,
            objective: None,
            trace: Vec::with_capacity(max_steps + 1),
            nails: Vec::new(),
            end: None,
            route: Vec::new(),
        })
    }

    /// The task of `scene`: its kind, tolerance, duration at its control rate
    /// ([`Scene::task_control_steps`]) and route.
    ///
    /// # Errors
    /// [`TaskError::NoTask`], [`TaskError::Peg`] for a route naming an obstacle that is not
    /// a cylinder, and as [`TaskRuntime::new`].
    pub fn of_scene(scene: &Scene) -> Result<TaskRuntime, TaskError> {
        let task = scene.task.as_ref().ok_or(TaskError::NoTask)?;
        let steps = scene.task_control_steps().ok_or(TaskError::NoTask)?;
        let pegs = task
            .route
            .iter()
            .enumerate()
            .map(|(index, r)| {
                Peg::of(scene, r).ok_or(TaskError::Peg {
                    index,
                    obstacle: r.obstacle,
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(
            TaskRuntime::new(task.kind.clone(), task.tolerance.get() as f64, steps)?
                .with_route(pegs),
        )
    }

    /// The same task, done only once the rope is routed around `pegs`.
    pub fn with_route(mut self, pegs: Vec<Peg>) -> TaskRuntime {
        self.pegs = pegs;
        self
    }

    /// The same task, given up early under `rules` (point and shape tasks).
    pub fn with_give_up(mut self, rules: GiveUp) -> TaskRuntime {
        self.give_up = Some(rules);
        self
    }

    /// The task's kind.
    pub fn kind(&self) -> &TaskKind {
        &self.kind
    }

    /// The distance within which a target counts as reached, m.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Control steps before the time is up.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Control steps observed after the first observation.
    pub fn steps(&self) -> usize {
        self.trace.len().saturating_sub(1)
    }

    /// The task's targets and their points (a path's first waypoint).
    pub fn targets(&self) -> &[(Feature, Vec3)] {
        &self.targets
    }

    /// Whether the rope must be routed (the task has pegs).
    pub fn has_route(&self) -> bool {
        !self.pegs.is_empty()
    }

    /// The route's pegs.
    pub fn pegs(&self) -> &[Peg] {
        &self.pegs
    }

    /// Where the rope whose centre line is `centre_line` is against each peg, in the route's
    /// order (pegs the line does not pass are left out).
    pub fn check_route(&self, centre_line: &[Vec3]) -> Vec<PegCheck> {
        self.pegs
            .iter()
            .filter_map(|p| p.check(centre_line))
            .collect()
    }

    /// The route at the last check the task made (at observations where it was due).
    pub fn last_route(&self) -> &[PegCheck] {
        &self.route
    }

    /// Why the task ended, once it has.
    pub fn end(&self) -> Option<&TaskEnd> {
        self.end.as_ref().map(|e| &e.0)
    }

    /// When the task ended, s.
    pub fn ended_at(&self) -> Option<f64> {
        self.end.as_ref().map(|e| e.1)
    }

    /// Whether the task ended with its goal reached.
    pub fn succeeded(&self) -> bool {
        matches!(self.end(), Some(TaskEnd::Succeeded))
    }

    /// Whether anything is left to pursue: false once a sequence's last target is nailed or
    /// the physics failed.
    pub fn goal_left(&self) -> bool {
        !matches!(self.end(), Some(TaskEnd::Failed(_))) && self.active < self.targets.len()
    }

    /// The index of the active target (sequences; a shape's furthest; 0 otherwise), at most
    /// the last.
    pub fn active_target(&self) -> usize {
        match self.trace.last() {
            Some(row) if matches!(self.kind, TaskKind::Shape { .. }) => row.target,
            _ => self.active.min(self.targets.len() - 1),
        }
    }

    /// The first time the error was within tolerance (not for sequences), s.
    pub fn first_within(&self) -> Option<f64> {
        self.first_within
    }

    /// What the controller pursues after the last observation; `None` before the first.
    pub fn objective(&self) -> Option<&Objective> {
        self.objective.as_ref()
    }

    /// The record: one row per observation.
    pub fn trace(&self) -> &[TraceRow] {
        &self.trace
    }

    /// The error at the last observation, m (NaN before the first).
    pub fn error(&self) -> f64 {
        self.trace.last().map_or(f64::NAN, |r| r.error)
    }

    /// The targets nailed so far.
    pub fn nails(&self) -> &[NailRecord] {
        &self.nails
    }

    /// Ends the task with the loop's physics failure (or a nail it could not place) at `t`,
    /// unless it had ended.
    pub fn fail(&mut self, t: f64, reason: String) {
        if self.end.is_none() {
            self.end = Some((TaskEnd::Failed(reason), t));
        }
    }

    /// The objective of target `k` at `t`.
    fn objective_at(&self, k: usize, t: f64) -> Objective {
        match &self.kind {
            TaskKind::Shape { .. } => Objective::Shape(ShapeGoal {
                features: self.targets.iter().map(|t| t.0).collect(),
                positions: self.targets.iter().map(|t| t.1).collect(),
            }),
            TaskKind::Path { feature, waypoints } => {
                let (position, velocity) = path_goal(waypoints, t);
                Objective::Point(Goal {
                    feature: *feature,
                    position,
                    velocity,
                })
            }
            _ => Objective::Point(Goal::point(self.targets[k].0, self.targets[k].1)),
        }
    }

    /// The active target's index and error for `features` at `t`.
    fn measure(&self, t: f64, features: &[Vec3]) -> (usize, f64) {
        let distance = |f: Feature, p: Vec3| {
            features
                .get(f.index())
                .map_or(f64::INFINITY, |y| (*y - p).as_dvec3().length())
        };
        match &self.kind {
            TaskKind::Shape { .. } => self
                .targets
                .iter()
                .map(|(f, p)| distance(*f, *p))
                .enumerate()
                .fold(
                    (0, f64::MIN),
                    |best, (k, e)| if e > best.1 { (k, e) } else { best },
                ),
            TaskKind::Path { feature, waypoints } => {
                (0, distance(*feature, path_goal(waypoints, t).0))
            }
            _ => {
                let k = self.active.min(self.targets.len() - 1);
                (k, distance(self.targets[k].0, self.targets[k].1))
            }
        }
    }

    /// Observes the rope at `t`: `features` its feature positions (from the first end),
    /// `last_command` the command applied over the last period (for the give-up rules),
    /// `centre_line` its centre line from the first end, asked for only when a route is due.
    /// Updates the verdict, the record and the objective; returns the features to nail now
    /// (a sequence's targets that have stayed within tolerance for its hold), which the loop
    /// nails before it steps again. After the end it only records.
    pub fn observe(
        &mut self,
        t: f64,
        features: &[Vec3],
        last_command: &[f32],
        centre_line: impl FnOnce() -> Vec<Vec3>,
    ) -> Vec<Feature> {
        let steps = self.trace.len();
        let mut nailed = Vec::new();
        if !self.goal_left() {
            // A finished sequence or a failure: nothing is left to pursue.
            let (target, error) = self
                .trace
                .last()
                .map_or((0, f64::NAN), |r| (r.target, r.error));
            self.trace.push(TraceRow { t, target, error });
            return nailed;
        }
        let (mut target, mut error) = self.measure(t, features);
        let ended = self.end.is_some();
        if let Some(hold) = self.hold {
            // Nail each target that has been held, then judge the next from the same moment.
            while !ended && error < self.tolerance {
                let since = *self.within_since.get_or_insert(t);
                if t - since < hold - 1e-9 {
                    break;
                }
                let feature = self.targets[self.active].0;
                self.nails.push(NailRecord {
                    target: self.active,
                    feature,
                    point: features[feature.index()],
                    time: t,
                    error,
                });
                nailed.push(feature);
                self.within_since = None;
                self.active += 1;
                if self.active == self.targets.len() {
                    self.first_within = Some(t);
                    self.end = Some((TaskEnd::Succeeded, t));
                    self.objective = None;
                    self.trace.push(TraceRow { t, target, error });
                    return nailed;
                }
                (target, error) = self.measure(t, features);
            }
            if error >= self.tolerance {
                self.within_since = None;
            }
        }
        let within = error < self.tolerance;
        if within && self.hold.is_none() && self.first_within.is_none() {
            self.first_within = Some(t);
        }
        self.trace.push(TraceRow { t, target, error });
        self.objective = Some(self.objective_at(self.active, t));
        if ended {
            return nailed;
        }
        let due = t >= self.due_from - 1e-9;
        let reached = if self.hold.is_some() {
            false
        } else if self.pegs.is_empty() {
            within && due
        } else if due {
            let line = centre_line();
            self.route = self.pegs.iter().filter_map(|p| p.check(&line)).collect();
            self.route.len() == self.pegs.len() && self.route.iter().all(|p| p.routed)
        } else {
            false
        };
        if reached {
            self.end = Some((TaskEnd::Succeeded, t));
        } else if steps >= self.max_steps {
            self.end = Some((TaskEnd::TimeUp, t));
        } else if let Some(rules) = self.give_up
            && !matches!(self.kind, TaskKind::Path { .. })
        {
            let start = self.trace[0].error;
            let idle = steps > 0 && !within && last_command.iter().all(|u| *u == 0.0);
            let idle_for = if idle {
                t - *self.idle_since.get_or_insert(t)
            } else {
                self.idle_since = None;
                0.0
            };
            if error > start + rules.lost_by_m {
                self.end = Some((TaskEnd::Lost, t));
            } else if idle_for >= rules.stalled_s - 1e-9 {
                self.end = Some((TaskEnd::Stalled, t));
            }
        }
        nailed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::NonNegative;

    fn f(n: usize) -> Feature {
        Feature::new(n).unwrap()
    }

    /// Two features, feature 2 at `x` on the x axis.
    fn at(x: f32) -> Vec<Vec3> {
        vec![Vec3::ZERO, Vec3::new(x, 0.0, 0.0)]
    }

    #[test]
    fn a_fixed_target_is_done_when_first_within_tolerance() {
        let kind = TaskKind::FixedTarget {
            feature: f(2),
            position: [0.1, 0.0, 0.0],
        };
        let mut task = TaskRuntime::new(kind, 0.01, 5).unwrap();
        for (k, x) in [0.0, 0.05, 0.089, 0.095].into_iter().enumerate() {
            assert!(
                task.observe(0.1 * k as f64, &at(x), &[0.0; 3], Vec::new)
                    .is_empty()
            );
        }
        assert_eq!(task.end(), Some(&TaskEnd::Succeeded));
        assert_eq!(task.ended_at(), Some(0.30000000000000004));
        let errors: Vec<f64> = task.trace().iter().map(|r| r.error).collect();
        assert!(
            (errors[2] - 0.011).abs() < 1e-6 && errors[3] < 0.01,
            "{errors:?}"
        );
    }

    #[test]
    fn time_is_up_after_the_duration_and_the_verdict_then_stays() {
        let kind = TaskKind::FixedTarget {
            feature: f(2),
            position: [0.1, 0.0, 0.0],
        };
        let mut task = TaskRuntime::new(kind, 0.01, 2).unwrap();
        for k in 0..3 {
            task.observe(k as f64, &at(0.0), &[0.0; 3], Vec::new);
        }
        assert_eq!(task.end(), Some(&TaskEnd::TimeUp));
        task.observe(3.0, &at(0.1), &[0.0; 3], Vec::new);
        assert_eq!(task.end(), Some(&TaskEnd::TimeUp));
        assert_eq!(task.trace().len(), 4);
    }

    #[test]
    fn a_path_is_done_only_at_its_end() {
        let kind = TaskKind::Path {
            feature: f(2),
            waypoints: vec![(0.0, [0.0, 0.0, 0.0]), (1.0, [0.1, 0.0, 0.0])],
        };
        let mut task = TaskRuntime::new(kind, 0.01, 100).unwrap();
        task.observe(0.5, &at(0.05), &[0.0; 3], Vec::new);
        assert!(task.end().is_none(), "on the path but before its end");
        let Some(Objective::Point(goal)) = task.objective() else {
            panic!()
        };
        assert!((goal.velocity.x - 0.1).abs() < 1e-6);
        task.observe(1.0, &at(0.1), &[0.0; 3], Vec::new);
        assert_eq!(task.end(), Some(&TaskEnd::Succeeded));
    }

    #[test]
    fn a_sequence_nails_each_held_target_and_is_done_at_the_last() {
        let kind = TaskKind::Sequence {
            targets: vec![(f(2), [0.1, 0.0, 0.0]), (f(1), [0.0, 0.0, 0.0])],
            hold_seconds: NonNegative::lit(0.15),
        };
        let mut task = TaskRuntime::new(kind, 0.01, 100).unwrap();
        assert!(task.observe(0.0, &at(0.1), &[0.0; 3], Vec::new).is_empty());
        assert!(task.observe(0.1, &at(0.1), &[0.0; 3], Vec::new).is_empty());
        // Held 0.15 s by 0.2: feature 2 is nailed, and feature 1, already at its point, is judged at
        // the same moment; its hold starts there.
        assert_eq!(task.observe(0.2, &at(0.1), &[0.0; 3], Vec::new), [f(2)]);
        assert_eq!(task.active_target(), 1);
        assert!(task.end().is_none());
        assert!(task.observe(0.3, &at(0.1), &[0.0; 3], Vec::new).is_empty());
        assert_eq!(task.observe(0.4, &at(0.1), &[0.0; 3], Vec::new), [f(1)]);
        assert_eq!(task.end(), Some(&TaskEnd::Succeeded));
        assert!(!task.goal_left() && task.objective().is_none());
        assert_eq!(task.nails().len(), 2);
    }

    #[test]
    fn a_route_counts_and_the_points_only_guide() {
        let scene = Scene::from_ron_str(
            "route.ron",
            "(obstacles: [Cylinder(center: (0.0, 0.1), base: 0.0, radius: 0.01, height: 0.1, friction: 0.5)],
              task: Some((name: \"r\", kind: FixedTarget(feature: 2, position: (0.1, 0.0, 0.0)),
                          model: \"m.ron\", duration: 10.0,
                          route: [(obstacle: 0, side: Left)])))",
        )
        .unwrap();
        let mut task = TaskRuntime::of_scene(&scene).unwrap();
        assert!(task.has_route());
        // At its point, but the line from (-0.1, 0, 0) to (0.1, 0, 0) leaves the peg, at
        // y = 0.1, on the left 9 cm off: not routed.
        let straight = || vec![Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0)];
        task.observe(0.0, &at(0.1), &[0.0; 3], straight);
        assert!(task.end().is_none(), "{:?}", task.last_route());
        // A line bent up to pass just below the peg, still on its left, touches it.
        let around = || {
            vec![
                Vec3::new(-0.1, 0.0, 0.0),
                Vec3::new(0.0, 0.1 - 0.016, 0.0),
                Vec3::new(0.1, 0.0, 0.0),
            ]
        };
        task.observe(0.1, &at(0.05), &[0.0; 3], around);
        assert_eq!(
            task.end(),
            Some(&TaskEnd::Succeeded),
            "{:?}",
            task.last_route()
        );
    }

    #[test]
    fn give_up_rules_end_a_lost_or_stalled_run() {
        let kind = TaskKind::FixedTarget {
            feature: f(2),
            position: [0.1, 0.0, 0.0],
        };
        let rules = GiveUp {
            lost_by_m: 0.05,
            stalled_s: 0.25,
        };
        let mut lost = TaskRuntime::new(kind.clone(), 0.01, 100)
            .unwrap()
            .with_give_up(rules);
        lost.observe(0.0, &at(0.0), &[0.1; 3], Vec::new);
        lost.observe(0.1, &at(-0.06), &[0.1; 3], Vec::new);
        assert_eq!(lost.end(), Some(&TaskEnd::Lost));
        let mut stalled = TaskRuntime::new(kind, 0.01, 100)
            .unwrap()
            .with_give_up(rules);
        for k in 0..5 {
            stalled.observe(0.1 * k as f64, &at(0.0), &[0.0; 3], Vec::new);
        }
        assert_eq!(stalled.end(), Some(&TaskEnd::Stalled));
    }

    #[test]
    fn empty_and_repeated_targets_are_refused() {
        let empty = TaskKind::Shape { targets: vec![] };
        assert!(matches!(
            TaskRuntime::new(empty, 0.01, 1),
            Err(TaskError::Empty("target"))
        ));
        let twice = TaskKind::Shape {
            targets: vec![(f(1), [0.0; 3]), (f(1), [0.1; 3])],
        };
        let e = TaskRuntime::new(twice, 0.01, 1).unwrap_err();
        assert!(e.to_string().starts_with("task.kind:"), "{e}");
    }
}
