"""A vector of task environments stepped in parallel in Rust (the GIL released while they
step), following gymnasium's vector API with next-step autoreset: on the step after an
environment's episode ended, that environment is reset (its action ignored) and returns its
first observation with reward 0, neither terminated nor truncated.

``gymnasium.make_vec("rapier_dlo/Reach-v0", num_envs=16, vectorization_mode="vector_entry_point")``
makes one; so does ``TaskVectorEnv(num_envs=16, scene="task1_fixed_target")``. ``reset(seed=s)``
seeds environment i with ``s + i``, so environment i runs exactly what a
:class:`rapier_dlo.envs.TaskEnv` reset with ``seed=s + i`` runs.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from .envs import (
    GoalOffset,
    SceneLike,
    _action_scale,
    _checked_goal_offset,
    _to_action,
    _to_command,
    make_scene,
    observation_space,
)

__all__ = ["TaskVectorEnv"]


class TaskVectorEnv(VectorEnv):
    """``num_envs`` copies of a task environment (see :class:`rapier_dlo.envs.TaskEnv` for
    the scene, ``randomize``, ``solver``, ``tension_weight`` and ``goal_offset`` arguments,
    and for the actions, normalised to [-1, 1])."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        scene: SceneLike = "task1_fixed_target",
        randomize: Optional[dict] = None,
        solver: Optional[str] = None,
        tension_weight: float = 0.0,
        goal_offset: Optional[GoalOffset] = None,
        **kwargs: Any,
    ):
        if kwargs.get("render_mode") is not None:
            raise ValueError("render_mode: the vector environment does not render")
        self._scene = make_scene(scene, solver)
        offset = _checked_goal_offset(goal_offset)
        self._env = _native.VecTaskEnv(self._scene, num_envs, randomize, tension_weight, offset)
        one = _native.TaskEnv(self._scene, randomize, tension_weight, offset)
        self.num_envs = num_envs
        self.single_observation_space = observation_space(
            self._scene, one.goal_count, randomize, offset
        )
        self._action_scale = _action_scale(one)
        self.single_action_space = spaces.Box(
            -1.0, 1.0, shape=self._action_scale.shape, dtype=np.float32
        )
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        self._ready = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if options:
            raise ValueError("options: the vector environment takes none (randomize at construction)")
        if isinstance(seed, (list, tuple)):
            raise ValueError("seed: pass one int; environment i is seeded with seed + i")
        if seed is None and not self._ready:
            # Unseeded, the environments still draw distinct ropes: a fresh entropy seed.
            seed = int(np.random.default_rng().integers(2**62))
        self._np_random_seed = seed
        obs = self._env.reset(seed)
        self._ready = True
        return obs, {}

    @property
    def action_scale(self) -> np.ndarray:
        """The physical command of action 1 per component (see ``TaskEnv.action_scale``)."""
        return self._action_scale.copy()

    def to_action(self, commands: Any) -> np.ndarray:
        """Actions in [-1, 1] for physical gripper velocities (see ``TaskEnv.to_action``)."""
        return _to_action(commands, self._action_scale)

    def step(self, actions: Any):
        commands = _to_command(actions, self._action_scale, "actions")
        (obs, rewards, terminated, truncated, errors, successes, tensions, stalled,
         failures) = self._env.step(commands)
        every = np.ones(self.num_envs, dtype=bool)
        infos: dict = {
            "error": errors,
            "_error": every,
            "is_success": successes,
            "_is_success": every,
            "tension": tensions,
            "_tension": every,
            "stalled": stalled,
            "_stalled": every,
        }
        failed = np.array([f is not None for f in failures])
        if failed.any():
            infos["failure"] = np.array([f or "" for f in failures], dtype=object)
            infos["_failure"] = failed
        return obs, rewards, terminated, truncated, infos

    def reset_envs(self, indices: Sequence[int]) -> dict:
        """Starts a new episode now in each environment of ``indices`` (from its own
        generator, as its autoreset would on its next step) and returns the batched
        observation: a same-step autoreset on top of this vector (stable-baselines3's, see
        :mod:`rapier_dlo.sb3`)."""
        return self._env.reset_envs([int(i) for i in indices])

    def close_extras(self, **kwargs: Any) -> None:
        pass
