import json
from pathlib import Path

from typer.testing import CliRunner

from omnimanip_cli.sim.commands import sim_app

runner = CliRunner()


def test_list_shows_ids_and_instructions() -> None:
    result = runner.invoke(sim_app, ["list"])
    assert result.exit_code == 0
    assert "pick_cup_on_dish" in result.output and "pick up the cup on the dish" in result.output
    rows = json.loads(runner.invoke(sim_app, ["list", "--json"]).output)
    assert {"id": "recycle_battery", "instruction": "recycle the battery"} in rows


def test_unknown_task_exits_2_listing_known_ids(tmp_path: Path) -> None:
    for args in (["oracle", "nope"], ["capture", "nope", "--out", str(tmp_path)], ["render", "nope", "--out", "x.png"]):
        result = runner.invoke(sim_app, args)
        assert result.exit_code == 2, result.output
        assert "pick_cup_on_dish" in result.output and "task" in result.output


def test_bad_elevation_and_size_exit_2_naming_the_field(tmp_path: Path) -> None:
    result = runner.invoke(sim_app, ["capture", "pick_cup_on_dish", "--out", str(tmp_path), "--elevation", "120"])
    assert result.exit_code == 2 and "elevation" in result.output
    result = runner.invoke(sim_app, ["capture", "pick_cup_on_dish", "--out", str(tmp_path), "--size", "32x32"])
    assert result.exit_code == 2 and "size" in result.output


def test_capture_and_render(tmp_path: Path) -> None:
    run = tmp_path / "run"
    result = runner.invoke(sim_app, ["capture", "recycle_battery", "--seed", "1", "--out", str(run), "--size", "64x64"])
    assert result.exit_code == 0, result.output
    assert (run / "observation" / "task.json").exists() and (run / "sim" / "scene.json").exists()
    png = tmp_path / "view.png"
    result = runner.invoke(sim_app, ["render", "recycle_battery", "--seed", "1", "--out", str(png), "--size", "64x64"])
    assert result.exit_code == 0 and png.read_bytes()[:4] == b"\x89PNG"


def test_oracle_json_report(tmp_path: Path) -> None:
    out = tmp_path / "oracle.json"
    result = runner.invoke(sim_app, ["oracle", "pick_cup_on_dish", "--trials", "1", "--seed-start", "3",
                                     "--json", str(out)])
    assert result.exit_code == 0, result.output
    assert "seed 3: success" in result.output
    report = json.loads(out.read_text())
    assert report == {"task": "pick_cup_on_dish", "trials": [{"seed": 3, "success": True}], "success_rate": 1.0}
