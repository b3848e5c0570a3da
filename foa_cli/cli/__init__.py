"""The ``foa`` command line: thin typer commands over the stages (the only room that imports typer and rich).

app.py holds the app, the global options and main(); each group of commands
registers itself on import: stages.py (parse, select, detect, encode, run,
batch), data.py (config, inspect, plot, synth), evaluation.py (eval,
eval-train, parse-bench).
"""

from foa_cli.cli import data, evaluation, stages  # noqa: F401  (registers the commands)
from foa_cli.cli.app import app, main

__all__ = ["app", "main"]
