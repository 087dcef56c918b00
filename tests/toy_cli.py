"""`python -m tests.toy_cli ...`: the omnimanip CLI with toy stages (for the Makefile test)."""

from tests import toy_stages

toy_stages.install()

from omnimanip_cli.cli import main  # noqa: E402

main()
