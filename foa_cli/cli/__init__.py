"""The ``foa`` command line: thin typer commands over the stages (see app.py)."""

from foa_cli.cli.app import app, main

__all__ = ["app", "main"]
