"""rapier-dlo as a cosseratbench solver: found through the suite's entry point, scored by the
suite's own metrics against its references, and honest about what it cannot map."""

import numpy as np
import pytest

cosseratbench = pytest.importorskip("cosseratbench")

from cosseratbench.experiments.capstan import capstan, slide  # noqa: E402
from cosseratbench.experiments.cantilever import cantilever, tip_deflection_error  # noqa: E402
from cosseratbench.experiments.catenary import catenary, sag_error  # noqa: E402
from cosseratbench.experiments.crossing import crossing  # noqa: E402
from cosseratbench.experiments.twist import twist  # noqa: E402
from cosseratbench.experiments.pendulum import (  # noqa: E402
    amplitude_change,
    pendulum,
    period_error,
)
from cosseratbench.registry import load_solver  # noqa: E402
from cosseratbench.scenario import EndCondition, Material, Motion, Plane, Rod, Scenario  # noqa: E402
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
    # At the suite's finer resolution a 2.5 cm element is shorter than the 4 cm thick rod;
    # its links within a hairpin of each other must not push each other apart.
    trajectory = solver.run(scenario, n_elements=40, n_frames=101)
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


def test_the_twist_turns_each_rods_sliding_end_as_its_motion_says(solver):
    # Six rods, each clamped at its start and twisted at its end, which slides along the rod
    # under a load: the first the scene's DLO (its gripper on a rail), the others
    # `other_rods` driven by their motions' keyframes.
    scenario = twist.scenario
    trajectory = solver.run(scenario, n_elements=20, n_frames=11)
    assert len(trajectory.positions) == 6
    for rod, directors, positions in zip(
        scenario.rods, trajectory.directors, trajectory.positions
    ):
        # The last element's director turned about the rod's axis (x) as the motion's last
        # rotation says: the clamp holds it.
        start, end = directors[0, -1], directors[-1, -1]
        turned = np.arctan2(np.cross(start, end)[0], np.dot(start, end))
        target = rod.end_motion.rotation[-1][0]
        assert abs(np.angle(np.exp(1j * (turned - target)))) < 1e-3, (turned, target)
        # Held across its rail: the end stays on the rod's axis line.
        assert np.abs(positions[:, -1, 1:] - positions[0, -1, 1:]).max() < 1e-3


def test_what_the_adapter_cannot_map_is_unsupported_not_wrong(solver):
    # Only the scene's DLO can have its near end driven.
    still = Motion(times=(0.0, 1.0), displacement=((0.0,) * 3,) * 2, rotation=((0.0,) * 3,) * 2)
    material = Material(youngs_modulus=1e7, shear_modulus=1e7 / 3.0, density=1000.0)
    rods = tuple(
        Rod(
            centerline=((0.0, y, 0.0), (0.5, y, 0.0)),
            radius=0.005,
            material=material,
            start=EndCondition.CLAMPED,
            start_motion=still,
        )
        for y in (0.0, 0.2)
    )
    two_driven = Scenario(rods=rods, duration=1.0, quasi_static=True)
    with pytest.raises(NotImplementedError, match="near ends on 2 rods"):
        solver.run(two_driven, n_elements=10, n_frames=11)
    # The cantilever's radius is 2 cm: 60 elements of 1.7 cm are shorter than it.
    with pytest.raises(NotImplementedError, match="shorter than the rod's radius"):
        solver.run(cantilever.scenario, n_elements=60, n_frames=11)


def test_two_ropes_crossing_rest_one_on_the_other(solver):
    # The crossing's two pinned ropes: one a scene's DLO, the other its `other_rods[0]`.
    scenario = crossing.scenario
    trajectory = solver.run(scenario, n_elements=51, n_frames=9)
    assert len(trajectory.positions) == 2
    assert trajectory.positions[1].shape == (9, 52, 3)
    # The suite's own metrics: the lower rope holds the upper one up by the elastica's
    # force to within 5% (PyElastica's row 4e-3, MuJoCo's 5e-4), both ropes within 1e-3 rod
    # lengths of their shapes.
    assert crossing.metrics["lift_error"](scenario, trajectory) < 0.05
    assert crossing.metrics["shape_error"](scenario, trajectory) < 1e-3


def test_a_rope_over_a_cylinder_that_friction_holds_stays_put(solver):
    # The suite's default: the heavy side hangs 0.8 of the longest overhang that holds.
    scenario = capstan.scenario
    trajectory = solver.run(scenario, n_elements=100, n_frames=21)
    # The suite publishes 2.5 mm for MuJoCo and 14 cm for PyElastica here.
    assert slide(scenario, trajectory) < 2e-3
    # Resting on the cylinder, not sunk into it: each node's distance from its axis (y).
    nodes = trajectory.positions[0][-1]
    cylinder = scenario.obstacles[0]
    rope = scenario.rods[0]
    wrapped = nodes[:, 2] > 0.0
    from_axis = np.hypot(nodes[wrapped, 0], nodes[wrapped, 2])
    assert from_axis.min() > cylinder.radius + rope.radius - 2e-4


def test_a_rod_dropped_on_a_plane_comes_to_rest_on_it(solver):
    floor = Plane(point=(0.0, 0.0, -0.1), normal=(0.0, 0.0, 1.0), friction=0.5)
    rod = Rod(
        centerline=((0.0, 0.0, -0.08), (0.5, 0.0, -0.08)),
        radius=0.005,
        material=Material(youngs_modulus=1e7, shear_modulus=1e7 / 3.0, density=1000.0),
    )
    scenario = Scenario(
        rods=(rod,),
        obstacles=(floor,),
        duration=0.5,
        gravity=(0.0, 0.0, -9.81),
        quasi_static=True,
        self_contact=False,
    )
    trajectory = solver.run(scenario, n_elements=20, n_frames=11)
    heights = trajectory.positions[0][-1][:, 2] + 0.1
    # Fallen 2 cm and lying on the floor along its length, its axis one radius up.
    assert np.allclose(heights, rod.radius, atol=5e-4)


def test_a_driven_clamp_carries_the_rod_along_its_motion(solver):
    # A stiff rod clamped at its start, moved 10 cm and turned 45 degrees about z over 1 s,
    # then held for 1 s: it ends where the clamp's motion puts it, as a rigid body would.
    turn = np.pi / 4.0
    times = np.linspace(0.0, 1.0, 41)
    ease = 0.5 - 0.5 * np.cos(np.pi * times)
    motion = Motion(
        times=tuple(times),
        displacement=tuple((0.1 * e, 0.0, 0.0) for e in ease),
        rotation=tuple((0.0, 0.0, turn * e) for e in ease),
    )
    rod = Rod(
        centerline=((0.0, 0.0, 0.0), (0.5, 0.0, 0.0)),
        radius=0.005,
        material=Material(youngs_modulus=1e8, shear_modulus=1e8 / 3.0, density=1000.0),
        start=EndCondition.CLAMPED,
        start_motion=motion,
    )
    scenario = Scenario(rods=(rod,), duration=2.0, quasi_static=True, self_contact=False)
    trajectory = solver.run(scenario, n_elements=10, n_frames=21)
    start = rod.nodes(10)
    displacement, rotation = motion.pose(2.0)
    expected = displacement + start @ rotation.T
    assert np.abs(trajectory.positions[0][-1] - expected).max() < 1e-3
    # The material frame turned with it.
    assert np.allclose(trajectory.directors[0][-1], rod.directors(10) @ rotation.T, atol=1e-3)
