//! The native module `rapier_dlo._native` of the Python package `rapier_dlo`.
//!
//! It wraps the library crate: scenes, worlds, data sets, training, models, controllers, and
//! the entry points a Python user wants from its `experiments` layer and its renderer (task
//! runs, the benchmark, `rgb_array` frames). It holds the gymnasium environments' episodes
//! ([`episode::TaskEnv`]) so that one environment and a vector of them step the same Rust code.
//! The Python side (`rapier_dlo/*.py`) adds gymnasium's spaces, registration and wrappers.
//!
//! | module | owns |
//! |---|---|
//! | `errors` | the Python exceptions and how the crate's errors become them |
//! | `arrays`, `json` | checked numpy arrays in and out; dicts through JSON |
//! | `scene`, `world` | `Scene`, `World` (snapshot, restore, nails) |
//! | `learn` | `Dataset`, `collect`, `train`, `Model` |
//! | `control` | `Controller`: the adaptive controller and the benchmark's estimators |
//! | `randomize`, `episode`, `envs` | domain randomisation, the episode core, `TaskEnv`, `VecTaskEnv` |
//! | `runs` | `run_task`, `run_benchmark` |

mod arrays;
mod control;
mod envs;
mod episode;
mod errors;
mod json;
mod learn;
mod randomize;
mod runs;
mod scene;
mod world;

use pyo3::prelude::*;

/// The scenes this repository ships (`scenes/*.ron`), compiled in so an installed package has
/// them: name, RON text.
const BUILTIN_SCENES: [(&str, &str); 11] = [
    ("coil", include_str!("../../../scenes/coil.ron")),
    (
        "dual_arm_shape",
        include_str!("../../../scenes/dual_arm_shape.ron"),
    ),
    (
        "free_motion",
        include_str!("../../../scenes/free_motion.ron"),
    ),
    ("long_rope", include_str!("../../../scenes/long_rope.ron")),
    ("obstacles", include_str!("../../../scenes/obstacles.ron")),
    (
        "overhand_knot",
        include_str!("../../../scenes/overhand_knot.ron"),
    ),
    (
        "task1_fixed_target",
        include_str!("../../../scenes/task1_fixed_target.ron"),
    ),
    (
        "task1_unseen_rope",
        include_str!("../../../scenes/task1_unseen_rope.ron"),
    ),
    (
        "task2_cylinder_path",
        include_str!("../../../scenes/task2_cylinder_path.ron"),
    ),
    (
        "task3_u_shape",
        include_str!("../../../scenes/task3_u_shape.ron"),
    ),
    (
        "task_routing",
        include_str!("../../../scenes/task_routing.ron"),
    ),
];

/// The names of the built-in scenes.
#[pyfunction]
fn builtin_scene_names() -> Vec<&'static str> {
    BUILTIN_SCENES.iter().map(|(name, _)| *name).collect()
}

/// A built-in scene by name (see `builtin_scene_names()`). Its task's model path is relative
/// to the repository's `scenes/` folder, which an installed package does not have: pass a
/// model explicitly to `run_task`.
#[pyfunction]
fn builtin_scene(name: &str) -> PyResult<scene::PyScene> {
    let (_, text) = BUILTIN_SCENES
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| {
            errors::value_error(format!(
                "no built-in scene {name:?}; there are {:?}",
                builtin_scene_names()
            ))
        })?;
    let scene = rapier_dlo::Scene::from_ron_str(format!("scenes/{name}.ron"), text)
        .map_err(errors::scene_error)?;
    Ok(scene::PyScene::new(scene))
}

/// Panics in Rust, for the test that a panic surfaces as an exception (PyO3's
/// `PanicException`) and never takes the interpreter down.
#[pyfunction]
fn _raise_rust_panic() {
    panic!("deliberate panic, raised for a test");
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("TrainingError", py.get_type::<errors::TrainingError>())?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<world::PyWorldState>()?;
    m.add_class::<learn::PyDataset>()?;
    m.add_class::<learn::PyModel>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<envs::PyTaskEnv>()?;
    m.add_class::<envs::PyVecTaskEnv>()?;
    m.add_function(wrap_pyfunction!(learn::collect, m)?)?;
    m.add_function(wrap_pyfunction!(learn::train_model, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run_task, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(runs::benchmark_model_jobs, m)?)?;
    m.add_function(wrap_pyfunction!(runs::benchmark_train, m)?)?;
    m.add_function(wrap_pyfunction!(runs::benchmark_shard, m)?)?;
    m.add_function(wrap_pyfunction!(runs::benchmark_merge, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scene_names, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scene, m)?)?;
    m.add_function(wrap_pyfunction!(_raise_rust_panic, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("__revision__", env!("RAPIER_DLO_REVISION"))?;
    Ok(())
}
