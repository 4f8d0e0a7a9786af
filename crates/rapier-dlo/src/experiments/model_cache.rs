//! Task models: made (collected, trained) on first use and cached under a name keyed by the
//! provenance of the rope and features they are made for and by how they are made, or loaded
//! from a file the user names and checked against the rope they are deployed on.

use crate::collect::{CollectError, collect};
use crate::learn::Layout;
use crate::learn::rbfn::{ModelError, Rbfn};
use crate::learn::train::{TrainError, train};
use crate::scene::{Provenance, Scene, TaskSpec};
use crate::sim::RunOptions;
use std::path::{Path, PathBuf};

/// An error while loading or making a task's model.
#[derive(Debug, thiserror::Error)]
pub enum ModelCacheError {
    /// The scene has no task, hence no model.
    #[error("the scene has no `task` section")]
    NoTask,
    /// The model file is unusable or does not fit the scene.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Collecting data for a missing model failed.
    #[error(transparent)]
    Collect(#[from] CollectError),
    /// Training a missing model failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// The scene named by `task.model_from` could not be read.
    #[error("task.model_from: {0}")]
    ModelFrom(#[source] Box<crate::scene::SceneError>),
}

/// A task's model and where it came from.
#[derive(Clone, Debug)]
pub struct TaskModel {
    /// The network.
    pub model: Rbfn,
    /// The file it was loaded from or cached to.
    pub path: PathBuf,
    /// What differs between the model's training data and the rope it is meant for, when the
    /// caller allowed a mismatch (recorded in the task's `summary.json`).
    pub mismatch: Option<String>,
}

/// The task's model from the cache: the file `task.model` with the provenance key of the rope
/// it is made on (the scene's, or `task.model_from`'s) and the key of its [`recipe`] inserted
/// (see [`cache_path`]); when that file is missing,
/// collects `task.model_minutes` of data with that scene's `collect` settings, trains with its
/// `training` settings and caches the model there (logged at `info` level). Either way the
/// model's provenance and dimensions are checked.
///
/// # Errors
/// [`ModelCacheError`] saying which step failed, naming the file, dimension or what differs.
pub fn ensure_model(scene: &Scene, options: &RunOptions<'_>) -> Result<Rbfn, ModelCacheError> {
    let task = scene.task.as_ref().ok_or(ModelCacheError::NoTask)?;
    let source = model_source(task, scene)?;
    let expected = Provenance::of(&source);
    let path = cache_file_of(task, &source);
    let model = if path.exists() {
        Rbfn::load(&path)?
    } else {
        log::info!(
            "{} is missing: collecting {} min of data and training it (cached for next time)",
            path.display(),
            task.model_minutes.get()
        );
        let data = collect(&source, task.model_minutes.get() as f64, options)?;
        let (model, _) = train(&[&data], &source.training, options.progress)?;
        model.save(&path)?;
        model
    };
    let context = format!("the cache file {}", path.display());
    model.check_provenance(&expected, &context)?;
    check_fits(&model, scene, task)?;
    Ok(model)
}

/// The task's model from the file `path` (e.g. a model trained elsewhere), checked against the
/// rope it is meant for (the scene's, or `task.model_from`'s). A model of another rope or
/// feature layout is refused unless `allow_mismatch`; then it is used, the difference is
/// logged as a warning and returned in [`TaskModel::mismatch`] to be recorded.
///
/// # Errors
/// [`ModelCacheError::Model`] for an unreadable file, dimensions that do not fit, or a
/// provenance mismatch that was not allowed.
pub fn load_model(
    scene: &Scene,
    path: &Path,
    allow_mismatch: bool,
) -> Result<TaskModel, ModelCacheError> {
    let task = scene.task.as_ref().ok_or(ModelCacheError::NoTask)?;
    let source = model_source(task, scene)?;
    let model = Rbfn::load(path)?;
    let context = format!("the rope of task `{}`", task.name);
    let mismatch = match model.check_provenance(&Provenance::of(&source), &context) {
        Ok(()) => None,
        Err(e @ ModelError::Provenance { .. }) if allow_mismatch => {
            log::warn!("{}: {e} (allowed)", path.display());
            Some(e.to_string())
        }
        Err(e) => return Err(e.into()),
    };
    check_fits(&model, scene, task)?;
    Ok(TaskModel {
        model,
        path: path.to_path_buf(),
        mismatch,
    })
}

/// The cache file [`ensure_model`] reads or makes for the task of `scene`.
///
/// # Errors
/// [`ModelCacheError::NoTask`], [`ModelCacheError::ModelFrom`].
pub fn cache_file(scene: &Scene) -> Result<PathBuf, ModelCacheError> {
    let task = scene.task.as_ref().ok_or(ModelCacheError::NoTask)?;
    Ok(cache_file_of(task, &model_source(task, scene)?))
}

fn cache_file_of(task: &TaskSpec, source: &Scene) -> PathBuf {
    cache_path(
        Path::new(&task.model),
        &Provenance::of(source),
        &recipe(task, source),
    )
}

/// The scene whose rope the model is made on.
fn model_source(task: &TaskSpec, scene: &Scene) -> Result<Scene, ModelCacheError> {
    match &task.model_from {
        Some(file) => Scene::load(file).map_err(|e| ModelCacheError::ModelFrom(Box::new(e))),
        None => Ok(scene.clone()),
    }
}

fn check_fits(model: &Rbfn, scene: &Scene, task: &TaskSpec) -> Result<(), ModelCacheError> {
    model.check_layout(
        &Layout::new(scene.features.count.get(), scene.gripper_kinds()),
        &format!("the scene of task `{}`", task.name),
    )?;
    Ok(())
}

/// How a cached model is made, as text: the minutes of data and the `physics` (its solver
/// resolved for this build), `collect` and `training` settings of the scene it is made on. A
/// change to any of them makes a new cache file.
pub fn recipe(task: &TaskSpec, source: &Scene) -> String {
    let mut physics = source.physics.clone();
    physics.multibody_solver = physics.multibody_solver.resolve();
    format!(
        "{}/{}/{}/{}",
        task.model_minutes,
        ron::to_string(&physics).expect("physics settings serialise"),
        ron::to_string(&source.collect).expect("collection settings serialise"),
        ron::to_string(&source.training).expect("training settings serialise")
    )
}

/// `dir/name.ext` becomes `dir/name-KEY-RECIPE.ext`: KEY the provenance key of the rope and
/// features, RECIPE 8 hex digits of the FNV-1a hash of `recipe` (see [`recipe`]).
///
/// ```
/// use rapier_dlo::experiments::model_cache::cache_path;
/// use rapier_dlo::scene::{Provenance, Scene};
/// let provenance = Provenance::of(&Scene::default());
/// let path = cache_path("models/task1.ron".as_ref(), &provenance, "5 min");
/// let name = path.file_name().unwrap().to_str().unwrap();
/// assert!(name.starts_with(&format!("task1-{}-", provenance.key())) && name.ends_with(".ron"));
/// assert_ne!(path, cache_path("models/task1.ron".as_ref(), &provenance, "60 min"));
/// ```
pub fn cache_path(base: &Path, provenance: &Provenance, recipe: &str) -> PathBuf {
    let stem = base.file_stem().unwrap_or_default().to_string_lossy();
    let key = format!(
        "{}-{:08x}",
        provenance.key(),
        crate::common::hash::fnv1a(recipe.as_bytes()) >> 32
    );
    let name = match base.extension() {
        Some(ext) => format!("{stem}-{key}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{key}"),
    };
    base.with_file_name(name)
}
