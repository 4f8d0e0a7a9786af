"""The gymnasium environments: the checker, spaces, seeding, termination, rendering."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import FlattenObservation

import rapier_dlo as rd
from rapier_dlo.envs import ENVIRONMENTS, TaskEnv


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_every_registered_environment_passes_the_checker(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
    assert (frame < 250).any(axis=2).mean() > 0.01  # something was drawn
    env.close()


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_the_registered_time_limit_is_where_the_task_truncates(env_id):
    env = gym.make(env_id)
    assert gym.spec(env_id).max_episode_steps == env.unwrapped.native.max_steps > 0
    env.close()


def test_the_flattening_wrapper_works():
    env = FlattenObservation(gym.make("rapier_dlo/Reach-v0"))
    obs, _ = env.reset(seed=0)
    assert obs.ndim == 1 and env.observation_space.contains(obs)
    obs, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)


def rollout(env, seed, steps):
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs["features"].copy()]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(
            rng.uniform(-1.0, 1.0, 3).astype(np.float32)
        )
        out.append(obs["features"].copy())
        if terminated or truncated:
            break
    return np.array(out)


def test_reset_with_a_seed_is_reproducible_bit_for_bit(task1_scene):
    env = TaskEnv(task1_scene, randomize={"dlo.length": (0.45, 0.55), "dlo.stiffness.Rigidities.bending": (0.005, 0.02)})
    a, b = rollout(env, 5, 30), rollout(env, 5, 30)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, rollout(env, 6, 30))


def oracle_step(env, controller):
    goal = env.native.controller_goal()
    controller.set_jacobian(env.native.oracle_jacobian(goal["feature"]))
    command = controller.command(env.native.controller_observation(), goal)
    return env.step(env.to_action(command))


def test_the_goal_terminates_and_the_time_limit_truncates(task1_scene):
    env = TaskEnv(task1_scene)
    env.reset(seed=0)
    controller = rd.Controller.given()
    for _ in range(env.native.max_steps):
        obs, reward, terminated, truncated, info = oracle_step(env, controller)
        assert reward == pytest.approx(-info["error"])
        if terminated or truncated:
            break
    assert terminated and info["is_success"] and info["error"] < env.native.tolerance
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, np.float32))

    env.reset(seed=0)
    for k in range(env.native.max_steps):
        _, _, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
        assert not terminated
    assert truncated and k + 1 == 400


def _an_episode_that_breaks(scene_dict):
    """Task 1 with a link speed bound no motion keeps, driven until it breaks: the last
    step's reward, whether it terminated, and its info."""
    d = dict(scene_dict, invariants=dict(scene_dict["invariants"], link_speed=0.01))
    env = TaskEnv(rd.Scene.from_dict(d))
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, _, info = env.step(np.array([1.0, 0, 0], np.float32))
        if terminated:
            break
    return reward, terminated, info


def test_a_physics_failure_terminates_with_the_reason(task1_scene):
    _, terminated, info = _an_episode_that_breaks(task1_scene.to_dict())
    assert terminated and "speed" in info["failure"] and not info["is_success"]


def test_breaking_the_rope_never_scores_better_than_carrying_on(task1_scene):
    # The failure is charged its error for every step the episode had left: its last reward
    # is what holding that error to the task's duration would have earned.
    d = task1_scene.to_dict()
    reward, _, info = _an_episode_that_breaks(d)
    assert "failure" in info
    steps_left = round(d["task"]["duration"] * d["control_rate_hz"]) - info["steps"]
    assert steps_left > 300
    assert info["reward_failure"] == pytest.approx(-info["error"] * steps_left)
    assert reward == pytest.approx(-info["error"] * (1 + steps_left))
    terms = info["reward_error"] + info["reward_tension"] + info["reward_failure"]
    assert reward == pytest.approx(terms, rel=1e-12)


def test_a_sequence_nails_its_target_and_moves_to_the_next():
    # A wider tolerance than the task's, so that the oracle's servo (not the task's adaptive
    # controller) nails the first target quickly: this tests the nailing, not the controller.
    d = rd.builtin_scene("task3_u_shape").to_dict()
    d["task"]["tolerance"] = 0.02
    env = TaskEnv(rd.Scene.from_dict(d))
    obs, _ = env.reset(seed=0)
    first_goal = obs["goal"].copy()
    controller = rd.Controller.given()
    for _ in range(env.native.max_steps):
        obs, _, terminated, truncated, info = oracle_step(env, controller)
        if "nailed" in info or terminated or truncated:
            break
    assert info.get("nailed") == 0 and info["active_target"] == 1, info
    assert not np.array_equal(obs["goal"], first_goal)
    assert env.native.controller_observation()["features"].shape == (10, 3)


def test_a_routing_environments_success_requires_the_route():
    # The routing scene with its goal where the 8th feature already is: within tolerance from
    # the start, but the settled cable is not routed around the pegs, so the task is not done.
    # Without the route the same goal is done at once.
    d = rd.builtin_scene("task_routing").to_dict()
    obs, _ = TaskEnv(rd.Scene.from_dict(d)).reset(seed=0)
    d["task"]["kind"] = {"FixedTarget": {"feature": 8, "position": obs["features"][7].tolist()}}
    routed = TaskEnv(rd.Scene.from_dict(d))
    routed.reset(seed=0)
    for _ in range(3):
        _, _, terminated, _, info = routed.step(np.zeros(3, np.float32))
        assert info["error"] < routed.native.tolerance
        assert not terminated and not info["is_success"]
    d["task"]["route"] = []
    plain = TaskEnv(rd.Scene.from_dict(d))
    plain.reset(seed=0)
    _, _, terminated, _, info = plain.step(np.zeros(3, np.float32))
    assert terminated and info["is_success"]


def test_bad_actions_and_options_are_value_errors():
    env = gym.make("rapier_dlo/Reach-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(4, np.float32))
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([np.nan, 0, 0], np.float32))
    with pytest.raises(ValueError, match="render_mode"):
        TaskEnv(render_mode="human")
    with pytest.raises(ValueError, match="no such field"):
        env.reset(seed=0, options={"randomize": {"dlo.colour": (0, 1)}})
    with pytest.raises(ValueError, match="task"):
        TaskEnv(rd.Scene())


def test_a_taut_rope_is_a_state_with_its_tension_in_info_and_reward(task1_scene):
    d = task1_scene.to_dict()
    d["gripper"]["workspace"] = None
    scene = rd.Scene.from_dict(d)
    plain, charged = TaskEnv(scene), TaskEnv(scene, tension_weight=0.5)
    plain.reset(seed=0)
    charged.reset(seed=0)
    stalled = 0
    for _ in range(40):
        away = np.array([1.0, 0.0, 0.0], np.float32)
        _, reward, terminated, truncated, info = plain.step(away)
        _, charged_reward, *_, charged_info = charged.step(away)
        # Pulling the rope taut ends nothing.
        assert not terminated and "failure" not in info
        stalled += info["stalled"]
        assert info["tension"] >= 0.0 and info["reward_tension"] == 0.0
        assert charged_info["reward_tension"] == pytest.approx(-0.5 * info["tension"])
        assert charged_reward == pytest.approx(reward - 0.5 * info["tension"])
        terms = ("reward_error", "reward_tension", "reward_failure")
        assert charged_reward == pytest.approx(sum(charged_info[t] for t in terms), rel=1e-12)
        assert charged_info["reward_error"] == -charged_info["error"]
    assert stalled > 20


@pytest.mark.parametrize("weight", [-1.0, float("nan")])
def test_a_bad_tension_weight_is_a_value_error(task1_scene, weight):
    with pytest.raises(ValueError, match="tension_weight"):
        TaskEnv(task1_scene, tension_weight=weight)


def test_actions_are_normalised_to_the_speed_limit_and_clipped_there(task1_scene):
    env = TaskEnv(task1_scene)
    assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()
    limit = task1_scene.to_dict()["gripper"]["speed_limit"]
    np.testing.assert_array_equal(env.action_scale, np.full(3, limit, np.float32))
    # Action 1 commands the speed limit: the gripper moves one limit's period along y.
    start, _ = env.reset(seed=0)
    obs, *_ = env.step(np.array([0.0, 1.0, 0.0], np.float32))
    moved = obs["gripper_poses"] - start["gripper_poses"]
    np.testing.assert_allclose(moved, [0.0, limit * task1_scene.control_period, 0.0], atol=1e-6)
    # Beyond [-1, 1] an action is clipped, so it commands what 1 does, to the last bit.
    env.reset(seed=0)
    clipped, *_ = env.step(np.array([0.0, 7.0, 0.0], np.float32))
    np.testing.assert_array_equal(clipped["features"], obs["features"])
    # A controller's physical command becomes the action that commands it.
    np.testing.assert_allclose(env.to_action([0.5 * limit, -limit, 9.0]), [0.5, -1.0, 1.0])


def test_the_goals_features_are_numbered_from_1_as_the_controllers_goal(task1_scene):
    env = TaskEnv(task1_scene)
    obs, _ = env.reset(seed=0)
    feature = task1_scene.to_dict()["task"]["kind"]["FixedTarget"]["feature"]
    assert obs["target"].tolist() == [feature] == [env.native.controller_goal()["feature"]]
    shape = TaskEnv("dual_arm_shape")
    obs, _ = shape.reset(seed=0)
    assert obs["target"].tolist() == shape.native.controller_goal()["features"]
    assert obs["target"].min() == 1


def test_the_goal_error_is_where_each_target_still_has_to_go(task1_scene):
    for env in (TaskEnv(task1_scene), TaskEnv("dual_arm_shape")):
        obs, _ = env.reset(seed=3)
        for _ in range(3):
            rows = obs["features"][obs["target"] - 1]
            np.testing.assert_allclose(obs["goal_error"], obs["goal"] - rows, atol=1e-7)
            obs, *_, info = env.step(env.action_space.sample())
        largest = np.linalg.norm(obs["goal_error"], axis=1).max()
        assert info["error"] == pytest.approx(largest, abs=1e-6)


def test_the_seed_draws_the_goal_offset_and_the_rope_stays_settled(task1_scene):
    offset = ((-0.02, 0.02), (-0.01, 0.01), (0.0, 0.03))
    env = TaskEnv(task1_scene, goal_offset=offset)
    plain = TaskEnv(task1_scene)
    nominal = np.array(task1_scene.to_dict()["task"]["kind"]["FixedTarget"]["position"])
    goals = []
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        plain_obs, _ = plain.reset(seed=seed)
        # Only the goal moved: the same settled rope (the base world forked, not rebuilt).
        np.testing.assert_array_equal(obs["features"], plain_obs["features"])
        d = obs["goal"][0] - nominal
        assert all(low - 1e-6 <= x <= high + 1e-6 for x, (low, high) in zip(d, offset)), d
        assert info["error"] == pytest.approx(np.linalg.norm(obs["features"][4] - obs["goal"][0]), abs=1e-6)
        # The goal a controller is given, and the episode's scene, moved with it.
        np.testing.assert_array_equal(env.native.controller_goal()["position"], obs["goal"][0])
        scene_goal = env.native.scene.to_dict()["task"]["kind"]["FixedTarget"]["position"]
        np.testing.assert_allclose(scene_goal, obs["goal"][0])
        goals.append(obs["goal"][0].copy())
    assert len({tuple(g) for g in goals}) == 8
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(again["goal"][0], goals[3])


def test_a_path_and_a_shape_move_whole():
    d = rd.builtin_scene("task2_cylinder_path").to_dict()
    waypoints = np.array([w[1] for w in d["task"]["kind"]["Path"]["waypoints"]])
    env = TaskEnv("task2_cylinder_path", goal_offset=((0.0, 0.0), (0.0, 0.0), (0.01, 0.02)))
    env.reset(seed=1)
    moved = env.native.scene.to_dict()["task"]["kind"]["Path"]["waypoints"]
    shift = np.array([w[1] for w in moved]) - waypoints
    np.testing.assert_allclose(shift, np.broadcast_to(shift[0], shift.shape), atol=1e-6)
    assert 0.01 - 1e-6 <= shift[0, 2] <= 0.02 + 1e-6 and shift[0, 0] == shift[0, 1] == 0.0


@pytest.mark.parametrize(
    "offset", [((0.0, 0.1),) * 2, ((0.1, 0.0),) * 3, ((0.0, float("nan")),) * 3, ((0.0,),) * 3]
)
def test_a_bad_goal_offset_is_a_value_error(task1_scene, offset):
    with pytest.raises(ValueError, match="goal_offset"):
        TaskEnv(task1_scene, goal_offset=offset)


def test_the_observation_space_bounds_the_goal_and_the_quaternions(task1_scene):
    env = TaskEnv(task1_scene, goal_offset=((-0.02, 0.02),) * 3)
    goal = env.observation_space["goal"]
    nominal = np.array(task1_scene.to_dict()["task"]["kind"]["FixedTarget"]["position"])
    np.testing.assert_allclose(goal.low[0], nominal - 0.02, atol=1e-5)
    np.testing.assert_allclose(goal.high[0], nominal + 0.02, atol=1e-5)
    dual = TaskEnv("dual_arm_shape", goal_offset=((-0.01, 0.01),) * 3)
    poses = dual.observation_space["gripper_poses"]
    assert np.isinf(poses.high[[0, 1, 2, 7, 8, 9]]).all()
    np.testing.assert_allclose(poses.high[[3, 4, 5, 6, 10, 11, 12, 13]], 1.0, atol=1e-5)
    # Random actions in every direction: every observation stays in the space.
    rng = np.random.default_rng(0)
    for e in (env, dual):
        obs, _ = e.reset(seed=0)
        for _ in range(60):
            action = rng.choice([-1.0, 1.0], e.action_space.shape).astype(np.float32)
            obs, _, terminated, truncated, _ = e.step(action)
            assert e.observation_space.contains(obs)
            if terminated or truncated:
                break
    # A randomised task field leaves the goal unbounded.
    loose = TaskEnv(task1_scene, randomize={"task.kind.FixedTarget.position.2": (0.1, 0.2)})
    assert np.isinf(loose.observation_space["goal"].high).all()
    obs, _ = loose.reset(seed=0)
    assert 0.1 <= obs["goal"][0, 2] <= 0.2


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_a_registered_environments_seed_draws_its_goal(env_id):
    env = gym.make(env_id)
    goals = [env.reset(seed=seed)[0]["goal"] for seed in range(3)]
    assert not np.array_equal(goals[0], goals[1]) and not np.array_equal(goals[1], goals[2])
    np.testing.assert_array_equal(env.reset(seed=1)[0]["goal"], goals[1])
    env.close()
