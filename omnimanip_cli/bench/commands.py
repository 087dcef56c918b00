"""The ``omnimanip bench`` sub-app. Commands only, no algorithms.

``omnimanip bench --tasks ... --trials N`` runs end-to-end trials (the callback, when no subcommand is
given); subcommands measure one part (``bench solve``) or rebuild a report (``bench report DIR``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer

bench_app = typer.Typer(help="Benchmarks: end-to-end trials in the simulated suite, the solver, reports.",
                        invoke_without_command=True)


def print_report(result: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    settings = result["settings"]
    table = Table(title=f"end-to-end, elevation {settings['elevation']:g} deg, depth noise {settings['depth_noise']}, "
                        f"seeds {settings['seeds'][0]}-{settings['seeds'][-1]}")
    for col in ("task", "success", "failures (stage: count)", "plan s", "exec s", "re-plans", "track mm"):
        table.add_column(col)
    rows = [*result["per_task"].items(), *result["groups"].items(), ("overall", result["overall"])]
    for name, s in rows:
        fails = ", ".join(f"{stage}: {f['count']}" for stage, f in s["failures"].items()) or "-"
        plan = s["planning_seconds"]["median"] if s["planning_seconds"] else None
        exe = s["execution_seconds"]["median"] if s["execution_seconds"] else None
        table.add_row(name, f"{s['successes']}/{s['trials']}", fails, "-" if plan is None else f"{plan:.1f}",
                      "-" if exe is None else f"{exe:.1f}", str(s["replans"]),
                      "-" if s["tracking_error_mm"] is None else f"{s['tracking_error_mm']:.1f}",
                      style="bold" if name in ("overall", "rigid", "articulated") else None)
    Console(width=160).print(table)


@bench_app.callback()
def trials(
    ctx: typer.Context,
    tasks: str = typer.Option("all", "--tasks", help="all, or task ids separated by commas"),
    trials_: int = typer.Option(10, "--trials", min=1, help="trials (seeds) per task"),
    seed_start: int = typer.Option(10000, "--seed-start", help="first seed (reporting seeds are 10000-10999)"),
    elevation: float = typer.Option(45.0, "--elevation", help="third-person camera elevation, degrees"),
    size: str = typer.Option("320x240", "--size", help="image size WIDTHxHEIGHT"),
    depth_noise: str = typer.Option("realsense", "--depth-noise", help="sensor noise: none, realsense, heavy"),
    config: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value (repeatable)"),
    out: Path = typer.Option(Path("runs/bench"), "--out", help="run directories go to OUT/<task>/seed_<seed>"),
    json_path: Path | None = typer.Option(None, "--json", help="write the report here (rewritten after each trial)"),
) -> None:
    """End-to-end trials: a capture, all seven stages and the execution per trial."""
    if ctx.invoked_subcommand is not None:
        return
    from omnimanip_cli.bench.trials import run_bench
    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.errors import ArtifactError
    from omnimanip_cli.sim.cameras import parse_size
    from omnimanip_cli.sim.errors import SimConfigError
    from omnimanip_cli.sim.tasks import task_ids

    known = task_ids()
    chosen = known if tasks == "all" else [t.strip() for t in tasks.split(",") if t.strip()]
    unknown = [t for t in chosen if t not in known]
    if unknown:
        raise typer.BadParameter(f"unknown task(s) {', '.join(unknown)}; known: {', '.join(known)}",
                                 param_hint="--tasks")
    if not 0.0 <= elevation <= 90.0:
        raise typer.BadParameter(f"{elevation} deg is outside 0..90", param_hint="--elevation")
    from omnimanip_cli.sim.depth_noise import NOISE_LEVELS

    if depth_noise not in NOISE_LEVELS:
        raise typer.BadParameter(f"{depth_noise!r} is not one of {', '.join(NOISE_LEVELS)}", param_hint="--depth-noise")
    try:
        image_size = parse_size(size)
        cfg = resolve_config(config, set_)
    except SimConfigError as e:
        raise typer.BadParameter(str(e), param_hint="--size") from e
    except ArtifactError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    seeds = range(seed_start, seed_start + trials_)
    total = len(chosen) * trials_
    interactive = sys.stderr.isatty()

    def line(r) -> str:  # type: ignore[no-untyped-def]
        verdict = "success" if r.success else f"failure at {r.failed_stage}: {r.reason}"
        return (f"{r.task} seed {r.seed}: {verdict} (plan {r.planning_seconds:.1f} s, "
                f"execute {r.execution_seconds:.1f} s)")

    if interactive:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      transient=False) as bar:
            job = bar.add_task("bench", total=total)

            def on_trial(r) -> None:  # type: ignore[no-untyped-def]
                bar.console.print(line(r))
                bar.advance(job)

            result = run_bench(chosen, seeds, out, cfg, elevation=elevation, image_size=image_size,
                               depth_noise=depth_noise, json_path=json_path, on_trial=on_trial,
                               progress=lambda m: bar.update(job, description=m[:60]))
    else:
        result = run_bench(chosen, seeds, out, cfg, elevation=elevation, image_size=image_size,
                           depth_noise=depth_noise, json_path=json_path, on_trial=lambda r: typer.echo(line(r)))
    print_report(result)
    if json_path is not None:
        typer.echo(f"wrote {json_path}")


@bench_app.command("solve")
def solve(
    runs: list[Path] = typer.Argument(..., help="Run directories whose rrc stage is done (their constraints)."),
    json_path: Path | None = typer.Option(None, "--json", help="Write the full result (every solve) here."),
    optimizers: str = typer.Option("torch,slsqp,dual_annealing", help="Comma-separated optimisers to time."),
    repeats: int = typer.Option(3, min=1, help="Solves per problem and optimiser (dual_annealing: once)."),
    config: Path | None = typer.Option(None, "--config", help="Config file (default: the embedded defaults)."),
    set_: list[str] = typer.Option([], "--set", help="section.key=value overrides."),
) -> None:
    """Time the end-effector pose optimisers, cold and warm, on the pose problems of real runs."""
    from omnimanip_cli.bench.solve_bench import OPTIMIZERS, bench_solve, table
    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.errors import ArtifactError

    chosen = tuple(o.strip() for o in optimizers.split(",") if o.strip())
    unknown = [o for o in chosen if o not in OPTIMIZERS]
    if unknown or not chosen:
        typer.echo(f"error: --optimizers: unknown {unknown} (known: {', '.join(OPTIMIZERS)})", err=True)
        raise typer.Exit(2)
    try:
        cfg = resolve_config(config, set_)
        result = bench_solve(list(runs), cfg, chosen, repeats, progress=typer.echo)
    except ArtifactError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(e.exit_code) from e
    if json_path is not None:
        from omnimanip_cli.artifacts.io import write_json_atomic

        write_json_atomic(json_path, result)
    typer.echo(table(result))
    if result["collision"] is not None:
        c = result["collision"]
        grid, ray = c["sdf_grid_ms"]["median"], c["raycasting_ms"]["median"]
        typer.echo(f"collision queries ({c['points_median']:.0f} points, median): SDF grid {grid:.2f} ms, "
                   f"RaycastingScene {ray:.2f} ms")
    if result["segment_to_solve_s"] is not None:
        s = result["segment_to_solve_s"]
        typer.echo(f"segment..solve: median {s['median']:.2f} s, p95 {s['p95']:.2f} s over {s['n']:.0f} runs")
