"""Pickling, which subprocess vector environments and Ray workers rely on: scenes round-trip
equal, exceptions keep their type and message, an environment is rebuilt from its arguments."""

import pickle

import gymnasium as gym
import numpy as np
import pytest

import rapier_dlo as rd
from rapier_dlo.envs import TaskEnv


@pytest.mark.parametrize("name", rd.builtin_scene_names())
def test_every_builtin_scene_pickles_to_an_equal_scene(name):
    scene = rd.builtin_scene(name)
    assert pickle.loads(pickle.dumps(scene)) == scene


@pytest.mark.parametrize("error", [rd.SimulationError, rd.TrainingError])
def test_the_exceptions_pickle_with_their_type_and_message(error):
    again = pickle.loads(pickle.dumps(error("step 12: the joint gap reached 3 mm")))
    assert type(again) is error and str(again) == "step 12: the joint gap reached 3 mm"


def test_a_raised_simulation_error_pickles(task1_scene):
    d = task1_scene.to_dict()
    d["invariants"]["link_speed"] = 0.01
    world = rd.World(rd.Scene.from_dict(d))
    with pytest.raises(rd.SimulationError) as raised:
        for _ in range(50):
            world.step([0.1, 0.0, 0.0])
    again = pickle.loads(pickle.dumps(raised.value))
    assert isinstance(again, rd.SimulationError) and str(again) == str(raised.value)


def test_an_unpickled_environment_runs_the_same_episodes(task1_scene):
    env = TaskEnv(task1_scene, randomize={"dlo.length": (0.45, 0.55)}, goal_offset=((-0.01, 0.01),) * 3,
                  tension_weight=0.2)
    env.reset(seed=4)
    again = pickle.loads(pickle.dumps(env))
    with pytest.raises(RuntimeError, match="reset"):
        again.step(np.zeros(3, np.float32))  # unpickled unreset
    actions = np.random.default_rng(0).uniform(-1, 1, (20, 3)).astype(np.float32)
    for e in (env, again):
        e.reset(seed=7)
    for a in actions:
        obs, reward, *_ = env.step(a)
        obs_again, reward_again, *_ = again.step(a)
        np.testing.assert_array_equal(obs["features"], obs_again["features"])
        assert reward == reward_again


def test_a_registered_environment_pickles_through_its_wrappers():
    env = gym.make("rapier_dlo/Reach-v0")
    again = pickle.loads(pickle.dumps(env))
    obs, _ = env.reset(seed=1)
    obs_again, _ = again.reset(seed=1)
    np.testing.assert_array_equal(obs["goal"], obs_again["goal"])
