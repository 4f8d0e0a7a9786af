"""The benchmark in pieces, as a cluster runs it: models trained job by job, the run list in
shards, the shards merged. The merged outputs equal one whole run's, run for run."""

import csv
import json

import pytest

import rapier_dlo as rd
from rapier_dlo import _native
from rapier_dlo.ray_benchmark import compare

# Small models (0.5 min of data) on the nominal rope, two draws: two short training jobs.
OPTIONS = dict(controllers=["adaptive", "offline-rbfn"], variants=["model 0.5 min"], targets=2, seeds=2)


def read_runs(path):
    lines = path.read_text().splitlines()
    info = json.loads(lines[0].removeprefix("# rapier-dlo benchmark: "))
    return info, list(csv.DictReader(lines[1:]))


def test_shards_of_a_sweep_merge_into_the_whole_run(task1_scene, tmp_path):
    jobs = _native.benchmark_model_jobs(task1_scene, **OPTIONS)
    assert jobs == [(0, 0.5), (1, 0.5)]
    models = [m for draw, minutes in jobs for m in _native.benchmark_train(task1_scene, draw, minutes, **OPTIONS)]
    assert len(models) == 2
    dirs = []
    for k in (1, 2):
        text = _native.benchmark_shard(task1_scene, k, 2, models=models, **OPTIONS)
        d = tmp_path / f"shard{k}"
        d.mkdir()
        (d / "runs.csv").write_text(text)
        dirs.append(d)
    files = _native.benchmark_merge(dirs, tmp_path / "merged")
    assert {f.name for f in files} == {"runs.csv", "summary.json"}

    whole = rd.run_benchmark(task1_scene, **OPTIONS)
    info, runs = read_runs(tmp_path / "merged" / "runs.csv")
    assert info == whole["info"]
    assert info["revision"] == rd.__revision__ and info["shard"] == {"index": 1, "count": 1}
    assert len(runs) == len(whole["runs"]) == 2 * 2 * 2
    def as_in_csv(value):
        return str(value).lower() if isinstance(value, bool) else value

    for merged, one in zip(runs, whole["runs"]):
        for column in ("index", "draw", "controller", "target", "success", "steps"):
            assert merged[column] == str(as_in_csv(one[column])), (column, merged, one)
        assert float(merged["final_error_m"]) == one["final_error_m"]
    summary = json.loads((tmp_path / "merged" / "summary.json").read_text())
    strip = lambda cells: [{k: v for k, v in c.items() if k != "step_us"} for c in cells]
    assert strip(summary["cells"]) == strip(whole["summary"]["cells"])
    assert summary["comparisons"] == whole["summary"]["comparisons"]
    assert compare(tmp_path / "merged", tmp_path / "merged") == []
    # compare names a changed run and a changed summary field, and ignores wall times.
    changed = tmp_path / "changed"
    changed.mkdir()
    text = (tmp_path / "merged" / "runs.csv").read_text().splitlines()
    row = text[2].split(",")
    row[7] = "99"  # time_to_goal_s of run 0
    row[11] = "12345"  # step_us, a wall time
    (changed / "runs.csv").write_text("\n".join(text[:2] + [",".join(row)] + text[3:]) + "\n")
    edited = dict(summary, comparisons=[dict(summary["comparisons"][0], pairs=0)])
    (changed / "summary.json").write_text(json.dumps(edited))
    differences = compare(tmp_path / "merged", changed)
    assert any("run 0, `time_to_goal_s`" in d for d in differences), differences
    assert any("comparisons[0].pairs" in d for d in differences), differences
    assert not any("step_us" in d for d in differences), differences

    # A shard of other settings is refused, naming the setting.
    odd = tmp_path / "odd"
    odd.mkdir()
    (odd / "runs.csv").write_text(_native.benchmark_shard(task1_scene, 2, 2, models=models, **dict(OPTIONS, seed=7)))
    with pytest.raises(ValueError, match="setting `seed`: 7 against 2024"):
        _native.benchmark_merge([dirs[0], odd], tmp_path / "bad")
    with pytest.raises(ValueError, match="not one of the benchmark's model jobs"):
        _native.benchmark_train(task1_scene, 5, 0.5, **OPTIONS)
    with pytest.raises(ValueError, match="models\\[0\\]"):
        _native.benchmark_shard(task1_scene, 1, 2, models=["{}"], **OPTIONS)
