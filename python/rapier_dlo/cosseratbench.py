"""rapier-dlo as a solver of the cosseratbench rod benchmark suite.

Registered under the entry point group ``cosseratbench.solvers`` as ``rapier-dlo``, so that
``cosseratbench run -s rapier-dlo -o DIR EXPERIMENT`` runs it beside the suite's own
adapters. Install the suite with the extra: ``pip install ./python[cosseratbench]``.

A scenario's rod becomes a rapier-dlo scene: ``n_elements`` capsule links with the rod's
bending (``E I``), twisting (``G J``) and axial (``E A``) rigidities and its mass, gravity
as the scenario gives it, and its ends as rapier-dlo holds them. Every numerical choice is
one rule, the same for every experiment (:meth:`RapierDloSolver.settings` reports it):

- the time step resolves the slowest mode with 400 steps a period, and is never longer
  than 1/240 s or the frame interval, times the ``time_step_scale`` option;
- a dynamic scenario (``quasi_static`` false) uses ``SecondOrder`` springs and no damping;
- a quasi-static one uses backward-Euler springs and a Kelvin-Voigt damping time of
  ``2 / omega`` for the slowest mode's ``omega``, which damps that mode critically and the
  faster ones more;
- a run has diverged when a link moves faster than twice what a fall lasting the whole
  scenario reaches (at least the scenes' 10 m/s), or breaks another of the scene's invariants.

Obstacles become scene obstacles: a cylinder a scene ``Cylinder`` turned onto its axis, a
plane the top face of a ``Table`` a hundred rod lengths across, each with the friction the
suite means against the rod (the larger of the two coefficients).

What the adapter cannot map raises ``NotImplementedError`` naming it, which the suite
reports as unsupported: driven near ends on two rods, a driven near end that slides, elements
shorter than the rod's radius.

Several rods become one scene: the rod whose near end is driven (or else the first driven or
loaded rod, or else the first) is the scene's ``dlo``, the others its ``other_rods``, each
touching the rest.

A driven clamp of the DLO is a 6-DoF gripper commanded, step by step, with the displacement
and the turn the motion makes over the step divided by it, which a kinematic gripper
integrates exactly. A driven clamp of another rod is that rod's ``drive``: the motion's own
keyframes, which rapier-dlo interpolates as the suite does. An end that slides along an axis
is held on a rail along it (``slides_along``), and loads act on the ends they name.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from cosseratbench.scenario import Cylinder, End, EndCondition, Motion, Plane, Rod, Scenario
from cosseratbench.solver import Capability, Diverged
from cosseratbench.trajectory import Trajectory

from rapier_dlo import Scene, SimulationError, World

#: Steps per period of the slowest mode.
STEPS_PER_SLOWEST_PERIOD = 400
#: The longest step, s: the scenes' own 1/60 s resolves a rope in a gripper, not a vibration.
LONGEST_STEP = 1.0 / 240.0
#: The scenes' default link speed invariant, m/s.
DEFAULT_SPEED_LIMIT = 10.0
#: A scenario's end condition as a scene's `near_end` or `far_end`.
_END_NAMES = {
    EndCondition.CLAMPED: "Clamped",
    EndCondition.PINNED: "Pinned",
    EndCondition.FREE: "Free",
}


def _backend_version() -> str:
    try:
        return version("rapier-dlo")
    except PackageNotFoundError:  # run from a source tree
        return "unknown"


@dataclass(frozen=True)
class _Layout:
    """How a scenario's rod lies in a rapier-dlo scene: which of its ends is rapier-dlo's
    near end (the one that can be clamped or pinned), the far end's condition (free, clamped
    by a gripper held still, or pinned by a nail at its tip), and the motion of each end
    that is driven (a clamped end a 6-DoF gripper moves)."""

    reversed: bool
    near: EndCondition
    far: EndCondition
    near_motion: Motion | None
    far_motion: Motion | None


def _layout(rod: Rod) -> _Layout:
    start, end = rod.start, rod.end
    start_motion, end_motion = rod.start_motion, rod.end_motion
    # rapier-dlo holds its near end in place (clamped or pinned) or leaves it free, and its
    # far end free, in a gripper (which clamps it) or nailed (which pins it): put the held
    # end near.
    if start is EndCondition.FREE and end is not EndCondition.FREE:
        return _Layout(True, end, start, end_motion, start_motion)
    return _Layout(False, start, end, start_motion, end_motion)


def _loads(rod: Rod, layout: _Layout) -> str:
    """A rod's point loads as a scene's ``loads`` (RON list items), on the ends the layout
    puts them at."""
    loads = []
    for load in rod.loads:
        far = (load.at is End.END) != layout.reversed
        loads.append(f"(at: {'Far' if far else 'Near'}, force: {_vec(load.force)})")
    return ", ".join(loads)


def _rail(motion: Motion | None) -> str:
    """A driven end's rail as a scene's ``slides_along``: the direction it slides along, if
    it does."""
    if motion is None or motion.slides_along is None:
        return "None"
    return f"Some({_vec(motion.axis)})"


def _drive(motion: Motion | None) -> str:
    """A far clamp's motion as an other rod's ``drive``: the motion's keyframes, which the
    scene interpolates as the suite does (displacement and rotation vector, each straight
    between keyframes), and its rail."""
    if motion is None:
        return "None"
    keyframes = ", ".join(
        f"({float(t)!r}, {_vec(d)}, {_vec(r)})"
        for t, d, r in zip(motion.times, motion.displacement, motion.rotation)
    )
    return f"Some((keyframes: [{keyframes}], slides_along: {_rail(motion)}))"


def _gripper_commands(motion: Motion | None, times: np.ndarray) -> np.ndarray:
    """The 6-DoF gripper command (velocity, then angular velocity, world frame) for each step
    between consecutive ``times`` that takes a clamped end along ``motion``: the displacement
    over the step, and the rotation vector of the turn over it, each divided by the step. A
    kinematic gripper integrates them exactly, so the end lands on the motion's pose at every
    step rather than drifting from it. Zero without a motion (a clamp held still)."""
    commands = np.zeros((len(times) - 1, 6))
    if motion is None:
        return commands
    poses = [motion.pose(float(t)) for t in times]
    steps = np.diff(times)
    for k, ((d0, r0), (d1, r1)) in enumerate(zip(poses[:-1], poses[1:])):
        commands[k, :3] = (d1 - d0) / steps[k]
        commands[k, 3:] = _rotation_vector(r1 @ r0.T) / steps[k]
    return commands


def _rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis times angle (rad) of a rotation matrix whose angle is below pi."""
    cosine = np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)
    angle = math.acos(cosine)
    skew = np.array(
        [
            rotation[2, 1] - rotation[1, 2],
            rotation[0, 2] - rotation[2, 0],
            rotation[1, 0] - rotation[0, 1],
        ]
    )
    if angle < 1e-6:
        return skew / 2.0
    return angle / (2.0 * math.sin(angle)) * skew


class RapierDloSolver:
    """The cosseratbench ``Solver`` for rapier-dlo (see the module docs)."""

    name = "rapier-dlo"
    backend_version = _backend_version()
    # What the rod model has, whether or not this adapter maps it yet: extensible joints,
    # self-contact with Coulomb friction, cylinder and plane obstacles. Its joints do not
    # shear.
    capabilities = frozenset(
        {
            Capability.STRETCH,
            Capability.ROD_CONTACT,
            Capability.ROD_FRICTION,
            Capability.CYLINDER_CONTACT,
            Capability.PLANE_CONTACT,
        }
    )

    def __init__(self, time_step_scale: float = 1.0) -> None:
        if not time_step_scale > 0.0:
            raise ValueError(f"time_step_scale must be positive, got {time_step_scale}")
        self.time_step_scale = time_step_scale

    # The one rule for the numerics.
    def _steps(self, scenario: Scenario, n_frames: int) -> tuple[float, int]:
        """The time step, and how many of them make up one frame."""
        frame_interval = scenario.duration / (n_frames - 1)
        slowest_period = 2.0 * math.pi / scenario.slowest_frequency()
        limit = self.time_step_scale * min(
            LONGEST_STEP, slowest_period / STEPS_PER_SLOWEST_PERIOD
        )
        steps_per_frame = max(1, math.ceil(frame_interval / limit))
        return frame_interval / steps_per_frame, steps_per_frame

    @staticmethod
    def _damping_time(scenario: Scenario) -> float:
        return 2.0 / scenario.slowest_frequency() if scenario.quasi_static else 0.0

    @staticmethod
    def _speed_limit(scenario: Scenario) -> float:
        """The link speed past which a run counts as diverged: the scenes' 10 m/s, or twice
        what a fall lasting the whole scenario reaches, whichever is more (a rope that slides
        off a cylinder falls; that is not broken physics)."""
        fall = float(np.linalg.norm(scenario.gravity)) * scenario.duration
        return max(DEFAULT_SPEED_LIMIT, 2.0 * fall)

    @staticmethod
    def _springs(scenario: Scenario) -> str:
        return "BackwardEuler" if scenario.quasi_static else "SecondOrder"

    def settings(self, scenario: Scenario, *, n_elements: int, n_frames: int) -> dict:
        """The numerical choices this adapter makes for a scenario."""
        dt, _ = self._steps(scenario, n_frames)
        return {
            "time_step": dt,
            "substeps": 1,
            "joint_iterations": 16,
            "multibody_solver": "Articulated",
            "spring_integration": self._springs(scenario),
            "kelvin_voigt_damping_time": self._damping_time(scenario),
            "link_speed_limit": self._speed_limit(scenario),
        }

    def _scene(
        self, scenario: Scenario, n_elements: int, dt: float
    ) -> tuple[Scene, int, list[_Layout]]:
        """The scene, which of the scenario's rods is its DLO, and every rod's layout."""
        layouts = [_layout(rod) for rod in scenario.rods]
        # Only the DLO's near end can be driven (by its near gripper): the rod whose near end
        # is, or else the first that is driven or loaded, is the scene's DLO.
        near_driven = [k for k, layout in enumerate(layouts) if layout.near_motion is not None]
        if len(near_driven) > 1:
            raise NotImplementedError(
                f"driven near ends on {len(near_driven)} rods: a rapier-dlo scene drives the "
                "near end of its DLO only (other rods' drives move their far clamps)"
            )
        acted_on = [
            k
            for k, rod in enumerate(scenario.rods)
            if rod.loads or rod.start_motion is not None or rod.end_motion is not None
        ]
        primary = (near_driven or acted_on or [0])[0]
        near_motion = layouts[primary].near_motion
        if near_motion is not None and near_motion.slides_along is not None:
            raise NotImplementedError(
                "a driven near end that slides along an axis: the adapter reads a held near "
                "end's node from its motion, which does not say where the end slid"
            )
        rod = scenario.rods[primary]
        layout = layouts[primary]
        held_far = layout.far is EndCondition.CLAMPED
        others = []
        for k, (other, other_layout) in enumerate(zip(scenario.rods, layouts)):
            if k == primary:
                continue
            far = _END_NAMES[other_layout.far]
            drive = _drive(other_layout.far_motion)
            others.append(
                f"(rod: {self._rod(scenario, other, other_layout, n_elements)}, far_end: {far}, "
                f"drive: {drive}, loads: [{_loads(other, other_layout)}])"
            )

        # A driven near clamp is a gripper holding the near end (the multibody's root welded
        # to it); a still one is the fixed root itself. Grippers are unlimited: the scenario
        # prescribes their motion, whatever it takes.
        def gripper(motion: Motion | None) -> str:
            return (
                "Some((kind: SixDof, speed_limit: None, angular_speed_limit: None, "
                f"max_force: None, max_torque: None, slides_along: {_rail(motion)}))"
            )

        text = f"""(
            physics: (
                dt: {dt!r}, substeps: 1, joint_iterations: 16,
                multibody_solver: Articulated,
                spring_integration: {self._springs(scenario)},
                self_collision: {"true" if scenario.self_contact else "false"},
                gravity: {_vec(scenario.gravity)},
            ),
            dlo: {self._rod(scenario, rod, layout, n_elements)},
            other_rods: [{", ".join(others)}],
            obstacles: [{", ".join(_obstacle(o, rod) for o in scenario.obstacles)}],
            gripper: {gripper(layout.far_motion) if held_far else "None"},
            near_gripper: {gripper(layout.near_motion) if layout.near_motion else "None"},
            loads: [{_loads(rod, layout)}],
            invariants: (link_speed: {self._speed_limit(scenario)!r}),
            control_rate_hz: {1.0 / dt!r},
            settle_seconds: 0.0,
            duration: {scenario.duration!r},
        )"""
        try:
            scene = Scene.from_ron(text, "cosseratbench scenario")
        except ValueError as refusal:
            # The scene's own rule, in its single precision: a link no shorter than the rod's
            # radius. Anything else it refuses is a fault of this adapter, and raised as is.
            if re.search(r"field `[^`]*\bradius`", str(refusal)) is None:
                raise
            rod = max(scenario.rods, key=lambda r: r.radius / r.length)
            raise NotImplementedError(
                f"elements shorter than the rod's radius ({n_elements} elements of "
                f"{rod.length / n_elements:.4g} m, radius {rod.radius:.4g} m): {refusal}"
            ) from refusal
        return scene, primary, layouts

    def _rod(self, scenario: Scenario, rod: Rod, layout: _Layout, n_elements: int) -> str:
        """One rod as a scene's rod description (a ``dlo`` or an ``other_rods[i].rod``)."""
        # Material points evenly spaced along the unstretched rod: the links' ends.
        nodes = rod.nodes(n_elements)
        if layout.reversed:
            nodes = nodes[::-1]
        material = rod.material
        second_moment = rod.second_moment_of_area
        near = _END_NAMES[layout.near]
        direction = nodes[1] - nodes[0]
        points = ", ".join(_vec(p) for p in nodes[1:])
        # Each node at its rest arc length, so a rod that starts stretched does (for one that
        # does not, the polyline's own).
        rest = ", ".join(repr(float(s)) for s in np.linspace(0.0, rod.length, n_elements + 1)[1:])
        return f"""(
                links: {n_elements}, length: {rod.length!r}, radius: {rod.radius!r},
                mass: Total({material.density * rod.area * rod.length!r}),
                stiffness: Rigidities(
                    bending: {material.youngs_modulus * second_moment!r},
                    twisting: {material.shear_modulus * 2.0 * second_moment!r},
                ),
                stretch: AxialRigidity({material.youngs_modulus * rod.area!r}),
                damping_time: {self._damping_time(scenario)!r},
                friction: {rod.friction!r},
                fixed_end: {_vec(nodes[0])}, near_end: {near},
                direction: {_vec(direction)},
                shape: Polyline([{points}]),
                rest_arc_length: [{rest}],
            )"""

    def run(self, scenario: Scenario, *, n_elements: int, n_frames: int) -> Trajectory:
        dt, steps_per_frame = self._steps(scenario, n_frames)
        scene, primary, layouts = self._scene(scenario, n_elements, dt)
        world = World(scene)
        layout = layouts[primary]
        if layout.far is EndCondition.PINNED:
            # A nail is a ball joint to the world: the tip's point held, its turn free.
            world.nail_at(scenario.rods[primary].length)
        # Each gripper's command for every step, in command order (the near gripper's first).
        step_times = np.arange(n_frames * steps_per_frame) * dt
        drives = []
        if layout.near_motion is not None:
            drives.append(_gripper_commands(layout.near_motion, step_times))
        if layout.far is EndCondition.CLAMPED:
            drives.append(_gripper_commands(layout.far_motion, step_times))
        commands = (
            np.concatenate(drives, axis=1)
            if drives
            else np.zeros((len(step_times) - 1, world.command_dim))
        )
        assert commands.shape[1] == world.command_dim
        # The scene's other rods in the scenario's order, around its DLO.
        pose_readers = [
            (lambda k=k: world.other_rod_link_poses(k)) for k in range(len(scenario.rods) - 1)
        ]
        pose_readers.insert(primary, lambda: world.link_poses)
        recorders = [
            _Recorder(rod, layout, n_elements, read())
            for rod, layout, read in zip(scenario.rods, layouts, pose_readers)
        ]

        def record(time: float) -> None:
            for recorder, read in zip(recorders, pose_readers):
                recorder.record(read(), time)

        record(0.0)
        for frame in range(1, n_frames):
            try:
                first = (frame - 1) * steps_per_frame
                world.step_many(commands[first : first + steps_per_frame])
            except SimulationError as error:
                raise Diverged(f"rapier-dlo: {error}", time=frame * steps_per_frame * dt) from error
            record(frame * steps_per_frame * dt)
        times = np.linspace(0.0, scenario.duration, n_frames)
        return Trajectory(
            times,
            tuple(np.stack(r.positions) for r in recorders),
            tuple(np.stack(r.directors) for r in recorders),
        )


class _Recorder:
    """One rod's nodes and directors, frame by frame, read from its links' poses."""

    def __init__(self, rod: Rod, layout: _Layout, n_elements: int, poses: np.ndarray) -> None:
        self.layout = layout
        self.half = 0.5 * rod.length / n_elements
        self.start_rotations = _rotations(poses)
        self.held_point = rod.nodes(n_elements)[-1 if layout.reversed else 0]
        directors = rod.directors(n_elements)
        self.directors_0 = directors[::-1] if layout.reversed else directors
        self.positions: list[np.ndarray] = []
        self.directors: list[np.ndarray] = []

    def record(self, poses: np.ndarray, time: float) -> None:
        layout = self.layout
        rotations = _rotations(poses)
        axes = rotations[:, :, 0]  # each link's local x runs along the rope
        starts = poses[:, :3] - self.half * axes
        ends = poses[:, :3] + self.half * axes
        # A joint's two sides part by its stretch: its node is their midpoint.
        nodes = np.concatenate(([starts[0]], 0.5 * (ends[:-1] + starts[1:]), [ends[-1]]))
        if layout.near is not EndCondition.FREE:
            # The held end is the root's point (fixed, or where its gripper has taken it); the
            # first link slides off it by the first joint's stretch.
            nodes[0] = self.held_point
            if layout.near_motion is not None:
                nodes[0] = self.held_point + layout.near_motion.pose(time)[0]
        # A director is a material line: it turns with its link.
        turned = np.einsum(
            "kij,kjl,kl->ki", rotations, self.start_rotations.transpose(0, 2, 1), self.directors_0
        )
        if layout.reversed:
            nodes, turned = nodes[::-1], turned[::-1]
        self.positions.append(nodes.astype(float))
        self.directors.append(turned.astype(float))


#: How far a plane reaches each way from its point, in rod lengths: far enough that no rod of
#: the scenario comes near its edge, since rapier-dlo's floor is a table.
PLANE_REACH = 100.0


def _orientation(z_to) -> str:
    """A scene ``rotation`` that turns +z onto the direction ``z_to``."""
    direction = np.asarray(z_to, dtype=float)
    direction /= np.linalg.norm(direction)
    axis = np.cross((0.0, 0.0, 1.0), direction)
    sine, cosine = float(np.linalg.norm(axis)), float(direction[2])
    if sine < 1e-12:
        # Along +z already, or along -z: a half-turn about x.
        axis, degrees = (1.0, 0.0, 0.0), (0.0 if cosine > 0.0 else 180.0)
    else:
        degrees = math.degrees(math.atan2(sine, cosine))
    return f"(axis: {_vec(axis)}, degrees: {degrees!r})"


def _obstacle(obstacle, rod: Rod) -> str:
    """A scenario's obstacle as a scene obstacle of the same friction against the rod.

    The suite's friction between two things is the larger of their coefficients; Rapier's
    is their mean. Giving the obstacle ``2 max - rod`` makes the mean the suite's larger."""
    friction = 2.0 * max(obstacle.friction, rod.friction) - rod.friction
    if isinstance(obstacle, Cylinder):
        # A scene cylinder stands on its base's centre until rotated about it.
        axis = obstacle.unit_axis
        base = np.asarray(obstacle.center, dtype=float) - 0.5 * obstacle.length * axis
        return (
            f"Cylinder(center: ({float(base[0])!r}, {float(base[1])!r}), base: {float(base[2])!r}, "
            f"radius: {obstacle.radius!r}, height: {obstacle.length!r}, "
            f"friction: {friction!r}, rotation: {_orientation(axis)})"
        )
    if isinstance(obstacle, Plane):
        # A table whose top face is the plane, centred on its point.
        point = np.asarray(obstacle.point, dtype=float)
        reach = 2.0 * PLANE_REACH * rod.length
        return (
            f"Table(center: ({float(point[0])!r}, {float(point[1])!r}), top: {float(point[2])!r}, "
            f"size: ({reach!r}, {reach!r}), thickness: {rod.length!r}, "
            f"friction: {friction!r}, rotation: {_orientation(obstacle.unit_normal)})"
        )
    raise NotImplementedError(f"a {type(obstacle).__name__} obstacle: not mapped")


def _vec(v) -> str:
    """A 3-vector as RON, each component a plain float's shortest exact repr."""
    return "({!r}, {!r}, {!r})".format(*(float(x) for x in v))


def _rotations(poses: np.ndarray) -> np.ndarray:
    """Rotation matrices [n, 3, 3] of link poses (centre, then quaternion x, y, z, w)."""
    x, y, z, w = (poses[:, 3 + i].astype(float) for i in range(4))
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )
