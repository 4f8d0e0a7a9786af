"""Shared fixtures: the paper's task 1 scene (a 0.5 m, 20-link rope, 10 features) and a model
trained on 5 minutes of its open-loop data, as the task runs use; both take seconds."""

import pytest

import rapier_dlo as rd


@pytest.fixture(scope="session")
def task1_scene() -> rd.Scene:
    return rd.builtin_scene("task1_fixed_target")


@pytest.fixture(scope="session")
def task1_data(task1_scene) -> rd.Dataset:
    return rd.collect(task1_scene, 5.0)


@pytest.fixture(scope="session")
def task1_model(task1_data, task1_scene) -> rd.Model:
    model, _ = rd.train(task1_data, scene=task1_scene)
    return model
