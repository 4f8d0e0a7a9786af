"""The vector environment: gymnasium's vector API, autoreset, and the same results as
stepping the environments one by one; the GIL is released while it steps."""

import threading
import time

import gymnasium as gym
import numpy as np

import rapier_dlo as rd  # noqa: F401  (registers the environments)
from rapier_dlo.envs import TaskEnv
from rapier_dlo.vector import TaskVectorEnv

RANGES = {"dlo.length": (0.45, 0.55), "dlo.damping_time": (0.02, 0.08)}


def short(scene):
    d = scene.to_dict()
    d["task"]["duration"] = 1.5  # 15 steps: several autoresets in the run below
    return rd.Scene.from_dict(d)


def test_the_vector_equals_the_environments_stepped_one_by_one(task1_scene):
    scene = short(task1_scene)
    n, steps = 4, 40
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, (steps, n, 3)).astype(np.float32)

    vec = TaskVectorEnv(n, scene=scene, randomize=RANGES)
    obs, _ = vec.reset(seed=10)
    vec_features, vec_rewards, vec_done = [obs["features"]], [], []
    for a in actions:
        obs, reward, terminated, truncated, info = vec.step(a)
        vec_features.append(obs["features"])
        vec_rewards.append(reward)
        vec_done.append(terminated | truncated)

    for i in range(n):
        env = TaskEnv(scene, randomize=RANGES)
        obs, _ = env.reset(seed=10 + i)
        np.testing.assert_array_equal(vec_features[0][i], obs["features"])
        done = False
        for k, a in enumerate(actions):
            if done:  # next-step autoreset: this step resets, its action is ignored
                obs, _ = env.reset()
                reward, done = 0.0, False
            else:
                obs, reward, terminated, truncated, _ = env.step(a[i])
                done = terminated or truncated
            np.testing.assert_array_equal(vec_features[k + 1][i], obs["features"])
            assert vec_rewards[k][i] == reward
            assert vec_done[k][i] == done
    assert np.array(vec_done).sum() >= n  # every environment reset at least once


def test_make_vec_builds_it_with_batched_spaces():
    vec = gym.make_vec("rapier_dlo/Reach-v0", num_envs=3, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=0)
    assert obs["features"].shape == (3, 10, 3)
    assert vec.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert reward.shape == (3,) and terminated.dtype == bool and info["error"].shape == (3,)
    vec.close()


def test_another_python_thread_runs_while_the_vector_steps(task1_scene):
    vec = TaskVectorEnv(8, scene=task1_scene, solver="Dense")
    vec.reset(seed=0)
    actions = np.zeros((8, 3), np.float32)
    counter = {"ticks": 0, "stop": False}

    def tick():
        while not counter["stop"]:
            counter["ticks"] += 1
            time.sleep(0.0005)

    thread = threading.Thread(target=tick)
    thread.start()
    time.sleep(0.01)
    before = counter["ticks"]
    start = time.perf_counter()
    steps = 0
    while time.perf_counter() - start < 0.5:
        vec.step(actions)
        steps += 1
    during = counter["ticks"] - before
    counter["stop"] = True
    thread.join()
    # With the GIL held through each step the thread would tick about once per step.
    assert during > 3 * steps, (during, steps)


def test_unseeded_environments_draw_different_ropes(task1_scene):
    vec = TaskVectorEnv(3, scene=task1_scene, randomize={"dlo.length": (0.45, 0.55)})
    obs, _ = vec.reset()
    tips = obs["features"][:, -1]
    assert len({tuple(t) for t in tips}) == 3
