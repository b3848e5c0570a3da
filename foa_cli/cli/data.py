"""foa config, inspect, plot and synth: the config, recordings, figures and simulated demonstrations."""

from __future__ import annotations

import json
import sys
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import typer
from rich.table import Table

from foa_cli.cli.app import _mkdir, app, cfg, err, out
from foa_cli.errors import UsageError

if TYPE_CHECKING:

    pass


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
    moved = "moved"  # the demonstrator first moves an object the instruction does not name (part of both too)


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
    no_depth: bool = typer.Option(False, "--no-depth", help="As a plain video: no depth, no TF, the joints in pixels (the image plane)."),
    steps: int = typer.Option(1, "--steps", min=1, max=3, help="Manipulations said and shown: the scenario's, then pick-places of other objects."),
    jobs: int = typer.Option(1, "--jobs", "-j", min=1, help="Recordings synthesized in parallel (--dataset)."),
    conditions: Optional[list[Condition]] = typer.Option(None, "--only", help="Only this condition (--dataset; repeatable)."),
    scenarios: Optional[list[Scenario]] = typer.Option(None, "--only-scenario", help="Only this scenario (--dataset; repeatable)."),
    keep: bool = typer.Option(False, "--keep", help="Keep recordings already written with the same seed and options (--dataset)."),
    fmt: str = typer.Option("mcap", "--format", help="mcap, or k4a-mkv: as the Azure Kinect recorder writes (720P MJPG, NFOV depth)."),
) -> None:
    """Write simulated demonstrations with their ground truth beside them."""
    from foa_cli.synth.record import SynthOptions, synthesize

    opts = SynthOptions(width, height, rate, skeleton_hz, colour.value, detections, transcript, photos, duration, no_depth, steps)
    if fmt not in ("mcap", "k4a-mkv"):
        raise UsageError(f"foa synth: unknown --format {fmt!r}; use mcap or k4a-mkv")
    suffix = ".mcap" if fmt == "mcap" else ".mkv"
    if fmt == "k4a-mkv" and dataset is not None:
        raise UsageError("foa synth --format k4a-mkv writes one recording: give -o FILE.mkv, not --dataset")
    if dataset is None:
        if output is None:
            raise UsageError(f"foa synth: give -o FILE{suffix}, or --dataset DIR")
        if output.suffix != suffix:
            raise UsageError(f"{output}: the output must end in {suffix}")
        _mkdir(output.parent)
        if fmt == "k4a-mkv":
            from foa_cli.synth.k4a_mkv import write_k4a_mkv

            truth = write_k4a_mkv(scenario.value, condition.value, seed, output, opts)  # 720P colour, NFOV depth
        else:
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


@app.command("import")
def import_cmd(
    recording: Path = typer.Argument(..., help="An Azure Kinect recording (.mkv, as k4arecorder writes it) or a plain video."),
    output: Path = typer.Option(..., "-o", "--out", help="The MCAP file to write."),
    text: Optional[str] = typer.Option(None, "--text", help="The instruction, written as the transcript."),
    hands: str = typer.Option("mediapipe", "--hands", help="mediapipe: the hands from the colour images, as the skeleton; none."),
) -> None:
    """A recording foa does not read directly as the MCAP it reads: an Azure Kinect Matroska recording (colour, depth
    raw and registered to colour, IMU, TF), or a plain video (colour and the hands in the image plane)."""
    from foa_cli.recording.video_import import import_video, is_k4a

    if output.suffix != ".mcap":
        raise UsageError(f"{output}: foa import writes an MCAP file; give -o NAME.mcap")
    if is_k4a(recording):
        from foa_cli.recording.k4a_import import import_k4a

        counts = import_k4a(recording, output, text, hands, cfg().recording)
    else:
        counts = import_video(recording, output, text, hands, cfg().recording)
    out.print(f"wrote {output}: " + ", ".join(f"{topic} x{n}" for topic, n in sorted(counts.items())), highlight=False)

