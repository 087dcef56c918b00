"""The ``omnimanip bench`` sub-app. Commands only, no algorithms.

``omnimanip bench --tasks ... --trials N`` runs end-to-end trials (the callback, when no subcommand is
given); subcommands measure one part (``bench solve``) or rebuild a report (``bench report DIR``).
"""

from __future__ import annotations

from pathlib import Path

import typer

bench_app = typer.Typer(help="Benchmarks: end-to-end trials in the simulated suite, the solver, reports.",
                        invoke_without_command=True)


@bench_app.callback()
def trials(ctx: typer.Context) -> None:
    """End-to-end trials: a capture, all seven stages and the execution per trial."""
    if ctx.invoked_subcommand is not None:
        return
    typer.echo("error: the end-to-end trial loop is not built yet (omnimanip bench); see the execute issue",
               err=True)
    raise typer.Exit(1)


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
