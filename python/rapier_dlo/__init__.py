"""rapier-dlo: learn and control ropes and cables (deformable linear objects) in Rapier.

The simulation (`Scene`, `World`), data (`collect`, `Dataset`), offline learning (`train`,
`Model`), control (`Controller`), task runs and the benchmark (`run_task`, `run_benchmark`), all
from numpy; importing the package registers the gymnasium environments of `rapier_dlo.envs`
(``gymnasium.make("rapier_dlo/Reach-v0")``).

Arrays are float32 numpy arrays; every shape is in the docstrings. Bad input raises
`ValueError` naming the argument or field, a failed simulation `SimulationError`.
"""

from ._native import (
    Controller,
    Dataset,
    Model,
    Scene,
    SimulationError,
    TrainingError,
    World,
    WorldState,
    __revision__,
    __version__,
    builtin_scene,
    builtin_scene_names,
    collect,
    run_benchmark,
    run_task,
    train,
)
from . import envs

__all__ = [
    "Controller",
    "Dataset",
    "Model",
    "Scene",
    "SimulationError",
    "TrainingError",
    "World",
    "WorldState",
    "__revision__",
    "__version__",
    "builtin_scene",
    "builtin_scene_names",
    "collect",
    "envs",
    "run_benchmark",
    "run_task",
    "train",
]
