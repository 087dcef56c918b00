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


def print_report(result: dict[str, Any], title: str | None = None) -> None:
    from rich.console import Console
    from rich.table import Table

    settings = result["settings"]
    table = Table(title=title or f"end-to-end, elevation {settings['elevation']:g} deg, depth noise "
                                 f"{settings['depth_noise']}, seeds {settings['seeds'][0]}-{settings['seeds'][-1]}")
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


def _line(r: dict[str, Any]) -> str:
    if r.get("status") != "done":
        return f"{r['task']} seed {r['seed']} [{r.get('ablation', 'none')}]: {r.get('status')} ({r.get('reason', '')})"
    verdict = "success" if r.get("success") else f"failure at {r.get('failed_stage')}: {r.get('reason', '')}"
    return (f"{r['task']} seed {r['seed']} [{r.get('ablation', 'none')}, {r.get('elevation', 45):g} deg, "
            f"{r.get('depth_noise')}]: {verdict} (plan {r.get('planning_seconds', 0):.1f} s, "
            f"execute {r.get('execution_seconds', 0):.1f} s)")


def _split(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


@bench_app.callback()
def trials(
    ctx: typer.Context,
    tasks: str = typer.Option("all", "--tasks", help="all, or task ids separated by commas"),
    trials_: int = typer.Option(10, "--trials", min=1, help="trials (seeds) per task"),
    seed_start: int = typer.Option(10000, "--seed-start", help="first seed (reporting seeds are 10000-10999)"),
    elevation: float = typer.Option(45.0, "--elevation", help="third-person camera elevation, degrees"),
    elevations: str | None = typer.Option(None, "--elevations", help="viewpoint sweep: elevations separated by "
                                          "commas, e.g. 0,25,45,75,90 (replaces --elevation)"),
    size: str = typer.Option("320x240", "--size", help="image size WIDTHxHEIGHT"),
    depth_noise: str = typer.Option("realsense", "--depth-noise", help="sensor noise: none, realsense, heavy; "
                                    "several separated by commas sweep them"),
    ablation: list[str] = typer.Option([], "--ablation", help="none, open_loop_planning, open_loop_execution, "
                                       "uniform_sampling, reasoner_noise=P (repeatable or comma-separated; "
                                       "default none)"),
    perturb: str = typer.Option("0", "--perturb", help="mid-episode displacement of the last stage's target, cm "
                                "(0: none; several separated by commas sweep them)"),
    wrist: str = typer.Option("look", "--wrist", help="the wrist camera at the capture: look (the hand turned "
                              "to see the workspace), home (arm at home: third-person view only); both "
                              "separated by a comma compare them"),
    config: Path | None = typer.Option(None, "--config", help="run config YAML (defaults otherwise)"),
    set_: list[str] = typer.Option([], "--set", help="config override section.key=value (repeatable)"),
    out: Path = typer.Option(Path("runs/bench"), "--out", help="DIR: report.json, report.md, plots/, and the "
                             "trials' run directories DIR/<task>/seed_<seed>-<config hash>"),
    json_path: Path | None = typer.Option(None, "--json", help="also write report.json here (after each trial)"),
    workers: int = typer.Option(1, "--workers", min=1, help="local worker processes (each its own MuJoCo); with "
                                "--executor ray and no address: the local Ray's CPUs"),
    keep: str = typer.Option("failed", "--keep", help="trial run directories to keep: failed, all, none"),
    executor: str = typer.Option("local", "--executor", help="local (processes on this machine) or ray"),
    ray_address: str | None = typer.Option(None, "--ray-address", help="an existing Ray cluster (e.g. "
                                           "ray://head:10001 or auto); none: start a local Ray"),
) -> None:
    """End-to-end trials: a capture, all seven stages and the execution per trial, per condition; a report.

    The same command again skips the trials DIR/report.json already holds (keyed by task, seed, config hash).
    """
    if ctx.invoked_subcommand is not None:
        return
    from omnimanip_cli.bench.conditions import ConditionError, conditions, parse_floats, trial_matrix
    from omnimanip_cli.bench.driver import EXECUTORS, run_benchmark
    from omnimanip_cli.bench.executors import ExecutorError
    from omnimanip_cli.bench.records import KEEP
    from omnimanip_cli.config import resolve_config
    from omnimanip_cli.errors import ArtifactError
    from omnimanip_cli.sim.cameras import parse_size
    from omnimanip_cli.sim.depth_noise import NOISE_LEVELS
    from omnimanip_cli.sim.errors import SimConfigError
    from omnimanip_cli.sim.tasks import task_ids

    known = task_ids()
    chosen = known if tasks == "all" else _split(tasks)
    unknown = [t for t in chosen if t not in known]
    if unknown:
        raise typer.BadParameter(f"unknown task(s) {', '.join(unknown)}; known: {', '.join(known)}",
                                 param_hint="--tasks")
    try:
        elevs = parse_floats(elevations, "--elevations") if elevations is not None else [elevation]
        perturbs = parse_floats(perturb, "--perturb")
    except ConditionError as e:
        raise typer.BadParameter(str(e)) from e
    bad = [e for e in elevs if not 0.0 <= e <= 90.0]
    if bad:
        raise typer.BadParameter(f"{bad[0]:g} deg is outside 0..90", param_hint="--elevation(s)")
    if any(p < 0 for p in perturbs):
        raise typer.BadParameter("a displacement cannot be negative", param_hint="--perturb")
    noises = _split(depth_noise)
    wrong = [n for n in noises if n not in NOISE_LEVELS]
    if wrong or not noises:
        raise typer.BadParameter(f"{(wrong or [depth_noise])[0]!r} is not one of {', '.join(NOISE_LEVELS)}",
                                 param_hint="--depth-noise")
    from omnimanip_cli.sim.capture import check_wrist

    try:
        wrists = [check_wrist(w) for w in _split(wrist)] or [check_wrist(wrist)]
    except SimConfigError as e:
        raise typer.BadParameter(str(e), param_hint="--wrist") from None
    if keep not in KEEP:
        raise typer.BadParameter(f"{keep!r} is not one of {', '.join(KEEP)}", param_hint="--keep")
    if executor not in EXECUTORS:
        raise typer.BadParameter(f"{executor!r} is not one of {', '.join(EXECUTORS)}", param_hint="--executor")
    ablations = [a for text in ablation for a in _split(text)] or ["none"]
    try:
        image_size = parse_size(size)
        cfg = resolve_config(config, set_)
        conds = conditions(ablations, elevs, noises, perturbs, wrists)
        specs = trial_matrix(cfg, conds, chosen, list(range(seed_start, seed_start + trials_)), image_size,
                             str(out.resolve()), keep)  # absolute: a Ray worker may start elsewhere
    except SimConfigError as e:
        raise typer.BadParameter(str(e), param_hint="--size") from e
    except ConditionError as e:
        raise typer.BadParameter(str(e), param_hint="--ablation") from e
    except ArtifactError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    command = "omnimanip bench " + " ".join(sys.argv[sys.argv.index("bench") + 1:] if "bench" in sys.argv else [])
    interactive = sys.stderr.isatty()

    def plan(todo: int, skipped: int, echo: Any = typer.echo) -> None:
        echo(f"{len(specs)} trials ({len(conds)} conditions x {len(chosen)} tasks x {trials_} seeds): "
             f"{skipped} already in {out / 'report.json'}, {todo} to run on {executor} x{workers}")

    try:
        if interactive:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            with Progress(TextColumn("bench"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as bar:
                job = bar.add_task("bench", total=len(specs))

                def on_plan(todo: int, skipped: int) -> None:
                    plan(todo, skipped, echo)
                    bar.update(job, completed=skipped)

                def on_record(r: dict[str, Any]) -> None:
                    bar.console.print(_line(r), markup=False, highlight=False)  # "[none, ...]" is no markup
                    bar.advance(job)

                def echo(text: str) -> None:
                    bar.console.print(text, markup=False, highlight=False)

                result = run_benchmark(specs, out, executor=executor, workers=workers, ray_address=ray_address,
                                       command=command, json_copy=json_path, on_record=on_record, on_plan=on_plan)
        else:
            result = run_benchmark(specs, out, executor=executor, workers=workers, ray_address=ray_address,
                                   command=command, json_copy=json_path, on_record=lambda r: typer.echo(_line(r)),
                                   on_plan=plan)
    except ExecutorError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from e
    _print_conditions(result["ledger"], specs)
    typer.echo(f"{result['ran']} trials run in {result['seconds']:.0f} s, {result['skipped']} skipped; "
               f"wrote {result['markdown']}, {result['json']}, {len(result['plots'])} plots in {out / 'plots'}")


def _print_conditions(ledger: Any, specs: list[Any]) -> None:
    """The trial-loop table per condition of this command (the tables with the paper's are in report.md)."""
    from omnimanip_cli.bench.tables import as_result
    from omnimanip_cli.bench.trials import report

    by_condition: dict[Any, list[Any]] = {}
    for s in specs:
        r = ledger.trials.get(s.key)
        if r is not None and r.get("status") == "done":
            by_condition.setdefault(s.condition, []).append(as_result(r))
    for c, results in by_condition.items():
        seeds = sorted({r.seed for r in results})
        print_report(report(results, {"elevation": c.elevation, "depth_noise": c.depth_noise, "seeds": seeds}),
                     title=f"{c.label()}, seeds {seeds[0]}-{seeds[-1]}")


@bench_app.command("report")
def report_cmd(out: Path = typer.Argument(..., help="a benchmark's DIR (holding report.json)")) -> None:
    """Rebuild DIR/report.md, the tables in DIR/report.json and DIR/plots/ from the trials in DIR/report.json."""
    from omnimanip_cli.bench.driver import rebuild_report
    from omnimanip_cli.errors import ArtifactError

    try:
        result = rebuild_report(out)
    except ArtifactError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(e.exit_code) from e
    n = len(result["ledger"].trials)
    typer.echo(f"{n} trials: wrote {result['markdown']}, {result['json']}, {len(result['plots'])} plots")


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
