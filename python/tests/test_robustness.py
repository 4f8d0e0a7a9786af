"""What must never happen: a crashed interpreter, a leak, a silent wrong answer."""

import gc

import numpy as np
import pytest

import rapier_dlo as rd
from rapier_dlo import _native
from rapier_dlo.envs import TaskEnv

TINY = """
(
    dlo: (links: 4, length: 0.2, radius: 0.004),
    features: (count: 3, include_ends: true),
    settle_seconds: 0.2,
    task: (name: "tiny", kind: FixedTarget(feature: 3, position: (0.1, 0.1, 0.1)),
           model: "unused.ron", duration: 2.0),
)
"""


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def test_no_memory_growth_over_100000_steps():
    env = TaskEnv(rd.Scene.from_ron(TINY))
    env.reset(seed=0)
    action = env.to_action([0.01, 0.0, 0.0])
    steps, start = 0, None
    while steps < 100_000:
        _, _, terminated, truncated, _ = env.step(action)
        steps += 1
        if terminated or truncated:
            env.reset()
        if steps == 10_000:
            gc.collect()
            start = rss_bytes()
    gc.collect()
    grown = rss_bytes() - start
    # 90,000 steps leaking even 100 bytes each would grow by 9 MB.
    assert grown < 8 * 2**20, f"RSS grew by {grown / 2**20:.1f} MiB over 90,000 steps"


def test_a_rust_panic_surfaces_as_an_exception():
    with pytest.raises(BaseException, match="deliberate panic") as caught:
        _native._raise_rust_panic()
    assert type(caught.value).__name__ == "PanicException"


@pytest.mark.parametrize(
    "call",
    [
        lambda: rd.World(rd.Scene()).step(None),
        lambda: rd.World(rd.Scene()).step(np.zeros((3, 3))),
        lambda: rd.World(rd.Scene()).step(np.array([1e40, 0.0, 0.0])),  # inf in float32
        lambda: rd.Scene.from_dict({"dlo": {"links": 10**30}}),
        lambda: rd.Scene.from_dict({"dlo": "rope"}),
        lambda: rd.Scene.from_dict("not a dict"),
        lambda: rd.Dataset.from_arrays(np.zeros((0, 5, 3)), np.zeros((0, 5, 3)), np.zeros((0, 3)), np.zeros((0, 3)), 0.1),
        lambda: rd.Dataset.from_arrays(np.zeros((2, 5, 3)), np.zeros((2, 5, 3)), np.zeros((2, 3)), np.zeros((2, 3)), float("nan")),
        lambda: rd.collect(rd.Scene(), -1.0),
        lambda: TaskEnv(rd.Scene.from_ron(TINY)).native.render_rgb(),
        lambda: rd.envs.TaskEnv(rd.Scene.from_ron(TINY), randomize={"dlo.links": (1, 10**12)}).reset(seed=0),
    ],
)
def test_bad_input_raises_and_never_crashes(call):
    with pytest.raises((ValueError, RuntimeError, TypeError)):
        call()
