"""Collect open-loop data on one rope, train the RBFN, and drive a rope it has not seen.

    pip install "./python[examples]"      # matplotlib, for the plot
    python python/examples/learn_and_control.py [--minutes 5] [--out errors.png]

The model learns on the paper's task-1 rope (0.5 m); the task runs on a 0.6 m rope
(scenes/task1_unseen_rope.ron), once with the online update of the adaptive controller and once
with the offline model alone, and the target's distance from its goal is plotted for both.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rapier_dlo as rd  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=5.0, help="minutes of training data")
    parser.add_argument("--out", type=Path, default=Path("errors.png"))
    args = parser.parse_args()

    seen = rd.builtin_scene("task1_fixed_target")
    unseen = rd.builtin_scene("task1_unseen_rope")
    data = rd.collect(seen, args.minutes)
    print(f"collected {data}")
    model, report = rd.train(data, scene=seen)
    print(f"trained {model}: final loss {report['epoch_loss'][-1]:.4f} in {report['train_seconds']:.1f} s")
    held_out = rd.collect(seen, 1.0, seed=1234)
    print("held-out errors on the seen rope:", model.evaluate(held_out, 5))

    fig, ax = plt.subplots(figsize=(7, 4))
    for online, label in [(True, "adaptive (online update)"), (False, "offline model only")]:
        controller = rd.Controller.adaptive(model, scene=unseen, online_update=online)
        run = rd.run_task(unseen, controller=controller)
        log, summary = run["log"], run["summary"]
        error_mm = 1000 * np.linalg.norm(log["dy"], axis=1)
        ax.plot(log["t"], error_mm, label=label)
        reached = summary["time_to_goal_s"]
        print(f"{label}: goal {'reached at %.1f s' % reached if reached is not None else 'not reached'}, "
              f"final error {1000 * summary['final_error_m']:.2f} mm, {controller.updates} updates")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("target error (mm)")
    ax.set_title("Task 1 on a 0.6 m rope, model trained on the 0.5 m rope")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
