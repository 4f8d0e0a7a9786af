"""Reinforcement learning beside the controllers: PPO and SAC trained on a task environment,
evaluated with the adaptive controller and the classic Jacobian estimators on the same goals
and ropes.

    python python/bench/rl_benchmark.py [--env rapier_dlo/Reach-v0] [--ppo-steps 500000]
        [--sac-steps 20000] [--episodes 20] [--fixed-goal] [--json FILE]

Needs stable-baselines3 and torch, which are not dependencies of the package
(``pip install stable-baselines3``).

Training: stable-baselines3's PPO and SAC with their default hyper-parameters and
``MlpPolicy``, seed 0, on the CPU with one torch thread; PPO on 8 environments of
:class:`rapier_dlo.sb3.TaskSB3VecEnv`, SAC on one. The environment is the registered one: its
goal drawn per episode, actions normalised, the failure penalty on.

``--fixed-goal`` trains and evaluates on the scene's own goal instead (the setting of the
first trial, before goals were drawn).

Evaluation: ``--episodes`` episodes from seeds 10000, 10001, ... (goals no training episode was
seeded with) on the nominal rope, and as many on ropes of random length (0.4-0.6 m), each
policy and controller through the same :class:`rapier_dlo.envs.TaskEnv`: the trained policies
(deterministic actions), the adaptive controller on the task's 5-minute model with and without
its online update, Broyden's update, windowed least squares and the diminishing-rigidity
Jacobian (``Controller.named``, on each episode's rope). Success is the environment's
``is_success``; time to goal is over the successful episodes.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import rapier_dlo as rd
from rapier_dlo.envs import TaskEnv

EVAL_SEED = 10_000
LENGTHS = (0.4, 0.6)
CLASSIC = ("broyden", "least-squares", "diminishing-rigidity")


def env_kwargs(env_id: str, fixed_goal: bool = False) -> dict:
    """The registered environment's arguments; with ``fixed_goal``, the scene's own goal."""
    kwargs = dict(gym.spec(env_id).kwargs)
    if fixed_goal:
        kwargs["goal_offset"] = None
    return kwargs


def train(algo: str, env_id: str, steps: int, fixed_goal: bool) -> tuple:
    """A policy trained for ``steps`` environment steps, and the training's wall time."""
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.vec_env import VecMonitor

    from rapier_dlo.sb3 import TaskSB3VecEnv

    torch.set_num_threads(1)
    overrides = {"goal_offset": None} if fixed_goal else {}
    venv = VecMonitor(TaskSB3VecEnv.from_id(env_id, num_envs=8 if algo == "ppo" else 1, **overrides))
    venv.seed(0)
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    model = cls("MlpPolicy", venv, seed=0, device="cpu", verbose=0)
    start = time.perf_counter()
    model.learn(steps)
    return model, time.perf_counter() - start


def policy_driver(model):
    def start(env):
        return lambda obs: model.predict(spaces.flatten(env.observation_space, obs), deterministic=True)[0]

    return start


def controller_driver(make):
    """A driver that builds a fresh controller per episode (``make(env)``) and turns its
    command into the environment's action."""

    def start(env):
        controller = make(env)
        native = env.native

        def act(obs):
            u = controller.command(native.controller_observation(), native.controller_goal())
            return env.to_action(u)

        return act

    return start


def evaluate(env_id: str, start, episodes: int, randomize, fixed_goal: bool) -> dict:
    env = TaskEnv(**env_kwargs(env_id, fixed_goal), randomize=randomize)
    successes, failures, times = 0, 0, []
    clock = time.perf_counter()
    for i in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED + i)
        act = start(env)
        while True:
            obs, _, terminated, truncated, info = env.step(act(obs))
            if terminated or truncated:
                break
        failures += "failure" in info
        if info["is_success"]:
            successes += 1
            times.append(info["time"])
    return {
        "success": successes,
        "episodes": episodes,
        "failures": failures,
        "median_time_to_goal_s": statistics.median(times) if times else None,
        "wall_s": time.perf_counter() - clock,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="rapier_dlo/Reach-v0")
    parser.add_argument("--ppo-steps", type=int, default=500_000)
    parser.add_argument("--sac-steps", type=int, default=20_000)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--fixed-goal", action="store_true",
                        help="the scene's own goal in every episode (no goal offset drawn)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()

    scene = TaskEnv(**env_kwargs(args.env)).native.scene
    model, _ = rd.train(rd.collect(scene, 5.0), scene=scene)
    drivers = {
        "adaptive (online update)": (controller_driver(lambda env: rd.Controller.adaptive(model, scene=scene)), 0, 0.0),
        "offline RBFN": (
            controller_driver(lambda env: rd.Controller.adaptive(model, scene=scene, online_update=False)),
            0,
            0.0,
        ),
    }
    for kind in CLASSIC:
        drivers[kind] = (
            controller_driver(lambda env, kind=kind: rd.Controller.named(kind, rd.World(env.native.scene))),
            0,
            0.0,
        )
    for algo, steps in (("ppo", args.ppo_steps), ("sac", args.sac_steps)):
        if steps > 0:
            policy, seconds = train(algo, args.env, steps, args.fixed_goal)
            drivers[algo.upper()] = (policy_driver(policy), steps, seconds)
            print(f"{algo.upper()}: {steps} steps in {seconds:.0f} s", flush=True)

    rows = []
    for name, (start, steps, seconds) in drivers.items():
        row = {"controller": name, "training_steps": steps, "training_wall_s": seconds}
        row["nominal"] = evaluate(args.env, start, args.episodes, None, args.fixed_goal)
        row["random_length"] = evaluate(args.env, start, args.episodes, {"dlo.length": LENGTHS}, args.fixed_goal)
        rows.append(row)
        print(json.dumps(row), flush=True)

    def cell(r):
        t = r["median_time_to_goal_s"]
        return f"{r['success']}/{r['episodes']} | {'' if t is None else f'{t:.1f}'} | {r['failures']}"

    goals = "the scene's goal" if args.fixed_goal else "goals drawn per episode"
    print(f"\n{args.env}, {goals}, {args.episodes} episodes each")
    print("| controller | training steps | training wall s | nominal: success | time to goal s | failures "
          "| random length: success | time to goal s | failures |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['controller']} | {r['training_steps']:,} | {r['training_wall_s']:.0f} | "
              f"{cell(r['nominal'])} | {cell(r['random_length'])} |")
    if args.json:
        args.json.write_text(json.dumps({"env": args.env, "fixed_goal": args.fixed_goal, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
