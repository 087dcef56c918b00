from typer.testing import CliRunner

from omnimanip_cli.evaluation.commands import eval_app, markdown_table, print_table


def test_unknown_task_is_a_usage_error():
    result = CliRunner().invoke(eval_app, ["perception", "--tasks", "no_such_task", "--seeds", "0"])
    assert result.exit_code == 2
    assert "unknown task" in " ".join(result.output.replace("│", " ").split())


def test_table_prints_every_task_and_overall_with_failure_counts(capsys):
    from omnimanip_cli.evaluation.perception_eval import summarise

    objects = [{"mask_iou": 0.95, "rot_err_deg": 3.0, "upright": True},
               {"mask_iou": None, "rot_err_deg": None, "upright": True, "missing": "mask: none"}]
    good = summarise([{"plan_correct": True, "error": None, "seconds": 0.5}], objects[:1])
    bad = summarise([{"plan_correct": False, "error": "segment: x", "seconds": 0.5}] * 3, objects)
    print_table({"elevation": 45.0, "image_size": [320, 240], "depth_noise": "realsense", "seeds": [10000, 10001],
                 "seed_set": "reporting", "per_task": {"pour_tea": good, "open_drawer": bad}, "overall": bad})
    out = capsys.readouterr().out
    assert "pour_tea" in out and "overall" in out and "10000-10001" in out and "realsense" in out
    row = next(line for line in out.splitlines() if "open_drawer" in line)
    assert "(0/3)" in row and "0.950 / 0.950 (1)" in row
    md = markdown_table({"per_task": {"open_drawer": bad}, "overall": bad})
    assert "| `open_drawer` | 0/3 | 3 | 2 | 0.950 / 0.950 (1) |" in md and "**overall**" in md
