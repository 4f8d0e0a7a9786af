//! The experiments a Python user wants (the library's `experiments` layer): a task scene's run
//! and the unknown-rope benchmark, with their summaries as dicts and logs as arrays.

use crate::arrays::to_array;
use crate::control::PyController;
use crate::errors::{model_error, sim_error, value_error};
use crate::json::to_python;
use crate::learn::PyModel;
use crate::scene::PyScene;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rapier_dlo::control::AdaptiveController;
use rapier_dlo::experiments::benchmark::{
    BenchmarkSpec, DeployedModel, ModelJob, Shard, merge, run_benchmark as run, runs_csv,
    summarise, train_models, write_tables,
};
use rapier_dlo::experiments::model_cache::{ModelCacheError, ensure_model};
use rapier_dlo::experiments::tasks::{TaskError, TaskRun, adaptive_params, run_task as run_one};
use rapier_dlo::sim::RunOptions;
use std::path::PathBuf;

fn task_error(e: TaskError) -> PyErr {
    match e {
        TaskError::Sim(s) => sim_error(s),
        e => value_error(e),
    }
}

fn cache_error(e: ModelCacheError) -> PyErr {
    match e {
        ModelCacheError::Model(m) => model_error(m),
        e => value_error(e),
    }
}

fn log_arrays<'py>(py: Python<'py>, run: &TaskRun) -> PyResult<Bound<'py, PyDict>> {
    let log = PyDict::new(py);
    let rows = run.log.len();
    let n = run.log.first().map_or(0, |r| r.command.len());
    let m = run.log.first().map_or(0, |r| r.features.len() / 3);
    let flat = |f: &dyn Fn(&rapier_dlo::experiments::tasks::LogRow) -> Vec<f32>| -> Vec<f32> {
        run.log.iter().flat_map(f).collect()
    };
    log.set_item("t", run.log.iter().map(|r| r.t).collect::<Vec<f64>>())?;
    log.set_item(
        "target",
        run.log.iter().map(|r| r.target).collect::<Vec<usize>>(),
    )?;
    log.set_item(
        "desired",
        to_array(py, flat(&|r| r.desired.to_array().to_vec()), &[rows, 3])?,
    )?;
    log.set_item(
        "dy",
        to_array(py, flat(&|r| r.dy.to_array().to_vec()), &[rows, 3])?,
    )?;
    log.set_item(
        "command",
        to_array(py, flat(&|r| r.command.clone()), &[rows, n])?,
    )?;
    log.set_item(
        "features",
        to_array(py, flat(&|r| r.features.clone()), &[rows, m, 3])?,
    )?;
    log.set_item(
        "model_error",
        run.log.iter().map(|r| r.model_error).collect::<Vec<f64>>(),
    )?;
    Ok(log)
}

/// Runs `scene`'s task once and returns `{"summary": dict, "log": dict of arrays}` (log: `t`,
/// `target`, `desired` (T, 3), `dy` (T, 3), `command` (T, n), `features` (T, m, 3),
/// `model_error`). The controller is `controller` when given; otherwise the adaptive controller
/// on `model`, or on the task's cached offline model (collected and trained on first use, as
/// the task examples do), with the online update `online_update`.
#[pyfunction]
#[pyo3(signature = (scene, model = None, controller = None, online_update = true))]
pub fn run_task<'py>(
    py: Python<'py>,
    scene: &PyScene,
    model: Option<&PyModel>,
    controller: Option<&Bound<'py, PyController>>,
    online_update: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = &scene.inner;
    if scene.task.is_none() {
        return Err(value_error("scene: it has no `task` section"));
    }
    let run = match controller {
        Some(c) => {
            let mut c = c.borrow_mut();
            // A controller made in Python is stepped with the GIL held: it is not `Send`.
            run_one(
                scene,
                c.controller_mut(),
                online_update,
                &RunOptions::default(),
            )
            .map_err(task_error)?
        }
        None => {
            let model = match model {
                Some(m) => m.inner.clone(),
                None => py
                    .detach(|| ensure_model(scene, &RunOptions::default()))
                    .map_err(cache_error)?,
            };
            let params = adaptive_params(scene, online_update).map_err(task_error)?;
            let mut adaptive = AdaptiveController::new(model, params);
            py.detach(|| run_one(scene, &mut adaptive, online_update, &RunOptions::default()))
                .map_err(task_error)?
        }
    };
    let out = PyDict::new(py);
    out.set_item("summary", to_python(py, &run.summary)?)?;
    out.set_item("log", log_arrays(py, &run)?)?;
    Ok(out)
}

/// The benchmark on `scene` as the keyword arguments of `run_benchmark` choose it.
#[allow(clippy::too_many_arguments)]
fn benchmark_spec(
    scene: &PyScene,
    quick: bool,
    controllers: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    targets: Option<usize>,
    seed: Option<u64>,
    seeds: Option<usize>,
) -> PyResult<BenchmarkSpec> {
    let base = scene.inner.clone();
    let mut spec = if quick {
        BenchmarkSpec::quick(base)
    } else {
        BenchmarkSpec::full(base)
    };
    // The commit this package was built from, as the `dlo` binary records it, so shards of
    // either merge.
    spec.revision = env!("RAPIER_DLO_REVISION").into();
    let mut spec = spec
        .select(
            &controllers.unwrap_or_default(),
            &variants.unwrap_or_default(),
        )
        .map_err(value_error)?;
    if let Some(t) = targets {
        if t == 0 {
            return Err(value_error("targets: must be at least 1"));
        }
        spec.targets = t;
    }
    if let Some(seed) = seed {
        spec.seed = seed;
    }
    if let Some(k) = seeds {
        if k == 0 {
            return Err(value_error("seeds: must be at least 1"));
        }
        spec.seeds = k;
    }
    Ok(spec)
}

/// Runs the unknown-rope benchmark on `scene` (its nominal rope, workspaces and training
/// settings): `quick` (3 variants x 8 targets x every controller, one path) or the full one,
/// optionally only the named `controllers` and `variants`, with offline `models` given as
/// `{minutes: Model}` (draw 0's; missing ones are collected and trained), and `seeds` model
/// draws per data budget (default: 2 quick, 5 full). Returns the summary dict (`controllers`,
/// `variants`, `cells` with success rates, median times and their 95% intervals per cell,
/// `comparisons` of each adaptive controller against its offline model run for run), the runs
/// as a list of dicts, and `info` (the code revision, shard and settings). The GIL is
/// released while it runs.
#[pyfunction]
#[pyo3(signature = (scene, quick = true, controllers = None, variants = None, targets = None, models = None, seed = None, seeds = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_benchmark<'py>(
    py: Python<'py>,
    scene: &PyScene,
    quick: bool,
    controllers: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    targets: Option<usize>,
    models: Option<Vec<(f64, PyModel)>>,
    seed: Option<u64>,
    seeds: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut spec = benchmark_spec(scene, quick, controllers, variants, targets, seed, seeds)?;
    if let Some(models) = models {
        spec.models = models
            .into_iter()
            .map(|(minutes, model)| DeployedModel {
                draw: 0,
                minutes,
                model: model.inner,
            })
            .collect();
    }
    let runs = py
        .detach(|| run(&spec, Shard::ALL, &RunOptions::default()))
        .map_err(value_error)?;
    let out = PyDict::new(py);
    out.set_item("summary", to_python(py, &summarise(&runs.records))?)?;
    out.set_item("runs", to_python(py, &runs.records)?)?;
    out.set_item("info", to_python(py, &runs.info)?)?;
    Ok(out)
}

/// The benchmark's model jobs as `run_benchmark`'s keyword arguments choose it: a list of
/// `(draw, minutes)`, each an independent collection and training (`benchmark_train`), for a
/// cluster to spread.
#[pyfunction]
#[pyo3(signature = (scene, quick = true, controllers = None, variants = None, targets = None, seed = None, seeds = None))]
#[allow(clippy::too_many_arguments)]
pub fn benchmark_model_jobs(
    scene: &PyScene,
    quick: bool,
    controllers: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    targets: Option<usize>,
    seed: Option<u64>,
    seeds: Option<usize>,
) -> PyResult<Vec<(usize, f64)>> {
    let spec = benchmark_spec(scene, quick, controllers, variants, targets, seed, seeds)?;
    Ok(spec
        .model_jobs()
        .into_iter()
        .map(|j| (j.draw, j.minutes))
        .collect())
}

/// Collects and trains the models of one job `(draw, minutes)` of `benchmark_model_jobs`;
/// returns them as JSON texts (to pass to `benchmark_shard`). The GIL is released while it
/// runs.
#[pyfunction]
#[pyo3(signature = (scene, draw, minutes, quick = true, controllers = None, variants = None, targets = None, seed = None, seeds = None))]
#[allow(clippy::too_many_arguments)]
pub fn benchmark_train(
    py: Python<'_>,
    scene: &PyScene,
    draw: usize,
    minutes: f64,
    quick: bool,
    controllers: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    targets: Option<usize>,
    seed: Option<u64>,
    seeds: Option<usize>,
) -> PyResult<Vec<String>> {
    let spec = benchmark_spec(scene, quick, controllers, variants, targets, seed, seeds)?;
    let job = ModelJob { draw, minutes };
    if !spec.model_jobs().contains(&job) {
        return Err(value_error(format!(
            "draw, minutes: ({draw}, {minutes}) is not one of the benchmark's model jobs"
        )));
    }
    let models = py
        .detach(|| train_models(&spec, job, &RunOptions::default()))
        .map_err(value_error)?;
    Ok(models
        .iter()
        .map(|m| serde_json::to_string(m).expect("a model serialises"))
        .collect())
}

/// Runs slice `index` of `count` of the benchmark with the models of `benchmark_train` (JSON
/// texts; missing ones are trained here); returns the slice's `runs.csv` text, which records
/// the code revision, the shard and the settings. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scene, index, count, models = None, quick = true, controllers = None, variants = None, targets = None, seed = None, seeds = None))]
#[allow(clippy::too_many_arguments)]
pub fn benchmark_shard(
    py: Python<'_>,
    scene: &PyScene,
    index: usize,
    count: usize,
    models: Option<Vec<String>>,
    quick: bool,
    controllers: Option<Vec<String>>,
    variants: Option<Vec<String>>,
    targets: Option<usize>,
    seed: Option<u64>,
    seeds: Option<usize>,
) -> PyResult<String> {
    let mut spec = benchmark_spec(scene, quick, controllers, variants, targets, seed, seeds)?;
    let shard = Shard::parse(&format!("{index}/{count}")).map_err(value_error)?;
    spec.models = models
        .unwrap_or_default()
        .iter()
        .enumerate()
        .map(|(k, text)| {
            serde_json::from_str::<DeployedModel>(text)
                .map_err(|e| value_error(format!("models[{k}]: {e}")))
        })
        .collect::<PyResult<_>>()?;
    let runs = py
        .detach(|| run(&spec, shard, &RunOptions::default()))
        .map_err(value_error)?;
    Ok(runs_csv(&runs))
}

/// Merges the shard directories `dirs` (each holding a `runs.csv`) into the benchmark's
/// tables in `out`, `runs.csv` and `summary.json`, as `benchmark merge` does; returns the files
/// written. The heat maps are the command line's: `dlo benchmark merge OUT --out FIGURES`
/// draws them from `out`. Shards of other
/// revisions or settings, or a missing or repeated shard, raise `ValueError` naming it.
#[pyfunction]
pub fn benchmark_merge(py: Python<'_>, dirs: Vec<PathBuf>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
    py.detach(|| {
        let runs = merge(&dirs)?;
        write_tables(&out, &runs, &summarise(&runs.records))
    })
    .map_err(value_error)
}
