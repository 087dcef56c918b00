"""The ``omnimanip bench`` sub-app. Commands only, no algorithms.

``omnimanip bench --tasks ... --trials N`` runs end-to-end trials (the callback, when no subcommand is
given); subcommands measure one part (``bench solve``) or rebuild a report (``bench report DIR``).
"""

from __future__ import annotations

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
