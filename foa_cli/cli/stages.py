"""foa parse, select, detect, encode, run and batch: the stages, one by one or all."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.table import Table

from foa_cli.cli.app import DETECTOR_OPT, FORCE_OPT, OUT_OPT, RECORDING_ARG, _state, app, cfg, err, out
from foa_cli.errors import UsageError
from foa_cli.stages.detect import stage as detect_stage
from foa_cli.stages.encode import stage as encode_stage
from foa_cli.stages.parse import stage as parse_stage
from foa_cli.stages.select import stage as select_stage

if TYPE_CHECKING:
    from rich.progress import Progress

    from foa_cli.stages.parse.parser import LanguageParser


class ParserName(str, Enum):
    auto = "auto"
    stanza = "stanza"
    spacy = "spacy"


def language_parser(name: Optional[ParserName]) -> LanguageParser:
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
        lp = language_parser(parser)
        for line in parse_stage.parse_lines(lp, cfg(), from_file):
            sys.stdout.write(line + "\n")
        return
    if recording is None:
        if text is None:
            raise UsageError("foa parse: give a recording, --text \"...\", or --from-file FILE")
        sys.stdout.write(json.dumps(parse_stage.parse_text(language_parser(parser), cfg(), text), indent=2) + "\n")
        return
    resolved = cfg()
    path, parsed, _ = parse_stage.parse_recording(lambda: language_parser(parser), _backend_name(parser), resolved,
                                                  recording, output, text, force=True)
    target = parsed.target
    what = f"target {target.name} {target.attributes or ''}".rstrip() if target else "no target"
    out.print(f"wrote {path}: verbs {parsed.result.verbs}, {what}", highlight=False)


def _backend_name(name: Optional[ParserName]) -> str:
    from foa_cli.stages.parse.backends import resolve_backend

    return resolve_backend(name.value if name else cfg().parse.backend)


class DetectorName(str, Enum):
    auto = "auto"
    recorded = "recorded"
    ssd_coco = "ssd-coco"
    onnx = "onnx"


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
               force: bool = FORCE_OPT,
               text: Optional[str] = typer.Option(None, "--text", help="The instruction: parse it first (else parse.json)."),
               ) -> None:
    """The object selector: the target's locations (paper III-B-2) into select.npz and select.json."""
    if text is not None:
        parse_stage.parse_recording(lambda: language_parser(None), _backend_name(None), cfg(), recording, output, text, force)
    progress, update = _frames_progress(recording)
    with progress:
        sel = select_stage.select_recording(cfg(), recording, output, detector.value if detector else None, force, update)
    out.print(f"select: {sel.attribute_foa} of {sel.detections} detections are the target "
              f"({sel.target_class} {sel.target.attributes or ''}) in {len(sel.voxels)} voxels, "
              f"detector {sel.detector}", highlight=False)


@app.command("detect")
def detect_cmd(recording: Path = RECORDING_ARG, output: Path = OUT_OPT, force: bool = FORCE_OPT) -> None:
    """The grasp-release detector (paper III-B-3) into detect.json."""
    out.print(_events_line(detect_stage.detect_recording(cfg(), recording, output, force)), highlight=False)


def _events_line(det: detect_stage.Detected) -> str:
    g, r = det.grasp, det.release
    assert g is not None and r is not None  # detect_recording raises without both
    return (f"detect: grasp t={g.t:.2f} s with the {g.hand} hand at {list(g.position)}, "
            f"release t={r.t:.2f} s at {list(r.position)} ({len(det.candidates)} candidates)")


@app.command("encode")
def encode_cmd(recording: Path = RECORDING_ARG, output: Path = OUT_OPT, force: bool = FORCE_OPT) -> None:
    """The task-model encoder (paper III-C) into task_model.yaml."""
    model = encode_stage.encode_recording(cfg(), recording, output, force)
    out.print(f"encode: {', '.join(t.type for t in model.tasks)} -> {output / model.recording / 'task_model.yaml'}",
              highlight=False)


@app.command("run")
def run_cmd(
    recording: Path = RECORDING_ARG, output: Path = OUT_OPT,
    text: Optional[str] = typer.Option(None, "--text", help="The instruction, when the recording has no transcript."),
    detector: Optional[DetectorName] = DETECTOR_OPT,
    parser: Optional[ParserName] = typer.Option(None, "--parser", help="auto (default: parse.backend), stanza or spacy."),
    force: bool = FORCE_OPT,
) -> None:
    """parse -> select -> detect -> encode into OUT/NAME/, skipping stages whose inputs did not change. A video or an
    Azure Kinect .mkv is imported first, into OUT/imported/NAME.mcap (as foa import would)."""
    resolved = cfg()
    if recording.is_file() and recording.suffix.lower() in VIDEO_SUFFIXES:
        recording = _imported(recording, output, text, force)
    _, parsed, fresh = parse_stage.parse_recording(lambda: language_parser(parser), _backend_name(parser), resolved,
                                              recording, output, text, force)
    progress, update = _frames_progress(recording)
    with progress:
        sel = select_stage.select_recording(resolved, recording, output, detector.value if detector else None, force, update)
    det = detect_stage.detect_recording(resolved, recording, output, force)
    model = encode_stage.encode_recording(resolved, recording, output, force)
    out.print(f"parse: {parsed.result.verbs} target {sel.target.name} {sel.target.attributes or ''}{'' if fresh else ' (cached)'}",
              highlight=False)
    out.print(f"select: {sel.attribute_foa} target detections of {sel.detections} in {len(sel.voxels)} voxels "
              f"({sel.detector})", highlight=False)
    out.print(_events_line(det), highlight=False)
    out.print(f"wrote {output / model.recording / 'task_model.yaml'}: {', '.join(t.type for t in model.tasks)}",
              highlight=False)


VIDEO_SUFFIXES = (".mp4", ".mov", ".m4v", ".avi", ".mkv", ".webm", ".mpg", ".mpeg")


def _imported(src: Path, output: Path, text: Optional[str], force: bool) -> Path:
    """OUT/imported/NAME.mcap from a video or an Azure Kinect recording; kept while it is newer than its source."""
    from foa_cli.recording.k4a_import import import_k4a
    from foa_cli.recording.video_import import import_video, is_k4a

    dst = output / "imported" / f"{src.stem}.mcap"
    if force or not dst.exists() or dst.stat().st_mtime < src.stat().st_mtime:
        importer = import_k4a if is_k4a(src) else import_video
        importer(src, dst, text, cfg().recording.hands if cfg().recording.hands != "auto" else "mediapipe", cfg().recording)
        out.print(f"import: {src} -> {dst}", highlight=False)
    return dst


class ExecutorName(str, Enum):
    local = "local"
    ray = "ray"


@app.command("batch")
def batch_cmd(
    data: Path = typer.Argument(..., help="A folder: every .mcap file and rosbag2 folder under it is run."),
    output: Path = OUT_OPT,
    jobs: int = typer.Option(1, "--jobs", "-j", min=1, help="Recordings run in parallel (--executor local)."),
    executor: ExecutorName = typer.Option(ExecutorName.local, "--executor",
                                          help="local: processes on this machine; ray: one Ray task per recording."),
    address: Optional[str] = typer.Option(None, "--address", help="The Ray cluster (HEAD:6379); none starts a "
                                          "local instance. Recordings and OUT must be on storage every node sees."),
    retries: int = typer.Option(2, "--retries", min=0, help="Times Ray retries a task whose worker died."),
    detector: Optional[DetectorName] = DETECTOR_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """foa run on every recording under DATA, in parallel; a failure does not stop the rest."""
    import time

    from foa_cli.pipeline import batch
    from foa_cli.recording.files import find_recordings

    recordings = find_recordings(data)
    if not recordings:
        raise UsageError(f"{data}: no .mcap file or rosbag2 folder under it")
    if address and executor is not ExecutorName.ray:
        raise UsageError("--address is for --executor ray")
    command = batch.Command(
        global_opts=tuple(([f"--config={_state['config']}"] if _state["config"] else []) + [f"--set={s}" for s in _state["set"]]),
        run_opts=tuple((["--detector", detector.value] if detector else []) + (["--force"] if force else [])))
    t0 = time.perf_counter()
    if executor is ExecutorName.ray:
        results = batch.run_ray(recordings, output, command, address, retries)
        how = f"ray{' ' + address if address else ', local instance'}"
    else:
        results = batch.run_local(recordings, output, command, jobs)
        how = f"jobs {jobs}"
    failed = [r for r in results if r.code != 0]
    table = Table(title=f"foa batch: {len(results) - len(failed)} of {len(results)} ok in {time.perf_counter() - t0:.1f} s ({how})")
    table.add_column("recording", no_wrap=True)
    for col in ("exit", "s", "result"):
        table.add_column(col)
    for r in results:
        table.add_row(str(r.recording), str(r.code), f"{r.seconds:.1f}", "ok" if r.code == 0 else r.line)
    out.print(table)
    if failed:
        raise typer.Exit(1)
