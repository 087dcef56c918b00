"""The stage runner on toy stages: caching, staleness, --from/--to/--force, failure, kill -9 recovery."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from omnimanip_cli.cli import app
from tests import toy_stages

REPO = Path(__file__).resolve().parents[1]
cli = CliRunner()


@pytest.fixture(autouse=True)
def toys(monkeypatch):
    toy_stages.install(monkeypatch)


def calls(run: Path) -> list[str]:
    log = run / "toy_calls.log"
    return log.read_text().split() if log.exists() else []


def invoke(*args: str):
    return cli.invoke(app, [*args])


def test_run_caches_and_status(run_dir: Path) -> None:
    res = invoke("run", str(run_dir), "--to", "canonicalize")
    assert res.exit_code == 0, res.output
    assert calls(run_dir) == ["segment", "mesh", "canonicalize"]
    res = invoke("run", str(run_dir), "--to", "canonicalize")
    assert res.exit_code == 0 and res.output.count("up to date") == 3
    assert calls(run_dir) == ["segment", "mesh", "canonicalize"]
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert manifest["stages"]["mesh"]["status"] == "done"
    assert "mesh/result.json" in manifest["stages"]["mesh"]["outputs"]
    assert any(k.startswith("segment/") for k in manifest["stages"]["mesh"]["inputs"])
    out = invoke("status", str(run_dir)).output
    assert "segment" in out and "stale: never ran" in out  # primitives onwards never ran


def test_changing_one_section_reruns_that_stage_and_later_only(run_dir: Path) -> None:
    assert invoke("run", str(run_dir), "--to", "canonicalize").exit_code == 0
    status = invoke("status", str(run_dir), "--set", "mesh.completion.symmetry_tolerance=0.37").output
    assert "config changed" in status
    res = invoke("run", str(run_dir), "--to", "canonicalize", "--set", "mesh.completion.symmetry_tolerance=0.37")
    assert res.exit_code == 0, res.output
    assert calls(run_dir) == ["segment", "mesh", "canonicalize", "mesh", "canonicalize"]
    # the override is now part of the run's config.yaml: a plain rerun keeps it
    assert "symmetry_tolerance: 0.37" in (run_dir / "config.yaml").read_text()
    assert invoke("run", str(run_dir), "--to", "canonicalize").output.count("up to date") == 3


def test_edited_output_and_from_and_force(run_dir: Path) -> None:
    assert invoke("run", str(run_dir), "--to", "canonicalize").exit_code == 0
    (run_dir / "canonicalize" / "result.json").write_text('{"digest": "hand edit"}')
    assert "outputs changed" in invoke("status", str(run_dir)).output
    invoke("run", str(run_dir), "--to", "canonicalize")
    assert calls(run_dir)[-1] == "canonicalize" and len(calls(run_dir)) == 4
    invoke("run", str(run_dir), "--from", "mesh", "--to", "canonicalize")
    assert calls(run_dir)[4:] == ["mesh", "canonicalize"]
    invoke("run", str(run_dir), "--force", "--to", "mesh")
    assert calls(run_dir)[6:] == ["segment", "mesh"]


def test_single_stage_needs_upstream(run_dir: Path) -> None:
    res = invoke("mesh", str(run_dir))
    assert res.exit_code == 2 and "stage 'segment' has not run" in res.output


def test_a_failing_stage_exits_1_and_keeps_state(run_dir: Path) -> None:
    res = invoke("run", str(run_dir), "--to", "primitives", "--set", "viz.enabled=false")
    assert res.exit_code == 1
    assert "primitives" in res.output and "failed on purpose" in res.output
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert manifest["stages"]["primitives"]["status"] == "failed"
    assert "failed on purpose" in manifest["stages"]["primitives"]["error"]
    assert manifest["stages"]["canonicalize"]["status"] == "done"
    assert not (run_dir / "primitives").exists()


def test_a_failing_stage_may_keep_its_record(run_dir: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(toy_stages.FailingToyStage, "keep", True)
    res = invoke("run", str(run_dir), "--to", "primitives", "--set", "viz.enabled=false")
    assert res.exit_code == 1
    assert json.loads((run_dir / "primitives" / "record.json").read_text()) == {"tried": 3}
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert manifest["stages"]["primitives"]["status"] == "failed"
    assert "primitives" in invoke("status", str(run_dir)).output


def test_unknown_stage_name_exit_2(run_dir: Path) -> None:
    res = invoke("run", str(run_dir), "--to", "nonsense")
    assert res.exit_code == 2 and "unknown stage" in res.output


def test_recording_has_every_stage(run_dir: Path) -> None:
    from omnimanip_cli.viz.recorder import recording_entity_paths

    assert invoke("run", str(run_dir), "--to", "canonicalize").exit_code == 0
    paths = recording_entity_paths(run_dir / "recording.rrd")
    for expected in ("/observation/front/rgb", "/observation/front/depth", "/observation/cloud/front",
                     "/observation/front", "/segment/result", "/mesh/result", "/canonicalize/result"):
        assert expected in paths, paths
    res = invoke("view", str(run_dir), "--save")
    assert res.exit_code == 0 and "recording.rrd" in res.output


SUBPROCESS = """
import sys
sys.path.insert(0, {repo!r})
from tests import toy_stages
toy_stages.install()
from omnimanip_cli.cli import main
sys.argv = ["omnimanip", "run", {run!r}, "--to", "canonicalize", "--set", "viz.enabled=false"]
main()
"""


def _start(run: Path, slow: str) -> subprocess.Popen:
    env = dict(os.environ, TOY_SLOW_STAGE=slow)
    return subprocess.Popen([sys.executable, "-c", SUBPROCESS.format(repo=str(REPO), run=str(run))], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _wait_for(path: Path, timeout: float = 60) -> None:
    t0 = time.time()
    while not path.exists():
        assert time.time() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.05)


def test_kill_9_mid_write_then_rerun_recovers(run_dir: Path) -> None:
    assert invoke("run", str(run_dir), "--to", "canonicalize", "--set", "viz.enabled=false").exit_code == 0
    good = (run_dir / "mesh" / "result.json").read_text()
    # change mesh's config so it reruns, and kill it in the middle of writing its output
    cfg = run_dir / "config.yaml"
    data = yaml.safe_load(cfg.read_text())
    data["mesh"]["completion"]["symmetry_tolerance"] += 0.05
    cfg.write_text(yaml.safe_dump(data))
    proc = _start(run_dir, slow="mesh")
    _wait_for(run_dir / "toy_started")
    # a second process on the same run directory is refused with the holder's pid
    res = invoke("run", str(run_dir), "--to", "canonicalize")
    assert res.exit_code == 2 and f"pid {proc.pid}" in res.output
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (run_dir / "mesh" / "result.json").read_text() == good  # last good artifact, no partial file
    json.loads((run_dir / "manifest.json").read_text())  # manifest still valid JSON
    assert "interrupted" in invoke("status", str(run_dir)).output
    res = invoke("run", str(run_dir), "--to", "canonicalize", "--set", "viz.enabled=false")
    assert res.exit_code == 0, res.output
    assert (run_dir / "mesh" / "result.json").read_text() != good
    json.loads((run_dir / "mesh" / "result.json").read_text())
    assert not list(run_dir.glob(".staging-*"))


def test_oracle_backend_reads_sim_folder_as_input(run_dir: Path) -> None:
    (run_dir / "sim").mkdir()
    (run_dir / "sim" / "ground_truth.json").write_text("{}")
    assert invoke("run", str(run_dir), "--to", "segment", "--set", "viz.enabled=false").exit_code == 0
    (run_dir / "sim" / "ground_truth.json").write_text('{"changed": 1}')
    segment_row = next(line for line in invoke("status", str(run_dir)).output.splitlines() if "segment" in line)
    assert "up to date" in segment_row  # the geometric backend does not read sim/
    res = invoke("run", str(run_dir), "--to", "segment", "--set", "segment.backend=oracle", "--set",
                 "viz.enabled=false")
    assert res.exit_code == 0 and calls(run_dir) == ["segment", "segment"]
    (run_dir / "sim" / "ground_truth.json").write_text('{"changed": 2}')
    assert "inputs changed (sim/ground_truth.json)" in invoke("status", str(run_dir)).output
