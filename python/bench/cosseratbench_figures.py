"""The figures of docs/cosseratbench.md, drawn from a ``cosseratbench run`` output folder's
trajectories (the suite's ``site`` plays the same files back in a browser).

    python python/bench/cosseratbench_figures.py OUT docs/figures

- ``cosseratbench_capstan.png``: how far each solver's rope has slid over the cylinder (the
  suite's ``slide``, the light end's highest rise so far), against time, at three overhangs (fractions of the longest that holds): below 1 it should stay put,
  above 1 slide off.
- ``cosseratbench_pile.png``: each solver's rope at the end of the pile experiment, seen from
  the side and from above.

Needs matplotlib (not a dependency of the package).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cosseratbench.trajectory import Trajectory  # noqa: E402

SOLVERS = ("rapier-dlo", "mujoco", "pyelastica")
COLOURS = {"rapier-dlo": "tab:red", "mujoco": "tab:blue", "pyelastica": "tab:green"}


def _trajectory(out: Path, experiment: str, variation: str, solver: str) -> Trajectory | None:
    path = out / experiment / variation / solver / "trajectory.npz"
    return Trajectory.load(path) if path.exists() else None


def capstan(out: Path, figures: Path) -> None:
    overhangs = (("default", 0.8), ("overhang=0.95", 0.95), ("overhang=1.1", 1.1))
    fig, axes = plt.subplots(1, len(overhangs), figsize=(11, 3.4), sharey=True)
    for ax, (variation, overhang) in zip(axes, overhangs):
        for solver in SOLVERS:
            trajectory = _trajectory(out, "capstan", variation, solver)
            if trajectory is None:
                continue
            # The suite's slide: the most the light end has risen so far (a rope that slides
            # off falls, so its height alone would mislead).
            light_end = trajectory.positions[0][:, 0, 2]
            rise = np.maximum(np.maximum.accumulate(light_end - light_end[0]), 1e-5)
            ax.semilogy(trajectory.times, rise * 1000.0, color=COLOURS[solver], label=solver)
        verdict = "should hold" if overhang < 1.0 else "should slide off"
        ax.set_title(f"overhang {overhang} ({verdict})")
        ax.set_xlabel("time (s)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("slide: light end's highest rise (mm)")
    axes[0].legend()
    fig.suptitle("cosseratbench capstan, friction 0.3, 100 elements")
    fig.tight_layout()
    fig.savefig(figures / "cosseratbench_capstan.png", dpi=110)


def pile(out: Path, figures: Path) -> None:
    present = [s for s in SOLVERS if _trajectory(out, "pile", "default", s) is not None]
    fig, axes = plt.subplots(2, len(present), figsize=(3.6 * len(present), 6.4), squeeze=False)
    for column, solver in enumerate(present):
        nodes = _trajectory(out, "pile", "default", solver).positions[0][-1]
        side, top = axes[0, column], axes[1, column]
        side.plot(nodes[:, 0], nodes[:, 2], color=COLOURS[solver], lw=1.5)
        side.set_title(f"{solver}: side (x, z)")
        top.plot(nodes[:, 0], nodes[:, 1], color=COLOURS[solver], lw=1.5)
        top.set_title("from above (x, y)")
        for ax in (side, top):
            ax.set_aspect("equal")
            ax.grid(True, alpha=0.3)
        side.set_ylim(-0.01, 0.2)
    fig.suptitle("cosseratbench pile, default variation, at the end of the run (m)")
    fig.tight_layout()
    fig.savefig(figures / "cosseratbench_pile.png", dpi=110)


def main(out: Path, figures: Path) -> None:
    figures.mkdir(parents=True, exist_ok=True)
    capstan(out, figures)
    pile(out, figures)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
