"""The markdown tables of docs/cosseratbench.md from a ``cosseratbench run`` output folder.

    python python/bench/cosseratbench_table.py OUT

For every experiment and variation in OUT (``OUT/EXPERIMENT/VARIATION/SOLVER/result.json``, as
``cosseratbench run -o OUT`` writes them): each solver's outcome, metrics and wall time, then
rapier-dlo's ratios to the best of the others on each metric that is an error (its absolute
value: a ratio under 1 is closer to the reference) and to the fastest of them in wall time. Only
the suite's own files are read; nothing is recomputed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

OURS = "rapier-dlo"


def _is_error(experiment: str, metric: str, values: dict) -> bool:
    """Whether a metric is an error, smaller the closer to the reference. Most are. A capstan
    rope past the holding overhang should slide, so its `slide` is then a result, not an
    error; the pile has no reference, so only its settling residual is one."""
    if experiment == "capstan" and metric == "slide":
        return values.get("overhang", 0.0) < 1.0
    if experiment == "pile":
        return metric == "settling_residual"
    return True


def _results(out: Path) -> dict[tuple[str, str], dict[str, dict]]:
    runs: dict[tuple[str, str], dict[str, dict]] = {}
    for path in sorted(out.glob("*/*/*/result.json")):
        result = json.loads(path.read_text())
        variation = path.parent.parent.name
        runs.setdefault((result["experiment"], variation), {})[result["solver"]] = result
    return runs


def _number(x: float | None) -> str:
    return "" if x is None else f"{x:.2e}"


def _outcome(result: dict) -> str:
    if result["outcome"] == "completed":
        return "completed"
    if result.get("diverged_at") is not None:
        return f"diverged at {result['diverged_at']:.2g} s"
    reason = result.get("failure") or ", ".join(result.get("missing", [])) or ""
    return f"{result['outcome']} ({reason})" if reason else result["outcome"]


def main(out: Path) -> None:
    runs = _results(out)
    print("| experiment | variation | solver | outcome | metrics | wall s |")
    print("|---|---|---|---|---|---:|")
    for (experiment, variation), solvers in runs.items():
        for name in sorted(solvers, key=lambda s: (s != OURS, s)):
            r = solvers[name]
            metrics = ", ".join(f"{k} {_number(v)}" for k, v in (r.get("metrics") or {}).items())
            # How deep nodes sank into obstacles, in rod radii: the suite reports it on every
            # run that has obstacles.
            sunk = (r.get("observations") or {}).get("max_penetration")
            if sunk is not None and sunk == sunk:
                metrics += f" (max_penetration {_number(sunk)})"
            wall = f"{r['wall_time']:.2f}" if r["outcome"] == "completed" else ""
            print(f"| {experiment} | {variation} | {name} | {_outcome(r)} | {metrics} | {wall} |")
    print()
    print("| experiment | variation | rapier-dlo / best peer, per metric | rapier-dlo / fastest peer, wall time |")
    print("|---|---|---|---:|")
    for (experiment, variation), solvers in runs.items():
        ours = solvers.get(OURS)
        peers = [r for n, r in solvers.items() if n != OURS and r["outcome"] == "completed"]
        if ours is None or ours["outcome"] != "completed" or not peers:
            continue
        ratios = []
        for metric, value in ours["metrics"].items():
            if not _is_error(experiment, metric, ours.get("values") or {}):
                continue
            best = min(
                (abs(p["metrics"][metric]) for p in peers if p["metrics"].get(metric) is not None),
                default=None,
            )
            if value is not None and best:
                ratios.append(f"{metric} {abs(value) / best:.2g}")
        fastest = min(p["wall_time"] for p in peers)
        print(
            f"| {experiment} | {variation} | {', '.join(ratios)} | {ours['wall_time'] / fastest:.2g} |"
        )


if __name__ == "__main__":
    main(Path(sys.argv[1]))
