"""Type stubs of the native module (`crates/rapier-dlo-python/src/*.rs`); the docstrings there are the reference."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "SimulationError",
    "TrainingError",
    "Scene",
    "World",
    "WorldState",
    "Dataset",
    "Model",
    "Controller",
    "TaskEnv",
    "VecTaskEnv",
    "collect",
    "train",
    "run_task",
    "run_benchmark",
    "benchmark_model_jobs",
    "benchmark_train",
    "benchmark_shard",
    "benchmark_merge",
    "builtin_scene_names",
    "builtin_scene",
    "_raise_rust_panic",
    "__version__",
    "__revision__",
]

__version__: str
__revision__: str

_FloatArray = npt.NDArray[np.float32]
_ArrayLike = Union[npt.ArrayLike, Sequence[float]]
_Path = Union[str, PathLike]

class SimulationError(RuntimeError):
    """The physics failed (non-finite state, broken invariant, engine failure)."""

class TrainingError(RuntimeError):
    """Training diverged or its threads could not start."""

@final
class Scene:
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: _Path) -> Scene: ...
    @staticmethod
    def from_ron(text: str, name: str = "<string>") -> Scene: ...
    @staticmethod
    def from_dict(value: Mapping[str, Any]) -> Scene: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_ron(self) -> str: ...
    @property
    def links(self) -> int: ...
    @property
    def feature_count(self) -> int: ...
    @property
    def command_dim(self) -> int: ...
    @property
    def control_period(self) -> float: ...
    @property
    def task_name(self) -> Optional[str]: ...
    @property
    def task_model(self) -> Optional[PathLike]: ...
    @property
    def task_control_steps(self) -> Optional[int]: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class WorldState: ...

@final
class World:
    def __new__(
        cls,
        scene: Scene,
        randomize: Optional[Mapping[str, tuple[float, float]]] = None,
        seed: Optional[int] = None,
    ) -> World: ...
    def reset(self, seed: Optional[int] = None) -> None: ...
    def step(self, command: _ArrayLike) -> _FloatArray:
        """Shape (n,) in, the applied command (n,) out."""
    def step_many(self, commands: _ArrayLike, count: Optional[int] = None) -> None:
        """Rows of `commands` (N, n), or `count` periods of one command (n,)."""
    @property
    def features(self) -> _FloatArray:
        """(m, 3), m."""
    @property
    def feature_velocities(self) -> _FloatArray:
        """(m, 3), m/s."""
    @property
    def gripper_poses(self) -> _FloatArray:
        """(p,)."""
    @property
    def link_poses(self) -> _FloatArray:
        """(links, 7): centre, quaternion x, y, z, w."""
    @property
    def other_rod_count(self) -> int:
        """The scene's ``other_rods``."""
    def other_rod_link_poses(self, rod: int) -> _FloatArray:
        """(links, 7) of ``other_rods[rod]``, as ``link_poses``; ``IndexError`` past the last."""
    @property
    def command(self) -> _FloatArray: ...
    @property
    def achieved_command(self) -> _FloatArray:
        """(n,): the grippers' motion over the last period; less than `command` where one stalled."""
    @property
    def gripper_wrenches(self) -> _FloatArray:
        """(g, 6): each gripper's force (N) then torque (N m) on the rope, world axes."""
    @property
    def tension(self) -> _FloatArray:
        """(g,), N."""
    @property
    def stalled(self) -> list[bool]: ...
    @property
    def time_at_limit(self) -> list[float]: ...
    @property
    def arc_lengths(self) -> _FloatArray: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def control_period(self) -> float: ...
    @property
    def command_dim(self) -> int: ...
    @property
    def feature_count(self) -> int: ...
    @property
    def scene(self) -> Scene: ...
    def invariants(self) -> dict[str, dict[str, float]]: ...
    def observation(self) -> dict[str, Any]: ...
    def snapshot(self) -> WorldState: ...
    def restore(self, state: WorldState) -> None: ...
    def fork(self) -> World: ...
    def nail_feature(self, feature: int) -> int: ...
    def nail_at(self, s: float) -> int: ...
    def release(self, nail: int) -> None: ...
    def nail_drift(self, nail: int) -> float: ...
    def oracle_jacobian(self, feature: Union[int, Sequence[int]]) -> _FloatArray:
        """(3, n) for one feature, (3 k, n) stacked for k: a column per command component."""

@final
class Dataset:
    @staticmethod
    def load(path: _Path) -> Dataset: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def from_arrays(
        features: _ArrayLike,
        feature_velocities: _ArrayLike,
        commands: _ArrayLike,
        poses: _ArrayLike,
        sample_period: float,
        grippers: Optional[Sequence[str]] = None,
        t: Optional[_ArrayLike] = None,
        episode: Optional[Sequence[int]] = None,
        description: str = "external data",
    ) -> Dataset: ...
    def __len__(self) -> int: ...
    @property
    def t(self) -> _FloatArray: ...
    @property
    def episode(self) -> npt.NDArray[np.uint32]: ...
    @property
    def poses(self) -> _FloatArray: ...
    @property
    def commands(self) -> _FloatArray: ...
    @property
    def features(self) -> _FloatArray: ...
    @property
    def feature_velocities(self) -> _FloatArray: ...
    @property
    def meta(self) -> dict[str, Any]: ...

def collect(scene: Scene, minutes: float, seed: Optional[int] = None) -> Dataset: ...

@final
class Model:
    @staticmethod
    def load(path: _Path) -> Model: ...
    def save(self, path: _Path) -> None: ...
    @property
    def m(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def neurons(self) -> int: ...
    @property
    def pose_dim(self) -> int: ...
    @property
    def grippers(self) -> list[str]: ...
    @property
    def input(self) -> str: ...
    @property
    def prior(self) -> str: ...
    def jacobians(self, features: _ArrayLike, poses: Optional[_ArrayLike] = None) -> _FloatArray:
        """(..., m, 3) and (..., p) in, (..., m, 3, n) out."""
    def evaluate(self, data: Dataset, target: int) -> dict[str, float]: ...

def train(
    data: Union[Dataset, Sequence[Dataset]],
    scene: Optional[Scene] = None,
    settings: Optional[Mapping[str, Any]] = None,
) -> tuple[Model, dict[str, Any]]: ...

@final
class Controller:
    @staticmethod
    def adaptive(
        model: Model,
        scene: Optional[Scene] = None,
        online_update: bool = True,
        kp: Optional[float] = None,
        l_gain: Optional[float] = None,
        lambda_: Optional[float] = None,
        truncation: Optional[float] = None,
        max_feature_speed: Optional[float] = None,
        update_law: Optional[str] = None,
    ) -> Controller: ...
    @staticmethod
    def named(
        kind: str, world: World, model: Optional[Model] = None, kp: float = 0.2, truncation: float = 0.01
    ) -> Controller: ...
    @staticmethod
    def given(kp: float = 0.2, truncation: float = 0.01) -> Controller: ...
    def command(self, observation: Mapping[str, Any], goal: Mapping[str, Any]) -> _FloatArray: ...
    def set_jacobian(self, jacobian: _ArrayLike) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def model_error(self) -> Optional[float]: ...
    @property
    def updates(self) -> Optional[int]: ...
    @property
    def online_update(self) -> Optional[bool]: ...
    def set_online_update(self, on: bool) -> None: ...
    def jacobian(
        self, feature: int, features: Optional[_ArrayLike] = None, gripper_poses: Optional[_ArrayLike] = None
    ) -> Optional[_FloatArray]: ...

@final
class TaskEnv:
    def __new__(
        cls,
        scene: Scene,
        randomize: Optional[Mapping[str, tuple[float, float]]] = None,
        tension_weight: float = 0.0,
        goal_offset: Optional[Sequence[tuple[float, float]]] = None,
    ) -> TaskEnv: ...
    def reset(self, seed: Optional[int] = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]: ...
    def step(self, action: _ArrayLike) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]: ...
    def observation(self) -> dict[str, np.ndarray]: ...
    def controller_observation(self) -> dict[str, Any]: ...
    def controller_goal(self) -> dict[str, Any]: ...
    def oracle_jacobian(self, feature: Union[int, Sequence[int]]) -> _FloatArray: ...
    def render_rgb(self, width: int = 480, height: int = 360) -> npt.NDArray[np.uint8]: ...
    @property
    def is_ready(self) -> bool: ...
    @property
    def action_bounds(self) -> _FloatArray: ...
    @property
    def feature_count(self) -> int: ...
    @property
    def goal_count(self) -> int: ...
    @property
    def command_dim(self) -> int: ...
    @property
    def pose_dim(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def control_period(self) -> float: ...
    @property
    def scene(self) -> Scene: ...

@final
class VecTaskEnv:
    def __new__(
        cls,
        scene: Scene,
        num_envs: int,
        randomize: Optional[Mapping[str, tuple[float, float]]] = None,
        tension_weight: float = 0.0,
        goal_offset: Optional[Sequence[tuple[float, float]]] = None,
    ) -> VecTaskEnv: ...
    @property
    def num_envs(self) -> int: ...
    def reset(self, seed: Optional[int] = None) -> dict[str, np.ndarray]: ...
    def step(
        self, actions: _ArrayLike
    ) -> tuple[
        dict[str, np.ndarray],
        np.ndarray,
        np.ndarray,
        np.ndarray,
        np.ndarray,
        np.ndarray,
        np.ndarray,
        np.ndarray,
        list[Optional[str]],
    ]: ...
    def reset_envs(self, indices: Sequence[int]) -> dict[str, np.ndarray]: ...
    def observe(self) -> dict[str, np.ndarray]: ...

def run_task(
    scene: Scene, model: Optional[Model] = None, controller: Optional[Controller] = None, online_update: bool = True
) -> dict[str, Any]: ...
def run_benchmark(
    scene: Scene,
    quick: bool = True,
    controllers: Optional[Sequence[str]] = None,
    variants: Optional[Sequence[str]] = None,
    targets: Optional[int] = None,
    models: Optional[Sequence[tuple[float, Model]]] = None,
    seed: Optional[int] = None,
    seeds: Optional[int] = None,
) -> dict[str, Any]: ...
def benchmark_model_jobs(
    scene: Scene,
    quick: bool = True,
    controllers: Optional[Sequence[str]] = None,
    variants: Optional[Sequence[str]] = None,
    targets: Optional[int] = None,
    seed: Optional[int] = None,
    seeds: Optional[int] = None,
) -> list[tuple[int, float]]: ...
def benchmark_train(
    scene: Scene,
    draw: int,
    minutes: float,
    quick: bool = True,
    controllers: Optional[Sequence[str]] = None,
    variants: Optional[Sequence[str]] = None,
    targets: Optional[int] = None,
    seed: Optional[int] = None,
    seeds: Optional[int] = None,
) -> list[str]: ...
def benchmark_shard(
    scene: Scene,
    index: int,
    count: int,
    models: Optional[Sequence[str]] = None,
    quick: bool = True,
    controllers: Optional[Sequence[str]] = None,
    variants: Optional[Sequence[str]] = None,
    targets: Optional[int] = None,
    seed: Optional[int] = None,
    seeds: Optional[int] = None,
) -> str: ...
def benchmark_merge(dirs: Sequence[PathLike[str]], out: PathLike[str]) -> list[_Path]: ...
def builtin_scene_names() -> list[str]: ...
def builtin_scene(name: str) -> Scene: ...
def _raise_rust_panic() -> None: ...
