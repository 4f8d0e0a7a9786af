//! The exceptions Python sees, and how the crate's typed errors become them.
//!
//! Bad input (a malformed scene, an array of the wrong shape, a model of other dimensions) is a
//! `ValueError` whose message names the file, field or argument; a file that cannot be read is
//! an `OSError`; a simulation whose physics failed (a non-finite state, a broken invariant, an
//! engine panic) raises [`SimulationError`], naming the step. A Rust panic anywhere else
//! surfaces as PyO3's `PanicException`, never as a crashed interpreter.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rapier_dlo::collect::CollectError;
use rapier_dlo::control::ControlError;
use rapier_dlo::learn::dataset::DatasetError;
use rapier_dlo::learn::rbfn::ModelError;
use rapier_dlo::learn::train::TrainError;
use rapier_dlo::scene::SceneError;
use rapier_dlo::sim::SimError;

// Named by their full module path, so that pickle finds them again (a worker process of a
// vector environment or of Ray sends its exceptions back pickled).
pyo3::create_exception!(
    rapier_dlo._native,
    SimulationError,
    PyRuntimeError,
    "The physics of a simulation failed: a non-finite state, a broken invariant or an engine \
     failure, at the step the message names. The world must be reset before it steps again."
);

// Named by their full module path, so that pickle finds them again (a worker process of a
// vector environment or of Ray sends its exceptions back pickled).
pyo3::create_exception!(
    rapier_dlo._native,
    TrainingError,
    PyRuntimeError,
    "Training could not finish: it diverged (the message names the epoch) or its threads \
     could not start."
);

/// A `ValueError` with `message`.
pub fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// Feature `number` (numbered from 1, as in the paper), for the argument `what`.
pub fn feature_number(number: usize, what: &str) -> PyResult<rapier_dlo::Feature> {
    rapier_dlo::Feature::new(number)
        .ok_or_else(|| value_error(format!("{what}: features are numbered from 1")))
}

/// A scene that cannot be read (`OSError`) or is invalid (`ValueError` naming the field).
pub fn scene_error(e: SceneError) -> PyErr {
    match e {
        SceneError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => value_error(e),
    }
}

/// A failure of the simulation: physics failures are [`SimulationError`], the rest bad input.
pub fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::Scene(scene) => scene_error(*scene),
        e if e.is_physics_failure() => SimulationError::new_err(e.to_string()),
        e => value_error(e),
    }
}

/// A data set that cannot be read (`OSError`) or does not fit (`ValueError`).
pub fn dataset_error(e: DatasetError) -> PyErr {
    match e {
        DatasetError::Io { .. } => PyOSError::new_err(e.to_string()),
        e => value_error(e),
    }
}

/// A model that cannot be read (`OSError`) or does not fit (`ValueError`).
pub fn model_error(e: ModelError) -> PyErr {
    match e {
        ModelError::Io { .. } => PyOSError::new_err(e.to_string()),
        e => value_error(e),
    }
}

/// Training that diverged or could not start ([`TrainingError`]) or got unfit data.
pub fn train_error(e: TrainError) -> PyErr {
    match e {
        TrainError::Diverged { .. } | TrainError::Threads { .. } => {
            TrainingError::new_err(e.to_string())
        }
        TrainError::Data(d) => dataset_error(d),
        e => value_error(e),
    }
}

/// A collection whose episodes failed ([`SimulationError`]) or whose scene cannot collect.
pub fn collect_error(e: CollectError) -> PyErr {
    match e {
        CollectError::Sim { ref source, .. } if source.is_physics_failure() => {
            SimulationError::new_err(e.to_string())
        }
        CollectError::AllEpisodesFailed { .. } => SimulationError::new_err(e.to_string()),
        e => value_error(e),
    }
}

/// A controller that refused its input.
pub fn control_error(e: ControlError) -> PyErr {
    match e {
        ControlError::Model(m) => model_error(m),
        e => value_error(e),
    }
}
