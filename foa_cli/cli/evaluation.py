"""foa eval, eval-train and parse-bench: the paper's comparison and the parser's benchmark."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.table import Table

from foa_cli.cli.app import app, cfg, err, out
from foa_cli.cli.stages import ParserName, language_parser

if TYPE_CHECKING:

    pass


@app.command("parse-bench")
def parse_bench_cmd(
    labelled: Path = typer.Option(Path("tests/data/instructions.tsv"), "--labelled", help="Our labelled set (TSV)."),
    steps: Path = typer.Option(Path("tests/data/steps.jsonl"), "--steps", help="Our set of several steps (JSONL)."),
    alfred: Path = typer.Option(Path("../shared/instructions/alfred_valid_seen_goals.jsonl"), "--alfred", help="ALFRED goals (JSONL)."),
    alfred_steps: Path = typer.Option(Path("../shared/instructions/alfred_valid_seen_steps.jsonl"), "--alfred-steps",
                                      help="ALFRED step-by-step instructions (JSONL)."),
    parser: Optional[ParserName] = typer.Option(None, "--parser"),
    misses: int = typer.Option(0, "--misses", help="Show this many misses per set."),
) -> None:
    """Accuracy per field of the language parser, and its speed."""
    import time

    from foa_cli.eval.parse_bench import load_alfred, load_alfred_steps, load_steps, load_tsv, score

    t0 = time.perf_counter()
    lp = language_parser(parser)
    load_s = time.perf_counter() - t0
    table = Table(title=f"language parser: {lp.backend.info.backend} {lp.backend.info.model} {lp.backend.info.version} (loaded in {load_s:.1f} s)")
    fields = ("verbs", "target", "target (head noun)", "color", "step", "steps (whole list)")
    for col in ("set", "instructions", *fields, "instructions/s"):
        table.add_column(col, justify="left" if col == "set" else "right")
    for name, path, loader in (("ours", labelled, load_tsv), ("ours, several steps", steps, load_steps),
                               ("ALFRED valid_seen", alfred, load_alfred),
                               ("ALFRED valid_seen steps", alfred_steps, load_alfred_steps)):
        if not path.exists():
            err.print(f"[yellow]skipped[/] {name}: {path} not found", highlight=False)
            continue
        items = loader(path)
        t0 = time.perf_counter()
        result = score(lp, items)
        rate = len(items) / max(time.perf_counter() - t0, 1e-9)
        cells = [f"{100 * result.accuracy(k):.1f}%" if k in result.labelled else "—" for k in fields]
        table.add_row(name, str(len(items)), *cells, f"{rate:.0f}")
        for miss in result.misses[:misses]:
            got = [(st["object"]["name"], st["type"]) for st in miss["got"]["steps"]] if "steps (whole list)" in miss["failed"] else (miss["got"]["verbs"], miss["got"]["target"])
            err.print(f"  {name} miss {miss['failed']}: {miss['text']!r} -> {got}", highlight=False)
    out.print(table)


@app.command("eval")
def eval_cmd(
    data: Path = typer.Argument(..., help="A dataset folder: recordings with NAME.truth.json beside them."),
    report: Path = typer.Option(Path("report"), "-o", "--out", help="report.json, fig7_errors.png and runs/ go here."),
    model: Optional[Path] = typer.Option(None, "--model", help="A BSN baseline from foa eval-train (default: models/bsn.pt when it exists)."),
    jobs: int = typer.Option(1, "--jobs", "-j", min=1),
) -> None:
    """The paper's comparison (section IV): verbal FoA against the no-FoA and BSN baselines."""
    from rich.progress import Progress

    from foa_cli.eval.outcome import TABLE_HEAD, table_cells
    from foa_cli.eval.runner import evaluate_dataset

    if model is None and Path("models/bsn.pt").exists():
        model = Path("models/bsn.pt")
    with Progress(console=err, transient=True, disable=not err.is_terminal) as progress:
        task = progress.add_task("evaluating", total=None)
        rows, path = evaluate_dataset(cfg(), data, report, model, jobs, lambda n: progress.update(task, completed=n))
    table = Table(title=f"foa eval: {data}")
    for i, col in enumerate(TABLE_HEAD):
        table.add_column(col, justify="left" if i < 3 else "right")
    for r in rows:
        table.add_row(*table_cells(r))
    out.print(table)
    out.print(f"wrote {path}, {report / 'report.md'} and {report / 'fig7_errors.png'}", highlight=False)


@app.command("eval-train")
def eval_train_cmd(
    data: Path = typer.Argument(..., help="Training recordings (clean, another seed than the test set), with truth."),
    model: Path = typer.Option(Path("models/bsn.pt"), "-o", "--out", help="Where the model goes."),
    jobs: int = typer.Option(1, "--jobs", "-j", min=1),
    epochs: int = typer.Option(300, "--epochs"),
) -> None:
    """Train the BSN-style baseline of foa eval."""
    from foa_cli.eval.runner import train_dataset

    n = train_dataset(cfg(), data, model, model.parent / "train-runs", jobs, epochs)
    out.print(f"trained on {n} recordings: wrote {model}", highlight=False)
