//! Scene files: the RON description of one experiment.
//!
//! A scene owns *what* is simulated (physics settings, the DLO, the grippers, obstacles,
//! features, an open-loop script, data collection, training and a task) but nothing about
//! *how*: building Rapier objects is the job of [`crate::sim`], learning of [`crate::learn`].
//! This layer only parses and validates; it imports nothing of the crate but [`crate::common`].
//!
//! Every error names the file, the line and column and, where it can, the field. Checks that
//! a single value can make (a positive length, a non-zero count) happen while parsing, so RON
//! itself reports the position; checks that relate several fields (a radius that does not fit in
//! a link) run after parsing ([`Scene::validate`]) and locate the field in the source text.
//!
//! ```
//! use rapier_dlo::scene::Scene;
//! let scene = Scene::from_ron_str("inline.ron", "(dlo: (links: 12, length: 0.4))").unwrap();
//! assert_eq!(scene.dlo.links.get(), 12);
//! assert_eq!(scene.features.count.get(), 10); // defaults fill the rest
//! ```

pub mod curve;
mod dlo;
mod error;
mod features;
mod gripper;
mod invariants;
mod learning;
pub mod mesh;
mod motion;
mod obstacle;
mod physics;
mod provenance;
mod rope_change;
mod task;
mod validate;
mod values;

pub use dlo::{
    DloSpec, EndDrive, FarEnd, InitialShape, Mass, NearEnd, OtherRod, Stiffness, Stretch,
};
pub use error::SceneError;
pub use features::FeatureSpec;
pub use gripper::{
    DEFAULT_MAX_FORCE, DEFAULT_MAX_TORQUE, GripperKind, GripperSpec, LockedAxes, TautGuardSpec,
};
pub use invariants::InvariantSpec;
pub use learning::{CollectSpec, InputRepresentation, PriorKind, TrainSpec};
pub use motion::Motion;
pub use obstacle::{Obstacle, Orientation};
pub use physics::{
    DEFAULT_MULTIBODY_LINKS, MultibodySolver, PhysicsSpec, SpringIntegration, multibody_pieces,
};
pub use provenance::Provenance;
pub use rope_change::{RopeChange, RopeChangeError};
pub use task::{ControllerSpec, RouteSpec, Side, TaskKind, TaskSpec};
pub use validate::bounds;
pub use values::{Aabb, Count, NonNegative, Positive, ValueError, Vec3};

pub(crate) use values::{dot, norm, normalize};

use error::{locate_field, parse_error_field};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which end of the DLO a gripper holds (or a load acts on).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
pub enum HeldEnd {
    /// The end at `dlo.fixed_end` (arc length 0).
    Near,
    /// The other end (arc length = the DLO's length).
    Far,
}

/// A constant force on a free end of the DLO, in the world frame: a weight hung from it, a
/// test load.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EndLoad {
    /// The end it acts on: `Near` (at `dlo.fixed_end`) or `Far`.
    pub at: HeldEnd,
    /// The force, N.
    pub force: Vec3,
}

/// A whole scene.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Solver settings.
    pub physics: PhysicsSpec,
    /// The DLO.
    pub dlo: DloSpec,
    /// The controlled gripper at the far end; `None` leaves that end free (e.g. a cantilever).
    pub gripper: Option<GripperSpec>,
    /// A controlled gripper holding the near end (at `dlo.fixed_end`, which then moves with
    /// it); `None` (the default) leaves that end as `dlo.near_end` says: clamped in place
    /// (the default) or free. Its command components come first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub near_gripper: Option<GripperSpec>,
    /// Obstacles: fixed, or moving on their scripts.
    pub obstacles: Vec<Obstacle>,
    /// Further rods beside the DLO (none by default), held only at their ends.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub other_rods: Vec<OtherRod>,
    /// Constant forces on the DLO's free ends (none by default), acting from the first step
    /// of settling on.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<EndLoad>,
    /// Feature points.
    pub features: FeatureSpec,
    /// Control (and feature sampling) rate in Hz; must divide the physics rate.
    pub control_rate_hz: Positive,
    /// Seconds the DLO settles under gravity, gripper still, before time 0.
    pub settle_seconds: NonNegative,
    /// Length of a scripted run in simulated seconds.
    pub duration: NonNegative,
    /// Open-loop gripper script, if any.
    pub motion: Option<Motion>,
    /// Random open-loop data collection (see [`crate::collect`]).
    pub collect: CollectSpec,
    /// Offline training of the RBFN (see [`crate::learn::rbfn`]).
    pub training: TrainSpec,
    /// A manipulation task for the adaptive controller (run by the experiment harness, or by an app through [`crate::plugin`]), if any.
    pub task: Option<TaskSpec>,
    /// Tolerances of the physical invariants checked at every control step.
    pub invariants: InvariantSpec,
}
impl Default for Scene {
    fn default() -> Self {
        Scene {
            physics: PhysicsSpec::default(),
            dlo: DloSpec::default(),
            gripper: Some(GripperSpec::default()),
            near_gripper: None,
            obstacles: Vec::new(),
            other_rods: Vec::new(),
            loads: Vec::new(),
            features: FeatureSpec::default(),
            control_rate_hz: Positive::lit(10.0),
            settle_seconds: NonNegative::lit(2.0),
            duration: NonNegative::lit(10.0),
            motion: None,
            collect: CollectSpec::default(),
            training: TrainSpec::default(),
            task: None,
            invariants: InvariantSpec::default(),
        }
    }
}

impl Scene {
    /// The controlled grippers in command order (the near end's first), with the end each
    /// holds.
    pub fn grippers(&self) -> Vec<(HeldEnd, &GripperSpec)> {
        self.near_gripper
            .iter()
            .map(|g| (HeldEnd::Near, g))
            .chain(self.gripper.iter().map(|g| (HeldEnd::Far, g)))
            .collect()
    }

    /// The kinds of the controlled grippers, in command order.
    pub fn gripper_kinds(&self) -> Vec<GripperKind> {
        self.grippers().iter().map(|(_, g)| g.kind).collect()
    }

    /// Control periods ([`Scene::control_period`]) in the task's duration, rounded to the
    /// nearest (halves away from zero): where a task run ends and an environment truncates
    /// its episode. `None` for a scene without a task.
    pub fn task_control_steps(&self) -> Option<usize> {
        let task = self.task.as_ref()?;
        let periods = task.duration.get() as f64 / self.control_period() as f64;
        Some(periods.round() as usize)
    }

    /// Whether the rope is held the paper's way: clamped at its near end, one translating
    /// gripper at the far one.
    pub fn holds_the_papers_way(&self) -> bool {
        self.near_gripper.is_none()
            && crate::common::gripper_kinds::is_papers(&self.gripper_kinds())
    }

    /// Reads and validates a scene file, and the mesh files its obstacles name. Relative paths
    /// in it (`task.model`, `task.model_from`, obstacle mesh files) are resolved against the
    /// file's directory.
    ///
    /// # Errors
    /// [`SceneError::Io`] when the file cannot be read, [`SceneError::Parse`] and
    /// [`SceneError::Invalid`] naming the line, column and field of what is wrong.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let mut scene = Scene::from_ron_str(path, &text)?;
        scene.resolve_paths(path.parent().unwrap_or(Path::new("")));
        scene
            .check_files()
            .map_err(|failure| invalid(path, &text, failure))?;
        Ok(scene)
    }

    /// Reads every file the scene refers to for its geometry (obstacle meshes) and checks it,
    /// as [`Scene::load`] does; returns the dotted field and the reason of the first refusal.
    fn check_files(&self) -> Result<(), (String, String)> {
        for (i, o) in self.obstacles.iter().enumerate() {
            if let Obstacle::Mesh { file, scale, .. } = o {
                mesh::load_mesh(Path::new(file), scale.get())
                    .map_err(|e| (format!("obstacles[{i}].file"), e.to_string()))?;
            }
        }
        Ok(())
    }

    /// Makes the relative paths of the scene (`task.model`, `task.model_from`, obstacle mesh
    /// files) relative to `dir` instead. [`Scene::load`] does this with the scene file's directory; scenes parsed
    /// from text keep their paths relative to the working directory.
    pub fn resolve_paths(&mut self, dir: &Path) {
        let resolve = |p: &mut String| {
            if Path::new(p.as_str()).is_relative() {
                *p = dir.join(p.as_str()).to_string_lossy().into_owned();
            }
        };
        for o in &mut self.obstacles {
            if let Obstacle::Mesh { file, .. } = o {
                resolve(file);
            }
        }
        if let Some(task) = &mut self.task {
            resolve(&mut task.model);
            if let Some(from) = &mut task.model_from {
                resolve(from);
            }
        }
    }

    /// Parses and validates scene text; `file` is only used in error messages.
    ///
    /// # Errors
    /// As [`Scene::load`], without the I/O.
    pub fn from_ron_str(file: impl AsRef<Path>, text: &str) -> Result<Scene, SceneError> {
        let file = file.as_ref();
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let scene: Scene = options.from_str(text).map_err(|e| {
            let (line, column) = (e.span.start.line, e.span.start.col);
            SceneError::Parse {
                file: file.to_path_buf(),
                line,
                column,
                field: parse_error_field(text, &e),
                message: e.code.to_string(),
            }
        })?;
        scene
            .check()
            .map_err(|failure| invalid(file, text, failure))?;
        Ok(scene)
    }

    /// Physics steps per control step (the scene is validated, so the ratio is whole).
    pub fn steps_per_control(&self) -> usize {
        crate::common::steps_per_control(self.physics.dt.get(), self.control_rate_hz.get())
            .unwrap_or(1)
    }

    /// The control period in seconds (a whole number of physics steps).
    pub fn control_period(&self) -> f32 {
        self.steps_per_control() as f32 * self.physics.dt.get()
    }
}

/// A failed check as the error of scene text: the field located in `text`, line and column 0
/// when the field was left out and took its default.
fn invalid(file: &Path, text: &str, (field, message): (String, String)) -> SceneError {
    let (line, column) = locate_field(text, &field).unwrap_or((0, 0));
    SceneError::Invalid {
        file: file.to_path_buf(),
        line,
        column,
        field,
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_nested_fields() {
        let text = "(\n  dlo: (\n    links: 3,\n    radius: 0.2,\n  ),\n)";
        assert_eq!(locate_field(text, "dlo.radius"), Some((4, 5)));
    }

    #[test]
    fn locates_list_items_and_falls_back_to_the_parent() {
        let text = "(obstacles: [\n  Ball(center: (0, 0, 0)),\n  Ball(radius: 1),\n])";
        assert_eq!(locate_field(text, "obstacles[1].radius"), Some((3, 8)));
        assert_eq!(locate_field(text, "obstacles[1].friction"), Some((3, 3)));
        assert_eq!(locate_field(text, "task.kind"), None);
    }

    #[test]
    fn names_field_of_parse_error() {
        let text = "(dlo: (links: 0))";
        let err = Scene::from_ron_str("x.ron", text).unwrap_err();
        assert_eq!(err.field(), Some("dlo.links"), "{err}");
    }
}
