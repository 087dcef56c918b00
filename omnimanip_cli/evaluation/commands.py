"""``omnimanip eval ...``: measurements against simulator ground truth (the lead mounts ``eval_app``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import typer

from omnimanip_cli.artifacts.io import write_json_atomic
from omnimanip_cli.evaluation.seeds import seed_text

eval_app = typer.Typer(no_args_is_help=True, help="Measure the stages against simulator ground truth.")



@eval_app.callback()
def _group() -> None:
    """Measure the stages against simulator ground truth."""  # keeps `eval perception` a subcommand


# (summary key, column title, format)
_METRIC_COLUMNS = [("mask_iou", "mask IoU", "{:.3f}"), ("chamfer_cm", "Chamfer cm", "{:.2f}"),
                   ("up_err_deg", "up deg", "{:.1f}"), ("axis_err_deg", "axis deg", "{:.1f}"),
                   ("rot_err_deg", "rotation deg", "{:.1f}"), ("center_err_cm", "centre cm", "{:.2f}")]


def _fmt(value: Any, pattern: str) -> str:
    return "-" if value is None else pattern.format(value)


def metric_cell(summary: dict[str, Any], key: str, pattern: str) -> str:
    """'median / p90 (failures)' of one metric; failures are objects without a value (no mask, mesh, pose)."""
    m = summary.get(key) or {}
    cell = f"{_fmt(m.get('median'), pattern)} / {_fmt(m.get('p90'), pattern)}"
    return cell + (f" ({m['failures']})" if m.get("failures") else "")


def _share(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def print_table(result: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"perception, elevation {result['elevation']:g} deg, {result['image_size'][0]}x"
                        f"{result['image_size'][1]}, depth noise {result.get('depth_noise', '?')}, "
                        f"wrist camera at {result.get('wrist', 'home')}, seeds "
                        f"{seed_text(result.get('seeds', []))} ({result.get('seed_set', '?')}); cells: median / "
                        "p90 (objects failed)")
    for title in ("task", "captures", "stage failed", "plan acc", "objects"):
        table.add_column(title, justify="left" if title == "task" else "right", no_wrap=True)
    for _, title, _ in _METRIC_COLUMNS:
        table.add_column(title, justify="right")
    table.add_column("rot <= 10", justify="right")
    table.add_column("symmetry", justify="right")
    rows = list(result["per_task"].items()) + [("overall", result["overall"])]
    for name, s in rows:
        table.add_row(name, str(s["captures"]), str(s["stage_failures"]),
                      f"{_share(s['plan_accuracy'])} ({s['plans_correct']}/{s['captures']})", str(s["objects"]),
                      *[metric_cell(s, k, p) for k, _, p in _METRIC_COLUMNS], _share(s.get("rot_within_10deg")),
                      _share(s.get("symmetry_accuracy")), style="bold" if name == "overall" else None)
    console = Console(width=200)  # wide enough that no column is cut, also in logs
    console.print(table)
    apart = result["overall"].get("not_upright") or {}
    if apart.get("objects"):
        console.print(f"objects not standing upright: {apart['objects']}; up err "
                      f"{metric_cell(apart, 'up_err_deg', '{:.1f}')} deg, rotation "
                      f"{metric_cell(apart, 'rot_err_deg', '{:.1f}')} deg, mask IoU "
                      f"{metric_cell(apart, 'mask_iou', '{:.3f}')}")


def _check_wrist(wrist: str) -> None:
    from omnimanip_cli.sim.capture import check_wrist
    from omnimanip_cli.sim.errors import SimConfigError

    try:
        check_wrist(wrist)
    except SimConfigError as e:
        raise typer.BadParameter(str(e), param_hint="--wrist") from None


def _tasks_and_seeds(tasks: str, seeds: str, depth_noise: str, extra_tasks: Sequence[str] = ()
                     ) -> tuple[list[str], list[int]]:
    """--tasks (all or ids), --seeds and --depth-noise checked as usage errors (exit 2)."""
    from omnimanip_cli.evaluation.perception_eval import parse_seeds
    from omnimanip_cli.sim.depth_noise import NOISE_LEVELS
    from omnimanip_cli.sim.tasks import task_ids

    known = task_ids()
    chosen = known if tasks == "all" else [t.strip() for t in tasks.split(",") if t.strip()]
    known = [*known, *extra_tasks]
    unknown = [t for t in chosen if t not in known]
    if unknown or not chosen:
        raise typer.BadParameter(f"unknown task(s) {', '.join(unknown) or '(none given)'}; known: {', '.join(known)}",
                                 param_hint="--tasks")
    try:
        seed_list = parse_seeds(seeds)
    except ValueError as e:
        raise typer.BadParameter(str(e), param_hint="--seeds") from e
    if depth_noise not in NOISE_LEVELS:
        raise typer.BadParameter(f"{depth_noise!r} is not one of {', '.join(NOISE_LEVELS)}",
                                 param_hint="--depth-noise")
    return chosen, seed_list


def markdown_table(result: dict[str, Any]) -> str:
    """The per-task table as Markdown (the README's form): cells are median / p90 (objects failed)."""
    head = ["task", "plans right", "stage failed", "objects", *[t for _, t, _ in _METRIC_COLUMNS], "rot <= 10 deg",
            "symmetry right"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, s in [*result["per_task"].items(), ("overall", result["overall"])]:
        cells = [f"`{name}`" if name != "overall" else "**overall**", f"{s['plans_correct']}/{s['captures']}",
                 str(s["stage_failures"]), str(s["objects"]), *[metric_cell(s, k, p) for k, _, p in _METRIC_COLUMNS],
                 _share(s.get("rot_within_10deg")), _share(s.get("symmetry_accuracy"))]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"



@eval_app.command("perception")
def perception(
    tasks: str = typer.Option("all", "--tasks", help="all, or task ids separated by commas"),
    seeds: str = typer.Option("0-4", "--seeds", help="seeds: A-B, or a comma list"),
    elevation: float = typer.Option(45.0, "--elevation", help="third-person camera elevation, degrees"),
    size: str = typer.Option("320x240", "--size", help="image size WIDTHxHEIGHT"),
    depth_noise: str = typer.Option("realsense", "--depth-noise", help="sensor model: none, realsense, heavy"),
    wrist: str = typer.Option("look", "--wrist", help="the wrist camera at the capture: look (turned to see the "
                              "workspace) or home"),
    json_path: Path | None = typer.Option(None, "--json", help="write every record and the summaries here"),
    markdown_path: Path | None = typer.Option(None, "--markdown", help="write the per-task table as Markdown here"),
    config_path: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value"),
) -> None:
    """Capture each task and seed, run segment, mesh and canonicalize, and score them against ground truth."""
    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.evaluation.perception_eval import evaluate
    from omnimanip_cli.sim.cameras import parse_size
    from omnimanip_cli.sim.pose_scenes import EVAL_SCENES

    chosen, seed_list = _tasks_and_seeds(tasks, seeds, depth_noise, extra_tasks=EVAL_SCENES)
    _check_wrist(wrist)
    config = resolve_config(config_path, set_)

    def progress(cap: dict[str, Any], objects: list[dict[str, Any]]) -> None:
        parts = [f"{o['object']} iou {_fmt(o.get('mask_iou'), '{:.3f}')} cd {_fmt(o.get('chamfer_cm'), '{:.2f}')} "
                 f"rot {_fmt(o.get('rot_err_deg'), '{:.1f}')}" + (f" [{o['missing']}]" if o.get("missing") else "")
                 for o in objects]
        typer.echo(f"{cap['task']} seed {cap['seed']}: plan {cap.get('plan_correct')} "
                   f"{_fmt(cap.get('seconds'), '{:.2f}')} s; " + "; ".join(parts)
                   + (f" [{cap['error']}]" if cap.get("error") else ""), err=True)

    result = evaluate(chosen, seed_list, elevation=elevation, image_size=parse_size(size), config=config,
                      depth_noise=depth_noise, wrist=wrist, progress=progress)
    print_table(result)
    if json_path is not None:
        write_json_atomic(json_path, result)
    if markdown_path is not None:
        from omnimanip_cli.artifacts.io import write_text_atomic

        write_text_atomic(markdown_path, markdown_table(result))


@eval_app.command("outside")
def outside(
    dir_: Path = typer.Option(..., "--dir", help="folder of captures in the shared outside layout (searched "
                              "recursively for folders with instruction.txt and cam_<name>.json)"),
    json_path: Path | None = typer.Option(None, "--json", help="write every record and the summary here"),
    config_path: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value"),
    keep: Path | None = typer.Option(None, "--keep", help="keep the run directories under this folder"),
) -> None:
    """Import each outside capture, run segment, mesh and canonicalize, and score the plan and the masks."""
    from rich.console import Console
    from rich.table import Table

    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.evaluation.outside import evaluate_outside, plan_text

    config = resolve_config(config_path, set_)

    def progress(rec: dict[str, Any]) -> None:
        typer.echo(f"{rec['capture']}: segment {'ok' if rec.get('segment_ok') else 'failed'}, covers "
                   f"{rec.get('covers')}, iou {_fmt(rec.get('mask_iou'), '{:.3f}')} "
                   f"[{rec.get('error') or 'ok'}]", err=True)

    result = evaluate_outside(dir_, config, workdir=keep, progress=progress)
    table = Table(title=f"outside captures: {dir_}")
    for col in ("capture", "segment", "canonicalize", "plan", "covers", "mask IoU"):
        table.add_column(col, overflow="fold")
    for r in result["records"]:
        table.add_row(r["capture"], "ok" if r.get("segment_ok") else "failed",
                      "ok" if r.get("to_canonicalize") else (r.get("error") or "failed"), plan_text(r.get("plan")),
                      f"{r.get('covers')}" + (f" ({r['covered_by']})" if r.get("covered_by") else ""),
                      _fmt(r.get("mask_iou"), "{:.3f}"))
    s = result["summary"]
    table.add_row("overall", f"{s['segment_ok']}/{s['captures']}", f"{s['to_canonicalize']}/{s['captures']}",
                  f"{s['planned']}/{s['captures']} planned", f"{s['covers']}/{s['captures']}",
                  _fmt(s.get("median_mask_iou"), "{:.3f}"), style="bold")
    Console(width=200).print(table)
    if json_path is not None:
        write_json_atomic(json_path, result)


@eval_app.command("primitives")
def primitives(
    tasks: str = typer.Option("all", "--tasks", help="all, or task ids separated by commas"),
    seeds: str = typer.Option("0-4", "--seeds", help="seeds: A-B, or a comma list"),
    elevation: float = typer.Option(45.0, "--elevation", help="third-person camera elevation, degrees"),
    size: str = typer.Option("320x240", "--size", help="image size WIDTHxHEIGHT"),
    depth_noise: str = typer.Option("realsense", "--depth-noise", help="sensor model: none, realsense, heavy"),
    rrc: bool = typer.Option(False, "--rrc", help="also run rrc and score the accepted constraints"),
    wrist: str = typer.Option("look", "--wrist", help="the wrist camera at the capture: look (turned to see the "
                              "workspace) or home"),
    json_path: Path = typer.Option(..., "--json", help="write every record and the summaries here"),
    markdown_path: Path | None = typer.Option(None, "--markdown", help="write the table as Markdown here"),
    workdir: Path | None = typer.Option(None, "--workdir", help="keep the runs here and reuse the stages that "
                                        "are up to date (captures and perception are shared between settings); "
                                        "up to date means same config and inputs, not same code: after a code "
                                        "change use a fresh folder"),
    config_path: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value"),
) -> None:
    """Capture each task and seed, run segment .. primitives (.. rrc), score each stage's chosen constraint
    against the simulator's named parts and joint axes."""
    import shlex
    import sys

    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.evaluation.primitives_eval import evaluate
    from omnimanip_cli.evaluation.primitives_report import markdown, print_table
    from omnimanip_cli.sim.cameras import parse_size

    chosen, seed_list = _tasks_and_seeds(tasks, seeds, depth_noise)
    _check_wrist(wrist)
    config = resolve_config(config_path, set_)

    def progress(cap: dict[str, Any], stages: list[dict[str, Any]]) -> None:
        parts = [f"{s['stage']} {s['action']} " + (f"[{s['failure']}]" if s.get("failure") else
                 f"pts {_fmt(s.get('active_err_cm'), '{:.1f}')}/{_fmt(s.get('passive_err_cm'), '{:.1f}')} cm "
                 f"dir {'ok' if s.get('direction_right') else 'WRONG'} plan {'ok' if s.get('plan_correct') else 'no'}"
                 + (f" rrc {s['rrc_iterations']} it" if s.get("rrc_iterations") is not None else ""))
                 for s in stages]
        typer.echo(f"{cap['task']} seed {cap['seed']}: primitives {_fmt(cap.get('primitives_s'), '{:.2f}')} s; "
                   + "; ".join(parts) + (f" [{cap['error']}]" if cap.get("error") else ""), err=True)

    result = evaluate(chosen, seed_list, elevation=elevation, image_size=parse_size(size), config=config,
                      depth_noise=depth_noise, with_rrc=rrc, workdir=workdir, wrist=wrist, progress=progress)
    result["overrides"] = list(set_)
    command = "omnimanip eval " + " ".join(shlex.quote(a) for a in sys.argv[sys.argv.index("primitives"):]) \
        if "primitives" in sys.argv else "omnimanip eval primitives"
    result["command"] = command
    print_table(result)
    write_json_atomic(json_path, result)
    if markdown_path is not None:
        markdown_path.write_text(markdown(result, command))
