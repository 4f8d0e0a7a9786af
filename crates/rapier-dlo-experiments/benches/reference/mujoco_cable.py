"""MuJoCo reference for `cargo bench --bench sim_speed -- --mujoco PYTHON`.

The shipped free-motion scene in MuJoCo's cable model (elasticity.cable plugin): a 0.5 m,
20-segment cable of radius 5 mm and 47 g with the same bending and twisting rigidities
(EI = 0.01, GJ = 0.008 N m^2), clamped at one end; the other end welded to a mocap gripper that
follows the scene's waypoints. Prints one JSON line: simulated seconds per wall second, the
largest weld gap (m) and weld angle (degrees), and with --features the positions of 10 points
evenly spaced along the cable (ends included) at 10 Hz, as rapier-dlo's features, for the
trajectory error against a converged run.

Run by hand: python mujoco_cable.py --dt 0.002 --seconds 60 --links 20 (needs
`pip install "mujoco<4"`: MuJoCo 4 no longer has the composite cable).
"""
import argparse
import json
import math
import time

import mujoco
import numpy as np

WAYPOINTS = [
    (6.0, (0.40, 0.10, 0.35)),
    (12.0, (0.30, 0.18, 0.25)),
    (18.0, (0.25, 0.00, 0.40)),
    (24.0, (0.35, -0.15, 0.45)),
    (30.0, (0.45, -0.10, 0.30)),
    (36.0, (0.30, -0.20, 0.20)),
    (42.0, (0.20, -0.05, 0.30)),
    (48.0, (0.35, 0.12, 0.42)),
    (54.0, (0.44, 0.05, 0.28)),
    (60.0, (0.47, 0.00, 0.30)),
]


def model_xml(dt, links=20, length=0.5, radius=0.005, mass=0.047, ei=0.01, gj=0.008):
    inertia = math.pi * radius**4 / 4
    young, shear = ei / inertia, gj / (2 * inertia)
    density = mass / (math.pi * radius**2 * length)
    return f"""
<mujoco>
  <extension><plugin plugin="mujoco.elasticity.cable"/></extension>
  <option timestep="{dt}" gravity="0 0 -9.81"/>
  <worldbody>
    <composite prefix="r" type="cable" curve="s" count="{links + 1} 1 1" size="{length}"
               offset="0 0 0.3" initial="none">
      <plugin plugin="mujoco.elasticity.cable">
        <config key="twist" value="{shear}"/>
        <config key="bend" value="{young}"/>
        <config key="vmax" value="0"/>
      </plugin>
      <joint kind="main" damping="0.001"/>
      <geom type="capsule" size="{radius}" density="{density}"/>
    </composite>
    <body name="gripper" mocap="true" pos="{length} 0 0.3"/>
  </worldbody>
  <equality><weld body1="rB_last" body2="gripper" solref="{2 * dt} 1"/></equality>
  <contact><exclude body1="rB_last" body2="gripper"/></contact>
</mujoco>"""


def target(t, start):
    prev = (0.0, np.array(start))
    for tw, p in WAYPOINTS:
        p = np.array(p)
        if t <= tw:
            a = (t - prev[0]) / (tw - prev[0])
            return prev[1] + (p - prev[1]) * min(max(a, 0.0), 1.0)
        prev = (tw, p)
    return prev[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--links", type=int, default=20)
    ap.add_argument("--features", action="store_true")
    a = ap.parse_args()
    model = mujoco.MjModel.from_xml_string(model_xml(a.dt, links=a.links, radius=min(0.005, 0.2 / a.links)))
    data = mujoco.MjData(model)
    names = ["rB_first"] + [f"rB_{i}" for i in range(1, a.links - 1)] + ["rB_last"]
    bodies = [model.body(n).id for n in names]
    last = bodies[-1]
    # A segment's body frame sits at its start; the weld holds the gripper at the far end of
    # the last one, one segment length along its x axis.
    segment = 0.5 / a.links
    mocap = model.body("gripper").mocapid[0]
    start = data.mocap_pos[mocap].copy()
    steps = int(round(a.seconds / a.dt))
    sample_every = max(1, int(round(0.1 / a.dt)))
    gap, angle, features = 0.0, 0.0, []

    def point(s):
        i = min(int(s / segment), a.links - 1)
        b = bodies[i]
        return data.xpos[b] + data.xmat[b].reshape(3, 3) @ np.array([s - i * segment, 0.0, 0.0])

    mujoco.mj_forward(model, data)
    # The weld holds the relative pose the gripper and the last segment start in.
    held = data.xquat[last].copy()
    clock = time.perf_counter()
    for k in range(steps):
        data.mocap_pos[mocap] = target(k * a.dt, start)
        mujoco.mj_step(model, data)
        if (k + 1) % sample_every == 0:
            tip = point(0.5)
            gap = max(gap, float(np.linalg.norm(tip - data.mocap_pos[mocap])))
            q = np.zeros(4)
            mujoco.mju_mulQuat(q, data.xquat[last], np.array([held[0], *-held[1:]]))
            angle = max(angle, math.degrees(2 * math.atan2(np.linalg.norm(q[1:]), abs(q[0]))))
            if a.features:
                features.append([float(c) for s in np.linspace(0, 0.5, 10) for c in point(s)])
    wall = time.perf_counter() - clock
    out = {"real_time_factor": a.seconds / wall, "max_weld_gap_m": gap,
           "max_weld_angle_deg": angle, "nan": bool(np.isnan(data.qpos).any()),
           "mujoco": mujoco.__version__}
    if a.features:
        out["features"] = features
    print(json.dumps(out))


if __name__ == "__main__":
    main()
