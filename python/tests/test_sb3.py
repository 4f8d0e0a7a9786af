"""The stable-baselines3 vector environment: SB3's conventions (same-step autoreset, the last
observation in the info, flattened observations) over the same episodes as the gymnasium
environment's. The training test runs where stable-baselines3 is installed."""

import numpy as np
import pytest
from gymnasium import spaces

import rapier_dlo as rd
from rapier_dlo.envs import TaskEnv
from rapier_dlo.sb3 import SameStepVector


def short(scene):
    d = scene.to_dict()
    d["task"]["duration"] = 1.5  # 15 steps: several resets in the run below
    return rd.Scene.from_dict(d)


def test_it_runs_the_episodes_of_the_environments_stepped_one_by_one(task1_scene):
    scene, n, steps = short(task1_scene), 3, 40
    offset = ((-0.01, 0.01),) * 3
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, n, 3)).astype(np.float32)
    vec = SameStepVector(n, scene=scene, goal_offset=offset)
    assert isinstance(vec.observation_space, spaces.Box)
    first = vec.reset(seed=20)
    rows = [vec.step(a) for a in actions]

    for i in range(n):
        env = TaskEnv(scene, goal_offset=offset)
        flat = lambda obs: spaces.flatten(env.observation_space, obs)  # noqa: E731
        obs, _ = env.reset(seed=20 + i)
        np.testing.assert_array_equal(first[i], flat(obs))
        ends = 0
        for a, (vec_obs, rewards, dones, infos) in zip(actions, rows):
            obs, reward, terminated, truncated, info = env.step(a[i])
            assert rewards[i] == np.float32(reward) and dones[i] == (terminated or truncated)
            assert infos[i]["error"] == info["error"]
            if dones[i]:  # reset in the same step, the last observation in the info
                ends += 1
                np.testing.assert_array_equal(infos[i]["terminal_observation"], flat(obs))
                assert infos[i]["TimeLimit.truncated"] == (truncated and not terminated)
                obs, _ = env.reset()
            np.testing.assert_array_equal(vec_obs[i], flat(obs))
        assert ends >= 2


def test_a_reset_of_an_environment_it_does_not_have_is_a_value_error(task1_scene):
    vec = SameStepVector(2, scene=task1_scene)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="indices: 2 is not an environment of the 2"):
        vec.vector.reset_envs([0, 2])


def test_ppo_trains_on_it_and_evaluates_with_the_task_success():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import VecMonitor

    from rapier_dlo.sb3 import TaskSB3VecEnv

    venv = VecMonitor(TaskSB3VecEnv.from_id("rapier_dlo/Reach-v0", num_envs=2))
    venv.seed(0)
    model = sb3.PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps >= 256
    returns, lengths = evaluate_policy(model, venv, n_eval_episodes=2, return_episode_rewards=True)
    assert len(returns) == 2 and all(r < 0 for r in returns) and all(0 < n <= 400 for n in lengths)
