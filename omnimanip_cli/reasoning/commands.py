"""``omnimanip reasoner ...``: the reasoner's own commands (the lead mounts ``reasoner_app``)."""

from __future__ import annotations

from pathlib import Path

import typer

from omnimanip_cli.config import resolve_config
from omnimanip_cli.errors import ArtifactError
from omnimanip_cli.reasoning.errors import ReasonerError

reasoner_app = typer.Typer(help="The reasoner (VLM seat): check the configured endpoint.", no_args_is_help=True)


@reasoner_app.callback()
def _reasoner() -> None:
    """Commands of the reasoner seat."""


@reasoner_app.command("check")
def check(
    config: Path | None = typer.Option(None, "--config", "-c", help="run config YAML (its reasoner section)"),
    set_: list[str] = typer.Option([], "--set", help="override, e.g. reasoner.model=gpt-4o-mini"),
) -> None:
    """Send one tiny request to the configured endpoint; report model, latency and tokens."""
    from omnimanip_cli.reasoning.backends.openai_chat import OpenAIReasoner
    from omnimanip_cli.reasoning.factory import make_reasoner

    try:
        cfg = resolve_config(config, set_).reasoner
        reasoner = make_reasoner(cfg, None)
        if not isinstance(reasoner, OpenAIReasoner):
            typer.echo(f"reasoner backend {cfg.backend}: offline, no endpoint to check")
            return
        done = reasoner.ping()
    except ArtifactError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(e.exit_code) from e
    except ReasonerError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(e.exit_code) from e
    typer.echo(f"endpoint: {reasoner.endpoint}")
    typer.echo(f"model: {done.model}")
    typer.echo(f"latency: {done.latency_s * 1000:.0f} ms ({done.calls} call{'s' if done.calls != 1 else ''})")
    typer.echo(f"tokens: prompt {done.usage.prompt_tokens}, completion {done.usage.completion_tokens}, "
               f"total {done.usage.total_tokens}")
    typer.echo(f"reply: {done.text.strip()[:80]!r}")
