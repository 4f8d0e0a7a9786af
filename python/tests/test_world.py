"""The simulation from numpy: shapes, dtypes, snapshots, nails, bad input."""

import numpy as np
import pytest

import rapier_dlo as rd


@pytest.fixture
def world(task1_scene):
    return rd.World(task1_scene)


def test_arrays_have_the_documented_shapes_and_dtypes(world):
    assert world.features.shape == (10, 3) and world.features.dtype == np.float32
    assert world.feature_velocities.shape == (10, 3)
    assert world.gripper_poses.shape == (3,)
    assert world.link_poses.shape == (20, 7)
    assert world.command.shape == (3,)
    assert world.arc_lengths.shape == (10,)
    # Link quaternions are unit quaternions.
    np.testing.assert_allclose(np.linalg.norm(world.link_poses[:, 3:], axis=1), 1.0, atol=1e-5)


def test_a_scenes_other_rods_are_read_by_index_and_a_missing_one_is_refused():
    scene = rd.Scene.from_ron(
        "(other_rods: [(rod: (links: 12, length: 0.3, fixed_end: (0.1, -0.15, 0.1),"
        " direction: (0, 1, 0), shape: Straight))], settle_seconds: 0.5)",
        "two_rods",
    )
    world = rd.World(scene)
    assert world.other_rod_count == 1
    poses = world.other_rod_link_poses(0)
    assert poses.shape == (12, 7) and poses.dtype == np.float32
    # A cantilever clamped at (0.1, -0.15, 0.1) along y: its first link starts there.
    assert poses[0, :3] == pytest.approx([0.1, -0.15 + 0.0125, 0.1], abs=2e-3)
    with pytest.raises(IndexError, match=r"other_rods\[1\]"):
        world.other_rod_link_poses(1)
    assert world.link_poses.shape == (20, 7)


def test_a_lifted_gripper_lifts_the_far_end(world):
    before = world.features[-1].copy()
    for _ in range(10):
        applied = world.step(np.array([0.0, 0.0, 0.02]))
    np.testing.assert_allclose(applied, [0.0, 0.0, 0.02], atol=1e-7)
    assert world.features[-1][2] - before[2] == pytest.approx(0.02, abs=2e-3)
    assert world.time == pytest.approx(1.0, abs=1e-6)


def test_the_speed_limit_applies(world):
    applied = world.step([1.0, 0.0, 0.0])
    assert np.linalg.norm(applied) == pytest.approx(0.1, rel=1e-5)


@pytest.mark.parametrize(
    "command, message",
    [
        (np.zeros(2), r"command: expected shape \(3,\), got \(2,\)"),
        (np.zeros((1, 3)), r"command: expected shape \(3,\), got \(1, 3\)"),
        (np.array([0.0, np.nan, 0.0]), "command: value NaN at flat index 1 is not finite"),
        (np.array([0.0, np.inf, 0.0]), "not finite"),
        (np.array([0, 1, 0], dtype=np.int32), "floating-point array"),
        ("fast", "command"),
    ],
)
def test_a_bad_command_is_a_value_error_naming_the_argument(world, command, message):
    with pytest.raises(ValueError, match=message):
        world.step(command)
    # Nothing was lost: the world still steps.
    world.step([0.0, 0.0, 0.0])


def test_a_snapshot_restores_bit_for_bit(world):
    world.step([0.05, 0.0, 0.0])
    state = world.snapshot()
    commands = [[0.05, 0.02 * k, -0.01] for k in range(5)]
    for c in commands:
        world.step(c)
    first = (world.features.copy(), world.link_poses.copy(), world.time)
    world.restore(state)
    for c in commands:
        world.step(c)
    np.testing.assert_array_equal(first[0], world.features)
    np.testing.assert_array_equal(first[1], world.link_poses)
    assert first[2] == world.time


def test_step_many_runs_a_trajectory_as_step_does(world):
    trajectory = np.array([[0.05, 0.01 * k, 0.0] for k in range(8)], np.float32)
    other = world.fork()
    world.step_many(trajectory)
    for command in trajectory:
        other.step(command)
    np.testing.assert_array_equal(world.features, other.features)
    world.step_many([0.0, 0.0, 0.01], count=5)
    assert world.time == pytest.approx(1.3, abs=1e-6)
    with pytest.raises(ValueError, match=r"commands: expected shape \(N, 3\)"):
        world.step_many(np.zeros((4, 2), np.float32))


def test_a_fork_is_independent(world):
    fork = world.fork()
    fork.step([0.1, 0.0, 0.0])
    assert not np.array_equal(fork.features, world.features)
    world.step([0.1, 0.0, 0.0])
    np.testing.assert_array_equal(fork.features, world.features)


def test_a_nailed_feature_stays_while_the_gripper_moves(world):
    nail = world.nail_feature(3)
    for _ in range(20):
        world.step([0.0, 0.05, 0.0])
    assert world.nail_drift(nail) < 1e-3
    world.release(nail)
    with pytest.raises(ValueError, match="nail"):
        world.release(nail)
    with pytest.raises(ValueError, match="numbered from 1"):
        world.nail_feature(0)


def test_resets_rebuild_the_same_world_and_randomized_ropes_follow_their_seed(task1_scene):
    world = rd.World(task1_scene)
    start = world.features.copy()
    world.step([0.1, 0.0, 0.0])
    world.reset()
    np.testing.assert_array_equal(start, world.features)

    ranges = {"dlo.length": (0.45, 0.55)}
    a = rd.World(task1_scene, randomize=ranges, seed=7)
    b = rd.World(task1_scene, randomize=ranges, seed=7)
    c = rd.World(task1_scene, randomize=ranges, seed=8)
    np.testing.assert_array_equal(a.features, b.features)
    assert a.scene.to_dict()["dlo"]["length"] != c.scene.to_dict()["dlo"]["length"]
    with pytest.raises(ValueError, match="no such field"):
        rd.World(task1_scene, randomize={"dlo.lenght": (0.45, 0.55)})
    with pytest.raises(ValueError, match="low <= high"):
        rd.World(task1_scene, randomize={"dlo.length": (0.55, 0.45)})


def test_a_drawn_rope_change_is_the_benchmarks_own_and_scales_the_workspaces(task1_scene):
    base = task1_scene.to_dict()
    world = rd.World(task1_scene, randomize={"rope.length": (0.4, 0.4), "rope.stiffness": (0.25, 0.25)}, seed=1)
    drawn = world.scene.to_dict()
    assert drawn["dlo"]["length"] == pytest.approx(0.4)
    ratio = 0.4 / base["dlo"]["length"]
    fixed = base["dlo"]["fixed_end"]
    for axis in range(3):
        want = fixed[axis] + (base["collect"]["workspace"]["max"][axis] - fixed[axis]) * ratio
        assert drawn["collect"]["workspace"]["max"][axis] == pytest.approx(want, abs=1e-6)
    bending = base["dlo"]["stiffness"]["Rigidities"]["bending"]
    assert drawn["dlo"]["stiffness"]["Rigidities"]["bending"] == pytest.approx(0.25 * bending)
    with pytest.raises(ValueError, match="rope.mass"):
        rd.World(task1_scene, randomize={"rope.weight": (1.0, 2.0)})
    with pytest.raises(ValueError, match="`mass` = 0"):
        rd.World(task1_scene, randomize={"rope.mass": (0.0, 0.0)})


def test_invariants_report_now_worst_and_tolerances(world):
    inv = world.invariants()
    assert set(inv) == {"now", "worst", "tolerances"}
    assert inv["now"]["joint_gap_m"] < 1e-4
    assert inv["tolerances"]["joint_gap"] > 0


def test_a_broken_invariant_raises_simulation_error_and_the_world_needs_a_reset(task1_scene):
    d = task1_scene.to_dict()
    d["invariants"]["link_speed"] = 0.01
    world = rd.World(rd.Scene.from_dict(d))
    with pytest.raises(rd.SimulationError, match="link_speed|speed"):
        for _ in range(20):
            world.step([0.1, 0.0, 0.0])
    with pytest.raises(rd.SimulationError, match="reset"):
        world.step([0.0, 0.0, 0.0])
    world.reset()
    world.step([0.0, 0.0, 0.0])


def test_the_oracle_jacobian_predicts_a_small_motion(world):
    j = world.oracle_jacobian(5)
    assert j.shape == (3, 3)
    u = np.array([0.01, 0.0, 0.0], dtype=np.float32)
    before = world.features[4].copy()
    world.step(u)
    predicted = j @ u * world.control_period
    np.testing.assert_allclose(world.features[4] - before, predicted, atol=2e-4)


def test_a_gripper_pulled_past_the_rope_stalls_and_reads_its_tension(task1_scene):
    d = task1_scene.to_dict()
    d["gripper"]["workspace"] = None
    world = rd.World(rd.Scene.from_dict(d))
    assert world.gripper_wrenches.shape == (1, 6) and world.gripper_wrenches.dtype == np.float32
    assert world.tension.shape == (1,) and world.stalled == [False]
    # 3 s away from the clamp at full speed: 30 cm past the rope's reach, and no error.
    for _ in range(20):
        world.step([0.1, 0.0, 0.0])
    a_second_ago = world.gripper_poses[0]
    stalled_periods = 0
    for _ in range(10):
        world.step([0.1, 0.0, 0.0])
        stalled_periods += world.stalled[0]
    # Stalled over the last second but for its retries, one every seven or eight periods.
    assert stalled_periods >= 7
    assert world.time_at_limit[0] > 2.0
    # Commanded 10 cm further out over the last second, it moved under a tenth of that: now
    # and then it tries its command again, a few millimetres, and is pulled back.
    assert abs(world.gripper_poses[0] - a_second_ago) < 0.01 and world.command[0] > 0.0
    assert world.tension[0] == pytest.approx(np.linalg.norm(world.gripper_wrenches[0, :3]))
    assert world.tension[0] > 1.0
    np.testing.assert_array_equal(world.observation()["gripper_wrenches"], world.gripper_wrenches)
    # Eased off, it follows its command again.
    for _ in range(20):
        world.step([-0.05, 0.0, 0.0])
    assert world.stalled == [False]
    assert world.achieved_command[0] == pytest.approx(-0.05, abs=1e-4)
