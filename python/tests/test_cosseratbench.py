"""rapier-dlo as a cosseratbench solver: found through the suite's entry point, scored by the
suite's own metrics against its references, and honest about what it cannot map."""

import pytest

cosseratbench = pytest.importorskip("cosseratbench")

from cosseratbench.experiments.cantilever import cantilever, tip_deflection_error  # noqa: E402
from cosseratbench.experiments.catenary import catenary, sag_error  # noqa: E402
from cosseratbench.experiments.crossing import crossing  # noqa: E402
from cosseratbench.experiments.pendulum import (  # noqa: E402
    amplitude_change,
    pendulum,
    period_error,
)
from cosseratbench.registry import load_solver  # noqa: E402
from cosseratbench.solver import Capability, Solver  # noqa: E402


@pytest.fixture(scope="module")
def solver():
    return load_solver("rapier-dlo")


def test_the_suite_finds_the_adapter_and_it_keeps_the_protocol(solver):
    assert isinstance(solver, Solver)
    assert solver.name == "rapier-dlo"
    # The joints do not shear: never claimed.
    assert Capability.SHEAR not in solver.capabilities
    settings = solver.settings(pendulum.scenario, n_elements=20, n_frames=101)
    assert settings["spring_integration"] == "SecondOrder"
    assert settings["kelvin_voigt_damping_time"] == 0.0
    quasi_static = solver.settings(cantilever.scenario, n_elements=20, n_frames=101)
    assert quasi_static["kelvin_voigt_damping_time"] > 0.0


def test_the_cantilever_bends_as_beam_theory_says(solver):
    scenario = cantilever.scenario
    trajectory = solver.run(scenario, n_elements=20, n_frames=101)
    assert trajectory.positions[0].shape == (101, 21, 3)
    assert trajectory.directors[0].shape == (101, 20, 3)
    # The suite's own metric: 7.4e-2 and 7.3e-2 for its MuJoCo and PyElastica rows.
    assert tip_deflection_error(scenario, trajectory) < 2e-3


def test_the_pendulum_keeps_its_swing_and_its_period(solver):
    scenario = pendulum.scenario
    trajectory = solver.run(scenario, n_elements=20, n_frames=201)
    assert abs(period_error(scenario, trajectory)) < 5e-4
    assert abs(amplitude_change(scenario, trajectory)) < 5e-4


def test_a_cable_pinned_at_both_ends_sags_as_the_elastic_catenary(solver):
    # The far end is pinned by a nail: a ball joint to the world at the tip.
    scenario = catenary.scenario
    trajectory = solver.run(scenario, n_elements=50, n_frames=51)
    ends = trajectory.positions[0][:, [0, -1]]
    # Both pins hold: the near one exactly (the multibody's fixed root), the far one to the
    # iterations of its joint.
    assert abs(ends[:, 0] - ends[0, 0]).max() < 1e-9
    assert abs(ends[:, 1] - ends[0, 1]).max() < 5e-4
    # The suite's default resolution; PyElastica's row there is 1.4e-4.
    assert sag_error(scenario, trajectory) < 1e-3


def test_what_the_adapter_cannot_map_is_unsupported_not_wrong(solver):
    with pytest.raises(NotImplementedError, match="2 rods"):
        solver.run(crossing.scenario, n_elements=20, n_frames=11)
    # The cantilever is 4 cm thick: 40 elements of 2.5 cm cannot be capsules.
    with pytest.raises(NotImplementedError, match="thick"):
        solver.run(cantilever.scenario, n_elements=40, n_frames=11)
