"""PyElastica reference for `cargo bench --bench sim_speed -- --pyelastica PYTHON`.

The beam tests of rapier-dlo (tests/physics/cantilever.rs and free_vibration.rs) in
PyElastica's Cosserat rod: a 0.5 m rod of radius 5 mm and 47 g with bending rigidity
EI = 0.29 N m^2, in 20 elements, clamped at one end (OneEndFixedBC), integrated with
PositionVerlet at `--dt`.

  --case cantilever  horizontal under gravity, with PyElastica's AnalyticalLinearDamper
                     (`--damping` 1/s), for `--seconds`: prints the tip's drop (m).
  --case vibration   weightless and undamped, released from a uniform bend of 10 degrees (as
                     rapier-dlo's test: an arc bulging down), for `--seconds`: prints the
                     tip's height every `--sample` s, about its mean.

Prints one JSON line with the result, the wall seconds of the integration alone (numba's
compilation is done by one warm-up step before the clock starts) and the wall seconds per
simulated second. A blow-up (a non-finite position) ends the run with `"nan": true`.

Run by hand: python pyelastica_beam.py --case vibration --dt 2e-5 --seconds 4
(needs `pip install pyelastica`).
"""
import argparse
import importlib.metadata
import json
import math
import time

import numpy as np
import elastica as ea

LENGTH, RADIUS, MASS, BENDING = 0.5, 0.005, 0.047, 0.29


class Beam(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
    pass


def rod(elements):
    inertia = math.pi * RADIUS**4 / 4
    density = MASS / (math.pi * RADIUS**2 * LENGTH)
    return ea.CosseratRod.straight_rod(
        elements,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        LENGTH,
        RADIUS,
        density,
        youngs_modulus=BENDING / inertia,
    )


def bend(beam_rod, degrees):
    """Lays the rod on an arc of `degrees` from the clamp, bulging down, at rest."""
    n = beam_rod.n_elems
    total = math.radians(degrees)
    ds = LENGTH / n
    position = np.zeros(3)
    positions = [position.copy()]
    for i in range(n):
        # The element's tangent turns linearly from 0 at the clamp to `total` at the tip;
        # `theta` is its mid-element angle below the horizontal.
        theta = total * (i + 0.5) / n
        tangent = np.array([math.cos(theta), 0.0, -math.sin(theta)])
        normal = np.array([math.sin(theta), 0.0, math.cos(theta)])
        binormal = np.cross(tangent, normal)
        beam_rod.director_collection[:, :, i] = np.array([normal, binormal, tangent])
        position = position + ds * tangent
        positions.append(position.copy())
    beam_rod.position_collection[:] = np.array(positions).T


def run(case, dt, seconds, damping, sample, elements):
    beam = Beam()
    r = rod(elements)
    beam.append(r)
    beam.constrain(r).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    if case == "cantilever":
        beam.add_forcing_to(r).using(ea.GravityForces, acc_gravity=np.array([0.0, 0.0, -9.81]))
        beam.dampen(r).using(ea.AnalyticalLinearDamper, uniform_damping_constant=damping, time_step=dt)
    else:
        bend(r, 10.0)
    beam.finalize()
    stepper = ea.PositionVerlet()
    steps = int(round(seconds / dt))
    every = max(1, int(round(sample / dt)))
    t = 0.0
    t = stepper.step(beam, t, dt)  # numba compiles here, off the clock
    tip = [(t, float(r.position_collection[2, -1]))]
    blown = False
    start = time.perf_counter()
    for k in range(1, steps):
        t = stepper.step(beam, t, dt)
        if (k + 1) % every == 0:
            z = float(r.position_collection[2, -1])
            if not math.isfinite(z):
                blown = True
                break
            tip.append((t, z))
    wall = time.perf_counter() - start
    simulated = max(t - dt, 1e-12)
    out = {
        "pyelastica": importlib.metadata.version("pyelastica"),
        "case": case,
        "dt": dt,
        "wall_seconds": wall,
        "wall_per_simulated_second": wall / simulated,
        "nan": blown,
    }
    if case == "cantilever":
        out["tip_drop_m"] = -tip[-1][1]
    else:
        out["tip"] = tip
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=["cantilever", "vibration"], required=True)
    ap.add_argument("--dt", type=float, required=True)
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--damping", type=float, default=5.0)
    ap.add_argument("--sample", type=float, default=0.001)
    ap.add_argument("--elements", type=int, default=20)
    a = ap.parse_args()
    print(json.dumps(run(a.case, a.dt, a.seconds, a.damping, a.sample, a.elements)))


if __name__ == "__main__":
    main()
