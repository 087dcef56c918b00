"""Stub trial functions for the benchmark's runner tests: records shaped like records.run_spec's, in no time.

Module-level functions, so spawned workers and Ray workers can import them. A call is logged by appending
the trial's key to ``spec.extra["log"]`` (a file), so a test can count what ran where.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from omnimanip_cli.bench.conditions import TrialSpec
from omnimanip_cli.bench.records import base_record, keep_run
from omnimanip_cli.bench.trials import TrialResult

# per ablation, which seeds fail (a made-up but fixed pattern: the tables must show it)
FAILING = {"none": {1}, "open_loop_planning": {0, 1}, "uniform_sampling": {0}}


def _log(spec: TrialSpec) -> None:
    log = spec.extra.get("log")
    if log:
        with open(log, "a") as f:
            f.write(f"{spec.key} {os.getpid()}\n")


def stub_trial(spec: TrialSpec) -> dict[str, Any]:
    _log(spec)
    Path(spec.run_dir).mkdir(parents=True, exist_ok=True)
    (Path(spec.run_dir) / "marker.txt").write_text("a trial ran here")
    success = spec.seed % 10 not in FAILING.get(spec.condition.ablation, set())
    result = TrialResult(spec.task, spec.seed, spec.run_dir, success, None if success else "rrc",
                         "" if success else "no candidate passed the checks", planning_seconds=2.5,
                         execution_seconds=10.0, stage_seconds={"segment": 0.5, "mesh": 0.5, "canonicalize": 0.5,
                                                                "primitives": 0.5, "rrc": 0.3, "solve": 0.2,
                                                                "execute": 10.0})
    iterations = [3, 2] if spec.condition.ablation == "uniform_sampling" else [1, 2]
    record = {**base_record(spec), **result.to_json(), "stages": {}, "execution_stages": [],
              "rrc_iterations": iterations, "wall_seconds": 0.01}
    record["kept"] = keep_run(spec.keep, success)
    if not record["kept"]:
        import shutil

        shutil.rmtree(spec.run_dir, ignore_errors=True)
    return record


def dies_once_trial(spec: TrialSpec) -> dict[str, Any]:
    """Its worker process dies the first time it runs a trial (a marker file remembers), then it works."""
    marker = Path(spec.extra["marker_dir"]) / spec.key.replace("/", "_")
    if not marker.exists():
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text("died")
        os._exit(3)
    return stub_trial(spec)


def always_dies_trial(spec: TrialSpec) -> dict[str, Any]:
    _log(spec)
    os._exit(3)


def raising_trial(spec: TrialSpec) -> dict[str, Any]:
    raise RuntimeError("the stub broke")
