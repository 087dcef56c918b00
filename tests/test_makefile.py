"""make's stage targets rebuild exactly what is stale (toy stages stand in for the algorithms)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="make not installed")


def make(tmp_path: Path, run: Path, target: str, args: str = "") -> str:
    venv = tmp_path / "venv"  # a marker newer than pyproject.toml: make skips set-up
    venv.mkdir(exist_ok=True)
    (venv / ".installed").touch()
    omni = f"{sys.executable} -m tests.toy_cli"
    res = subprocess.run(["make", "--no-print-directory", "-C", str(REPO), f"VENV={venv}", f"OMNI={omni}",
                          f"RUN={run}", f"ARGS={args} --set viz.enabled=false", target],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout + res.stderr


def test_make_rebuilds_only_what_is_stale(tmp_path: Path, run_dir: Path) -> None:
    calls = run_dir / "toy_calls.log"
    make(tmp_path, run_dir, "canonicalize")
    assert calls.read_text().split() == ["segment", "mesh", "canonicalize"]
    out = make(tmp_path, run_dir, "canonicalize")
    assert "toy_cli segment" not in out and "toy_cli mesh" not in out and "is up to date" in out
    out = make(tmp_path, run_dir, "canonicalize", args="--set mesh.completion.symmetry_tolerance=0.53")
    assert "toy_cli segment" not in out
    assert calls.read_text().split() == ["segment", "mesh", "canonicalize", "mesh", "canonicalize"]
    status = subprocess.run([sys.executable, "-m", "tests.toy_cli", "status", str(run_dir)], cwd=REPO,
                            capture_output=True, text=True).stdout
    assert status.count("up to date") >= 3
