//! The unknown-DLO benchmark: the paper's controller and the Jacobian estimators labs already
//! use, on ropes the offline model has not seen.
//!
//! An offline model is trained on the nominal rope of a base scene (task 1's), then deployed
//! unchanged on [`Variant`]s: other stiffness, length, mass or damping, a midpoint nailed
//! mid-run, models from too little data, and a camera's noisy, late features. Every goal comes
//! from open-loop motion of the rope it is used on ([`targets`]), so each is reachable. Each
//! run is a fixed target at the paper's task-1 gains from the settled shape (or a path, at
//! task 2's gain), for every [`ControllerKind`].
//!
//! One model is one sample: every data budget gets [`BenchmarkSpec::seeds`] models from
//! independent collection and training seeds ([`DrawSeeds`]), every controller with a model
//! runs on each, and the summaries give intervals over models and targets ([`summarise`]).
//!
//! Runs are independent, run in parallel with rayon and are bit-identical for a seed whatever
//! the thread count (wall times aside). [`Shard`] runs one slice of the run list; [`merge`]
//! combines slices, so a large sweep can run as a job array on any batch scheduler. Every
//! output records the code revision and the settings ([`RunInfo`]), and slices of different
//! ones are refused.

mod output;
mod provenance;
mod runs;
pub mod targets;
mod variants;

pub use output::{Cell, Comparison, Summary, merge, read_runs, runs_csv, summarise, write_tables};
pub use provenance::{DrawSeeds, ModelFingerprint, RunInfo, Settings};
pub use runs::{BenchmarkController, RIGIDITY_PER_M, RunLimits, RunPlan, run_one, run_one_traced};
pub use variants::{Camera, ControllerKind, Variant};

use crate::collect::{CollectError, collect};
use crate::common::Feature;
use crate::common::fs::WriteError;
use crate::common::progress::{Progress, Stage};
use crate::common::rng::derive_seed;
use crate::control::ControlError;
use crate::learn::rbfn::{ModelError, Rbfn};
use crate::learn::train::{TrainError, train};
use crate::scene::{InputRepresentation, PriorKind, RopeChangeError, Scene, TaskKind};
use crate::sim::RunOptions;
use crate::sim::SimError;
use glam::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

/// An error of the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchmarkError {
    /// A controller name that does not exist.
    #[error("unknown controller `{name}`; known: {}", known.join(", "))]
    UnknownController {
        /// The name given.
        name: String,
        /// The names that exist.
        known: Vec<String>,
    },
    /// A variant name that does not exist.
    #[error("unknown variant `{name}`; known: {}", known.join(", "))]
    UnknownVariant {
        /// The name given.
        name: String,
        /// The names that exist.
        known: Vec<String>,
    },
    /// A shard that is not `K/N` with `1 <= K <= N`.
    #[error("shard `{0}` must be K/N with 1 <= K <= N (e.g. 2/8)")]
    Shard(String),
    /// A variant's rope is invalid.
    #[error("variant rope: {0}")]
    Rope(#[from] RopeChangeError),
    /// Too few reachable targets came out of the open-loop motion.
    #[error("variant `{variant}`: only {found} of {wanted} targets far enough from the start")]
    Targets {
        /// The variant.
        variant: String,
        /// Targets found.
        found: usize,
        /// Targets wanted.
        wanted: usize,
    },
    /// The simulation failed outside a run (building a world, making targets).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A controller refused a step.
    #[error("run {run}: {source}")]
    Control {
        /// The run's index.
        run: usize,
        /// What the controller said.
        source: ControlError,
    },
    /// A run's goal does not make a task (no target, a feature twice).
    #[error("run {run}: {source}")]
    Task {
        /// The run's index.
        run: usize,
        /// What the task runtime said.
        source: crate::task::TaskError,
    },
    /// The model does not fit the rope.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Collecting training data failed.
    #[error(transparent)]
    Collect(#[from] CollectError),
    /// Training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// An output file could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// A runs file to merge is unreadable or malformed.
    #[error("{file}:{line}: {message}")]
    Runs {
        /// The file.
        file: PathBuf,
        /// 1-based line (0: the file as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A controller that needs the offline model was run without one.
    #[error("controller `{0}` needs an offline model")]
    NoModel(&'static str),
    /// No model draws.
    #[error("seeds: the benchmark needs at least one model draw")]
    Seeds,
    /// A given model of a draw the benchmark does not make.
    #[error("models: a model of draw {draw}, but the benchmark makes draws 0 to {} (seeds {seeds})", seeds - 1)]
    ModelDraw {
        /// The model's draw.
        draw: usize,
        /// The benchmark's draws.
        seeds: usize,
    },
}

/// One slice `K/N` of the run list: runs `K-1, K-1+N, K-1+2N, ...`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based index of the slice.
    pub index: usize,
    /// Number of slices.
    pub count: usize,
}

impl Shard {
    /// The whole run list.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N`.
    ///
    /// # Errors
    /// [`BenchmarkError::Shard`] unless `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Shard, BenchmarkError> {
        let bad = || BenchmarkError::Shard(text.into());
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    fn contains(&self, run: usize) -> bool {
        run % self.count == self.index - 1
    }
}

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkSpec {
    /// The base scene: the nominal rope, its workspaces, collection and training settings.
    pub scene: Scene,
    /// The variants, in output order.
    pub variants: Vec<Variant>,
    /// The controllers, in output order.
    pub controllers: Vec<ControllerKind>,
    /// Fixed targets per variant.
    pub targets: usize,
    /// Draw this many candidate targets per variant and keep the `targets` nearest to the
    /// feature's start (`None`: keep the first `targets` drawn).
    pub nearest_of: Option<usize>,
    /// Paths per variant, on the variants named in `path_variants`.
    pub paths: usize,
    /// The variants that also get paths.
    pub path_variants: Vec<String>,
    /// Seconds a fixed-target run may take.
    pub time_limit_s: f64,
    /// Distance within which a target counts as reached, m.
    pub tolerance_m: f64,
    /// Seed of the targets and the camera noise.
    pub seed: u64,
    /// Control periods between two finite-difference Jacobians of the oracle (1: every
    /// period). The rope's shape moves little in 0.2 s and the oracle is most of the
    /// benchmark's cost (four forked simulations per refresh).
    pub oracle_refresh: usize,
    /// Offline models to deploy, by draw and the minutes of data they stand for; a variant
    /// whose draw and minutes have no model of a kind here gets one collected and trained on
    /// the nominal rope ([`train_models`]).
    pub models: Vec<DeployedModel>,
    /// Model draws per data budget (K): independent collection and training seeds, each
    /// deployed by every controller with a model (and, under camera noise, every controller,
    /// each draw with its own noise).
    pub seeds: usize,
    /// The code revision every output records ([`RunInfo::revision`]); [`merge`] refuses runs
    /// of another. [`DEFAULT_REVISION`] unless the program knows better: the `dlo` binary and
    /// the Python package set the git commit they were built from.
    pub revision: String,
}

/// The revision a [`BenchmarkSpec`] records unless told otherwise: this crate's version.
pub const DEFAULT_REVISION: &str = concat!("rapier-dlo ", env!("CARGO_PKG_VERSION"));

impl BenchmarkSpec {
    /// The full benchmark on `scene`: every variant and controller, 30 targets per variant,
    /// 5 paths on the nominal rope and the two lengths' ropes, 5 model draws.
    ///
    /// A rope held by other grippers than the paper's one translating gripper gets desired
    /// shapes instead of targets and paths; every controller, the classic estimators
    /// included, then works on the stacked `3 m x n` Jacobian of all features.
    pub fn full(scene: Scene) -> BenchmarkSpec {
        BenchmarkSpec {
            scene,
            variants: Variant::all(),
            controllers: ControllerKind::ALL
                .into_iter()
                .filter(|c| c.by_default())
                .collect(),
            targets: 30,
            nearest_of: None,
            paths: 5,
            path_variants: vec![
                "nominal".into(),
                "length 0.6 m".into(),
                "stiffness x0.25".into(),
            ],
            time_limit_s: 30.0,
            tolerance_m: 0.005,
            seed: 2024,
            oracle_refresh: 2,
            models: Vec::new(),
            seeds: 5,
            revision: DEFAULT_REVISION.into(),
        }
    }

    /// The quick benchmark: 3 variants (nominal, length 0.6 m, stiffness x4) x 8 targets x all
    /// controllers, one path on the nominal rope, 2 model draws. A smoke test: its targets are
    /// the 8 nearest the start among the full benchmark's 30, so its runs are short; the full
    /// run measures.
    pub fn quick(scene: Scene) -> BenchmarkSpec {
        let keep = ["nominal", "length 0.6 m", "stiffness x4"];
        BenchmarkSpec {
            variants: Variant::all()
                .into_iter()
                .filter(|v| keep.contains(&v.name))
                .collect(),
            targets: 8,
            nearest_of: Some(30),
            paths: 1,
            path_variants: vec!["nominal".into()],
            seeds: 2,
            ..BenchmarkSpec::full(scene)
        }
    }

    /// Keeps only the named controllers and variants (all when a list is empty).
    ///
    /// # Errors
    /// [`BenchmarkError::UnknownController`] or [`BenchmarkError::UnknownVariant`].
    pub fn select(
        mut self,
        controllers: &[String],
        variants: &[String],
    ) -> Result<BenchmarkSpec, BenchmarkError> {
        if !controllers.is_empty() {
            self.controllers = controllers
                .iter()
                .map(|c| ControllerKind::named(c))
                .collect::<Result<_, _>>()?;
        }
        if !variants.is_empty() {
            self.variants = variants
                .iter()
                .map(|v| Variant::named(v))
                .collect::<Result<_, _>>()?;
        }
        Ok(self)
    }
}

/// A goal of one run: a fixed point, a path of `(time s, position)` waypoints, or a desired
/// shape of every feature. A run judges it as the task [`Goalpost::task_kind`] states.
#[derive(Clone, Debug, PartialEq)]
pub enum Goalpost {
    /// A fixed target.
    Point(Vec3),
    /// A path to follow from the feature's settled position.
    Path(Vec<(f32, Vec3)>),
    /// Every feature at its position (ropes held by other grippers than the paper's).
    Shape(Vec<Vec3>),
}

impl Goalpost {
    /// The task of this goal for `feature` (a shape's targets are every feature in order), as
    /// a scene would state it: what the benchmark's task runtime judges.
    pub fn task_kind(&self, feature: Feature) -> TaskKind {
        match self {
            Goalpost::Point(p) => TaskKind::FixedTarget {
                feature,
                position: p.to_array(),
            },
            Goalpost::Path(w) => TaskKind::Path {
                feature,
                waypoints: w.iter().map(|(t, p)| (*t, p.to_array())).collect(),
            },
            Goalpost::Shape(s) => TaskKind::Shape {
                targets: s
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (Feature::from_index(k), p.to_array()))
                    .collect(),
            },
        }
    }

    /// The position gain: the paper's task 1 for points and shapes, task 2 for paths.
    pub fn kp(&self) -> f64 {
        match self {
            Goalpost::Point(_) | Goalpost::Shape(_) => 0.2,
            Goalpost::Path(_) => 0.5,
        }
    }

    fn task(&self) -> &'static str {
        match self {
            Goalpost::Point(_) => "fixed_target",
            Goalpost::Path(_) => "path",
            Goalpost::Shape(_) => "shape",
        }
    }

    fn id(&self) -> String {
        let p = match self {
            Goalpost::Point(p) => *p,
            Goalpost::Path(w) => w.last().map_or(Vec3::ZERO, |w| w.1),
            Goalpost::Shape(s) => s.last().copied().unwrap_or(Vec3::ZERO),
        };
        format!("({:.4} {:.4} {:.4})", p.x, p.y, p.z)
    }
}

/// What one run measured: one row of `runs.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Position in the run list.
    pub index: usize,
    /// The model draw ([`DrawSeeds`]): whose models the controller used, and which camera
    /// noise it saw.
    pub draw: usize,
    /// The controller's name.
    pub controller: String,
    /// The variant's name.
    pub variant: String,
    /// `fixed_target` or `path`.
    pub task: String,
    /// The target (or the path's end) as text.
    pub target: String,
    /// Reached within tolerance before the time limit (paths: ended within tolerance), with
    /// no blow-up.
    pub success: bool,
    /// First time within tolerance (fixed targets only).
    pub time_to_goal_s: Option<f64>,
    /// Distance from the goal at the end.
    pub final_error_m: f64,
    /// RMS distance from the path over the run (paths only).
    pub rms_tracking_error_m: Option<f64>,
    /// RMS of the model error `||e_w||` the controller reported, m/s (controllers that have a
    /// model of the Jacobian).
    pub rms_model_error: Option<f64>,
    /// Mean wall time of one controller call, microseconds (not deterministic).
    pub step_us: f64,
    /// Control steps run.
    pub steps: usize,
    /// Simulated seconds.
    pub sim_seconds: f64,
    /// The physics failure that ended the run, if any: a non-finite state or a broken
    /// invariant (see [`crate::sim::InvariantMonitor`]).
    pub blow_up: Option<String>,
    /// The run was stopped as lost: the target got over 10 cm further from its goal than it
    /// started, or the controller commanded nothing for 2 s away from the goal.
    pub lost: bool,
    /// Seconds a gripper spent stalled (at its force or torque limit, or with its grasp
    /// slipping), the longest of the grippers'.
    pub stalled_s: f64,
    /// A gripper was stalled in the run's last control period: a failed run that ends so was
    /// the controller leaning on a taut rope.
    pub ended_stalled: bool,
}

/// A benchmark's runs and where they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Runs {
    /// The revision, shard and settings.
    pub info: RunInfo,
    /// The runs, in run-list order.
    pub records: Vec<RunRecord>,
}

/// One planned run.
struct Planned {
    index: usize,
    draw: usize,
    variant: usize,
    goal: Goalpost,
    controller: ControllerKind,
    /// Seeds the run's camera noise: fixed by the variant, goal and controller, so a run is
    /// the same whatever else was selected.
    seed: u64,
}

/// An offline model the benchmark deploys: the draw whose seeds trained it, the minutes of
/// data it stands for, and the network (its input and prior say which controllers use it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeployedModel {
    /// The model draw ([`DrawSeeds`]).
    pub draw: usize,
    /// Minutes of data.
    pub minutes: f64,
    /// The network.
    pub model: Rbfn,
}

/// Models the benchmark needs for one draw and data budget: one collection, one training per
/// kind of model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelJob {
    /// The model draw.
    pub draw: usize,
    /// Minutes of data.
    pub minutes: f64,
}

/// Models by draw, minutes of data, input and prior.
type ModelKey = (usize, u64, u8, u8);

fn model_key(
    draw: usize,
    minutes: f64,
    (input, prior): (InputRepresentation, PriorKind),
) -> ModelKey {
    (draw, minutes.to_bits(), input as u8, prior as u8)
}

impl BenchmarkSpec {
    /// The kinds of model (input and prior) the selected controllers use, world positions
    /// first.
    pub fn model_kinds(&self) -> Vec<(InputRepresentation, PriorKind)> {
        let mut kinds: Vec<(InputRepresentation, PriorKind)> = Vec::new();
        for c in self.controllers.iter().filter(|c| c.uses_model()) {
            if !kinds.contains(&c.model()) {
                kinds.push(c.model());
            }
        }
        kinds.sort_by_key(|(i, p)| {
            (
                *i != InputRepresentation::WorldPositions,
                *p != PriorKind::None,
            )
        });
        kinds
    }

    /// The draws and data budgets whose models are not given in [`BenchmarkSpec::models`],
    /// in the order they are trained: each is independent of the others, so a cluster can
    /// train them in parallel ([`train_models`]) and give them back.
    pub fn model_jobs(&self) -> Vec<ModelJob> {
        let kinds = self.model_kinds();
        let mut jobs: Vec<ModelJob> = Vec::new();
        for draw in 0..self.seeds {
            for v in &self.variants {
                let job = ModelJob {
                    draw,
                    minutes: v.model_minutes,
                };
                let missing = kinds.iter().any(|k| !self.gives(draw, v.model_minutes, *k));
                if missing && !jobs.contains(&job) {
                    jobs.push(job);
                }
            }
        }
        jobs
    }

    /// Whether [`BenchmarkSpec::models`] holds a model of `kind` for `draw` and `minutes`.
    fn gives(&self, draw: usize, minutes: f64, kind: (InputRepresentation, PriorKind)) -> bool {
        self.models
            .iter()
            .any(|m| model_key(m.draw, m.minutes, m.kind()) == model_key(draw, minutes, kind))
    }
}

impl DeployedModel {
    /// Its input representation and prior.
    fn kind(&self) -> (InputRepresentation, PriorKind) {
        (self.model.input, self.model.prior.kind())
    }
}

/// Collects `job.minutes` of data on the nominal rope with the draw's seeds and trains on it
/// every kind of model the selected controllers use that [`BenchmarkSpec::models`] does not
/// give for this draw and budget.
///
/// # Errors
/// [`BenchmarkError::Collect`] or [`BenchmarkError::Train`].
pub fn train_models(
    spec: &BenchmarkSpec,
    job: ModelJob,
    options: &RunOptions<'_>,
) -> Result<Vec<DeployedModel>, BenchmarkError> {
    let scene = DrawSeeds::of(&spec.scene, job.draw).apply(&spec.scene);
    let missing: Vec<(InputRepresentation, PriorKind)> = spec
        .model_kinds()
        .into_iter()
        .filter(|k| !spec.gives(job.draw, job.minutes, *k))
        .collect();
    if missing.is_empty() {
        return Ok(Vec::new());
    }
    let data = collect(&scene, job.minutes, options)?;
    missing
        .into_iter()
        .map(|(input, prior)| {
            let training = crate::scene::TrainSpec {
                input,
                prior,
                ..scene.training.clone()
            };
            let (model, _) = train(&[&data], &training, options.progress)?;
            Ok(DeployedModel {
                draw: job.draw,
                minutes: job.minutes,
                model,
            })
        })
        .collect()
}

/// Runs the benchmark's slice `shard` on the current rayon pool; returns its records in
/// run-list order, with the revision and settings they came from.
///
/// # Errors
/// [`BenchmarkError`] naming the step that failed: training a model, making a variant's
/// targets, or a run whose controller refused a step. Blow-ups inside runs are recorded.
pub fn run_benchmark(
    spec: &BenchmarkSpec,
    shard: Shard,
    options: &RunOptions<'_>,
) -> Result<Runs, BenchmarkError> {
    if spec.seeds == 0 {
        return Err(BenchmarkError::Seeds);
    }
    let kinds = spec.model_kinds();
    // Every variant is measured against the model of the nominal rope: given models must be it.
    let nominal = crate::scene::Provenance::of(&spec.scene);
    for m in &spec.models {
        m.model
            .check_provenance(&nominal, "the benchmark's nominal rope")?;
        if m.draw >= spec.seeds {
            return Err(BenchmarkError::ModelDraw {
                draw: m.draw,
                seeds: spec.seeds,
            });
        }
    }
    let mut models: BTreeMap<ModelKey, Rbfn> = BTreeMap::new();
    let trained = spec
        .model_jobs()
        .into_iter()
        .map(|job| train_models(spec, job, options))
        .collect::<Result<Vec<_>, _>>()?;
    // Given models first: of two with the same key, the first given is the one deployed.
    for m in spec.models.iter().chain(trained.iter().flatten()) {
        models
            .entry(model_key(m.draw, m.minutes, m.kind()))
            .or_insert_with(|| m.model.clone());
    }
    let scenes: Vec<Scene> = spec
        .variants
        .iter()
        .map(|v| v.scene(&spec.scene))
        .collect::<Result<_, _>>()?;
    for (v, scene) in spec.variants.iter().zip(&scenes) {
        for model in (0..spec.seeds)
            .flat_map(|d| kinds.iter().map(move |k| model_key(d, v.model_minutes, *k)))
            .filter_map(|k| models.get(&k))
        {
            model.check_layout(
                &crate::learn::Layout::new(scene.features.count.get(), scene.gripper_kinds()),
                &format!("variant `{}`", v.name),
            )?;
        }
    }
    let reachable: Vec<targets::Reachable> = spec
        .variants
        .par_iter()
        .zip(&scenes)
        .map(|(v, scene)| {
            let paths = if spec.path_variants.iter().any(|p| p == v.name) {
                spec.paths
            } else {
                0
            };
            // Variants on the same rope share targets: the seed depends on the rope only.
            let rope_seed = derive_seed(spec.seed, rope_key(v));
            let drawn = spec.nearest_of.unwrap_or(spec.targets).max(spec.targets);
            let mut r = targets::reachable(scene, v, drawn, paths, rope_seed)?;
            if spec.nearest_of.is_some() {
                r.keep_nearest(spec.targets);
            }
            Ok::<_, BenchmarkError>(r)
        })
        .collect::<Result<_, _>>()?;
    let mut plan = Vec::new();
    for (vi, r) in reachable.iter().enumerate() {
        let goals = r
            .points
            .iter()
            .map(|p| Goalpost::Point(*p))
            .chain(r.paths.iter().map(|p| Goalpost::Path(p.clone())))
            .chain(r.shapes.iter().map(|s| Goalpost::Shape(s.clone())));
        let variant = &spec.variants[vi];
        for (gi, goal) in goals.enumerate() {
            for &controller in &spec.controllers {
                // A controller that ignores the model does exactly on a "model" variant what
                // it does on the same rope with the nominal model: run it there only.
                if !controller.uses_model() && variant.differs_only_in_model() {
                    continue;
                }
                // Without a model, draws differ only in the camera's noise.
                let draws = if controller.uses_model() || variant.camera.is_some() {
                    spec.seeds
                } else {
                    1
                };
                let seed = [
                    name_key(variant.name),
                    gi as u64,
                    name_key(controller.name()),
                ]
                .iter()
                .fold(spec.seed, |acc, k| derive_seed(acc, *k));
                for draw in 0..draws {
                    plan.push(Planned {
                        index: plan.len(),
                        draw,
                        variant: vi,
                        goal: goal.clone(),
                        controller,
                        seed: provenance::draw_seed(seed, draw),
                    });
                }
            }
        }
    }
    let mine: Vec<&Planned> = plan.iter().filter(|p| shard.contains(p.index)).collect();
    let limits = RunLimits {
        time_limit_s: spec.time_limit_s,
        tolerance_m: spec.tolerance_m,
        oracle_refresh: spec.oracle_refresh,
    };
    let done = AtomicU64::new(0);
    let records = mine
        .par_iter()
        .map(|p| {
            let v = &spec.variants[p.variant];
            let model = models.get(&model_key(p.draw, v.model_minutes, p.controller.model()));
            let plan = RunPlan {
                index: p.index,
                kind: p.controller,
                goal: &p.goal,
                seed: p.seed,
            };
            let record = run_one(plan, &limits, v, &scenes[p.variant], model)
                .map(|r| RunRecord { draw: p.draw, ..r });
            options.progress.report(Progress {
                stage: Stage::Runs,
                done: done.fetch_add(1, Ordering::Relaxed) + 1,
                total: mine.len() as u64,
                seconds_per_unit: 0.0,
                loss: None,
            });
            record
        })
        .collect::<Result<_, _>>()?;
    let deployed: Vec<(usize, f64, &Rbfn)> = models
        .iter()
        .map(|((draw, minutes, _, _), model)| (*draw, f64::from_bits(*minutes), model))
        .collect();
    Ok(Runs {
        info: RunInfo::of(spec, shard, &deployed),
        records,
    })
}

/// A stable number for a name (FNV-1a).
fn name_key(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A key for a variant's rope and what happens to it, so variants that differ only in the
/// model or the camera get the same targets.
fn rope_key(v: &Variant) -> u64 {
    let r = v.rope;
    let bits = [
        r.stiffness.to_bits() as u64,
        r.length.map_or(0, |l| l.to_bits() as u64),
        r.mass.to_bits() as u64,
        r.damping.to_bits() as u64,
        v.nail_midpoint_at_s.map_or(0, f64::to_bits),
        v.feature.number() as u64,
    ];
    bits.iter().fold(0u64, |acc, b| derive_seed(acc, *b))
}
