"""gymnasium environments of rapier-dlo's tasks, registered on import.

- ``rapier_dlo/Reach-v0``: a feature to a fixed point (the paper's task 1);
- ``rapier_dlo/PathAroundCylinder-v0``: a feature along a path around a cylinder (task 2);
- ``rapier_dlo/NailedUShape-v0``: features in turn to points on a table, each nailed when held
  (task 3);
- ``rapier_dlo/DualArmShape-v0``: two six-DoF grippers bring all ten features to a desired
  shape.

Every environment is a :class:`TaskEnv` on a scene with a ``task`` section; pass ``scene=`` (a
:class:`rapier_dlo.Scene`, a path, or a built-in scene's name) to run another.

Observation (a ``Dict``): ``features`` (m, 3) and ``feature_velocities`` (m, 3) in m and m/s,
``gripper_poses`` (p,) (a position per gripper, then a six-DoF gripper's quaternion x, y, z,
w, in [-1, 1]), ``goal`` (k, 3) the goal points now (bounded by the
task's points and the goal offset), ``goal_error`` (k, 3) each goal point less its feature's
position (where the target still has to go, m), ``target`` (k,) the goal's features, numbered from 1 as
everywhere in the package and in scene files (``MultiDiscrete`` with ``start=1``).
``gymnasium.wrappers.FlattenObservation`` flattens it.

Action: the grippers' velocities (n,), normalised to [-1, 1] (and clipped there): component i
commands ``action[i] * env.unwrapped.action_scale[i]`` m/s (rad/s for a rotation), the scale
being each gripper's speed limit (1 m/s and pi rad/s without one). ``env.unwrapped.to_action(u)``
turns a controller's physical command ``u`` into an action. The scene's workspace and locked
axes apply after.

Reward: minus the error after the step, the largest distance in metres of a target feature
from its goal point, less ``tension_weight`` (a constructor argument, 0 by default) per newton
of the rope's largest tension at a gripper. A step whose physics fails is also charged its
error for every step the episode had left (``info["reward_failure"]``), so breaking the rope
never scores better than carrying on at the same error. ``terminated`` when the goal is reached (the error
below the task's tolerance; a path once its last waypoint's time has passed; a sequence when
its last target is nailed) or the physics truly failed (``info["failure"]`` says why);
``truncated`` at the task's duration. A taut rope is a state, not an end: a gripper pulled
past the rope's reach stalls at its force limit, or where its grasp slips, and follows its
command again once it eases off. ``info`` has ``error``, ``time``, ``steps``,
``active_target``, ``is_success``, and after a step ``tension`` (N), ``stalled``, and the
reward's terms ``reward_error``, ``reward_tension`` and ``reward_failure`` (their sum is the
reward).

Episodes differ by their seed: ``goal_offset=((-0.03, 0.03),) * 3`` moves the task's goal
(all its points together, so a shape or a path keeps its form) by an offset drawn per episode,
and the registered environments draw one (see ``GOAL_OFFSETS``); ``reset(seed=...)`` is
reproducible bit for bit. ``randomize={"dlo.length": (0.4, 0.6), ...}``
(dotted paths of :meth:`Scene.to_dict`, uniform ranges; ``"rope.length"``, ``"rope.stiffness"``,
``"rope.mass"`` and ``"rope.damping"`` change the rope as the benchmark's variants do) draws a
new rope each episode from the episode's seed; ``reset(options={"randomize": {...}})`` replaces the ranges.
``render_mode="rgb_array"`` renders with the crate's headless perspective renderer. An
environment pickles as its constructor's arguments (``gymnasium.utils.EzPickle``): it is
unpickled unreset, for subprocess vector environments and Ray workers to build their own.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Sequence, Tuple, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from . import _native

__all__ = ["TaskEnv", "ENVIRONMENTS", "GOAL_OFFSETS", "make_scene"]

#: Registered ids and the built-in scene each runs.
ENVIRONMENTS = {
    "rapier_dlo/Reach-v0": "task1_fixed_target",
    "rapier_dlo/PathAroundCylinder-v0": "task2_cylinder_path",
    "rapier_dlo/NailedUShape-v0": "task3_u_shape",
    "rapier_dlo/DualArmShape-v0": "dual_arm_shape",
}

#: The goal offset each registered environment draws per episode, m per axis: the task's goal
#: moved within a few centimetres (along the cylinder for the path, on the table for the
#: U-shape), where the task's own adaptive controller still reaches most goals (docs/python.md
#: has the counts).
GOAL_OFFSETS = {
    "rapier_dlo/Reach-v0": ((-0.02, 0.02), (-0.02, 0.02), (-0.02, 0.02)),
    "rapier_dlo/PathAroundCylinder-v0": ((0.0, 0.0), (0.0, 0.0), (-0.01, 0.01)),
    "rapier_dlo/NailedUShape-v0": ((-0.01, 0.01), (-0.01, 0.01), (0.0, 0.0)),
    "rapier_dlo/DualArmShape-v0": ((-0.02, 0.02), (-0.02, 0.02), (-0.02, 0.02)),
}

SceneLike = Union["_native.Scene", str, Path]


def make_scene(scene: SceneLike, solver: Optional[str] = None) -> "_native.Scene":
    """A scene from a Scene, a built-in scene's name or a RON file's path, with its multibody
    solver set to ``solver`` ("Auto", "Dense" or "Articulated") when given."""
    if isinstance(scene, _native.Scene):
        result = scene
    elif isinstance(scene, str) and scene in _native.builtin_scene_names():
        result = _native.builtin_scene(scene)
    elif isinstance(scene, (str, Path)):
        result = _native.Scene.load(scene)
    else:
        raise ValueError(f"scene: expected a Scene, a built-in scene name or a path, got {scene!r}")
    if solver is not None:
        if solver not in ("Auto", "Dense", "Articulated"):
            raise ValueError(f'solver: expected "Auto", "Dense" or "Articulated", got {solver!r}')
        d = result.to_dict()
        d["physics"]["multibody_solver"] = solver
        result = _native.Scene.from_dict(d)
    return result


GoalOffset = Sequence[Tuple[float, float]]


def _goal_points(kind: dict) -> np.ndarray:
    """Every goal point a task's ``kind`` (as in ``Scene.to_dict()``) names, (q, 3)."""
    (name, fields), = kind.items()
    if name == "FixedTarget":
        points = [fields["position"]]
    elif name == "Path":
        points = [w[1] for w in fields["waypoints"]]
    else:  # Sequence, Shape
        points = [t[1] for t in fields["targets"]]
    return np.asarray(points, dtype=np.float64)


def _goal_bounds(scene: dict, k: int, randomize: Optional[dict], goal_offset: Optional[GoalOffset]):
    """Bounds (k, 3) of the observation's goal points: the box of the task's goal points
    (each target's own point for a shape), moved by the goal offset's ranges; unbounded
    when a randomised field is in ``task``."""
    if randomize and any(path.split(".")[0] == "task" for path in randomize):
        return np.full((k, 3), -np.inf), np.full((k, 3), np.inf)
    points = _goal_points(scene["task"]["kind"])
    if k > 1:  # a shape: goal point i is always target i's
        low, high = points.copy(), points.copy()
    else:  # one goal point, somewhere in the box of the points
        low, high = points.min(axis=0, keepdims=True), points.max(axis=0, keepdims=True)
    if goal_offset is not None:
        offset = np.asarray(goal_offset, dtype=np.float64)
        low, high = low + offset[:, 0], high + offset[:, 1]
    return low, high


def _pose_bounds(scene: dict):
    """Bounds of the gripper poses: a position is unbounded (the workspace limits commands,
    but a gripper may start outside it, and a stalled or slipping one yields to the rope), a
    six-DoF gripper's unit quaternion is in [-1, 1]."""
    low: list = []
    high: list = []
    for key in ("near_gripper", "gripper"):  # the command order
        gripper = scene.get(key)
        if gripper is None:
            continue
        low += [-np.inf] * 3
        high += [np.inf] * 3
        if gripper.get("kind") == "SixDof":  # omitted when it is the default, translation
            low += [-1.0] * 4
            high += [1.0] * 4
    return np.asarray(low), np.asarray(high)


def observation_space(
    scene: "_native.Scene",
    k: int,
    randomize: Optional[dict] = None,
    goal_offset: Optional[GoalOffset] = None,
) -> spaces.Dict:
    """The observation space of an environment on ``scene`` with k goal points: features,
    their velocities and the grippers' positions unbounded, quaternions in [-1, 1], the goal
    within the task's goal points and their offsets, the goal error unbounded, the target
    features numbered from 1."""
    d = scene.to_dict()
    m = scene.feature_count
    unbounded = spaces.Box(-np.inf, np.inf, shape=(m, 3), dtype=np.float32)
    # The bounds are computed in float64 and the observation in float32: a micrometre of
    # slack keeps a goal point on its bound inside (a unit quaternion's 1 stays 1).
    slack = 1e-6
    pose_low, pose_high = _pose_bounds(d)
    goal_low, goal_high = _goal_bounds(d, k, randomize, goal_offset)
    box = lambda low, high: spaces.Box(  # noqa: E731
        (low - slack).astype(np.float32), (high + slack).astype(np.float32), dtype=np.float32
    )
    return spaces.Dict(
        {
            "features": unbounded,
            "feature_velocities": unbounded,
            "gripper_poses": box(pose_low, pose_high),
            "goal": box(goal_low, goal_high),
            "goal_error": spaces.Box(-np.inf, np.inf, shape=(k, 3), dtype=np.float32),
            "target": spaces.MultiDiscrete(
                np.full(k, m, dtype=np.int64), start=np.ones(k, dtype=np.int64)
            ),
        }
    )


def _checked_goal_offset(goal_offset: Optional[GoalOffset]) -> Optional[list]:
    if goal_offset is None:
        return None
    ranges = [tuple(float(x) for x in r) for r in goal_offset]
    if len(ranges) != 3 or any(len(r) != 2 for r in ranges):
        raise ValueError(
            f"goal_offset: expected three (low, high) ranges, one per axis, got {goal_offset!r}"
        )
    return ranges


def _action_scale(native: "_native.TaskEnv") -> np.ndarray:
    return np.asarray(native.action_bounds, dtype=np.float32)


class TaskEnv(gym.Env, EzPickle):
    """A gymnasium environment on a task scene (see the module's documentation).

    Args:
        scene: a :class:`rapier_dlo.Scene`, a built-in scene's name or a RON file's path.
        randomize: ranges of scene fields drawn per episode, ``{"dlo.length": (0.4, 0.6)}``.
        goal_offset: per axis, the ``(low, high)`` range in m of a translation of the task's
            goal (all its points together) drawn per episode; None keeps the scene's goal.
        solver: the multibody solver, "Auto", "Dense" or "Articulated" (default: the scene's,
            whose own default "Auto" is the articulated solver in this package).
        render_mode: None or "rgb_array".
        width, height: the rendered frame's size in pixels.
        tension_weight: reward charged per newton of the rope's largest tension at a gripper
            (>= 0; 0 by default).

    A pickled environment is unpickled as a new one built from the same arguments, not yet
    reset (as gymnasium's MuJoCo environments are).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scene: SceneLike = "task1_fixed_target",
        randomize: Optional[dict] = None,
        solver: Optional[str] = None,
        render_mode: Optional[str] = None,
        width: int = 480,
        height: int = 360,
        tension_weight: float = 0.0,
        goal_offset: Optional[GoalOffset] = None,
    ):
        EzPickle.__init__(
            self, scene, randomize, solver, render_mode, width, height, tension_weight, goal_offset
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self._scene = make_scene(scene, solver)
        self._randomize = randomize
        self._tension_weight = tension_weight
        self._goal_offset = _checked_goal_offset(goal_offset)
        self._env = self._native_env()
        self.render_mode = render_mode
        self._size = (width, height)
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._env.control_period))
        self.observation_space = observation_space(
            self._scene, self._env.goal_count, randomize, self._goal_offset
        )
        self._action_scale = _action_scale(self._env)
        self.action_space = spaces.Box(-1.0, 1.0, shape=self._action_scale.shape, dtype=np.float32)

    def _native_env(self) -> "_native.TaskEnv":
        return _native.TaskEnv(self._scene, self._randomize, self._tension_weight, self._goal_offset)

    @property
    def native(self) -> "_native.TaskEnv":
        """The Rust side: ``controller_observation()``, ``controller_goal()``, ``scene``...
        Its ``step`` takes physical commands (m/s, rad/s)."""
        return self._env

    @property
    def action_scale(self) -> np.ndarray:
        """The physical command of action 1 per component (n,): a gripper's speed limit in
        m/s (rad/s for a rotation), 1 m/s (pi rad/s) without one."""
        return self._action_scale.copy()

    def to_action(self, command: Any) -> np.ndarray:
        """The action (n,) in [-1, 1] that commands the gripper velocity ``command`` (m/s,
        rad/s), as far as the speed limits allow: a controller's output made an action."""
        return _to_action(command, self._action_scale)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if options and "randomize" in options:
            self._randomize = options["randomize"]
            self._env = self._native_env()
            # Ranges on the task's fields unbound the goal.
            self.observation_space = observation_space(
                self._scene, self._env.goal_count, self._randomize, self._goal_offset
            )
        if seed is None and not self._env.is_ready:
            # A first reset without a seed still draws from gymnasium's generator.
            seed = int(self.np_random.integers(2**63))
        return self._env.reset(seed)

    def step(self, action: Any):
        return self._env.step(_to_command(action, self._action_scale, "action"))

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.render_rgb(*self._size)
        return None


def _to_command(action: Any, scale: np.ndarray, name: str) -> np.ndarray:
    """The physical command of actions in [-1, 1] (clipped there), shape checked."""
    a = np.asarray(action, dtype=np.float32)
    if a.shape[-1:] != scale.shape:
        raise ValueError(f"{name}: expected {scale.shape[0]} values per row, got shape {a.shape}")
    return np.clip(a, -1.0, 1.0) * scale


def _to_action(command: Any, scale: np.ndarray) -> np.ndarray:
    return np.clip(np.asarray(command, dtype=np.float32) / scale, -1.0, 1.0)


def _register() -> None:
    for env_id, scene in ENVIRONMENTS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="rapier_dlo.envs:TaskEnv",
            vector_entry_point="rapier_dlo.vector:TaskVectorEnv",
            kwargs={"scene": scene, "goal_offset": GOAL_OFFSETS[env_id]},
            # The environment truncates there itself; the spec says so for wrappers and
            # trainers that read it. With another `scene=`, pass its own `max_episode_steps=`.
            max_episode_steps=_native.builtin_scene(scene).task_control_steps,
            disable_env_checker=False,
        )


_register()
