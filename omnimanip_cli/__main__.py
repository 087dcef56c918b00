"""``python -m omnimanip_cli`` runs the CLI (the same as the ``omnimanip`` console script)."""

from omnimanip_cli.cli import main

main()
