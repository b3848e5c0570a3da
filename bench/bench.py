"""`make bench`: foa's speed and memory, as ratios measured in one run on this machine.

It synthesizes (once; kept in bench/data/) two recordings at the Azure Kinect's
rates (colour and depth 1280x720 at 5 Hz, raw bgra8 and 16UC1; skeleton 15 Hz;
/detections), of 1 and 5 minutes, and eight short ones for the batch figure.
Not part of `make test` or CI: these machines are shared and noisy.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from mcap.stream_reader import StreamReader
from rich.console import Console
from rich.table import Table

from foa_cli.config import load_config
from foa_cli.errors import FoaError
from foa_cli.recording.reader import Recording
from foa_cli.synth.record import SynthOptions, synthesize

ROOT = Path(__file__).resolve().parent
DATA = ROOT / "data"
console = Console()


def _make(name: str, seconds: float, seed: int = 7, **opts: Any) -> Path:
    path = DATA / f"{name}.mcap"
    if not path.exists():
        DATA.mkdir(exist_ok=True)
        console.print(f"synthesizing {path} ({seconds:.0f} s) ...")
        synthesize("pick-place", "both", seed, path, SynthOptions(duration=seconds, **opts))
    return path


def _timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _bare_stream(path: Path) -> int:
    n = 0
    with path.open("rb") as f:
        for _ in StreamReader(f).records:
            n += 1
    return n


def _foa_read(path: Path) -> int:
    rec = Recording(path, load_config().recording)
    return sum(1 for _ in rec.frames())


# The child reports its own peak: its /proc/self/status VmHWM as it exits. A child's ru_maxrss (wait4, getrusage)
# also holds the memory of the process it was forked from, taken at exec: forked from this bench, which has just
# run a 5-minute recording's stages in-process, it read 610 MB where the same run alone peaks at 560 MB.
_PEAK = (
    "import atexit, os, sys\n"
    "def _peak():\n"
    "    with open('/proc/self/status') as f:\n"
    "        kb = next(int(line.split()[1]) for line in f if line.startswith('VmHWM:'))\n"
    "    with open(os.environ['FOA_BENCH_PEAK'], 'w') as out:\n"
    "        out.write(str(kb * 1024))\n"
    "atexit.register(_peak)\n"
    "sys.argv[0] = 'foa'\n"
    "from foa_cli.cli import main\n"
    "main()\n"
)


def _run_rss(args: list[str]) -> tuple[float, int]:
    """Wall time and peak RSS (bytes) of one `foa` process."""
    with tempfile.TemporaryDirectory() as tmp:
        peak = Path(tmp) / "peak"
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", _PEAK, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              env={**os.environ, "FOA_BENCH_PEAK": str(peak)})
        elapsed = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"foa {' '.join(args)} failed: {proc.stderr.decode()}")
        return elapsed, int(peak.read_text())


def _stage_times(path: Path, out: Path, detector: str) -> tuple[dict[str, float], bool]:
    """Seconds per stage of foa run (parse excluded: it does not depend on the recording's length)."""
    from foa_cli.stages.detect.stage import detect_recording
    from foa_cli.stages.encode.stage import encode_recording
    from foa_cli.stages.parse.backends import load_backend
    from foa_cli.stages.parse.parser import LanguageParser
    from foa_cli.stages.parse.stage import parse_recording
    from foa_cli.stages.select.stage import select_recording

    cfg = load_config()
    parse_recording(lambda: LanguageParser(load_backend("spacy"), cfg.parse), "spacy", cfg, path, out, None, force=True)
    times = {}
    times["select"], _ = _timed(lambda: select_recording(cfg, path, out, detector, force=True))
    t0 = time.perf_counter()
    try:
        times["detect"], _ = _timed(lambda: detect_recording(cfg, path, out, force=True))
        times["encode"], _ = _timed(lambda: encode_recording(cfg, path, out, force=True))
    except FoaError as err:  # timed all the same; reported as not found
        console.print(f"[yellow]{err}[/yellow]")
        times.setdefault("detect", time.perf_counter() - t0)
        return times, False
    return times, True


PARTS = ("kinect", "ssd", "batch")
# The batch figures' dataset: 16 recordings of 12 s. A local Ray instance's start-up and shutdown cost a fixed
# few seconds (measured apart, below), which a batch of a dataset's size amortizes and one of a handful does not.
BATCH = 16


def _ray_fixed() -> float:
    """Seconds a local Ray instance costs however small the batch: ray.init, two empty tasks, ray.shutdown."""
    code = ("import ray; ray.init(_node_ip_address='127.0.0.1', include_dashboard=False, log_to_driver=False, "
            "configure_logging=False); f = ray.remote(num_cpus=1)(lambda: 0); ray.get([f.remote(), f.remote()]); "
            "ray.shutdown()")
    t, _ = _timed(lambda: subprocess.run([sys.executable, "-c", code], check=True, capture_output=True))
    return t


def main() -> None:
    """`python bench/bench.py [kinect] [ssd] [batch]`: all parts, or those named (kept with the other parts' last results)."""
    parts = sys.argv[1:] or list(PARTS)
    if not set(parts) <= set(PARTS):
        raise SystemExit(f"bench: parts are {', '.join(PARTS)}")
    kinect = {"width": 1280, "height": 720, "rate_hz": 5.0, "skeleton_hz": 15.0, "colour_format": "raw"}
    one = _make("kinect-1min", 60, **kinect)
    five = _make("kinect-5min", 300, **kinect)
    small = [_make(f"batch-{i}", 12, width=640, height=360, rate_hz=5.0) for i in range(BATCH)]
    results: dict[str, Any] = {}
    if len(parts) < len(PARTS) and (ROOT / "results.json").exists():
        results = json.loads((ROOT / "results.json").read_text())
    results["machine"] = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        for label, path, seconds in (("1 min", one, 60.0), ("5 min", five, 300.0)) if "kinect" in parts else ():
            bare, _ = _timed(lambda p=path: _bare_stream(p))
            read, n = _timed(lambda p=path: _foa_read(p))
            stages, _ = _stage_times(path, tmpd / label.replace(" ", ""), "recorded")  # select includes detect+measure
            pipeline = sum(stages.values())
            wall, rss = _run_rss(["run", str(path), "-o", str(tmpd / f"run-{label[0]}"), "--force"])
            results[label] = {"frames": n, "bare_stream_s": bare, "foa_read_s": read, "read_overhead": read / bare,
                              "read_fps": n / read,
                              **{f"{k}_fps": n / v for k, v in stages.items()}, "pipeline_s": pipeline,
                              "speed_vs_real_time": seconds / pipeline, "run_wall_s": wall, "run_peak_rss_mb": rss / 2**20}
            _save(results)
        if "kinect" in parts:
            results["memory_5min_vs_1min"] = results["5 min"]["run_peak_rss_mb"] / results["1 min"]["run_peak_rss_mb"]
        if "ssd" in parts:
            # The built-in detector: a 1-minute scene of photographed objects (the target a cup, which it knows well).
            photo = _make("photo-1min", 60, seed=14, width=960, height=540, rate_hz=5.0, photos=True, detections=False,
                          colour_format="jpeg")
            ssd, found = _stage_times(photo, tmpd / "ssd", "ssd-coco")
            looked = len(np.load(tmpd / "ssd" / "photo-1min" / "detections.npz")["frame_stamp_ns"])
            results["ssd"] = {"frames": 301, "select_s": ssd["select"], "select_fps": 301 / ssd["select"],
                              "speed_vs_real_time": 60.0 / sum(ssd.values()), "grasp_and_release_found": found,
                              "frames_looked_at": looked, "looked_per_s": looked / 60.0}
        _save(results)
        if "batch" in parts:
            # Batch: BATCH recordings, JOBS=1 against JOBS=2.
            folder = tmpd / "batch"
            folder.mkdir()
            for p in small:
                shutil.copy(p, folder / p.name)
            b1, _ = _run_rss(["batch", str(folder), "-o", str(tmpd / "b1"), "--jobs", "1", "--force"])
            b2, _ = _run_rss(["batch", str(folder), "-o", str(tmpd / "b2"), "--jobs", "2", "--force"])
            results["batch"] = {"jobs1_s": b1, "jobs2_s": b2, "speedup": b1 / b2}
            # The same batch as Ray tasks on a local instance of this machine's CPUs (its start-up included).
            br, _ = _run_rss(["batch", str(folder), "-o", str(tmpd / "br"), "--executor", "ray", "--force"])
            results["batch"].update({"recordings": BATCH, "ray_s": br, "ray_speedup": b1 / br,
                                     "ray_fixed_s": _ray_fixed()})
    _save(results)
    _report(results)


def _save(results: dict[str, Any]) -> None:
    """Results so far, so that a long run that fails later keeps what it measured."""
    (ROOT / "results.json").write_text(json.dumps(results, indent=2) + "\n")


def _report(r: dict[str, Any]) -> None:
    table = Table(title=f"foa bench: {r['machine']}")
    for col in ("figure", "1 min", "5 min", "aim"):
        table.add_column(col, justify="right" if col != "figure" else "left")
    a, b = r.get("1 min", {}), r.get("5 min", {})

    def row(name: str, key: str, fmt: str, aim: str = "") -> None:
        if key in a and key in b:
            table.add_row(name, format(a[key], fmt), format(b[key], fmt), aim)

    row("read + decode colour and depth (frames/s)", "read_fps", ".1f")
    row("read overhead vs bare mcap streaming (x)", "read_overhead", ".2f", "<= 1.5")
    row("select: recorded detections, measured (frames/s)", "select_fps", ".1f")
    row("detect (frames/s)", "detect_fps", ".1f")
    row("encode (frames/s)", "encode_fps", ".1f")
    row("speed vs real time, recorded detections (x)", "speed_vs_real_time", ".1f", ">= 10")
    if "ssd" in r:
        table.add_row("select with ssd-coco, 960x540 photographs (frames/s)", f"{r['ssd']['select_fps']:.1f}", "", "")
        if "looked_per_s" in r["ssd"]:
            table.add_row("ssd-coco: frames looked at per second of recording", f"{r['ssd']['looked_per_s']:.2f}", "", "")
        table.add_row("speed vs real time, ssd-coco (x)", f"{r['ssd']['speed_vs_real_time']:.1f}", "", ">= 2")
    row("foa run peak RSS (MB)", "run_peak_rss_mb", ".0f", "< 1024")
    if "memory_5min_vs_1min" in r:
        table.add_row("peak RSS, 5 min / 1 min (x)", "", f"{r['memory_5min_vs_1min']:.2f}", "<= 1.2")
    if "batch" in r:
        n = r["batch"].get("recordings", 8)
        table.add_row(f"batch of {n}, JOBS=2 vs JOBS=1 (x)", f"{r['batch']['speedup']:.2f}", "", ">= 1.7")
        if "ray_speedup" in r["batch"]:
            table.add_row(f"batch of {n}, --executor ray (2 CPUs) vs JOBS=1 (x)", f"{r['batch']['ray_speedup']:.2f}", "",
                          ">= 1.6")
        if "ray_fixed_s" in r["batch"]:
            table.add_row("a local Ray instance's start-up and shutdown (s)", f"{r['batch']['ray_fixed_s']:.1f}", "", "")
    console.print(table)


if __name__ == "__main__":
    main()
