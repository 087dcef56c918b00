"""The benchmark: conditions to configs, the driver (resume, workers, lost workers, --keep), the report and plots.

Stub trial functions (tests/bench/stub_trials.py) stand in for real trials everywhere but in the one CLI test
that runs a real, short trial.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
from pathlib import Path

import pytest
from PIL import Image
from typer.testing import CliRunner

from omnimanip_cli.bench import records as records_module
from omnimanip_cli.bench.conditions import (
    Condition,
    ConditionError,
    TrialSpec,
    condition_config,
    conditions,
    trial_matrix,
)
from omnimanip_cli.bench.driver import run_benchmark
from omnimanip_cli.bench.records import run_spec
from omnimanip_cli.bench.tables import all_tables
from omnimanip_cli.cli import app
from omnimanip_cli.config import RunConfig
from tests.bench import stub_trials

REPO = Path(__file__).resolve().parents[2]
TASKS = ["pour_tea", "recycle_battery", "open_jar"]
SEEDS = [100, 101]


def matrix(out: Path, ablations=("none",), elevations=(45.0,), noises=("realsense",), perturbs=(0.0,),
           tasks=TASKS, seeds=SEEDS, keep: str = "failed", **extra: object) -> list[TrialSpec]:
    specs = trial_matrix(RunConfig(), conditions(list(ablations), list(elevations), list(noises), list(perturbs)),
                         list(tasks), list(seeds), (320, 240), str(out), keep)
    return [dataclasses.replace(s, extra=dict(extra)) for s in specs]


def logged(log: Path) -> list[str]:
    return log.read_text().split("\n")[:-1] if log.exists() else []


def report_json(out: Path) -> dict:
    return json.loads((out / "report.json").read_text())


def table(tables: list[dict], ident: str, n: int = 0) -> dict:
    return [t for t in tables if t["id"] == ident][n]


def row(t: dict, name: str) -> dict[str, str]:
    r = next(r for r in t["rows"] if r[0] == name)
    return dict(zip(t["columns"], r))


# ---------------------------------------------------------------- conditions


def test_each_ablation_changes_the_config_key_it_names() -> None:
    base = RunConfig()
    assert condition_config(base, Condition("open_loop_planning")).rrc.enabled is False
    assert condition_config(base, Condition("open_loop_execution")).execute.closed_loop is False
    assert condition_config(base, Condition("uniform_sampling")).primitives.direction_sampling == "uniform"
    assert condition_config(base, Condition("reasoner_noise=0.3")).reasoner.noise == 0.3
    moved = condition_config(base, Condition(perturb_cm=5.0)).execute.sim.displace
    assert moved.enabled and moved.distance == pytest.approx(0.05)
    assert condition_config(base, Condition()) == base
    for bad in ("open_loop", "reasoner_noise=2", "reasoner_noise=x"):
        with pytest.raises(ConditionError):
            Condition(bad).overrides()


def test_trials_are_keyed_by_task_seed_and_a_hash_of_everything_that_changes_them(tmp_path: Path) -> None:
    specs = matrix(tmp_path, ablations=("none", "open_loop_planning"), elevations=(0.0, 90.0))
    assert len(specs) == 2 * 2 * len(TASKS) * len(SEEDS) and len({s.key for s in specs}) == len(specs)
    assert len({s.config_hash for s in specs}) == 4  # per condition, not per task or seed
    again = matrix(tmp_path, ablations=("none", "open_loop_planning"), elevations=(0.0, 90.0))
    assert [s.key for s in again] == [s.key for s in specs]  # stable across runs: resumable
    assert len({s.run_dir for s in specs}) == len(specs)
    changed = RunConfig.model_validate({"rrc": {"max_initial": 3}})
    other = trial_matrix(changed, conditions(["none"], [0.0], ["realsense"], [0.0]), TASKS, SEEDS, (320, 240),
                         str(tmp_path))
    assert not {s.key for s in other} & {s.key for s in specs}
    assert conditions(["reasoner_noise=0.30", "reasoner_noise=0.3"], [45], ["none"], [0]) == [
        Condition("reasoner_noise=0.3", 45.0, "none", 0.0)]


def test_the_wrist_camera_setting_is_a_condition_of_its_own(tmp_path: Path) -> None:
    conds = conditions(["none"], [0.0], ["realsense"], [0.0], ["look", "home"])
    assert [c.wrist for c in conds] == ["look", "home"] and Condition().wrist == "look"
    assert conds[1].label() == "none, elev 0, noise realsense, wrist home" and "wrist" not in conds[0].label()
    specs = trial_matrix(RunConfig(), conds, TASKS, SEEDS, (320, 240), str(tmp_path))
    assert len({s.config_hash for s in specs}) == 2 and len({s.key for s in specs}) == len(specs)
    assert {s.describe()["wrist"] for s in specs} == {"look", "home"}


def test_tables_tell_the_wrist_settings_apart_and_old_records_were_at_home(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    specs = trial_matrix(RunConfig(), conditions(["none"], [0.0, 45.0], ["realsense"], [0.0], ["look", "home"]),
                         TASKS, SEEDS, (320, 240), str(out))
    run_benchmark(specs, out, trial_fn=stub_trials.stub_trial)
    trials = report_json(out)["trials"]
    sweeps = [t for t in all_tables(trials) if t["id"] == "sweep_elevation"]
    assert len(sweeps) == 2 and sorted("wrist camera at home" in t["title"] for t in sweeps) == [False, True]
    from omnimanip_cli.bench.tables import setting_of

    old = {k: v for k, v in trials[0].items() if k != "wrist"}
    assert setting_of(old).wrist == "home" and setting_of(trials[0]).wrist == trials[0]["wrist"]


# ---------------------------------------------------------------- driver


def test_a_rerun_skips_finished_trials_and_runs_only_new_ones(tmp_path: Path) -> None:
    out, log = tmp_path / "bench", tmp_path / "calls.log"
    first = run_benchmark(matrix(out, log=str(log)), out, trial_fn=stub_trials.stub_trial)
    assert first["ran"] == 6 and len(logged(log)) == 6
    data = report_json(out)
    assert len(data["trials"]) == 6 and data["runs"][0]["ran"] == 6
    t = data["trials"][0]
    assert {"seed", "config_hash", "stage_seconds", "failed_stage", "reason", "rrc_iterations"} <= t.keys()
    again = run_benchmark(matrix(out, log=str(log)), out, trial_fn=stub_trials.stub_trial)
    assert again["ran"] == 0 and again["skipped"] == 6 and len(logged(log)) == 6
    more = run_benchmark(matrix(out, seeds=[100, 101, 102], log=str(log)), out,
                         trial_fn=stub_trials.stub_trial)
    assert more["ran"] == 3 and {line.split()[0].split("/")[1] for line in logged(log)[6:]} == {"102"}
    assert len(report_json(out)["trials"]) == 9 and len(report_json(out)["runs"]) == 3


def test_two_workers_are_two_processes_and_record_every_trial(tmp_path: Path) -> None:
    out, log = tmp_path / "bench", tmp_path / "calls.log"
    result = run_benchmark(matrix(out, log=str(log)), out, trial_fn=stub_trials.stub_trial, workers=2)
    assert result["ran"] == 6
    assert len({line.split()[1] for line in logged(log)}) == 2  # two worker pids
    assert all(t["attempts"] == 1 for t in report_json(out)["trials"])


def test_a_lost_worker_costs_one_retry_and_twice_lost_is_listed_not_counted(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    specs = matrix(out, tasks=["pour_tea"], marker_dir=str(tmp_path / "markers"))
    run_benchmark(specs, out, trial_fn=stub_trials.dies_once_trial, workers=2)
    trials = report_json(out)["trials"]
    assert len(trials) == 2 and all(t["attempts"] == 2 and t["status"] == "done" for t in trials)

    out2, log = tmp_path / "bench2", tmp_path / "calls.log"
    run_benchmark(matrix(out2, tasks=["pour_tea"], seeds=[100], log=str(log)), out2,
                  trial_fn=stub_trials.always_dies_trial, workers=2)
    data = report_json(out2)
    assert data["trials"] == [] and len(data["lost"]) == 1 and len(logged(log)) == 2
    assert "worker lost 2 times" in data["lost"][0]["reason"]
    assert "lost" in (out2 / "report.md").read_text()
    run_benchmark(matrix(out2, tasks=["pour_tea"], seeds=[100], log=str(log)), out2,
                  trial_fn=stub_trials.stub_trial)
    data = report_json(out2)
    assert len(data["trials"]) == 1 and data["lost"] == []  # the rerun retried it


def test_a_trial_that_raises_is_a_counted_failure_at_crash(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    run_benchmark(matrix(out, tasks=["pour_tea"], seeds=[100]), out, trial_fn=stub_trials.raising_trial)
    (t,) = report_json(out)["trials"]
    assert t["status"] == "done" and not t["success"] and t["failed_stage"] == "crash"
    assert "RuntimeError: the stub broke" in t["reason"]


@pytest.mark.parametrize(("keep", "kept"), [("all", {100, 101}), ("failed", {101}), ("none", set())])
def test_keep_prunes_trial_run_directories(tmp_path: Path, keep: str, kept: set[int]) -> None:
    out = tmp_path / "bench"
    specs = matrix(out, tasks=["pour_tea"], keep=keep)  # the stub fails seed 101 under none
    run_benchmark(specs, out, trial_fn=stub_trials.stub_trial)
    assert {s.seed for s in specs if Path(s.run_dir).exists()} == kept
    assert {t["seed"] for t in report_json(out)["trials"] if t["kept"]} == kept


def test_a_displacement_on_a_fixed_target_is_not_applicable_and_not_run(tmp_path: Path) -> None:
    (spec,) = matrix(tmp_path, tasks=["close_drawer"], seeds=[3], perturbs=(5.0,))
    record = run_spec(spec)
    assert record["status"] == "not_applicable" and "cabinet" in record["reason"]
    assert not Path(spec.run_dir).exists()
    (movable,) = matrix(tmp_path, tasks=["recycle_battery"], seeds=[3], perturbs=(5.0,))
    assert records_module._perturb_not_applicable(movable) is None


# ---------------------------------------------------------------- report


def test_the_tables_put_the_papers_numbers_beside_ours(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    specs = matrix(out, ablations=("none", "open_loop_planning", "uniform_sampling"), elevations=(0.0, 45.0))
    run_benchmark(specs, out, trial_fn=stub_trials.stub_trial)
    tables = all_tables(report_json(out)["trials"])
    t1 = table(tables, "table1")
    pour = row(t1, "`pour_tea`")  # the stub: none fails seed 101, open-loop planning fails both
    assert pour["ours: none"] == "1/2" and pour["paper: closed-loop"] == "7/10"
    assert pour["vs paper closed-loop (points)"] == "-20.0"
    assert pour["ours: open_loop_planning"] == "0/2" and pour["paper: open-loop"] == "6/10"
    assert pour["vs paper open-loop (points)"] == "-60.0"
    rigid = row(t1, "**rigid total**")
    assert rigid["paper: closed-loop"] == "15/20 (75.0%)" and rigid["ours: none"] == "2/4 (50.0%)"
    assert row(t1, "**articulated total**")["paper: closed-loop"] == "6/10 (60.0%)"
    assert row(t1, "`open_jar`")["vs ours none (points)"] == "+0.0"  # uniform fails 100 instead of 101
    t2 = table(tables, "sweep_elevation")
    assert t2["columns"][1:3] == ["0 deg", "45 deg"]
    assert row(t2, "paper OmniManip (`recycle_battery`)")["0 deg"] == "7/10"
    assert row(t2, "paper ReKep (`recycle_battery`)")["45 deg"] == "3/10"
    t3 = table(tables, "table3")
    uniform = row(t3, "uniform (ours: uniform_sampling)")
    assert uniform["`recycle_battery` RRC iterations"].startswith("2.50")  # stub: [3, 2] per trial
    assert row(t3, "paper: uniform")["`pour_tea` RRC iterations"] == "3.4"
    deltas = table(tables, "ablations")
    assert row(deltas, "open_loop_planning")["overall"] == "0/6 (0.0%)"
    assert row(deltas, "open_loop_planning")["vs none"] == "-50.0"


def test_bench_report_rebuilds_markdown_and_plots_from_report_json(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    run_benchmark(matrix(out, ablations=("none", "uniform_sampling"), elevations=(0.0, 90.0)), out,
                  trial_fn=stub_trials.stub_trial)
    (out / "report.md").unlink()
    for p in (out / "plots").iterdir():
        p.unlink()
    res = CliRunner().invoke(app, ["bench", "report", str(out)])
    assert res.exit_code == 0, res.output
    text = (out / "report.md").read_text()
    assert "Table 1" in text and "Table 2" in text and "Table 3" in text and "paper: closed-loop" in text
    names = {p.name for p in (out / "plots").iterdir()}
    assert {"success_per_task.png", "success_vs_elevation.png", "rrc_iterations.png"} <= names
    for name in names:
        assert f"plots/{name}" in text
        with Image.open(out / "plots" / name) as im:
            assert im.format == "PNG" and im.size[0] > 500
            assert len(im.convert("RGB").getcolors(1 << 16) or []) > 5  # drawn, not blank


def test_bench_report_names_a_missing_or_corrupt_report(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["bench", "report", str(tmp_path)])
    assert res.exit_code == 2 and "report.json" in res.output
    (tmp_path / "report.json").write_text("{not json")
    res = CliRunner().invoke(app, ["bench", "report", str(tmp_path)])
    assert res.exit_code == 2 and "report.json" in res.output


# ---------------------------------------------------------------- CLI


def test_the_cli_builds_the_matrix_from_its_options(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(records_module, "run_spec", stub_trials.stub_trial)
    out = tmp_path / "bench"
    args = ["bench", "--tasks", "pour_tea,open_jar", "--trials", "2", "--seed-start", "100", "--ablation", "none",
            "--ablation", "open_loop_planning,reasoner_noise=0.5", "--elevations", "0,90", "--depth-noise",
            "none,heavy", "--out", str(out), "--keep", "none"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    trials = report_json(out)["trials"]
    assert len(trials) == 2 * 2 * 3 * 2 * 2
    assert {t["ablation"] for t in trials} == {"none", "open_loop_planning", "reasoner_noise=0.5"}
    assert {t["elevation"] for t in trials} == {0.0, 90.0} and {t["depth_noise"] for t in trials} == {"none", "heavy"}
    assert "Sensor noise sweep" in (out / "report.md").read_text()
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0 and "48 already in" in res.output


@pytest.mark.parametrize("bad", [["--ablation", "closed_loop"], ["--keep", "some"], ["--elevations", "0,120"],
                                 ["--depth-noise", "none,fog"], ["--executor", "slurm"], ["--perturb", "x"]])
def test_the_cli_refuses_a_bad_option(bad: list[str], tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["bench", "--tasks", "pour_tea", "--trials", "1", "--out", str(tmp_path), *bad])
    assert res.exit_code == 2, res.output
    assert not (tmp_path / "report.json").exists()


def test_one_real_trial_through_the_cli_records_stages_rrc_iterations_and_seconds(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    res = CliRunner().invoke(app, ["bench", "--tasks", "press_red_button", "--trials", "1", "--seed-start", "3",
                                   "--size", "160x120", "--set", "viz.enabled=false", "--keep", "all",
                                   "--out", str(out)])
    assert res.exit_code == 0, res.output
    (t,) = report_json(out)["trials"]
    assert t["status"] == "done" and t["seed"] == 3 and len(t["config_hash"]) == 12
    assert set(t["stages"]) == {"segment", "mesh", "canonicalize", "primitives", "rrc", "solve", "execute"}
    assert t["stages"]["segment"]["outcome"] == "done" and t["stages"]["segment"]["seconds"] > 0
    if t["stages"]["rrc"]["outcome"] == "done":
        assert t["rrc_iterations"] and all(n >= 1 for n in t["rrc_iterations"])
    if t["success"]:
        assert t["execution_stages"] and all(s["outcome"] == "success" for s in t["execution_stages"])
    else:
        assert t["failed_stage"] and t["reason"]
    assert Path(t["run_dir"]).is_dir() and (out / "report.md").is_file()


@pytest.mark.skipif(shutil.which("make") is None, reason="make not installed")
def test_make_bench_runs_the_default_table_and_writes_the_report(tmp_path: Path) -> None:
    venv = tmp_path / "venv"  # a marker newer than pyproject.toml: make skips set-up
    venv.mkdir()
    (venv / ".installed").touch()
    res = subprocess.run(["make", "--no-print-directory", "-n", "-C", str(REPO), f"VENV={venv}", "bench"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    line = next(s for s in res.stdout.replace("\\\n", " ").splitlines() if " bench " in s)
    for part in ("--tasks all", "--trials 10", "--seed-start 10000", "--out runs/bench"):
        assert part in line


def test_comparisons_use_only_the_trials_every_column_shares(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    run_benchmark(matrix(out, tasks=["pour_tea", "recycle_battery"]), out, trial_fn=stub_trials.stub_trial)
    run_benchmark(matrix(out, ablations=("open_loop_planning",), tasks=["pour_tea"]), out,
                  trial_fn=stub_trials.stub_trial)
    t1 = table(all_tables(report_json(out)["trials"]), "table1")
    assert [r[0] for r in t1["rows"]] == ["`pour_tea`", "**rigid total**"]  # recycle_battery has no open-loop twin
    assert "2 trials outside" in t1["note"]


def test_failure_reasons_that_differ_only_in_numbers_count_as_one() -> None:
    def failed(seed: int, mm: int) -> dict:
        return {"task": "recycle_battery", "seed": seed, "status": "done", "success": False, "failed_stage": "rrc",
                "reason": f"it penetrates the table by {mm} mm", "run_dir": "x"}

    (t,) = [t for t in all_tables([failed(1, 118), failed(2, 109), failed(3, 5)]) if t["id"] == "failures"]
    assert t["rows"][0][2] == "3" and t["rows"][0][4] == "e.g. it penetrates the table by 118 mm (3)"
