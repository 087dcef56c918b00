"""Guards that simulator ground truth never reaches a default stage.

A default run must not depend on RUN/sim/ (removing it changes no artifact) and must not even import
the simulator package; backends that do read RUN/sim/ say so when they register, and the manifest
then tracks it, whatever the backend is called.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from omnimanip_cli.backends import reads_sim, register
from omnimanip_cli.config import RunConfig
from omnimanip_cli.stages.registry import get_stage

REPO = Path(__file__).resolve().parents[1]

_RUN_DEFAULT_PIPELINE = """
import json, sys
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.runner import run_pipeline
config = RunConfig.model_validate({"viz": {"enabled": False}})
hashes = {}
for root in sys.argv[1:]:
    run = RunDir(root)
    results = run_pipeline(run, config, ["segment", "mesh", "canonicalize"])
    assert all(r.outcome == "ran" for r in results), [(r.stage, r.error) for r in results]
    hashes[root] = {s: run.hash_tree(run.stage_dir(s)) for s in ("segment", "mesh", "canonicalize")}
sim = sorted(m for m in sys.modules if m.startswith("omnimanip_cli.sim"))
print(json.dumps({"hashes": hashes, "sim_imported": sim}))
"""


def test_a_default_run_neither_reads_nor_imports_the_simulator(tmp_path: Path) -> None:
    from omnimanip_cli.sim.capture import capture

    with_sim = tmp_path / "with_sim"
    capture("pick_cup_on_dish", 0, with_sim, image_size=(160, 120))
    without_sim = tmp_path / "without_sim"
    shutil.copytree(with_sim, without_sim)
    shutil.rmtree(without_sim / "sim")
    env = {**os.environ, "PYTHONPATH": str(REPO), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run([sys.executable, "-c", _RUN_DEFAULT_PIPELINE, str(with_sim), str(without_sim)],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["sim_imported"] == []
    a, b = result["hashes"][str(with_sim)], result["hashes"][str(without_sim)]
    assert a == b and all(a.values())


def test_stage_inputs_track_sim_by_registration_not_by_name(monkeypatch) -> None:
    from omnimanip_cli import backends

    stage = get_stage("mesh")
    monkeypatch.setattr(backends, "BACKENDS", {seat: dict(table) for seat, table in backends.BACKENDS.items()})
    monkeypatch.setattr(backends, "READS_SIM", set(backends.READS_SIM))
    register("mesh", "from_sim_meshes", reads_sim=True)(lambda ctx, job: None)
    register("mesh", "oracle_lookalike")(lambda ctx, job: None)
    assert reads_sim("mesh", "from_sim_meshes") and not reads_sim("mesh", "oracle_lookalike")
    config = RunConfig.model_validate({"mesh": {"backend": "from_sim_meshes"}})
    assert "sim" in stage.reads(config)
    assert "sim" not in stage.reads(RunConfig.model_validate({"mesh": {"backend": "oracle_lookalike"}}))
    assert "sim" not in stage.reads(RunConfig())
    for seat in ("segment", "mesh", "canonicalize"):  # the built-in oracles declare it
        get_stage(seat)
        assert reads_sim(seat, "oracle")
