"""The task environments as a stable-baselines3 vector environment, stepped in parallel in Rust.

stable-baselines3 (SB3) has its own vector API: ``reset()`` returns the observation alone,
``step`` returns ``(observation, rewards, dones, infos)`` with one info dict per environment,
and an environment whose episode ended is reset in the same step, its last observation in
``infos[i]["terminal_observation"]`` and a time limit's end marked by
``infos[i]["TimeLimit.truncated"]``. :class:`TaskSB3VecEnv` gives rapier-dlo's native vector
environment that API::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from rapier_dlo.sb3 import TaskSB3VecEnv

    venv = VecMonitor(TaskSB3VecEnv.from_id("rapier_dlo/Reach-v0", num_envs=8))
    PPO("MlpPolicy", venv).learn(500_000)

Observations are flattened to one vector (``gymnasium.spaces.flatten``: the dict's entries in
key order, the target features one-hot), so SB3's default ``MlpPolicy`` takes them; actions
are the environments' normalised ones. ``venv.seed(s)`` then ``venv.reset()`` seeds
environment i with ``s + i``, as SB3's own vector environments and :class:`TaskVectorEnv` do,
so environment i runs the episodes a :class:`rapier_dlo.envs.TaskEnv` reset with ``s + i``
runs.

SB3 is not a dependency of this package: install it (and torch) yourself. The stepping itself
is :class:`SameStepVector`, which needs no SB3.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .vector import TaskVectorEnv

try:
    from stable_baselines3.common.vec_env import VecEnv as _VecEnv
except ImportError:  # SB3 is optional: only TaskSB3VecEnv needs it
    _VecEnv = None

__all__ = ["SameStepVector", "TaskSB3VecEnv"]


def _spec_kwargs(env_id: str) -> dict:
    spec = gym.spec(env_id)
    if spec.vector_entry_point != "rapier_dlo.vector:TaskVectorEnv":
        raise ValueError(f"env_id: {env_id!r} is not one of rapier-dlo's environments")
    return dict(spec.kwargs)


class SameStepVector:
    """A :class:`TaskVectorEnv` stepped with SB3's conventions (see the module's
    documentation): flattened observations, same-step autoreset, a list of info dicts.

    Args:
        num_envs: environments in the vector.
        **kwargs: the scene and options of :class:`rapier_dlo.vector.TaskVectorEnv`.
    """

    def __init__(self, num_envs: int = 1, **kwargs: Any):
        self.vector = TaskVectorEnv(num_envs, **kwargs)
        self.num_envs = num_envs
        self.dict_space = self.vector.single_observation_space
        self.observation_space = spaces.flatten_space(self.dict_space)
        self.action_space = self.vector.single_action_space

    def flatten(self, batch: dict) -> np.ndarray:
        """The batched dict observation as rows of the flattened space (num_envs, d)."""
        rows = [{key: value[i] for key, value in batch.items()} for i in range(self.num_envs)]
        return np.stack([spaces.flatten(self.dict_space, row) for row in rows])

    def reset(self, seed: Optional[int] = None) -> np.ndarray:
        """Resets every environment (environment i from ``seed + i`` when given)."""
        obs, _ = self.vector.reset(seed=seed)
        return self.flatten(obs)

    def step(self, actions: np.ndarray):
        """``(observation, rewards, dones, infos)``: an environment whose episode ended is
        reset in this step; its last observation is in its info's ``terminal_observation``."""
        obs, rewards, terminated, truncated, info = self.vector.step(actions)
        dones = terminated | truncated
        flat = self.flatten(obs)
        infos: list = [{} for _ in range(self.num_envs)]
        for i, entry in enumerate(infos):
            for key in ("error", "is_success", "tension", "stalled"):
                entry[key] = info[key][i]
            if "failure" in info and info["_failure"][i]:
                entry["failure"] = info["failure"][i]
        done = np.flatnonzero(dones)
        if done.size:
            for i in done:
                infos[i]["terminal_observation"] = flat[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            flat = self.flatten(self.vector.reset_envs(done.tolist()))
        return flat, rewards.astype(np.float32), dones, infos


if _VecEnv is not None:

    class TaskSB3VecEnv(_VecEnv):
        """A stable-baselines3 ``VecEnv`` of ``num_envs`` task environments (the arguments of
        :class:`rapier_dlo.vector.TaskVectorEnv`). ``TaskSB3VecEnv.from_id(env_id, n)`` takes
        a registered environment's scene and goal offset."""

        def __init__(self, num_envs: int = 1, **kwargs: Any):
            self._steps = SameStepVector(num_envs, **kwargs)
            self.render_mode = None
            self._actions: Optional[np.ndarray] = None
            super().__init__(num_envs, self._steps.observation_space, self._steps.action_space)

        @classmethod
        def from_id(cls, env_id: str, num_envs: int = 1, **overrides: Any) -> "TaskSB3VecEnv":
            """The registered environment ``env_id``'s vector, its keyword arguments
            replaced by ``overrides``."""
            return cls(num_envs, **dict(_spec_kwargs(env_id), **overrides))

        def reset(self):
            seed = self._seeds[0]
            obs = self._steps.reset(seed=seed)
            self._reset_seeds()
            self.reset_infos = [{} for _ in range(self.num_envs)]
            return obs

        def step_async(self, actions: np.ndarray) -> None:
            self._actions = actions

        def step_wait(self):
            if self._actions is None:
                raise RuntimeError("step_wait() without step_async()")
            actions, self._actions = self._actions, None
            return self._steps.step(actions)

        def close(self) -> None:
            pass

        def _indices(self, indices) -> Sequence[int]:
            if indices is None:
                return range(self.num_envs)
            if isinstance(indices, int):
                return [indices]
            return indices

        def get_attr(self, attr_name: str, indices=None) -> list:
            # Every environment of the vector has the same settings: they are the vector's.
            value = getattr(self._steps.vector, attr_name)
            return [value for _ in self._indices(indices)]

        def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
            raise AttributeError(
                f"set_attr({attr_name!r}): the environments run in Rust and have no attributes to set"
            )

        def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
            raise AttributeError(
                f"env_method({method_name!r}): the environments run in Rust and have no methods to call"
            )

        def env_is_wrapped(self, wrapper_class, indices=None) -> list:
            return [False for _ in self._indices(indices)]

else:

    class TaskSB3VecEnv:  # type: ignore[no-redef]
        """Needs stable-baselines3, which is not installed."""

        def __init__(self, *args: Any, **kwargs: Any):
            raise ImportError(
                "rapier_dlo.sb3.TaskSB3VecEnv needs stable-baselines3: pip install stable-baselines3"
            )

        @classmethod
        def from_id(cls, *args: Any, **kwargs: Any):
            return cls(*args, **kwargs)
