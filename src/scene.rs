//! Scene files: the RON description of one experiment.
//!
//! A scene owns *what* is simulated (physics settings, the DLO, the grippers, obstacles,
//! features, an open-loop script) but nothing about *how*: building Rapier objects is the job of
//! [`crate::dlo`] and [`crate::world`]. This module may only parse and validate.
//!
//! Every error names the file, the line and column and, where it can, the field. Checks that
//! a single value can make (a positive length, a non-zero count) happen while parsing, so RON
//! itself reports the position; checks that relate several fields (a radius that does not fit in
//! a link) run after parsing and locate the field in the source text.
//!
//! ```
//! use rapier_dlo::scene::Scene;
//! let scene = Scene::from_ron_str("inline.ron", "(dlo: (links: 12, length: 0.4))").unwrap();
//! assert_eq!(scene.dlo.links.0, 12);
//! assert_eq!(scene.features.count.0, 10); // defaults fill the rest
//! ```

use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

/// A 3-vector as written in scene files: `(x, y, z)`.
pub type Vec3 = [f32; 3];

/// An error while reading or validating a scene file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read scene: {source}")]
    Io {
        /// The scene file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The text is not a valid scene: bad syntax, an unknown or missing field, a value out of
    /// range for its field.
    #[error("{file}:{line}:{column}: {}{message}", field_prefix(.field))]
    Parse {
        /// The scene file.
        file: PathBuf,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column of the offending text.
        column: usize,
        /// The field being read, when known.
        field: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// The fields parse but contradict each other (e.g. a radius too large for the link length).
    #[error("{file}:{line}:{column}: field `{field}`: {message}")]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// 1-based line of the field (0 when the field is absent and took its default).
        line: usize,
        /// 1-based column of the field.
        column: usize,
        /// Dotted path of the field, e.g. `dlo.radius`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

fn field_prefix(field: &Option<String>) -> String {
    field
        .as_ref()
        .map(|f| format!("field `{f}`: "))
        .unwrap_or_default()
}

impl SceneError {
    /// The dotted field path the error is about, if known.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::Parse { field, .. } => field.as_deref(),
            SceneError::Invalid { field, .. } => Some(field),
        }
    }
}

/// A strictly positive, finite number. Refused at parse time otherwise.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct Positive(pub f32);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f32::deserialize(d)?;
        if v.is_finite() && v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(serde::de::Error::custom(format!(
                "must be a positive finite number, got {v}"
            )))
        }
    }
}

/// A finite number that is zero or more.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct NonNegative(pub f32);

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f32::deserialize(d)?;
        if v.is_finite() && v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(serde::de::Error::custom(format!(
                "must be a finite number >= 0, got {v}"
            )))
        }
    }
}

/// A count of one or more.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(transparent)]
pub struct Count(pub usize);

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        if v >= 1 {
            Ok(Count(v as usize))
        } else {
            Err(serde::de::Error::custom(format!(
                "must be at least 1, got {v}"
            )))
        }
    }
}

/// Solver settings.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Physics time step in seconds.
    pub dt: Positive,
    /// Solver substeps per step (Rapier's `num_solver_iterations`). Each substep rebuilds the
    /// multibody mass matrix, the dominant cost, so prefer more joint iterations to more substeps.
    pub substeps: Count,
    /// Constraint iterations per substep (Rapier's `num_internal_pgs_iterations`). These hold
    /// the gripper weld and the nails tight and cost little next to a substep.
    pub joint_iterations: Count,
    /// Gravity in m/s^2.
    pub gravity: Vec3,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        PhysicsSpec {
            dt: Positive(1.0 / 60.0),
            substeps: Count(1),
            joint_iterations: Count(16),
            gravity: [0.0, 0.0, -9.81],
        }
    }
}

/// How heavy the DLO is.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
pub enum Mass {
    /// Mass per unit length in kg/m.
    LinearDensity(Positive),
    /// Mass of the whole DLO in kg.
    Total(Positive),
}

/// How stiff the DLO is against bending and twisting.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
pub enum Stiffness {
    /// Material moduli in Pa; the section is the DLO's circular cross-section
    /// (`I = pi r^4 / 4`, `J = pi r^4 / 2`).
    Moduli {
        /// Young's modulus E.
        young: Positive,
        /// Shear modulus G.
        shear: Positive,
    },
    /// Section rigidities directly, in N m^2.
    Rigidities {
        /// Bending rigidity EI.
        bending: Positive,
        /// Twisting rigidity GJ.
        twisting: Positive,
    },
}

/// The DLO's shape at the start, before it settles.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
pub enum InitialShape {
    /// Straight along the fixed end's direction. Only allowed without a second gripper:
    /// a straight rope held at both ends is taut and its Jacobian is singular.
    Straight,
    /// A planar circular arc whose chord runs along `direction` and which bulges towards
    /// `bulge` (e.g. `(0, 0, -1)` for a rope sagging between its ends). The tangent turns by
    /// `bend_deg` from end to end; the slack this leaves (the chord is shorter than the DLO)
    /// keeps the start away from the taut, singular configuration.
    Arc {
        /// Total turning angle of the tangent, in degrees (0 < bend <= 360).
        bend_deg: Positive,
        /// The side the arc bulges towards (any vector not parallel to `direction`).
        bulge: Vec3,
    },
}

/// The deformable linear object.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DloSpec {
    /// Number of capsule links.
    pub links: Count,
    /// Total length in m.
    pub length: Positive,
    /// Radius of the cross-section in m.
    pub radius: Positive,
    /// Mass.
    pub mass: Mass,
    /// Bending and twisting stiffness.
    pub stiffness: Stiffness,
    /// Kelvin-Voigt relaxation time in s: each joint's damping is this times its stiffness,
    /// so damping scales with the material, not with the discretisation.
    pub damping_time: NonNegative,
    /// Coulomb friction coefficient of the DLO's surface.
    pub friction: NonNegative,
    /// Where the fixed end is held.
    pub fixed_end: Vec3,
    /// Direction from the fixed end towards the far end: the chord of an `Arc`, the tangent of
    /// a `Straight` DLO (normalised on load).
    pub direction: Vec3,
    /// Initial shape.
    pub shape: InitialShape,
}

impl Default for DloSpec {
    fn default() -> Self {
        DloSpec {
            links: Count(20),
            length: Positive(0.5),
            radius: Positive(0.005),
            mass: Mass::Total(Positive(0.047)),
            stiffness: Stiffness::Rigidities {
                bending: Positive(0.01),
                twisting: Positive(0.008),
            },
            damping_time: NonNegative(0.02),
            friction: NonNegative(0.5),
            fixed_end: [0.0, 0.0, 0.3],
            direction: [1.0, 0.0, 0.0],
            shape: InitialShape::Arc {
                bend_deg: Positive(60.0),
                bulge: [0.0, 0.0, -1.0],
            },
        }
    }
}

/// Which axes of the gripper command are forced to zero.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields, default)]
pub struct LockedAxes {
    /// Lock x.
    pub x: bool,
    /// Lock y.
    pub y: bool,
    /// Lock z (e.g. a DLO lying on a table).
    pub z: bool,
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Aabb {
    /// Whether `p` is inside (boundary included).
    pub fn contains(&self, p: Vec3) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }
}

/// The kinematic gripper holding the free end; its linear velocity is the control input.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GripperSpec {
    /// Largest command speed in m/s; commands are scaled down to it.
    pub speed_limit: Option<Positive>,
    /// Workspace the gripper may not leave; commands are clipped at its walls.
    pub workspace: Option<Aabb>,
    /// Command axes forced to zero.
    pub locked_axes: LockedAxes,
}

impl Default for GripperSpec {
    fn default() -> Self {
        GripperSpec {
            speed_limit: Some(Positive(0.1)),
            workspace: None,
            locked_axes: LockedAxes::default(),
        }
    }
}

/// A static obstacle the DLO can touch.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum Obstacle {
    /// A table: a box whose top face is at `top` height, centred at `center` (x, y).
    Table {
        /// Centre of the top face in x, y.
        center: [f32; 2],
        /// Height of the top face.
        top: f32,
        /// Full size in x and y.
        size: [Positive; 2],
        /// Thickness below the top face.
        thickness: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A vertical cylinder standing on z = `base`.
    Cylinder {
        /// Axis position in x, y.
        center: [f32; 2],
        /// Height of the bottom face.
        base: f32,
        /// Radius.
        radius: Positive,
        /// Height.
        height: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A ball.
    Ball {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// An axis-aligned box given by its centre and half extents.
    Cuboid {
        /// Centre.
        center: Vec3,
        /// Half extents.
        half_extents: [Positive; 3],
        /// Friction coefficient.
        friction: NonNegative,
    },
    /// A capsule between two points.
    Capsule {
        /// First end of the segment.
        a: Vec3,
        /// Second end of the segment.
        b: Vec3,
        /// Radius.
        radius: Positive,
        /// Friction coefficient.
        friction: NonNegative,
    },
}

/// Feature points read along the DLO.
#[derive(Clone, Debug, Deserialize)]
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
            count: Count(10),
            include_ends: true,
            smoothing: Positive(1.0),
        }
    }
}

/// An open-loop gripper script.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum Motion {
    /// Gripper positions at given times (s, m), reached by straight segments. The first
    /// waypoint's time must be >= 0; before it the gripper stays where it is.
    Waypoints(Vec<(f32, Vec3)>),
    /// Constant velocities (m/s) held for given durations (s), one after another.
    Velocities(Vec<(Positive, Vec3)>),
}

/// A whole scene.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Solver settings.
    pub physics: PhysicsSpec,
    /// The DLO.
    pub dlo: DloSpec,
    /// The controlled gripper at the far end; `None` leaves that end free (e.g. a cantilever).
    pub gripper: Option<GripperSpec>,
    /// Static obstacles.
    pub obstacles: Vec<Obstacle>,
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
    /// Random open-loop data collection (see [`crate::dataset`]).
    pub collect: CollectSpec,
    /// Offline training of the RBFN (see [`crate::rbfn`]).
    pub training: TrainSpec,
    /// A manipulation task for the adaptive controller (see [`crate::tasks`]), if any.
    pub task: Option<TaskSpec>,
}

/// What the controlled feature(s) must do. Feature numbers are 1-based, as in the paper.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub enum TaskKind {
    /// Move `feature` to a fixed `position` (task 1).
    FixedTarget {
        /// The target feature, 1-based.
        feature: usize,
        /// The desired position.
        position: Vec3,
    },
    /// Make `feature` follow a time-parameterised path (task 2): before the first waypoint's
    /// time it is driven to the first waypoint; then along straight segments, with the
    /// desired velocity the segment's; after the last, it holds the end.
    Path {
        /// The target feature, 1-based.
        feature: usize,
        /// `(time s, position)` pairs, times increasing.
        waypoints: Vec<(f32, Vec3)>,
    },
    /// Move several features in turn to their points (task 3); each is nailed where it is once
    /// it has stayed within tolerance for `hold_seconds`, then the next starts.
    Sequence {
        /// `(feature, position)` pairs, in order.
        targets: Vec<(usize, Vec3)>,
        /// Seconds within tolerance before nailing.
        hold_seconds: NonNegative,
    },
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
    /// Normalise the update by the activations' energy (see
    /// [`crate::control::AdaptiveParams::normalised_update`]).
    pub normalised_update: bool,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec {
            kp: Positive(0.2),
            l_gain: Positive(20.0),
            lambda: Positive(10.0),
            truncation: NonNegative(0.01),
            max_feature_speed: Positive(0.3),
            normalised_update: true,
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
    /// The offline model (relative to the working directory). When the file is missing, it is
    /// made: `model_minutes` of data collected with this scene's `collect` settings, trained
    /// with its `training` settings, and cached there.
    pub model: String,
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
}

fn default_model_minutes() -> Positive {
    Positive(5.0)
}

fn default_tolerance() -> Positive {
    Positive(0.005)
}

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
}

impl Default for CollectSpec {
    fn default() -> Self {
        CollectSpec {
            minutes: Positive(5.0),
            period: Positive(2.0),
            // Within 91% of a 0.5 m rope's reach from a fixed end at (0, 0, 0.3): never taut.
            workspace: Aabb {
                min: [0.25, -0.12, 0.18],
                max: [0.42, 0.12, 0.40],
            },
            speed_limit: Positive(0.05),
            sample_rate_hz: Positive(10.0),
            seed: 0,
            episode_seconds: Positive(60.0),
        }
    }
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
}

impl Default for TrainSpec {
    fn default() -> Self {
        TrainSpec {
            neurons: Count(256),
            epochs: Count(100),
            batch: Count(512),
            learning_rate: Positive(0.01),
            beta: Positive(1.0),
            seed: 0,
            kmeans_samples: Count(36_000),
            kmeans_restarts: Count(2),
            kmeans_iterations: Count(100),
            // The authors widen by sqrt(2) x 10; on held-out data it generalises far better than
            // narrow neurons (5-min model, target error 7% at 14.1 against 30% at 2).
            width_scale: Positive(14.142136),
            threads: None,
        }
    }
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            physics: PhysicsSpec::default(),
            dlo: DloSpec::default(),
            gripper: Some(GripperSpec::default()),
            obstacles: Vec::new(),
            features: FeatureSpec::default(),
            control_rate_hz: Positive(10.0),
            settle_seconds: NonNegative(2.0),
            duration: NonNegative(10.0),
            motion: None,
            collect: CollectSpec::default(),
            training: TrainSpec::default(),
            task: None,
        }
    }
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Scene::from_ron_str(path, &text)
    }

    /// Parses and validates scene text; `file` is only used in error messages.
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
                field: field_at(text, line, column),
                message: e.code.to_string(),
            }
        })?;
        scene.validate().map_err(|(field, message)| {
            let (line, column) = locate_field(text, &field).unwrap_or((0, 0));
            SceneError::Invalid {
                file: file.to_path_buf(),
                line,
                column,
                field,
                message,
            }
        })?;
        Ok(scene)
    }

    /// Physics steps per control step.
    pub fn steps_per_control(&self) -> usize {
        (1.0 / (self.control_rate_hz.0 * self.physics.dt.0))
            .round()
            .max(1.0) as usize
    }

    /// The control period in seconds (a whole number of physics steps).
    pub fn control_period(&self) -> f32 {
        self.steps_per_control() as f32 * self.physics.dt.0
    }

    /// Checks between fields; returns the dotted field path and the reason.
    fn validate(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        let d = &self.dlo;
        let link_length = d.length.0 / d.links.0 as f32;
        if d.radius.0 * 2.0 >= link_length {
            return bad(
                "dlo.radius",
                format!(
                    "radius {} m does not fit in a link of {:.4} m ({} links over {} m): \
                     the diameter must be shorter than a link",
                    d.radius.0, link_length, d.links.0, d.length.0
                ),
            );
        }
        if norm(d.direction) < 1e-6 {
            return bad("dlo.direction", "must be a non-zero vector".into());
        }
        match d.shape {
            InitialShape::Straight if self.gripper.is_some() => {
                return bad(
                    "dlo.shape",
                    "a straight DLO held by both grippers starts taut and singular; \
                     use Arc(..) or remove the gripper"
                        .into(),
                );
            }
            InitialShape::Arc { bend_deg, bulge } => {
                if bend_deg.0 > 360.0 {
                    return bad(
                        "dlo.shape",
                        format!("bend_deg must be <= 360, got {}", bend_deg.0),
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
        let ratio = 1.0 / (self.control_rate_hz.0 * self.physics.dt.0);
        if ratio < 0.999 || (ratio - ratio.round()).abs() > 1e-3 {
            return bad(
                "control_rate_hz",
                format!(
                    "the control period must be a whole number of physics steps (dt = {} s), \
                     got {} steps",
                    self.physics.dt.0, ratio
                ),
            );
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
        if self.features.smoothing.0 > 1.0 {
            return bad("features.smoothing", "must be in (0, 1]".into());
        }
        if self.features.count.0 < 2 && self.features.include_ends {
            return bad(
                "features.count",
                "with include_ends at least 2 features are needed (one per end)".into(),
            );
        }
        if let Some(task) = &self.task {
            let m = self.features.count.0;
            let features: Vec<usize> = match &task.kind {
                TaskKind::FixedTarget { feature, .. } | TaskKind::Path { feature, .. } => {
                    vec![*feature]
                }
                TaskKind::Sequence { targets, .. } => targets.iter().map(|t| t.0).collect(),
            };
            if features.is_empty() {
                return bad("task.kind", "a Sequence needs at least one target".into());
            }
            if let Some(f) = features.iter().find(|f| **f == 0 || **f > m) {
                return bad(
                    "task.kind",
                    format!("feature {f} does not exist: features are numbered 1..={m}"),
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

pub(crate) fn norm(v: Vec3) -> f32 {
    dot(v, v).sqrt()
}

pub(crate) fn dot(a: Vec3, b: Vec3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn normalize(v: Vec3) -> Vec3 {
    let n = norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}

/// The identifier written before the nearest `:` at or before (line, column): the field whose
/// value RON was reading when it failed.
fn field_at(text: &str, line: usize, column: usize) -> Option<String> {
    let offset = offset_of(text, line, column)?;
    let before = &text[..offset.min(text.len())];
    let colon = before.rfind(':')?;
    let ident: String = before[..colon]
        .trim_end()
        .chars()
        .rev()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    (!ident.is_empty()).then_some(ident)
}

fn offset_of(text: &str, line: usize, column: usize) -> Option<usize> {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let col_bytes: usize = l
                .chars()
                .take(column.saturating_sub(1))
                .map(char::len_utf8)
                .sum();
            return Some(offset + col_bytes);
        }
        offset += l.len();
    }
    Some(text.len())
}

/// Finds `a: ... b:` for the dotted path `a.b` in the source; 1-based (line, column).
fn locate_field(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    for name in path.split('.') {
        from = find_ident_colon(text, name, from)?;
    }
    let line = text[..from].matches('\n').count() + 1;
    let column = from - text[..from].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Some((line, column))
}

fn find_ident_colon(text: &str, name: &str, from: usize) -> Option<usize> {
    let mut start = from;
    while let Some(i) = text[start..].find(name) {
        let at = start + i;
        let prev_ok = text[..at]
            .chars()
            .next_back()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let rest = text[at + name.len()..].trim_start();
        if prev_ok && rest.starts_with(':') {
            return Some(at);
        }
        start = at + name.len();
    }
    None
}

impl fmt::Display for Positive {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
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
    fn names_field_of_parse_error() {
        let text = "(dlo: (links: 0))";
        let err = Scene::from_ron_str("x.ron", text).unwrap_err();
        assert_eq!(err.field(), Some("links"), "{err}");
    }
}
