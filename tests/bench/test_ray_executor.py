"""``--executor ray``: a local Ray with 2 CPUs runs two short (stub) trials; a lost worker's trial is retried once.

Skipped when ray is not installed (it is an optional extra: pip install -e '.[ray]'; the dev extra has it).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from omnimanip_cli.bench.driver import run_benchmark
from tests.bench import stub_trials
from tests.bench.test_benchmark import logged, matrix

ray = pytest.importorskip("ray", reason="ray is not installed (optional extra: pip install -e '.[ray]')")


@pytest.fixture(scope="module")
def local_ray():
    # the workers import the stubs from the repository (and keep whatever path found ray itself)
    path = os.pathsep.join(p for p in (str(Path(__file__).resolve().parents[2]), os.environ.get("PYTHONPATH")) if p)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": {"PYTHONPATH": path}})
    yield
    ray.shutdown()


def test_two_trials_run_as_ray_tasks_and_only_the_driver_writes_the_report(tmp_path: Path, local_ray) -> None:
    out, log = tmp_path / "bench", tmp_path / "calls.log"
    specs = matrix(out, tasks=["recycle_battery"], log=str(log))  # two seeds
    result = run_benchmark(specs, out, executor="ray", trial_fn=stub_trials.stub_trial)
    assert result["ran"] == 2
    trials = json.loads((out / "report.json").read_text())["trials"]
    assert sorted(t["seed"] for t in trials) == [100, 101]
    assert all(t["attempts"] == 1 and "pid" in t["worker"] for t in trials)
    assert len(logged(log)) == 2
    again = run_benchmark(specs, out, executor="ray", trial_fn=stub_trials.stub_trial)
    assert again["ran"] == 0 and len(logged(log)) == 2  # resumed: nothing ran twice


def test_a_trial_whose_ray_worker_died_is_retried_once(tmp_path: Path, local_ray) -> None:
    out = tmp_path / "bench"
    specs = matrix(out, tasks=["pour_tea"], seeds=[100], marker_dir=str(tmp_path / "markers"))
    run_benchmark(specs, out, executor="ray", trial_fn=stub_trials.dies_once_trial)
    (t,) = json.loads((out / "report.json").read_text())["trials"]
    assert t["status"] == "done" and t["attempts"] == 2

    out2 = tmp_path / "bench2"
    run_benchmark(matrix(out2, tasks=["pour_tea"], seeds=[100]), out2, executor="ray",
                  trial_fn=stub_trials.always_dies_trial)
    data = json.loads((out2 / "report.json").read_text())
    assert data["trials"] == [] and data["lost"][0]["attempts"] == 2
