from typer.testing import CliRunner

from omnimanip_cli.evaluation.commands import eval_app, print_table


def test_unknown_task_is_a_usage_error():
    result = CliRunner().invoke(eval_app, ["perception", "--tasks", "no_such_task", "--seeds", "0"])
    assert result.exit_code == 2
    assert "unknown task" in " ".join(result.output.replace("│", " ").split())


def test_table_prints_every_task_and_overall(capsys):
    summary = {"mask_iou": 0.9, "chamfer_cm": 0.4, "up_err_deg": 0.1, "axis_err_deg": 2.0, "x_dir_err_deg": 9.0,
               "center_err_cm": 0.3, "seconds": 0.7, "plan_accuracy": 1.0, "captures": 2, "failures": 0}
    bad = dict(summary, captures=3, failures=2)
    print_table({"elevation": 45.0, "image_size": [320, 240], "per_task": {"pour_tea": summary, "open_drawer": bad},
                 "overall": summary})
    out = capsys.readouterr().out
    assert "pour_tea" in out and "overall" in out and "failed" in out
    row = next(line for line in out.splitlines() if "open_drawer" in line)
    assert "1/3" in row and " 2 " in row
