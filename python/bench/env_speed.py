"""Environment steps per second from Python, against the same steps in Rust and against a
gymnasium environment on MuJoCo's cable.

    python python/bench/env_speed.py [--quick] [--json FILE]

The task is the reach task (scenes/task1_fixed_target.ron: a 0.5 m, 20-link rope, 10 features,
10 Hz control, the gripper wandering to random points of its collection workspace, resets
when an episode ends). Measured in
this one process, each figure the median of several timed runs:

* the Rust baseline: ``World.step_many``, the trajectory's control steps in a Rust loop with no
  Python between, in alternation with ``World.step`` (the same trajectory from the same
  snapshot, one Python call per step) and the gymnasium ``TaskEnv.step`` (the same actions,
  episodes reset when they end), so that the machine's drift falls on all three alike;
* the vector environment (16 and 64 environments) stepping in parallel on every core;
* the same environment on MuJoCo's cable (``mujoco<4``, which has the composite cable;
  ``benches/reference/mujoco_cable.py`` builds the same rope) at dt 1/2000 s, the finest step of
  the Rust speed bench, alone and in gymnasium's ``AsyncVectorEnv`` of 16 (one process per core).

Both rapier-dlo solvers run ("Articulated", the default, and "Dense"), at the scene's
dt of 1/60 s; the vectors also run with the articulated solver at dt 1/30 s, the coarsest step
of the Rust speed bench. The accuracy
column is the Rust speed bench's trajectory error of each setting against its own converged
run (docs/speed.md), not re-measured here.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import rapier_dlo as rd
from rapier_dlo.envs import TaskEnv, make_scene, observation_space
from rapier_dlo.vector import TaskVectorEnv

REPO = Path(__file__).resolve().parents[2]
# Trajectory RMS against each setting's own converged run, free-motion path, 20 links
# (docs/speed.md, `cargo bench --bench sim_speed`).
ACCURACY_MM = {"Dense": 0.022, "Articulated": 0.012, "Articulated, dt 1/30": 0.027, "MuJoCo dt 1/2000": 6.8}


def median_rate(run, repeats=3):
    """Median over `repeats` of `run()`, which returns (count, seconds): count per second."""
    rates = []
    for _ in range(repeats):
        count, seconds = run()
        rates.append(count / seconds)
    return statistics.median(rates)


def wandering_actions(scene, steps, seed=0):
    """Open-loop gripper velocities towards a new random point of the scene's collection
    workspace every 2 s, as data collection moves (uniform random velocities would soon pull
    the rope taut against its weld, which ends an episode as broken physics)."""
    rng = np.random.default_rng(seed)
    box = scene.to_dict()["collect"]["workspace"]
    low, high = np.array(box["min"]), np.array(box["max"])
    position = rd.World(scene).gripper_poses[:3].astype(np.float64)
    period = scene.control_period
    actions = np.zeros((steps, 3), np.float32)
    for k in range(steps):
        if k % 20 == 0:
            target = rng.uniform(low, high)
        u = (target - position) / (20 * period)
        speed = np.linalg.norm(u)
        if speed > 0.1:
            u *= 0.1 / speed
        actions[k] = u
        position += u * period
    return actions


def env_actions(scene, steps):
    """The wandering velocities as the environment's normalised actions."""
    return TaskEnv(scene).to_action(wandering_actions(scene, steps))


def alternating(scene, steps, repeats=7):
    """The same trajectory stepped three ways, one after the other in each of `repeats` rounds
    so that the machine's drift falls on all three: in a Rust loop (`World.step_many`), by a
    Python call per step (`World.step`, from the same snapshot), and through the gymnasium
    environment (`TaskEnv.step`, from its reset, resetting when an episode ends). Returns the
    median rate of each, control steps per second."""
    world = rd.World(scene)
    env = TaskEnv(scene)
    actions = wandering_actions(scene, steps)
    start = world.snapshot()
    rates = {"rust": [], "world": [], "env": []}

    def timed(key, run):
        t = time.perf_counter()
        run()
        rates[key].append(steps / (time.perf_counter() - t))

    def python_loop():
        for a in actions:
            world.step(a)

    normalised = env.to_action(actions)  # the environment's actions are normalised

    def env_loop():
        env.reset(seed=0)
        for a in normalised:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    for _ in range(repeats):
        world.restore(start)
        timed("rust", lambda: world.step_many(actions))
        world.restore(start)
        timed("world", python_loop)
        timed("env", env_loop)
    return {k: statistics.median(v) for k, v in rates.items()}


def single_env(env, actions, seed=0):
    steps = len(actions)
    env.reset(seed=seed)

    def run():
        start = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        return steps, time.perf_counter() - start

    return median_rate(run)


def vector_env(vec, single_actions, seed=0):
    """Every environment of `vec` follows `single_actions`, each from a different offset."""
    steps = len(single_actions)
    offsets = np.arange(vec.num_envs) * 7
    actions = np.stack([np.roll(single_actions, -o, axis=0) for o in offsets], axis=1)
    vec.reset(seed=seed)

    def run():
        start = time.perf_counter()
        for a in actions:
            vec.step(a)
        return steps * vec.num_envs, time.perf_counter() - start

    return median_rate(run)


class MujocoCableReach(gym.Env):
    """The reach task on MuJoCo's cable: the same rope (0.5 m, 20 segments, 47 g, EI 0.01,
    GJ 0.008 N m^2) clamped at one end, the other welded to a mocap gripper whose velocity is
    the action, 10 features along it, 10 Hz control, the reach task's goal and 40 s episodes; the speed limit of 0.1 m/s.
    The settled state is kept and restored at each reset, as rapier-dlo's environment forks
    its settled world."""

    metadata = {"render_modes": []}

    def __init__(self, dt=1 / 2000, links=20):
        import mujoco

        sys.path.insert(0, str(REPO / "benches" / "reference"))
        from mujoco_cable import model_xml

        self.mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(model_xml(dt, links=links))
        self.data = mujoco.MjData(self.model)
        names = ["rB_first"] + [f"rB_{i}" for i in range(1, links - 1)] + ["rB_last"]
        self.bodies = [self.model.body(n).id for n in names]
        self.segment = 0.5 / links
        self.links = links
        self.mocap = self.model.body("gripper").mocapid[0]
        self.substeps = int(round(0.1 / dt))
        self.dt = dt
        self.goal = np.array([[0.155, 0.04, 0.16]], np.float32)
        self.observation_space = observation_space(make_scene("task1_fixed_target"), 1)
        # Normalised as rapier-dlo's environment's actions: 1 is the speed limit, 0.1 m/s.
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        mujoco.mj_forward(self.model, self.data)
        for _ in range(int(round(2.0 / dt))):  # settle, as the scene does
            mujoco.mj_step(self.model, self.data)
        self.settled = (self.data.qpos.copy(), self.data.qvel.copy(), self.data.mocap_pos.copy())
        self.steps = 0
        self.previous = self.features()

    def point(self, s):
        i = min(int(s / self.segment), self.links - 1)
        b = self.bodies[i]
        return self.data.xpos[b] + self.data.xmat[b].reshape(3, 3) @ np.array([s - i * self.segment, 0.0, 0.0])

    def features(self):
        return np.array([self.point(s) for s in np.linspace(0, 0.5, 10)], np.float32)

    def observation(self, features):
        return {
            "features": features,
            "feature_velocities": ((features - self.previous) / 0.1).astype(np.float32),
            "gripper_poses": self.data.mocap_pos[self.mocap].astype(np.float32),
            "goal": self.goal,
            "target": np.array([5]),
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        qpos, qvel, mocap = self.settled
        self.data.qpos[:], self.data.qvel[:], self.data.mocap_pos[:] = qpos, qvel, mocap
        self.mujoco.mj_forward(self.model, self.data)
        self.steps = 0
        self.previous = self.features()
        return self.observation(self.previous), {}

    def step(self, action):
        u = 0.1 * np.clip(np.asarray(action, np.float64), -1.0, 1.0)
        speed = np.linalg.norm(u)
        if speed > 0.1:
            u *= 0.1 / speed
        for _ in range(self.substeps):
            self.data.mocap_pos[self.mocap] += u * self.dt
            self.mujoco.mj_step(self.model, self.data)
        features = self.features()
        obs = self.observation(features)
        self.previous = features
        self.steps += 1
        error = float(np.linalg.norm(features[4] - self.goal[0]))
        terminated = error < 0.005
        return obs, -error, terminated, not terminated and self.steps >= 400, {"error": error}


def table(rows):
    out = ["| what | solver | env steps/s | x Rust baseline | x MuJoCo (same way) | trajectory RMS |", "|---|---|---|---|---|---|"]
    for r in rows:
        out.append(
            f"| {r['what']} | {r['solver']} | {r['rate']:,.0f} | "
            f"{r.get('vs_rust', ''):{'.2f' if 'vs_rust' in r else ''}} | "
            f"{r.get('vs_mujoco', ''):{'.0f' if 'vs_mujoco' in r else ''}} | {r['accuracy']} |"
        )
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    parser.add_argument("--json", type=Path, help="write the rows here")
    parser.add_argument("--no-mujoco", action="store_true")
    args = parser.parse_args()
    steps = 100 if args.quick else 600
    rows = []
    mujoco_rates = {}
    if not args.no_mujoco:
        import mujoco

        env = MujocoCableReach()
        reach = make_scene("task1_fixed_target")
        mujoco_rates["single"] = single_env(env, env_actions(reach, max(20, steps // 10)))
        rows.append({"what": f"MuJoCo {mujoco.__version__} cable env", "solver": "dt 1/2000",
                     "rate": mujoco_rates["single"], "accuracy": f"{ACCURACY_MM['MuJoCo dt 1/2000']} mm"})
        vec = gym.vector.AsyncVectorEnv([MujocoCableReach] * 16)
        mujoco_rates["vector"] = vector_env(vec, env_actions(reach, max(5, steps // 40)))
        vec.close()
        rows.append({"what": "MuJoCo cable, AsyncVectorEnv of 16", "solver": "dt 1/2000",
                     "rate": mujoco_rates["vector"], "accuracy": f"{ACCURACY_MM['MuJoCo dt 1/2000']} mm"})
    for solver in ("Dense", "Articulated"):
        scene = make_scene("task1_fixed_target", solver)
        accuracy = f"{ACCURACY_MM[solver]} mm"
        rates = alternating(scene, steps)
        base = rates["rust"]
        rows.append({"what": "Rust loop (World.step_many)", "solver": solver, "rate": base, "vs_rust": 1.0, "accuracy": accuracy})
        rate = rates["world"]
        rows.append({"what": "World.step from Python", "solver": solver, "rate": rate, "vs_rust": rate / base, "accuracy": accuracy})
        rate = rates["env"]
        row = {"what": "TaskEnv.step (gymnasium)", "solver": solver, "rate": rate, "vs_rust": rate / base, "accuracy": accuracy}
        if mujoco_rates:
            row["vs_mujoco"] = rate / mujoco_rates["single"]
        rows.append(row)
        for n in (16, 64):
            rate = vector_env(TaskVectorEnv(n, scene=scene), env_actions(scene, max(5, steps // n * 4)))
            row = {"what": f"TaskVectorEnv of {n}", "solver": solver, "rate": rate, "vs_rust": rate / base, "accuracy": accuracy}
            if mujoco_rates and n == 16:
                row["vs_mujoco"] = rate / mujoco_rates["vector"]
            rows.append(row)
    # The articulated solver at twice the time step, the coarsest setting the Rust speed bench
    # measured (its accuracy beside it): not the task scenes' setting.
    d = make_scene("task1_fixed_target", "Articulated").to_dict()
    d["physics"]["dt"] = 1 / 30
    coarse = rd.Scene.from_dict(d)
    for n in (16, 64):
        rate = vector_env(TaskVectorEnv(n, scene=coarse), env_actions(coarse, max(5, steps // n * 4)))
        row = {"what": f"TaskVectorEnv of {n}", "solver": "Articulated, dt 1/30", "rate": rate,
               "accuracy": f"{ACCURACY_MM['Articulated, dt 1/30']} mm"}
        if mujoco_rates and n == 16:
            row["vs_mujoco"] = rate / mujoco_rates["vector"]
        rows.append(row)
    print(f"{os.cpu_count()} cores; rapier-dlo {rd.__version__}, numpy {np.__version__}, gymnasium {gym.__version__}")
    print(table(rows))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
