"""Shared fixtures: the config, and factories that write small recordings."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import settings

from foa_cli.config import Config, load_config
from foa_cli.recording.writer import RecordingWriter, header

# The fuzz tests draw the same examples on every run (a CI run cannot fail on an example no run before
# drew); HYPOTHESIS_PROFILE=explore draws new ones, to look for bugs on purpose.
settings.register_profile("fixed", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("FOA_SHARED", ROOT.parent / "shared"))
CONFORMANCE = SHARED / "fixtures" / "mcap-conformance"
ROSBAG2 = SHARED / "fixtures" / "rosbag2"
SAMPLES = ROOT / "recordings"

# The workplace's shared fixtures (MCAP conformance suite, rosbag2 bags, ALFRED goals) stand beside the
# checkout, or where FOA_SHARED says. A clone elsewhere has none: their tests are skipped, saying why.
needs_shared = pytest.mark.skipif(
    not SHARED.is_dir(),
    reason=f"no shared fixtures at {SHARED}: set FOA_SHARED to the folder holding fixtures/ and instructions/")


@pytest.fixture(scope="session")
def cfg() -> Config:
    return load_config()


def image_msg(stamp: int, pixels: np.ndarray, encoding: str, frame: str = "rgb_camera_link") -> dict[str, Any]:
    h, w = pixels.shape[:2]
    step = pixels.nbytes // h
    return {"header": header(stamp, frame), "height": h, "width": w, "encoding": encoding,
            "is_bigendian": 0, "step": step, "data": pixels.tobytes()}


def camera_info_msg(stamp: int, w: int, h: int, f: float = 100.0) -> dict[str, Any]:
    return {"header": header(stamp, "rgb_camera_link"), "height": h, "width": w, "distortion_model": "plumb_bob",
            "d": [0.0] * 5, "k": [f, 0, w / 2, 0, f, h / 2, 0, 0, 1], "r": [1.0, 0, 0, 0, 1, 0, 0, 0, 1],
            "p": [f, 0, w / 2, 0, 0, f, h / 2, 0, 0, 0, 1, 0], "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


Message = tuple[str, str, dict[str, Any], int]


@pytest.fixture
def write_mcap(tmp_path: Path) -> Callable[..., Path]:
    """Write (topic, type, message, log_time) tuples to an MCAP file with the real writer."""

    def make(messages: list[Message], name: str = "rec.mcap") -> Path:
        path = tmp_path / name
        with RecordingWriter(path) as writer:
            for topic, msg_type, msg, log in sorted(messages, key=lambda m: m[3]):
                writer.write(topic, msg_type, msg, log)
        return path

    return make


@pytest.fixture(scope="session")
def synth_recording(tmp_path_factory: pytest.TempPathFactory) -> Callable[..., tuple[Path, dict[str, Any]]]:
    """Synthesize (and cache for the session) a small recording with its truth."""
    from foa_cli.synth.record import SynthOptions, synthesize

    cache: dict[tuple[Any, ...], tuple[Path, dict[str, Any]]] = {}
    root = tmp_path_factory.mktemp("synth")

    def make(scenario: str = "pick-place", condition: str = "clean", seed: int = 1, **opts: Any) -> tuple[Path, dict[str, Any]]:
        key = (scenario, condition, seed, tuple(sorted(opts.items())))
        if key not in cache:
            options = SynthOptions(**{"width": 160, "height": 90, **opts})
            path = root / f"{scenario}-{condition}-{seed}-{len(cache)}.mcap"
            cache[key] = (path, synthesize(scenario, condition, seed, path, options))
        return cache[key]

    return make
