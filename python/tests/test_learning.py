"""Collection, data files, training and models from numpy."""

import json

import numpy as np
import pytest

import rapier_dlo as rd


def test_collected_data_has_the_documented_arrays(task1_data):
    n = len(task1_data)
    assert n == 3000  # five minutes at 10 Hz
    assert task1_data.features.shape == (n, 10, 3)
    assert task1_data.feature_velocities.shape == (n, 10, 3)
    assert task1_data.commands.shape == (n, 3)
    assert task1_data.poses.shape == (n, 3)
    assert task1_data.t.shape == (n,) and task1_data.episode.shape == (n,)
    assert task1_data.meta["m"] == 10 and task1_data.meta["n"] == 3
    assert np.abs(task1_data.commands).max() > 0.01


def test_a_data_set_round_trips_through_its_files(task1_data, tmp_path):
    path = tmp_path / "data.csv"
    task1_data.save(path)
    again = rd.Dataset.load(path)
    np.testing.assert_array_equal(again.features, task1_data.features)
    np.testing.assert_array_equal(again.commands, task1_data.commands)
    assert again.meta == task1_data.meta


def test_a_corrupt_data_file_is_refused_naming_it(task1_data, tmp_path):
    path = tmp_path / "data.csv"
    task1_data.save(path)
    lines = path.read_text().splitlines()
    lines[3] = lines[3].replace(",", ",x", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="data.csv"):
        rd.Dataset.load(path)
    with pytest.raises(OSError):
        rd.Dataset.load(tmp_path / "none.csv")


def test_external_arrays_make_a_data_set_and_wrong_shapes_are_refused(task1_data):
    d = rd.Dataset.from_arrays(
        task1_data.features,
        task1_data.feature_velocities,
        task1_data.commands,
        task1_data.poses,
        sample_period=0.1,
    )
    assert len(d) == len(task1_data) and d.meta["source"]["External"]
    with pytest.raises(ValueError, match="commands"):
        rd.Dataset.from_arrays(
            task1_data.features, task1_data.feature_velocities,
            task1_data.commands[:, :2], task1_data.poses, sample_period=0.1,
        )
    with pytest.raises(ValueError, match="grippers"):
        rd.Dataset.from_arrays(
            task1_data.features, task1_data.feature_velocities,
            task1_data.commands, task1_data.poses, sample_period=0.1, grippers=["Claw"],
        )


def test_a_trained_model_predicts_held_out_motion_better_than_nothing(task1_scene, task1_model):
    held_out = rd.collect(task1_scene, 0.5, seed=99)
    metrics = task1_model.evaluate(held_out, 5)
    # Relative RMS error of the predicted target velocity; 1.0 is predicting zero.
    assert metrics["ydot_rel_rms_target"] < 0.3, metrics
    assert metrics["samples"] == len(held_out)


def test_jacobians_are_batched_over_leading_axes(task1_model, task1_data):
    x, r = task1_data.features[:6], task1_data.poses[:6]
    batch = task1_model.jacobians(x.reshape(2, 3, 10, 3), r.reshape(2, 3, 3))
    assert batch.shape == (2, 3, 10, 3, 3)
    one = task1_model.jacobians(x[4], r[4])
    assert one.shape == (10, 3, 3)
    np.testing.assert_allclose(batch[1, 1], one, rtol=1e-6, atol=1e-7)
    # The model's Jacobians predict the recorded motion: J @ rdot ~ xdot.
    pred = np.einsum("nijc,nc->nij", task1_model.jacobians(task1_data.features, task1_data.poses), task1_data.commands)
    err = np.linalg.norm(pred - task1_data.feature_velocities) / np.linalg.norm(task1_data.feature_velocities)
    assert err < 0.3


def test_a_model_round_trips_and_refuses_other_dimensions(task1_model, task1_data, tmp_path):
    task1_model.save(tmp_path / "model.ron")
    again = rd.Model.load(tmp_path / "model.ron")
    np.testing.assert_array_equal(
        again.jacobians(task1_data.features[:3], task1_data.poses[:3]),
        task1_model.jacobians(task1_data.features[:3], task1_data.poses[:3]),
    )
    # JSON for tools without a RON parser: the same fields.
    task1_model.save(tmp_path / "model.json")
    fields = json.loads((tmp_path / "model.json").read_text())
    assert (fields["m"], fields["n"], fields["q"]) == (10, 3, task1_model.neurons)
    with pytest.raises(ValueError, match=r"features: expected shape \(\.\.\., 10, 3\)"):
        task1_model.jacobians(np.zeros((4, 3), np.float32))
    other = rd.Dataset.from_arrays(
        np.zeros((4, 7, 3)), np.zeros((4, 7, 3)), np.zeros((4, 3)), np.zeros((4, 3)), 0.1
    )
    with pytest.raises(ValueError, match="dimension m"):
        task1_model.evaluate(other, 1)
    (tmp_path / "bad.ron").write_text("(format_version: 99)")
    with pytest.raises(ValueError, match="bad.ron"):
        rd.Model.load(tmp_path / "bad.ron")


def test_training_settings_override_the_scene_and_are_checked(task1_data, task1_scene):
    model, report = rd.train(task1_data, scene=task1_scene, settings={"neurons": 8, "epochs": 3})
    assert model.neurons == 8 and len(report["epoch_loss"]) == 3
    with pytest.raises(ValueError, match="epochs"):
        rd.train(task1_data, settings={"epochs": 0})
    with pytest.raises(ValueError, match="neuronz"):
        rd.train(task1_data, settings={"neuronz": 8})
    with pytest.raises(ValueError, match="too few"):
        rd.train(rd.Dataset.from_arrays(
            np.zeros((4, 5, 3)), np.zeros((4, 5, 3)), np.zeros((4, 3)), np.zeros((4, 3)), 0.1
        ), settings={"neurons": 8})


def test_any_representation_and_gripper_layout_trains():
    dual = rd.builtin_scene("dual_arm_shape")
    data = rd.collect(dual, 0.5)
    assert data.commands.shape[1] == 12 and data.poses.shape[1] == 14  # 2 x (position + quaternion)
    model, _ = rd.train(data, scene=dual, settings={"epochs": 5, "neurons": 16})
    assert model.n == 12 and model.grippers == ["SixDof", "SixDof"]
    assert model.jacobians(data.features[:2], data.poses[:2]).shape == (2, 10, 3, 12)
    relative, _ = rd.train(data, scene=dual, settings={"epochs": 5, "neurons": 16, "input": "Relative"})
    assert relative.input == "Relative" and relative.prior == "None"
    # Far from every training shape a model on a prior predicts the prior's Jacobian, not zero.
    on_prior, _ = rd.train(data, scene=dual, settings={
        "epochs": 5, "neurons": 16, "prior": "DiminishingRigidity", "angular_by_length": True})
    assert on_prior.prior == "DiminishingRigidity"
    far = data.features[:1] + 50.0
    poses = data.poses[:1].copy()
    poses[:, [0, 1, 2, 7, 8, 9]] += 50.0
    assert np.abs(relative.jacobians(far, poses)).max() > 0  # relative input: shape, not place
    assert np.abs(model.jacobians(far, poses)).max() < 1e-6
    held = on_prior.jacobians(far, poses)[0, 9]  # the far end, held by gripper 2
    assert held[0, 6] > 0.5 and np.allclose(held[:, 6:9], held[0, 6] * np.eye(3), atol=1e-5)
