"""How episodes of the four environments end under a random policy.

    python python/bench/random_policy.py [--episodes 100] [--env ID ...] [--json FILE]

Each registered environment runs ``--episodes`` episodes (seeds 0, 1, ...) whose actions are
drawn uniformly from the action space (its own generator, seeded with the episode's seed), to
the episode's end. It prints, per environment: the episodes ended by a physics failure
(``info["failure"]``, the invariant monitor's reason) and how many of those were the gripper
weld opening, the episodes that reached the goal, the episodes truncated at the task's
duration, the share of steps in which a gripper was stalled on a taut rope, and the largest
tension seen. A random policy pulls the rope past its reach often: this is the measure of
whether a taut rope is a state of the episode or its end.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter

import gymnasium as gym
import numpy as np

import rapier_dlo  # noqa: F401  (registers the environments)
from rapier_dlo.envs import ENVIRONMENTS


def run(env_id: str, episodes: int) -> dict:
    env = gym.make(env_id)
    ends: Counter = Counter()
    failures: Counter = Counter()
    steps = stalled = 0
    max_tension = 0.0
    clock = time.perf_counter()
    for seed in range(episodes):
        env.reset(seed=seed)
        env.action_space.seed(seed)
        while True:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            steps += 1
            stalled += bool(info["stalled"])
            max_tension = max(max_tension, info["tension"])
            if "failure" in info:
                ends["failure"] += 1
                failures[info["failure"].split(" exceeds")[0]] += 1
                break
            if terminated:
                ends["success" if info["is_success"] else "terminated"] += 1
                break
            if truncated:
                ends["truncated"] += 1
                break
    env.close()
    return {
        "env": env_id,
        "episodes": episodes,
        "failures": ends["failure"],
        "weld_failures": sum(n for why, n in failures.items() if "weld" in why),
        "failure_reasons": dict(failures),
        "successes": ends["success"],
        "truncated": ends["truncated"],
        "steps": steps,
        "stalled_share": stalled / max(steps, 1),
        "max_tension_n": max_tension,
        "wall_seconds": time.perf_counter() - clock,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--env", nargs="+", choices=sorted(ENVIRONMENTS), help="only these")
    parser.add_argument("--json")
    args = parser.parse_args()
    rows = []
    print(f"{'environment':<36} {'failed':>7} {'weld':>5} {'goal':>5} {'trunc':>6} "
          f"{'stalled':>8} {'max N':>7} {'wall s':>7}")
    for env_id in args.env or sorted(ENVIRONMENTS):
        r = run(env_id, args.episodes)
        rows.append(r)
        print(f"{env_id:<36} {r['failures']:>7} {r['weld_failures']:>5} {r['successes']:>5} "
              f"{r['truncated']:>6} {100 * r['stalled_share']:>7.1f}% {r['max_tension_n']:>7.1f} "
              f"{r['wall_seconds']:>7.1f}")
        if r["failure_reasons"]:
            print(f"    {r['failure_reasons']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
