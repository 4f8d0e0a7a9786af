//! Task models: loaded from the scene's `task.model` file, or made (collected, trained) and
//! cached there on first use.

use super::RunOptions;
use super::collect::{CollectError, collect};
use crate::learn::rbfn::{ModelError, Rbfn};
use crate::learn::train::{TrainError, train};
use crate::scene::Scene;
use std::path::Path;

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

/// Loads the task's model, or, when its file is missing, collects `task.model_minutes` of data
/// with the `collect` settings of the scene (or of `task.model_from`, a model trained on
/// another rope), trains with its `training` settings and caches the model there (logged at
/// `info` level). Either way the model's dimensions are checked against
/// the scene.
///
/// # Errors
/// [`ModelCacheError`] saying which step failed, naming the file or dimension.
pub fn ensure_model(scene: &Scene, options: &RunOptions<'_>) -> Result<Rbfn, ModelCacheError> {
    let task = scene.task.as_ref().ok_or(ModelCacheError::NoTask)?;
    let path = Path::new(&task.model);
    let model = if path.exists() {
        Rbfn::load(path)?
    } else {
        log::info!(
            "{} is missing: collecting {} min of data and training it (cached for next time)",
            path.display(),
            task.model_minutes.get()
        );
        let source = match &task.model_from {
            Some(file) => Scene::load(file).map_err(|e| ModelCacheError::ModelFrom(Box::new(e)))?,
            None => scene.clone(),
        };
        let data = collect(&source, task.model_minutes.get() as f64, options)?;
        let (model, _) = train(&[&data], &source.training, options.progress)?;
        model.save(path)?;
        model
    };
    model.check_dimensions(
        scene.features.count.get(),
        3,
        3,
        &format!("the scene of task `{}`", task.name),
    )?;
    Ok(model)
}
