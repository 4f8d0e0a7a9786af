"""The unknown-rope benchmark on a Ray cluster, merged into the same outputs as a local run.

Every model (one per draw and data budget) is collected and trained as a Ray task; the run list
is then cut into shards, each run as a Ray task with those models, and the shards' ``runs.csv``
are merged on the driver into ``runs.csv`` and ``summary.json``, exactly as
``cargo run --release --bin dlo -- benchmark`` writes them on one machine (wall times aside: each
run's ``step_us`` is measured where it ran). Every worker needs this package installed, built
from the same revision: ``merge`` refuses shards of another revision or other settings. The
heat maps are the command line's: ``cargo run --release --bin dlo -- benchmark merge OUT --out
FIGURES`` draws them from the merged directory.

    python -m rapier_dlo.ray_benchmark --scene scenes/task1_fixed_target.ron --quick \\
        --out out/ray --address auto --shards 16

    python -m rapier_dlo.ray_benchmark compare out/local out/ray   # exit 1 on a difference

``ray`` is imported only when a sweep runs (``pip install ray``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

from ._native import (
    Scene,
    benchmark_merge,
    benchmark_model_jobs,
    benchmark_shard,
    benchmark_train,
)

# Each task is one process on one CPU: its rayon pool gets one thread (results do not depend
# on the thread count).
_TASK_ENV = {"env_vars": {"RAYON_NUM_THREADS": "1"}}


def _train(scene_ron: str, draw: int, minutes: float, options: dict[str, Any]) -> list[str]:
    scene = Scene.from_ron(scene_ron, "benchmark scene")
    return benchmark_train(scene, draw, minutes, **options)


def _shard(scene_ron: str, index: int, count: int, models: list[str], options: dict[str, Any]) -> str:
    scene = Scene.from_ron(scene_ron, "benchmark scene")
    return benchmark_shard(scene, index, count, models=models, **options)


def run(
    scene: Scene,
    out: Path,
    shards: int = 8,
    address: Optional[str] = None,
    **options: Any,
) -> list[Path]:
    """Runs the benchmark of `scene` on the Ray cluster at `address` (``None``: the one this
    process is connected to, or a local one) in `shards` slices, and writes the merged outputs
    into `out`; returns the files. `options` are ``run_benchmark``'s: ``quick``, ``controllers``,
    ``variants``, ``targets``, ``seed``, ``seeds``."""
    import ray

    if shards < 1:
        raise ValueError(f"shards: must be at least 1, got {shards}")
    if not ray.is_initialized():
        ray.init(address=address)
    train = ray.remote(num_cpus=1, runtime_env=_TASK_ENV)(_train)
    shard = ray.remote(num_cpus=1, runtime_env=_TASK_ENV)(_shard)
    scene_ron = scene.to_ron()
    jobs = benchmark_model_jobs(scene, **options)
    trained = [train.remote(scene_ron, draw, minutes, options) for draw, minutes in jobs]
    models = [m for models in ray.get(trained) for m in models]
    models_ref = ray.put(models)
    texts = ray.get([shard.remote(scene_ron, k, shards, models_ref, options) for k in range(1, shards + 1)])
    out = Path(out)
    dirs = []
    for k, text in enumerate(texts, start=1):
        d = out / "shards" / f"{k}"
        d.mkdir(parents=True, exist_ok=True)
        (d / "runs.csv").write_text(text)
        dirs.append(d)
    return [Path(f) for f in benchmark_merge(dirs, out)]


# Columns and fields that are wall times, measured wherever a run ran.
_WALL_TIMES = {"step_us"}


def _without_wall_times(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_wall_times(v) for k, v in value.items() if k not in _WALL_TIMES}
    if isinstance(value, list):
        return [_without_wall_times(v) for v in value]
    return value


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def compare(a: Path, b: Path) -> list[str]:
    """The differences between two benchmark output directories, field by field: the first
    line of ``runs.csv`` (revision, shard, settings), every run's every column, and every field
    of ``summary.json``, wall times (``step_us``) aside. Empty when they agree."""
    differences = []
    a, b = Path(a), Path(b)
    lines = [(p / "runs.csv").read_text().splitlines() for p in (a, b)]
    if lines[0][:1] != lines[1][:1]:
        differences.append(f"runs.csv line 1 (revision, shard, settings): {lines[0][:1]} against {lines[1][:1]}")
    rows = [list(csv.DictReader(text[1:])) for text in lines]
    if len(rows[0]) != len(rows[1]):
        differences.append(f"runs.csv: {len(rows[0])} runs against {len(rows[1])}")
    for x, y in zip(*rows):
        for column in x:
            if column not in _WALL_TIMES and x[column] != y.get(column):
                differences.append(f"runs.csv run {x['index']}, `{column}`: {x[column]} against {y.get(column)}")
    summaries = [_without_wall_times(json.loads((p / "summary.json").read_text())) for p in (a, b)]

    def walk(x: Any, y: Any, at: str) -> None:
        if isinstance(x, dict) and isinstance(y, dict):
            for k in sorted(set(x) | set(y)):
                walk(x.get(k), y.get(k), f"{at}.{k}" if at else k)
        elif isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
            for k, (u, v) in enumerate(zip(x, y)):
                walk(u, v, f"{at}[{k}]")
        elif not _same(x, y):
            differences.append(f"summary.json `{at}`: {x} against {y}")

    walk(summaries[0], summaries[1], "")
    return differences


def _main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rapier_dlo.ray_benchmark", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command")
    cmp = sub.add_parser("compare", help="compare two output directories, wall times aside")
    cmp.add_argument("a", type=Path)
    cmp.add_argument("b", type=Path)
    parser.add_argument("--scene", type=Path, default=Path("scenes/task1_fixed_target.ron"))
    parser.add_argument("--out", type=Path, default=Path("out/ray_benchmark"))
    parser.add_argument("--address", default=None, help="the Ray cluster (default: a local one)")
    parser.add_argument("--shards", type=int, default=8)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", type=int, default=None)
    parser.add_argument("--controllers", default=None, help="comma-separated names")
    parser.add_argument("--variants", default=None, help="comma-separated names")
    args = parser.parse_args(argv)
    if args.command == "compare":
        differences = compare(args.a, args.b)
        for d in differences[:50]:
            print(d)
        print(f"{len(differences)} differences between {args.a} and {args.b}")
        return 1 if differences else 0
    options: dict[str, Any] = {"quick": args.quick, "seeds": args.seeds}
    if args.controllers:
        options["controllers"] = args.controllers.split(",")
    if args.variants:
        options["variants"] = args.variants.split(",")
    files = run(Scene.load(args.scene), args.out, shards=args.shards, address=args.address, **options)
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(_main())
