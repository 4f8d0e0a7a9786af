"""Controllers from numpy: the adaptive controller and the benchmark's estimators."""

import numpy as np
import pytest

import rapier_dlo as rd


def drive(world, controller, feature, position, steps):
    goal = {"feature": feature, "position": np.asarray(position, np.float32)}
    errors = []
    for _ in range(steps):
        u = controller.command(world.observation(), goal)
        world.step(u)
        errors.append(float(np.linalg.norm(world.features[feature - 1] - position)))
    return errors


def test_the_adaptive_controller_brings_the_feature_to_its_goal(task1_scene, task1_model):
    world = rd.World(task1_scene)
    controller = rd.Controller.adaptive(task1_model, scene=task1_scene)
    goal = [0.155, 0.04, 0.16]  # task 1
    start = float(np.linalg.norm(world.features[4] - goal))
    errors = drive(world, controller, 5, goal, 400)
    assert errors[-1] < 0.005 < start, (start, errors[-1])
    assert controller.updates > 0 and controller.model_error is not None
    assert controller.jacobian(5, world.features, world.gripper_poses).shape == (3, 3)


def test_the_update_switch_stops_and_restarts_the_online_updates(task1_scene, task1_model):
    # Starts with the update on: this scene's model alone pulls the gripper's weld open in
    # 1.4 s (a poor model draw, docs/studies.md), and the update is what keeps it working.
    world = rd.World(task1_scene)
    controller = rd.Controller.adaptive(task1_model, online_update=True)
    drive(world, controller, 5, [0.155, 0.04, 0.16], 20)
    updates = controller.updates
    assert updates > 0 and controller.online_update is True
    controller.set_online_update(False)
    drive(world, controller, 5, [0.155, 0.04, 0.16], 20)
    assert controller.updates == updates and controller.online_update is False
    controller.set_online_update(True)
    drive(world, controller, 5, [0.17, 0.02, 0.18], 20)
    assert controller.updates > updates


@pytest.mark.parametrize("kind", ["broyden", "least-squares", "diminishing-rigidity"])
def test_every_estimator_reduces_the_error(task1_scene, kind):
    world = rd.World(task1_scene)
    controller = rd.Controller.named(kind, world)
    goal = [0.155, 0.04, 0.16]  # task 1
    start = float(np.linalg.norm(world.features[4] - goal))
    errors = drive(world, controller, 5, goal, 400)
    assert min(errors) < 0.5 * start, (kind, start, min(errors))
    assert controller.name


def test_the_oracle_with_its_jacobian_reaches_the_goal(task1_scene):
    world = rd.World(task1_scene)
    controller = rd.Controller.named("oracle", world)
    goal = {"feature": 5, "position": np.array([0.155, 0.04, 0.16])}
    for _ in range(200):
        controller.set_jacobian(world.oracle_jacobian(5))
        world.step(controller.command(world.observation(), goal))
    assert np.linalg.norm(world.features[4] - goal["position"]) < 0.005


@pytest.mark.parametrize("kind", ["broyden", "least-squares", "diminishing-rigidity", "oracle"])
def test_every_estimator_servos_two_six_dof_grippers_towards_a_shape(kind):
    scene = rd.builtin_scene("dual_arm_shape")
    world = rd.World(scene)
    # The shape after the grippers moved a little together and up: reachable by construction.
    target = world.fork()
    command = np.zeros(12, np.float32)
    command[[0, 2]] = [0.02, 0.01]
    command[[6, 8]] = [-0.02, 0.01]
    for _ in range(20):
        target.step(command)
    goal = {"features": list(range(1, 11)), "positions": target.features}
    controller = rd.Controller.named(kind, world)
    start = float(np.linalg.norm(world.features - target.features, axis=1).max())
    for _ in range(60):
        if kind == "oracle":
            controller.set_jacobian(world.oracle_jacobian(list(range(1, 11))))
        world.step(controller.command(world.observation(), goal))
    end = float(np.linalg.norm(world.features - target.features, axis=1).max())
    assert end < 0.5 * start, (kind, start, end)
    if kind != "oracle":
        assert controller.jacobian(3, world.features, world.gripper_poses).shape[1] == 12


def test_bad_observations_goals_and_names_are_value_errors(task1_scene, task1_model):
    world = rd.World(task1_scene)
    controller = rd.Controller.adaptive(task1_model)
    obs = world.observation()
    with pytest.raises(ValueError, match="feature"):
        controller.command(obs, {"feature": 11, "position": [0, 0, 0]})
    with pytest.raises(ValueError, match="goal"):
        controller.command(obs, {"position": [0, 0, 0]})
    with pytest.raises(ValueError, match="period"):
        controller.command({k: v for k, v in obs.items() if k != "period"}, {"feature": 1, "position": [0, 0, 0]})
    bad = dict(obs, features=np.zeros((4, 3), np.float32), feature_velocities=np.zeros((4, 3), np.float32))
    with pytest.raises(ValueError, match="features"):
        controller.command(bad, {"feature": 1, "position": [0, 0, 0]})
    with pytest.raises(ValueError, match="known"):
        rd.Controller.named("psychic", world)
    with pytest.raises(ValueError, match="model"):
        rd.Controller.named("adaptive", world)
    with pytest.raises(ValueError, match="estimates its own"):
        controller.set_jacobian(np.eye(3))


def test_a_task_run_returns_its_summary_and_log(task1_scene, task1_model):
    run = rd.run_task(task1_scene, model=task1_model)
    summary, log = run["summary"], run["log"]
    assert summary["time_to_goal_s"] is not None and summary["final_error_m"] < 0.005
    assert log["features"].shape == (len(log["t"]), 10, 3)
    controller = rd.Controller.named("broyden", rd.World(task1_scene))
    by_hand = rd.run_task(task1_scene, controller=controller)
    assert by_hand["summary"]["controller"] == controller.name
    assert by_hand["summary"]["final_error_m"] < 0.01


def test_the_benchmark_runs_from_python_and_returns_its_cells(task1_scene, task1_model):
    result = rd.run_benchmark(
        task1_scene,
        controllers=["adaptive", "diminishing-rigidity"],
        variants=["nominal"],
        targets=2,
        models=[(5.0, task1_model)],
        seeds=1,
    )
    summary, runs = result["summary"], result["runs"]
    assert result["info"]["settings"]["seeds"] == 1 and result["info"]["revision"]
    assert summary["controllers"] == ["adaptive", "diminishing-rigidity"]
    cell = summary["cells"][0]
    low, high = cell["success_rate_interval"]
    assert low <= cell["success_rate"] <= high
    assert summary["variants"] == ["nominal"]
    assert {r["task"] for r in runs} == {"fixed_target", "path"}
    assert sum(r["success"] for r in runs) >= 1
    with pytest.raises(ValueError, match="psychic"):
        rd.run_benchmark(task1_scene, controllers=["psychic"])
    with pytest.raises(ValueError, match="seeds"):
        rd.run_benchmark(task1_scene, seeds=0)
