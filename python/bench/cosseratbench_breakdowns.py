"""The breakdowns cosseratbench's authors report for other engines, tried with rapier-dlo and,
for comparison on the same scenarios, with the suite's MuJoCo adapter where it installs.

    python python/bench/cosseratbench_breakdowns.py [--solvers rapier-dlo mujoco pyelastica] [--only draped]

1. **Twisted several turns.** A cable clamped at both ends (1 m, 1 cm thick, E 1 MPa, no
   gravity), its far clamp turned steadily about the cable's axis by four turns over 8 s and
   then held for 2 s. The suite's MuJoCo adapter notes that MuJoCo's welds give way near
   5 rad. Past Greenhill's critical twist (`2.861 π E / 2 G`, 13.5 rad or 2.1 turns here)
   the straight cable buckles and coils onto itself, so the scenario asks for self-contact.
   Bowed by 1e-4 of its length to seed the buckling, and dynamic (nothing damps it).
2. **A sideways load.** The suite's cantilever (1 m, 4 cm thick, E 1 MPa, clamped) with its
   tip load turned sideways and raised 200-fold, to 1.5 N (`F L² / E I` = 12: the tip swings
   through large rotation rather than sagging 2%). Dynamic, so nothing damps it.
3. **Friction between two rods.** A soft rope (0.6 m, 1 cm thick, E 0.1 MPa, both ends
   free) draped over a stiff rod (1 m, E 10 GPa, clamped at both ends) that is tilted 10°
   along its length, for 3 s under gravity, quasi-static (the rope settles where friction
   holds it, so a solver may damp it) and once dynamic. Coulomb friction holds the rope
   where it hangs when `tan 10°` (0.18) is below its coefficient: with 0.5 it should stay,
   with 0 it slides down the rod. PyElastica's rods have no friction between them, so its
   rope slides either way.

Each run prints its outcome, when it diverged if it did, and what the cable reached: the far
clamp's turn, the tip's largest sideways deflection, or how far the draped rope slid along
the rod.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cosseratbench.registry import load_solver
from cosseratbench.scenario import EndCondition, Material, Motion, PointLoad, Rod, Scenario
from cosseratbench.solver import Diverged

TURNS = 4.0
TWIST_RAMP = 8.0  # s
TWIST_HOLD = 2.0  # s


def twisted_cable() -> Scenario:
    times = np.linspace(0.0, TWIST_RAMP, 161)
    # Eased in and out, so the clamp starts and stops without a jolt.
    angle = 2.0 * np.pi * TURNS * (0.5 - 0.5 * np.cos(np.pi * times / TWIST_RAMP))
    twist = Motion(
        times=tuple(times),
        displacement=tuple((0.0, 0.0, 0.0) for _ in times),
        rotation=tuple((float(a), 0.0, 0.0) for a in angle),
    )
    # Bowed by a ten-thousandth of its length, as the suite's twist experiment seeds its rods:
    # a perfectly straight cable can stay straight however unstable.
    s = np.linspace(0.0, 1.0, 101)
    bow = 1e-4 * (1.0 - np.cos(2.0 * np.pi * s)) / 2.0
    rod = Rod(
        centerline=tuple(map(tuple, np.stack([s, bow, np.zeros_like(s)], axis=1))),
        radius=0.005,
        material=Material(youngs_modulus=1e6, shear_modulus=1e6 / 3.0, density=1000.0),
        start=EndCondition.CLAMPED,
        end=EndCondition.CLAMPED,
        end_motion=twist,
    )
    # Dynamic: under the damping a quasi-static run may add, the buckling would grow too
    # slowly to see within the run.
    return Scenario(
        rods=(rod,), duration=TWIST_RAMP + TWIST_HOLD, quasi_static=False, self_contact=True
    )


def twist_at(time: float) -> float:
    """The far clamp's prescribed turn at ``time``, rad."""
    if time >= TWIST_RAMP:
        return 2.0 * np.pi * TURNS
    return float(2.0 * np.pi * TURNS * (0.5 - 0.5 * np.cos(np.pi * time / TWIST_RAMP)))


def sideways_load() -> Scenario:
    rod = Rod(
        centerline=((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
        radius=0.02,
        material=Material(youngs_modulus=1e6, shear_modulus=1e6 / 3.0, density=1000.0),
        start=EndCondition.CLAMPED,
        loads=(PointLoad(force=(0.0, 1.5, 0.0)),),
    )
    return Scenario(rods=(rod,), duration=2.0, quasi_static=False, self_contact=False)


TILT = np.radians(10.0)
ROD_RADIUS = 0.005


def draped_rope(friction: float, quasi_static: bool = True) -> Scenario:
    """A soft rope hung over a clamped rod tilted ``TILT`` along its length (see the module
    docs), each with Coulomb coefficient ``friction``; quasi-static (a solver may damp it as
    it settles) or dynamic."""
    along = np.array([np.cos(TILT), 0.0, np.sin(TILT)])
    rod = Rod(
        centerline=(tuple(-0.5 * along), tuple(0.5 * along)),
        radius=ROD_RADIUS,
        # Stiff enough that it sags under itself and the rope by under a millimetre: its
        # slope stays the tilt's.
        material=Material(youngs_modulus=1e10, shear_modulus=1e10 / 3.0, density=1000.0),
        start=EndCondition.CLAMPED,
        end=EndCondition.CLAMPED,
        friction=friction,
    )
    # An upside-down U across the rod at its middle: down 0.25 m on either side of a half
    # circle a millimetre clear of the rod's surface.
    wrap = 2.0 * ROD_RADIUS + 0.001
    side = 0.5 * (0.6 - np.pi * wrap)
    angles = np.linspace(np.pi, 0.0, 9)
    top = [(0.0, wrap * np.cos(a), wrap * np.sin(a)) for a in angles]
    legs_down = np.linspace(side, 0.0, 6)[:-1]
    centerline = (
        [(0.0, -wrap, -d) for d in legs_down]
        + top
        + [(0.0, wrap, -d) for d in legs_down[::-1]]
    )
    rope = Rod(
        centerline=tuple(centerline),
        radius=ROD_RADIUS,
        material=Material(youngs_modulus=1e5, shear_modulus=1e5 / 3.0, density=1000.0),
        normal=(1.0, 0.0, 0.0),  # the rope starts vertical, in the y-z plane
        friction=friction,
    )
    return Scenario(
        rods=(rod, rope), duration=3.0, gravity=(0.0, 0.0, -9.81), quasi_static=quasi_static,
        self_contact=False,
    )


def _reached(name: str, trajectory) -> str:
    positions = trajectory.positions[0]
    if name == "twisted":
        # The far clamp's material frame turns about x: its director's angle in y-z.
        director = trajectory.directors[0][:, -1]
        turned = np.unwrap(np.arctan2(director[:, 1], director[:, 2]))
        sideways = np.hypot(positions[:, :, 1], positions[:, :, 2]).max()
        return f"far clamp turned {abs(turned[-1] - turned[0]):.1f} rad, cable strayed {sideways * 100:.1f} cm"
    if name == "sideways load":
        tip = positions[:, -1]
        return f"tip swung up to {np.abs(tip[:, 1]).max():.3f} m sideways"
    # The draped rope's middle node: how far it moved along the tilted rod.
    rope = trajectory.positions[1]
    middle = rope[:, rope.shape[1] // 2]
    along = np.array([np.cos(TILT), 0.0, np.sin(TILT)])
    slid = (middle[-1] - middle[0]) @ along
    return f"the rope's middle slid {slid * 1000:+.1f} mm along the rod (downhill is -)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--solvers", nargs="+", default=["rapier-dlo", "mujoco", "pyelastica"])
    parser.add_argument(
        "--only", nargs="+", metavar="WORD", help="run only the tries whose name has one of these"
    )
    args = parser.parse_args()
    tries = {
        "twisted": (twisted_cable(), 40, 201),
        "sideways load": (sideways_load(), 20, 201),
        "draped, friction 0.5": (draped_rope(0.5), 40, 61),
        "draped, friction 0": (draped_rope(0.0), 40, 61),
        "draped, friction 0.5, dynamic": (draped_rope(0.5, quasi_static=False), 40, 61),
    }
    for solver_name in args.solvers:
        try:
            solver = load_solver(solver_name)
        except Exception as error:  # a peer that does not install here
            print(f"{solver_name}: not available ({error})")
            continue
        for name, (scenario, n_elements, n_frames) in tries.items():
            if args.only and not any(word in name for word in args.only):
                continue
            start = time.perf_counter()
            try:
                trajectory = solver.run(scenario, n_elements=n_elements, n_frames=n_frames)
            except NotImplementedError as error:
                print(f"{solver_name:11s} {name:24s} unsupported: {error}")
                continue
            except Diverged as error:
                when = getattr(error, "time", None)
                at = f" at {when:.3g} s" if when is not None else ""
                if name == "twisted" and when is not None:
                    at += f" (the clamp turned {twist_at(when):.1f} rad)"
                print(f"{solver_name:11s} {name:24s} diverged{at}: {error}")
                continue
            wall = time.perf_counter() - start
            finite = np.isfinite(trajectory.positions[0]).all()
            outcome = "completed" if finite else "non-finite"
            print(f"{solver_name:11s} {name:24s} {outcome} in {wall:.1f} s: {_reached(name, trajectory)}")


if __name__ == "__main__":
    main()
