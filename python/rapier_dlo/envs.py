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
w), ``goal`` (k, 3) the goal points now, ``target`` (k,) the goal's features (0-based,
``MultiDiscrete``). ``gymnasium.wrappers.FlattenObservation`` flattens it.

Action: the grippers' velocities (n,), m/s (and rad/s), bounded by each gripper's speed limit
(1 m/s and pi rad/s without one); the scene's workspace and locked axes apply after.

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
``active_target``, ``is_success``, and after a step ``tension`` (N), ``stalled`` and
``reward_tension`` and ``reward_failure`` (the penalty terms, already in the reward).

``reset(seed=...)`` is reproducible bit for bit. ``randomize={"dlo.length": (0.4, 0.6), ...}``
(dotted paths of :meth:`Scene.to_dict`, uniform ranges) draws a new rope each episode from the
episode's seed; ``reset(options={"randomize": {...}})`` replaces the ranges.
``render_mode="rgb_array"`` renders with the crate's headless perspective renderer.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native

__all__ = ["TaskEnv", "ENVIRONMENTS", "make_scene"]

#: Registered ids and the built-in scene each runs.
ENVIRONMENTS = {
    "rapier_dlo/Reach-v0": "task1_fixed_target",
    "rapier_dlo/PathAroundCylinder-v0": "task2_cylinder_path",
    "rapier_dlo/NailedUShape-v0": "task3_u_shape",
    "rapier_dlo/DualArmShape-v0": "dual_arm_shape",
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


def observation_space(m: int, p: int, k: int) -> spaces.Dict:
    """The observation space of an environment with m features, p pose components and k goal
    points."""
    unbounded = lambda *shape: spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32)  # noqa: E731
    return spaces.Dict(
        {
            "features": unbounded(m, 3),
            "feature_velocities": unbounded(m, 3),
            "gripper_poses": unbounded(p),
            "goal": unbounded(k, 3),
            "target": spaces.MultiDiscrete(np.full(k, m, dtype=np.int64)),
        }
    )


class TaskEnv(gym.Env):
    """A gymnasium environment on a task scene (see the module's documentation).

    Args:
        scene: a :class:`rapier_dlo.Scene`, a built-in scene's name or a RON file's path.
        randomize: ranges of scene fields drawn per episode, ``{"dlo.length": (0.4, 0.6)}``.
        solver: the multibody solver, "Auto", "Dense" or "Articulated" (default: the scene's,
            whose own default "Auto" is the articulated solver in this package).
        render_mode: None or "rgb_array".
        width, height: the rendered frame's size in pixels.
        tension_weight: reward charged per newton of the rope's largest tension at a gripper
            (>= 0; 0 by default).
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
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self._scene = make_scene(scene, solver)
        self._randomize = randomize
        self._tension_weight = tension_weight
        self._env = _native.TaskEnv(self._scene, randomize, tension_weight)
        self.render_mode = render_mode
        self._size = (width, height)
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._env.control_period))
        self.observation_space = observation_space(
            self._env.feature_count, self._env.pose_dim, self._env.goal_count
        )
        bound = self._env.action_bounds
        self.action_space = spaces.Box(-bound, bound, dtype=np.float32)

    @property
    def native(self) -> "_native.TaskEnv":
        """The Rust side: ``controller_observation()``, ``controller_goal()``, ``scene``..."""
        return self._env

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if options and "randomize" in options:
            self._randomize = options["randomize"]
            self._env = _native.TaskEnv(self._scene, self._randomize, self._tension_weight)
        if seed is None and not self._env.is_ready:
            # A first reset without a seed still draws from gymnasium's generator.
            seed = int(self.np_random.integers(2**63))
        return self._env.reset(seed)

    def step(self, action: Any):
        return self._env.step(action)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.render_rgb(*self._size)
        return None


def _task_control_steps(scene: "_native.Scene") -> int:
    """Control steps in the task's duration: where the environment truncates an episode."""
    return round(scene.to_dict()["task"]["duration"] / scene.control_period)


def _register() -> None:
    for env_id, scene in ENVIRONMENTS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="rapier_dlo.envs:TaskEnv",
            vector_entry_point="rapier_dlo.vector:TaskVectorEnv",
            kwargs={"scene": scene},
            # The environment truncates there itself; the spec says so for wrappers and
            # trainers that read it. With another `scene=`, pass its own `max_episode_steps=`.
            max_episode_steps=_task_control_steps(_native.builtin_scene(scene)),
            disable_env_checker=False,
        )


_register()
