"""The ``foa`` command line: thin typer commands over the stages.

Every FoaError becomes one line on stderr and its exit code; a traceback is
shown only with --debug.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console

from foa_cli import __version__
from foa_cli.config import Config, load_config
from foa_cli.errors import FoaError, UsageError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Verbal focus-of-attention task models from recorded demonstrations.")
out = Console(width=None if sys.stdout.isatty() else 160)
err = Console(stderr=True, width=None if sys.stderr.isatty() else 100000)
_state: dict[str, Any] = {"config": None, "set": ()}  # the global options, for cfg() and foa batch's workers


def _version(value: bool) -> None:
    if value:
        out.print(f"foa {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks."),
    config: Optional[Path] = typer.Option(None, "--config", help="A YAML file over configs/default.yaml."),
    set_: list[str] = typer.Option([], "--set", help="Override one key: section.key=value (repeatable)."),
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    _state.update(config=config, set=tuple(set_))  # --debug is read by main(), before click parses


def cfg() -> Config:
    """The resolved config of this invocation."""
    return load_config(_state["config"], _state["set"])


RECORDING_ARG = typer.Argument(..., help="An .mcap file or a rosbag2 folder.")
OUT_OPT = typer.Option(Path("out"), "-o", "--out", help="Artifacts go to OUT/NAME/.")
DETECTOR_OPT = typer.Option(None, "--detector", help="auto (default: select.measure.detector), recorded, ssd-coco or onnx.")
FORCE_OPT = typer.Option(False, "--force", help="Rerun even when the inputs did not change.")


def _mkdir(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise UsageError(f"{folder}: cannot create the folder, a file stands there; remove it or choose another path") from None


def main() -> None:
    """Entry point: run the app, mapping FoaError to one line and its exit code."""
    from foa_cli.pipeline.batch import die_with_parent

    die_with_parent()
    debug = "--debug" in sys.argv[1:]
    try:
        # Without standalone mode, click returns a typer.Exit's code; "foa" names the program in the usage line
        # however it was started (python -m foa_cli, or pytest's run of it, too).
        code = app(standalone_mode=False, prog_name="foa")
        if isinstance(code, int) and code:
            sys.exit(code)
    except FoaError as e:
        if debug:
            err.print_exception()
        err.print(f"[bold red]error:[/] {e}", highlight=False, soft_wrap=True)
        sys.exit(e.exit_code)
    except typer.Exit as e:
        sys.exit(e.exit_code)
    except typer.Abort:
        err.print("[bold red]aborted[/]")
        sys.exit(130)
    except typer.TyperException as e:  # click's (typer's own copy) usage errors: the message, the usage line, exit 2
        show = getattr(e, "show", None)
        if callable(show):
            show()
        else:
            err.print(f"[bold red]error:[/] {e}", highlight=False, soft_wrap=True)
        sys.exit(int(getattr(e, "exit_code", 2)))
    except Exception as e:  # anything unexpected
        if debug:
            raise
        err.print(f"[bold red]internal error:[/] {type(e).__name__}: {e} (run with --debug for the traceback)",
                  highlight=False, soft_wrap=True)
        sys.exit(70)
