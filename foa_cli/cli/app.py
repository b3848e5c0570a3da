"""The ``foa`` command line: thin typer commands over the stages.

Every FoaError becomes one line on stderr and its exit code; a traceback is
shown only with --debug.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import typer
from rich.console import Console
from rich.table import Table

from foa_cli import __version__
from foa_cli.config import Config, load_config
from foa_cli.errors import FoaError, UsageError

if TYPE_CHECKING:
    from rich.progress import Progress

    from foa_cli.stages.parse.parser import LanguageParser
from foa_cli.stages.detect import stage as detect_stage
from foa_cli.stages.encode import stage as encode_stage
from foa_cli.stages.parse import stage as parse_stage
from foa_cli.stages.select import stage as select_stage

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


@app.command("config")
def config_cmd() -> None:
    """Print the resolved config as YAML."""
    import yaml

    resolved = cfg()
    out.print(f"# from: {', '.join(resolved.source)}", highlight=False)
    out.print(yaml.safe_dump(resolved.to_dict(), sort_keys=False), highlight=False, end="")


@app.command("inspect")
def inspect_cmd(
    recording: Path = typer.Argument(..., help="An .mcap file or a rosbag2 folder."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
    salvage: bool = typer.Option(False, "--salvage", help="Read the readable part of a truncated file."),
) -> None:
    """Topics, types, counts, rates, duration, and which roles were found."""
    from foa_cli.recording.inspection import inspect
    from foa_cli.recording.reader import Recording

    info = inspect(Recording(recording, cfg().recording, salvage=salvage or None))
    if info.truncated:
        err.print(f"[yellow]warning:[/] {recording}: truncated; only the readable part was read (--salvage)",
                  highlight=False, soft_wrap=True)
    if as_json:
        sys.stdout.write(json.dumps(info.to_dict(), indent=2) + "\n")
        return
    table = Table(title=f"{recording}  ·  {info.duration_s:.2f} s  ·  {info.message_count} messages")
    for col in ("topic", "type", "encoding", "count", "rate Hz", "role"):
        table.add_column(col, justify="right" if col in ("count", "rate Hz") else "left")
    for row in info.topics:
        table.add_row(row.topic, row.type, row.encoding, str(row.count),
                      "" if row.rate_hz is None else f"{row.rate_hz:.2f}", row.role or "")
    out.print(table)
    for name, role in info.roles.items():
        topic = role["topic"] or (f"ambiguous: {', '.join(role['candidates'])}" if role["how"] == "ambiguous" else "—")
        how = f" ({role['how']})" if role["topic"] and role["how"] != "configured" else ""
        out.print(f"  {name:12} {topic}{how}", highlight=False)


class ParserName(str, Enum):
    auto = "auto"
    stanza = "stanza"
    spacy = "spacy"


def _language_parser(name: Optional[ParserName]) -> LanguageParser:
    from foa_cli.stages.parse.backends import load_backend
    from foa_cli.stages.parse.parser import LanguageParser

    resolved = cfg()
    return LanguageParser(load_backend(name.value if name else resolved.parse.backend), resolved.parse)


@app.command("parse")
def parse_cmd(
    recording: Optional[Path] = typer.Argument(None, help="A recording whose transcript to parse."),
    output: Path = typer.Option(Path("out"), "-o", "--out", help="Artifacts go to OUT/NAME/parse.json."),
    text: Optional[str] = typer.Option(None, "--text", help="The instruction (overrides the transcript)."),
    from_file: Optional[Path] = typer.Option(None, "--from-file", help="One instruction a line; prints JSON Lines."),
    parser: Optional[ParserName] = typer.Option(None, "--parser", help="auto (default: parse.backend), stanza or spacy."),
) -> None:
    """Task-candidate, target-name and attribute FoA of the instruction (paper III-B-1)."""


    if from_file is not None:
        if recording is not None or text is not None:
            raise UsageError("foa parse: --from-file takes neither a recording nor --text")
        lp = _language_parser(parser)
        for line in parse_stage.parse_lines(lp, cfg(), from_file):
            sys.stdout.write(line + "\n")
        return
    if recording is None:
        if text is None:
            raise UsageError("foa parse: give a recording, --text \"...\", or --from-file FILE")
        sys.stdout.write(json.dumps(parse_stage.parse_text(_language_parser(parser), cfg(), text), indent=2) + "\n")
        return
    resolved = cfg()
    path, doc, _ = parse_stage.parse_recording(lambda: _language_parser(parser), _backend_name(parser), resolved,
                                          recording, output, text, force=True)
    target = doc["target"]
    what = f"target {target['name']} {target['attributes'] or ''}".rstrip() if target else "no target"
    out.print(f"wrote {path}: verbs {doc['verbs']}, {what}", highlight=False)


def _backend_name(name: Optional[ParserName]) -> str:
    from foa_cli.stages.parse.backends import resolve_backend

    return resolve_backend(name.value if name else cfg().parse.backend)


class DetectorName(str, Enum):
    auto = "auto"
    recorded = "recorded"
    ssd_coco = "ssd-coco"
    onnx = "onnx"


RECORDING_ARG = typer.Argument(..., help="An .mcap file or a rosbag2 folder.")
OUT_OPT = typer.Option(Path("out"), "-o", "--out", help="Artifacts go to OUT/NAME/.")
DETECTOR_OPT = typer.Option(None, "--detector", help="auto (default: select.measure.detector), recorded, ssd-coco or onnx.")
FORCE_OPT = typer.Option(False, "--force", help="Rerun even when the inputs did not change.")


def _frames_progress(recording: Path) -> tuple[Progress, Callable[[int], None]]:
    """A rich progress bar over the recording's colour frames, and its update callback."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from foa_cli.recording.reader import Recording

    rec = Recording(recording, cfg().recording)
    topic = rec.roles["colour"].topic
    total = sum(ch.count for s in rec.scans for ch in s.channels.values() if ch.topic == topic) or None
    progress = Progress(TextColumn("detecting objects"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                        console=err, transient=True, disable=not err.is_terminal)
    task = progress.add_task("frames", total=total)
    return progress, lambda n: progress.update(task, completed=n)


@app.command("select")
def select_cmd(recording: Path = RECORDING_ARG, output: Path = OUT_OPT, detector: Optional[DetectorName] = DETECTOR_OPT,
               force: bool = FORCE_OPT) -> None:
    """The object selector: the target's locations (paper III-B-2) into select.npz and select.json."""
    progress, update = _frames_progress(recording)
    with progress:
        doc = select_stage.select_recording(cfg(), recording, output, detector.value if detector else None, force, update)
    out.print(f"select: {doc['attribute_foa']} of {doc['detections']} detections are the target "
              f"({doc['target_class']} {doc['target']['attributes'] or ''}) in {len(doc['voxels'])} voxels, "
              f"detector {doc['detector']}", highlight=False)


@app.command("detect")
def detect_cmd(recording: Path = RECORDING_ARG, output: Path = OUT_OPT, force: bool = FORCE_OPT) -> None:
    """The grasp-release detector (paper III-B-3) into detect.json."""
    doc = detect_stage.detect_recording(cfg(), recording, output, force)
    out.print(_events_line(doc), highlight=False)


def _events_line(doc: dict[str, Any]) -> str:
    g, r = doc["grasp"], doc["release"]
    return (f"detect: grasp t={g['t']:.2f} s with the {g['hand']} hand at {g['position']}, "
            f"release t={r['t']:.2f} s at {r['position']} ({len(doc['candidates'])} candidates)")


@app.command("encode")
def encode_cmd(recording: Path = RECORDING_ARG, output: Path = OUT_OPT, force: bool = FORCE_OPT) -> None:
    """The task-model encoder (paper III-C) into task_model.yaml."""
    doc = encode_stage.encode_recording(cfg(), recording, output, force)
    out.print(f"encode: {', '.join(t['type'] for t in doc['tasks'])} -> {output / doc['recording'] / 'task_model.yaml'}",
              highlight=False)


@app.command("run")
def run_cmd(
    recording: Path = RECORDING_ARG, output: Path = OUT_OPT,
    text: Optional[str] = typer.Option(None, "--text", help="The instruction, when the recording has no transcript."),
    detector: Optional[DetectorName] = DETECTOR_OPT,
    parser: Optional[ParserName] = typer.Option(None, "--parser", help="auto (default: parse.backend), stanza or spacy."),
    force: bool = FORCE_OPT,
) -> None:
    """parse -> select -> detect -> encode into OUT/NAME/, skipping stages whose inputs did not change."""
    resolved = cfg()
    _, parsed, fresh = parse_stage.parse_recording(lambda: _language_parser(parser), _backend_name(parser), resolved,
                                              recording, output, text, force)
    progress, update = _frames_progress(recording)
    with progress:
        sel = select_stage.select_recording(resolved, recording, output, detector.value if detector else None, force, update)
    det = detect_stage.detect_recording(resolved, recording, output, force)
    model = encode_stage.encode_recording(resolved, recording, output, force)
    target = parsed["target"]
    out.print(f"parse: {parsed['verbs']} target {target['name']} {target['attributes'] or ''}{'' if fresh else ' (cached)'}",
              highlight=False)
    out.print(f"select: {sel['attribute_foa']} target detections of {sel['detections']} in {len(sel['voxels'])} voxels "
              f"({sel['detector']})", highlight=False)
    out.print(_events_line(det), highlight=False)
    out.print(f"wrote {output / model['recording'] / 'task_model.yaml'}: {', '.join(t['type'] for t in model['tasks'])}",
              highlight=False)


@app.command("parse-bench")
def parse_bench_cmd(
    labelled: Path = typer.Option(Path("tests/data/instructions.tsv"), "--labelled", help="Our labelled set (TSV)."),
    alfred: Path = typer.Option(Path("../shared/instructions/alfred_valid_seen_goals.jsonl"), "--alfred", help="ALFRED goals (JSONL)."),
    parser: Optional[ParserName] = typer.Option(None, "--parser"),
    misses: int = typer.Option(0, "--misses", help="Show this many misses per set."),
) -> None:
    """Accuracy per field of the language parser, and its speed."""
    import time

    from foa_cli.eval.parse_bench import load_alfred, load_tsv, score

    t0 = time.perf_counter()
    lp = _language_parser(parser)
    load_s = time.perf_counter() - t0
    table = Table(title=f"language parser: {lp.backend.info.backend} {lp.backend.info.model} {lp.backend.info.version} (loaded in {load_s:.1f} s)")
    for col in ("set", "instructions", "verbs", "target", "target (head noun)", "color", "instructions/s"):
        table.add_column(col, justify="left" if col == "set" else "right")
    for name, path, loader in (("ours", labelled, load_tsv), ("ALFRED valid_seen", alfred, load_alfred)):
        if not path.exists():
            err.print(f"[yellow]skipped[/] {name}: {path} not found", highlight=False)
            continue
        items = loader(path)
        t0 = time.perf_counter()
        result = score(lp, items)
        rate = len(items) / max(time.perf_counter() - t0, 1e-9)
        cells = [f"{100 * result.accuracy(k):.1f}%" if k in result.labelled else "—"
                 for k in ("verbs", "target", "target (head noun)", "color")]
        table.add_row(name, str(len(items)), *cells, f"{rate:.0f}")
        for miss in result.misses[:misses]:
            err.print(f"  {name} miss {miss['failed']}: {miss['text']!r} -> {miss['got']['verbs']} {miss['got']['target']}", highlight=False)
    out.print(table)


@app.command("batch")
def batch_cmd(
    data: Path = typer.Argument(..., help="A folder: every .mcap file and rosbag2 folder under it is run."),
    output: Path = OUT_OPT,
    jobs: int = typer.Option(1, "--jobs", "-j", min=1, help="Recordings run in parallel."),
    detector: Optional[DetectorName] = DETECTOR_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """foa run on every recording under DATA, in parallel; a failure does not stop the rest."""
    import subprocess
    import time
    from concurrent.futures import ThreadPoolExecutor

    from foa_cli.recording.reader import find_recordings

    recordings = find_recordings(data)
    if not recordings:
        raise UsageError(f"{data}: no .mcap file or rosbag2 folder under it")
    extra = (["--detector", detector.value] if detector else []) + (["--force"] if force else [])
    opts = ([f"--config={_state['config']}"] if _state["config"] else []) + [f"--set={s}" for s in _state["set"]]

    def one(rec: Path) -> tuple[Path, int, str, float]:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "foa_cli", *opts, "run", str(rec), "-o", str(output), *extra],
                              capture_output=True, text=True)
        lines = (proc.stderr or proc.stdout).strip().splitlines()
        return rec, proc.returncode, lines[-1] if lines else "", time.perf_counter() - t0

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(one, recordings))
    failed = [r for r in results if r[1] != 0]
    table = Table(title=f"foa batch: {len(results) - len(failed)} of {len(results)} ok in {time.perf_counter() - t0:.1f} s (jobs {jobs})")
    for col in ("recording", "exit", "s", "result"):
        table.add_column(col)
    for rec, code, line, secs in results:
        table.add_row(str(rec), str(code), f"{secs:.1f}", "ok" if code == 0 else line)
    out.print(table)
    if failed:
        raise typer.Exit(1)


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


@app.command("plot")
def plot_cmd(
    folder: Path = typer.Argument(..., help="OUT/NAME/: a recording's artifacts."),
    recording: Optional[Path] = typer.Option(None, "--recording", help="The recording (default: the one that made the artifacts)."),
) -> None:
    """PNG figures like the paper's Fig. 3 and Fig. 4, and the frames at grasp and release."""
    from foa_cli import pipeline
    from foa_cli.plot import plot
    from foa_cli.recording.reader import Recording

    rec_path = recording or pipeline.source_of(folder)
    for path in plot(Recording(rec_path, cfg().recording), cfg(), folder):
        out.print(f"wrote {path}", highlight=False)


class Scenario(str, Enum):
    pick_place = "pick-place"
    open = "open"


class Condition(str, Enum):
    clean = "clean"
    spatial = "spatial"
    temporal = "temporal"
    both = "both"


class ColourFormat(str, Enum):
    raw = "raw"
    jpeg = "jpeg"


@app.command("synth")
def synth_cmd(
    output: Optional[Path] = typer.Option(None, "-o", "--out", help="The .mcap file to write."),
    scenario: Scenario = typer.Option(Scenario.pick_place, "--scenario"),
    condition: Condition = typer.Option(Condition.clean, "--condition"),
    seed: int = typer.Option(0, "--seed"),
    dataset: Optional[Path] = typer.Option(None, "--dataset", help="Write a dataset folder instead of one file."),
    count: int = typer.Option(4, "--count", help="Recordings per scenario and condition (--dataset)."),
    width: int = typer.Option(640, "--width"),
    height: int = typer.Option(360, "--height"),
    rate: float = typer.Option(5.0, "--rate", help="Colour and depth rate, Hz."),
    skeleton_hz: float = typer.Option(0.0, "--skeleton-hz", min=0.0, help="Body tracker rate, Hz; 0 draws 15 or 30 per recording."),
    colour: ColourFormat = typer.Option(ColourFormat.raw, "--colour", help="raw bgra8 Image, or jpeg CompressedImage."),
    detections: bool = typer.Option(True, "--detections/--no-detections", help="Write /detections."),
    transcript: bool = typer.Option(True, "--transcript/--no-transcript", help="Write /transcript."),
    photos: bool = typer.Option(False, "--photos", help="For ssd-coco: cups, apples and oranges from real photographs, camera nearer; in the open scenario a drawn fridge."),
    duration: float = typer.Option(0.0, "--duration", help="Seconds; a longer recording goes on with idle gestures after the task."),
    jobs: int = typer.Option(1, "--jobs", "-j", min=1, help="Recordings synthesized in parallel (--dataset)."),
    conditions: Optional[list[Condition]] = typer.Option(None, "--only", help="Only this condition (--dataset; repeatable)."),
    scenarios: Optional[list[Scenario]] = typer.Option(None, "--only-scenario", help="Only this scenario (--dataset; repeatable)."),
    keep: bool = typer.Option(False, "--keep", help="Keep recordings already written with the same seed and options (--dataset)."),
) -> None:
    """Write simulated demonstrations with their ground truth beside them."""
    from foa_cli.synth.record import SynthOptions, synthesize

    opts = SynthOptions(width, height, rate, skeleton_hz, colour.value, detections, transcript, photos, duration)
    if dataset is None:
        if output is None:
            raise UsageError("foa synth: give -o FILE.mcap, or --dataset DIR")
        if output.suffix != ".mcap":
            raise UsageError(f"{output}: the output must end in .mcap")
        _mkdir(output.parent)
        truth = synthesize(scenario.value, condition.value, seed, output, opts)
        out.print(f"wrote {output}: {truth['task']}, {truth['hand']} hand, grasp t={truth['grasp']['t']:.2f} s, "
                  f"release t={truth['release']['t']:.2f} s", highlight=False)
        return
    from concurrent.futures import ProcessPoolExecutor

    from rich.progress import Progress

    from foa_cli.synth.record import already_written

    work, kept = [], 0
    for sc in scenarios or list(Scenario):
        for co in conditions or list(Condition):
            folder = dataset / f"{sc.value}-{co.value}"
            _mkdir(folder)
            for i in range(count):
                job = (sc.value, co.value, seed * 100_003 + i, folder / f"{sc.value}-{co.value}-s{seed}-{i:03d}.mcap", opts)
                if keep and already_written(*job):
                    kept += 1
                else:
                    work.append(job)
    with Progress(console=err, transient=True, disable=not err.is_terminal) as progress, ProcessPoolExecutor(max_workers=jobs) as pool:
        task = progress.add_task("synthesizing", total=len(work))
        for _ in pool.map(_synth_one, work):
            progress.advance(task)
    out.print(f"wrote {len(work)} recordings under {dataset}" + (f", kept {kept}" if kept else ""), highlight=False)


def _synth_one(job: tuple[str, str, int, Path, Any]) -> None:
    from foa_cli.synth.record import synthesize

    synthesize(*job)


def _mkdir(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise UsageError(f"{folder}: cannot create the folder, a file stands there; remove it or choose another path") from None


def main() -> None:
    """Entry point: run the app, mapping FoaError to one line and its exit code."""
    debug = "--debug" in sys.argv[1:]
    try:
        code = app(standalone_mode=False)  # without standalone mode, click returns a typer.Exit's code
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
