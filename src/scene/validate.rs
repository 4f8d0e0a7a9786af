//! Checks between fields, run on every scene whether it was read from a file or built in code.

use super::{DloSpec, InitialShape, Motion, Scene, SceneError, TaskKind};
use super::{dot, norm, normalize};

/// The error of a check failed by a scene or rod built in code (no file, no position).
fn in_memory((field, message): (String, String)) -> SceneError {
    SceneError::Invalid {
        file: "<in memory>".into(),
        line: 0,
        column: 0,
        field,
        message,
    }
}

impl Scene {
    /// Checks everything that relates several fields (a radius that fits in a link, a control
    /// period that is a whole number of physics steps, task features that exist, ...). Files
    /// are checked on load; a scene built or changed in code is checked by every entry point
    /// that runs it, and can be checked here first.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the dotted field path, e.g. `dlo.radius`; for a scene
    /// built in code the file is `<in memory>` and the position 0:0.
    ///
    /// ```
    /// use rapier_dlo::scene::{Positive, Scene};
    /// let mut scene = Scene::default();
    /// scene.dlo.radius = Positive::new(0.05).unwrap(); // 0.1 m thick, in 25 mm links
    /// let err = scene.validate().unwrap_err();
    /// assert_eq!(err.field(), Some("dlo.radius"));
    /// ```
    pub fn validate(&self) -> Result<(), SceneError> {
        self.check().map_err(in_memory)
    }

    /// The checks of [`Scene::validate`]; returns the dotted field path and the reason.
    pub(super) fn check(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        self.check_finite()?;
        self.check_bounds()?;
        self.dlo.check(self.gripper.is_some())?;
        if let Err(e) =
            crate::common::steps_per_control(self.physics.dt.get(), self.control_rate_hz.get())
        {
            return bad("control_rate_hz", e.to_string());
        }
        if let Some(g) = &self.gripper
            && let Some(ws) = &g.workspace
            && (0..3).any(|i| ws.min[i] > ws.max[i])
        {
            return bad(
                "gripper.workspace",
                "min must be below max on every axis".into(),
            );
        }
        if self.features.smoothing.get() > 1.0 {
            return bad("features.smoothing", "must be in (0, 1]".into());
        }
        if self.features.count.get() < 2 && self.features.include_ends {
            return bad(
                "features.count",
                "with include_ends at least 2 features are needed (one per end)".into(),
            );
        }
        if let Some(task) = &self.task {
            let m = self.features.count.get();
            let features: Vec<crate::common::Feature> = match &task.kind {
                TaskKind::FixedTarget { feature, .. } | TaskKind::Path { feature, .. } => {
                    vec![*feature]
                }
                TaskKind::Sequence { targets, .. } => targets.iter().map(|t| t.0).collect(),
            };
            if features.is_empty() {
                return bad("task.kind", "a Sequence needs at least one target".into());
            }
            if let Some(f) = features.iter().find(|f| f.number() > m) {
                return bad(
                    "task.kind",
                    format!("{f} does not exist: features are numbered 1..={m}"),
                );
            }
            if let TaskKind::Path { waypoints, .. } = &task.kind
                && (waypoints.is_empty() || waypoints.windows(2).any(|w| w[1].0 <= w[0].0))
            {
                return bad("task.kind", "path waypoint times must be increasing".into());
            }
            if self.gripper.is_none() {
                return bad("task", "a task needs the controlled gripper".into());
            }
        }
        let ws = &self.collect.workspace;
        if (0..3).any(|i| ws.min[i] > ws.max[i]) {
            return bad(
                "collect.workspace",
                "min must not exceed max on any axis".into(),
            );
        }
        if let Some(Motion::Waypoints(w)) = &self.motion {
            if w.is_empty() {
                return bad("motion", "Waypoints needs at least one waypoint".into());
            }
            if w[0].0 < 0.0 || w.windows(2).any(|p| p[1].0 <= p[0].0) {
                return bad(
                    "motion",
                    "waypoint times must be >= 0 and increasing".into(),
                );
            }
        }
        Ok(())
    }
}

/// The largest scene the library accepts: beyond these a run would exhaust memory or never
/// end, so they are refused before anything is built.
pub mod bounds {
    /// Links of the rod.
    pub const MAX_LINKS: usize = 1_000;
    /// Feature points.
    pub const MAX_FEATURES: usize = 1_000;
    /// Physics steps per control period.
    pub const MAX_STEPS_PER_CONTROL: f32 = 10_000.0;
    /// Seconds of settling, of a scripted run, of a task.
    pub const MAX_SECONDS: f32 = 86_400.0;
}

impl Scene {
    /// Every number that has no checked type must at least be finite (NaN would otherwise be
    /// ignored by comparisons and the run would end "ok").
    fn check_finite(&self) -> Result<(), (String, String)> {
        let vectors = |v: &[f32]| v.iter().all(|x| x.is_finite());
        let mut named: Vec<(String, Vec<f32>)> = vec![
            ("physics.gravity".into(), self.physics.gravity.to_vec()),
            ("dlo.fixed_end".into(), self.dlo.fixed_end.to_vec()),
            ("dlo.direction".into(), self.dlo.direction.to_vec()),
            (
                "collect.workspace".into(),
                [self.collect.workspace.min, self.collect.workspace.max].concat(),
            ),
        ];
        if let InitialShape::Arc { bulge, .. } = self.dlo.shape {
            named.push(("dlo.shape".into(), bulge.to_vec()));
        }
        if let Some(ws) = self.gripper.as_ref().and_then(|g| g.workspace) {
            named.push(("gripper.workspace".into(), [ws.min, ws.max].concat()));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let values = match o {
                super::Obstacle::Table { center, top, .. } => vec![center[0], center[1], *top],
                super::Obstacle::Cylinder { center, base, .. } => {
                    vec![center[0], center[1], *base]
                }
                super::Obstacle::Ball { center, .. } | super::Obstacle::Cuboid { center, .. } => {
                    center.to_vec()
                }
                super::Obstacle::Capsule { a, b, .. } => [*a, *b].concat(),
            };
            named.push((format!("obstacles[{i}]"), values));
        }
        match &self.motion {
            Some(Motion::Waypoints(w)) => named.push((
                "motion".into(),
                w.iter().flat_map(|(t, p)| [*t, p[0], p[1], p[2]]).collect(),
            )),
            Some(Motion::Velocities(v)) => named.push((
                "motion".into(),
                v.iter().flat_map(|(_, u)| u.to_vec()).collect(),
            )),
            None => {}
        }
        if let Some(task) = &self.task {
            let values: Vec<f32> = match &task.kind {
                TaskKind::FixedTarget { position, .. } => position.to_vec(),
                TaskKind::Path { waypoints, .. } => waypoints
                    .iter()
                    .flat_map(|(t, p)| [*t, p[0], p[1], p[2]])
                    .collect(),
                TaskKind::Sequence { targets, .. } => {
                    targets.iter().flat_map(|(_, p)| p.to_vec()).collect()
                }
            };
            named.push(("task.kind".into(), values));
            named.push(("task.snapshots".into(), task.snapshots.clone()));
        }
        match named.into_iter().find(|(_, v)| !vectors(v)) {
            Some((field, _)) => Err((field, "every value must be a finite number".into())),
            None => Ok(()),
        }
    }

    /// The sizes of [`bounds`].
    fn check_bounds(&self) -> Result<(), (String, String)> {
        let too_big = |f: &str, what: &str, got: f64, max: f64| {
            Err((
                f.to_string(),
                format!("{what} {got} exceeds the limit of {max}"),
            ))
        };
        if self.dlo.links.get() > bounds::MAX_LINKS {
            let got = self.dlo.links.get() as f64;
            return too_big("dlo.links", "links", got, bounds::MAX_LINKS as f64);
        }
        if self.features.count.get() > bounds::MAX_FEATURES {
            let got = self.features.count.get() as f64;
            return too_big(
                "features.count",
                "features",
                got,
                bounds::MAX_FEATURES as f64,
            );
        }
        let per_control = 1.0 / (self.control_rate_hz.get() * self.physics.dt.get());
        if per_control > bounds::MAX_STEPS_PER_CONTROL {
            let max = bounds::MAX_STEPS_PER_CONTROL as f64;
            return too_big(
                "physics.dt",
                "physics steps per control period",
                per_control as f64,
                max,
            );
        }
        let seconds = [
            ("settle_seconds", self.settle_seconds.get()),
            ("duration", self.duration.get()),
            (
                "task.duration",
                self.task.as_ref().map_or(0.0, |t| t.duration.get()),
            ),
        ];
        for (field, s) in seconds {
            if s > bounds::MAX_SECONDS {
                return too_big(field, "seconds", s as f64, bounds::MAX_SECONDS as f64);
            }
        }
        Ok(())
    }
}

impl DloSpec {
    /// Checks the rod on its own, as [`Scene::validate`] does for a scene's `dlo`;
    /// `held_at_both_ends` says whether a gripper holds the far end.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the `dlo.*` field.
    pub fn validate(&self, held_at_both_ends: bool) -> Result<(), SceneError> {
        self.check(held_at_both_ends).map_err(in_memory)
    }

    fn check(&self, held_at_both_ends: bool) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        let d = self;
        let link_length = d.length.get() / d.links.get() as f32;
        if d.radius.get() * 2.0 >= link_length {
            return bad(
                "dlo.radius",
                format!(
                    "radius {} m does not fit in a link of {:.4} m ({} links over {} m): \
                     the diameter must be shorter than a link",
                    d.radius.get(),
                    link_length,
                    d.links.get(),
                    d.length.get()
                ),
            );
        }
        if !norm(d.direction).is_finite() || norm(d.direction) < 1e-6 {
            return bad(
                "dlo.direction",
                "must be a non-zero vector of finite length".into(),
            );
        }
        match d.shape {
            InitialShape::Straight if held_at_both_ends => {
                return bad(
                    "dlo.shape",
                    "a straight DLO held by both grippers starts taut and singular; \
                     use Arc(..) or remove the gripper"
                        .into(),
                );
            }
            InitialShape::Arc { bend_deg, bulge } => {
                if bend_deg.get() > 360.0 {
                    return bad(
                        "dlo.shape",
                        format!("bend_deg must be <= 360, got {}", bend_deg.get()),
                    );
                }
                let dir = normalize(d.direction);
                let along = dot(bulge, dir);
                let side = [
                    bulge[0] - along * dir[0],
                    bulge[1] - along * dir[1],
                    bulge[2] - along * dir[2],
                ];
                if norm(side) < 1e-6 {
                    return bad(
                        "dlo.shape",
                        "`bulge` must not be parallel to dlo.direction".into(),
                    );
                }
            }
            _ => {}
        }
        Ok(())
    }
}
