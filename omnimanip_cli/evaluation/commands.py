"""``omnimanip eval ...``: measurements against simulator ground truth (the lead mounts ``eval_app``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from omnimanip_cli.artifacts.io import write_json_atomic

eval_app = typer.Typer(no_args_is_help=True, help="Measure the stages against simulator ground truth.")



@eval_app.callback()
def _group() -> None:
    """Measure the stages against simulator ground truth."""  # keeps `eval perception` a subcommand


_COLUMNS = [("mask_iou", "mask IoU", "{:.3f}"), ("chamfer_cm", "Chamfer cm", "{:.2f}"),
            ("up_err_deg", "up err deg", "{:.1f}"), ("axis_err_deg", "axis err deg", "{:.1f}"),
            ("x_dir_err_deg", "+x err deg", "{:.1f}"),
            ("center_err_cm", "centre err cm", "{:.2f}"), ("seconds", "s / capture", "{:.2f}"),
            ("plan_accuracy", "plan acc", "{:.2f}")]


def _fmt(value: Any, pattern: str) -> str:
    return "-" if value is None else pattern.format(value)


def print_table(result: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"perception, elevation {result['elevation']:g} deg, "
                        f"{result['image_size'][0]}x{result['image_size'][1]}")
    table.add_column("task", no_wrap=True)
    table.add_column("ok", justify="right")
    table.add_column("failed", justify="right")
    for _, title, _ in _COLUMNS:
        table.add_column(title, justify="right")
    rows = list(result["per_task"].items()) + [("overall", result["overall"])]
    for name, summary in rows:
        failures = summary.get("failures", 0)
        n = f"{summary['captures'] - failures}/{summary['captures']}"
        table.add_row(name, n, str(failures), *[_fmt(summary.get(k), p) for k, _, p in _COLUMNS],
                      style="bold" if name == "overall" else None)
    Console(width=160).print(table)  # wide enough that no column is cut, also in logs


@eval_app.command("perception")
def perception(
    tasks: str = typer.Option("all", "--tasks", help="all, or task ids separated by commas"),
    seeds: str = typer.Option("0-4", "--seeds", help="seeds: A-B, or a comma list"),
    elevation: float = typer.Option(45.0, "--elevation", help="third-person camera elevation, degrees"),
    size: str = typer.Option("320x240", "--size", help="image size WIDTHxHEIGHT"),
    json_path: Path | None = typer.Option(None, "--json", help="write every record and the summaries here"),
    config_path: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value"),
) -> None:
    """Capture each task and seed, run segment, mesh and canonicalize, and score them against ground truth."""
    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.evaluation.perception_eval import evaluate, parse_seeds
    from omnimanip_cli.sim.cameras import parse_size
    from omnimanip_cli.sim.tasks import task_ids

    known = task_ids()
    chosen = known if tasks == "all" else [t.strip() for t in tasks.split(",") if t.strip()]
    unknown = [t for t in chosen if t not in known]
    if unknown:
        raise typer.BadParameter(f"unknown task(s) {', '.join(unknown)}; known: {', '.join(known)}",
                                 param_hint="--tasks")
    try:
        seed_list = parse_seeds(seeds)
    except ValueError as e:
        raise typer.BadParameter(str(e), param_hint="--seeds") from e
    config = resolve_config(config_path, set_)

    def progress(rec: dict[str, Any]) -> None:
        status = rec.get("error") or "ok"
        typer.echo(f"{rec['task']} seed {rec['seed']}: iou {_fmt(rec.get('mask_iou'), '{:.3f}')} "
                   f"chamfer {_fmt(rec.get('chamfer_cm'), '{:.2f}')} up {_fmt(rec.get('up_err_deg'), '{:.1f}')} "
                   f"axis {_fmt(rec.get('axis_err_deg'), '{:.1f}')} {_fmt(rec.get('seconds'), '{:.2f}')} s "
                   f"plan {rec.get('plan_correct')} [{status}]", err=True)

    result = evaluate(chosen, seed_list, elevation=elevation, image_size=parse_size(size), config=config,
                      progress=progress)
    print_table(result)
    if json_path is not None:
        write_json_atomic(json_path, result)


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
