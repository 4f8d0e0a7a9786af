//! Checks between fields, run on every scene whether it was read from a file or built in code.

use super::{DloSpec, InitialShape, Motion, Scene, SceneError, TaskKind};
use super::{dot, norm, normalize};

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
        self.check()
            .map_err(|(field, message)| SceneError::Invalid {
                file: "<in memory>".into(),
                line: 0,
                column: 0,
                field,
                message,
            })
    }

    /// The checks of [`Scene::validate`]; returns the dotted field path and the reason.
    pub(super) fn check(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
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

impl DloSpec {
    /// Checks the rod on its own, as [`Scene::validate`] does for a scene's `dlo`;
    /// `held_at_both_ends` says whether a gripper holds the far end.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the `dlo.*` field.
    pub fn validate(&self, held_at_both_ends: bool) -> Result<(), SceneError> {
        self.check(held_at_both_ends)
            .map_err(|(field, message)| SceneError::Invalid {
                file: "<in memory>".into(),
                line: 0,
                column: 0,
                field,
                message,
            })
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
        if norm(d.direction) < 1e-6 {
            return bad("dlo.direction", "must be a non-zero vector".into());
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
