"""A plain video as a recording: the import, the image plane's geometry, and the real demonstration end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from foa_cli.config import load_config
from foa_cli.recording.reader import Recording
from foa_cli.recording.types import IMAGE_PLANE
from foa_cli.recording.writer import RecordingWriter, header, joint_marker, uncalibrated_camera_info
from tests.conftest import SHARED, needs_shared
from tests.test_cli import run

VIDEO = SHARED / "fixtures" / "real" / "video" / "can-to-tray.mp4"
LABELS = json.loads((Path(__file__).parent / "data" / "can-to-tray.labels.json").read_text())


def _plane_recording(path: Path, joints: dict[int, tuple[float, float]]) -> Path:
    """Three grey 64x48 JPEG frames, an uncalibrated CameraInfo and the joints (pixels) as foa import writes them."""
    import cv2

    jpeg = cv2.imencode(".jpg", np.full((48, 64, 3), 128, np.uint8))[1].tobytes()
    with RecordingWriter(path) as w:
        w.write("/rgb/camera_info", "sensor_msgs/CameraInfo", uncalibrated_camera_info(64, 48, 0), 0)
        for i in range(3):
            stamp = i * 33_333_333
            w.write("/rgb/image_raw/compressed", "sensor_msgs/CompressedImage",
                    {"header": header(stamp, IMAGE_PLANE), "format": "jpeg", "data": jpeg}, stamp)
            markers = [joint_marker(stamp, 100 + j, (u, v, 0.0), IMAGE_PLANE) for j, (u, v) in joints.items()]
            w.write("/body_tracking_data", "visualization_msgs/MarkerArray", {"markers": markers}, stamp)
    return path


def test_the_image_plane_is_in_units_of_the_hands_apparent_size(tmp_path: Path) -> None:
    """A hand 50 px from wrist to knuckle stands for recording.plane_hand_length_m; a joint's plane point projects
    back to its own pixel, and every frame is at the plane's unit depth."""
    rec = Recording(_plane_recording(tmp_path / "p.mcap", {14: (40.0, 10.0), 15: (40.0, 60.0), 16: (30.0, 20.0)}),
                    load_config().recording)
    assert rec.image_plane and rec.env_frame == IMAGE_PLANE
    assert rec.plane_scale == pytest.approx(0.09 / 50.0)
    tip = rec.skeleton().joint(16)[0]
    assert tip == pytest.approx([30.0 * rec.plane_scale, 20.0 * rec.plane_scale, 1.0])
    assert rec.camera.project(tip) == pytest.approx([30.0, 20.0])
    frame = next(iter(rec.frames()))
    assert frame.depth_m is not None and frame.depth_m.shape == (48, 64) and np.all(frame.depth_m == 1.0)


def test_a_video_without_a_hand_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    path = _plane_recording(tmp_path / "nohand.mcap", {16: (30.0, 20.0)})  # a tip, but no wrist and knuckle
    code, _, err = run(capsys, monkeypatch, "select", str(path), "--text", "pick up the cup", "-o", str(tmp_path / "o"))
    assert code != 0 and err.count("\n") == 1 and "no hand (wrist and knuckle)" in err and str(path) in err


def test_a_file_that_is_no_video_gets_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    bad = tmp_path / "clip.mp4"
    bad.write_bytes(b"\x00" * 64)
    code, _, err = run(capsys, monkeypatch, "import", str(bad), "-o", str(tmp_path / "x.mcap"))
    assert code == 3 and err.count("\n") == 1 and "not a video PyAV can read" in err
    assert not (tmp_path / "x.mcap").exists()


def _within(value: float, label: dict[str, float]) -> float:
    return abs(value - float(label["t"]))


@needs_shared
def test_the_real_video_gives_its_pick_and_place(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """foa run on the real video (../shared/fixtures/real/video): a pick-place with the right hand, the grasp and the
    release within 0.2 s of the moments labelled by hand (tests/data/can-to-tray.labels.json), and the release's
    position on the can where it was put down, in pixels."""
    out = tmp_path / "out"
    code, stdout, err = run(capsys, monkeypatch, "run", str(VIDEO), "--text", "Grab the can and put it on the tray",
                            "-o", str(out))
    assert code == 0, err
    model = yaml.safe_load((out / "can-to-tray" / "task_model.yaml").read_text())
    assert model["frame"] == IMAGE_PLANE and model["units"] == "px"
    (task,) = model["tasks"]
    assert task["type"] == "pick-place" and task["hand"] == LABELS["hand"]
    assert _within(task["grasp"]["t"], LABELS["grasp"]) <= 0.2
    assert _within(task["release"]["t"], LABELS["release"]) <= 0.2
    for event, box in (("grasp", LABELS["can_before_px"]), ("release", LABELS["can_after_px"])):
        u, v, _ = task[event]["position"]
        assert box[0] <= u <= box[2] and box[1] <= v <= box[3], (event, u, v)


def test_a_synthesized_video_gives_its_moments_in_the_image_plane(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """foa synth --no-depth (our synthesizer, as a video would hold the demonstration: no depth, the joints in
    pixels), then foa run: the grasp and the release within 0.2 s of the truth, in pixels."""
    rec = tmp_path / "pp.mcap"
    code, _, err = run(capsys, monkeypatch, "synth", "--scenario", "pick-place", "--condition", "both", "--seed", "3",
                       "--width", "320", "--height", "180", "--no-depth", "-o", str(rec))
    assert code == 0, err
    truth = json.loads((tmp_path / "pp.truth.json").read_text())
    code, _, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(tmp_path / "out"))
    assert code == 0, err
    model = yaml.safe_load((tmp_path / "out" / "pp" / "task_model.yaml").read_text())
    (task,) = model["tasks"]
    assert model["units"] == "px" and task["hand"] == truth["hand"]
    assert abs(task["grasp"]["t"] - truth["grasp"]["t"]) <= 0.2 and abs(task["release"]["t"] - truth["release"]["t"]) <= 0.2
    u, v, _ = task["release"]["position"]
    assert 0 <= u < 320 and 0 <= v < 180
