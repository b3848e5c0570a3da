"""The typed reader: roles, decoding, pairing, TF, and agreement with the truth."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
import yaml

from foa_cli.config import Config
from foa_cli.errors import AmbiguousTopicError, MissingTopicError, RecordingError
from foa_cli.geometry import apply, make_transform
from foa_cli.recording.reader import Recording
from foa_cli.recording.types import JOINT_NAMES
from foa_cli.recording.writer import header
from tests.conftest import camera_info_msg, image_msg

MS = 1_000_000


def _tf_static(stamp: int) -> tuple[str, str, dict[str, Any], int]:
    tr = {"header": header(stamp, "world"), "child_frame_id": "rgb_camera_link",
          "transform": {"translation": {"x": 1.0, "y": 0.0, "z": 0.5}, "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}
    return "/tf_static", "tf2_msgs/TFMessage", {"transforms": [tr]}, stamp


def _frames(n: int, colour_topic: str = "/rgb/image_raw", depth_topic: str = "/depth_to_rgb/image_raw",
            depth_dt: int = 0, colour_enc: str = "bgr8", depth_enc: str = "16UC1") -> list[Any]:
    msgs = []
    for i in range(n):
        stamp = 10**18 + i * 200 * MS
        colour = np.full((6, 8, 3), (10, 20, 30), np.uint8)
        if colour_enc == "rgb8":
            colour = colour[:, :, ::-1].copy()
        if colour_enc == "mono8":
            colour = np.full((6, 8), 77, np.uint8)
        depth = np.full((6, 8), 1500, np.uint16) if depth_enc == "16UC1" else np.full((6, 8), 1.5, np.float32)
        depth[0, 0] = 0
        msgs.append((colour_topic, "sensor_msgs/Image", image_msg(stamp, colour, colour_enc), stamp + 30 * MS))
        msgs.append((depth_topic, "sensor_msgs/Image", image_msg(stamp + depth_dt, depth, depth_enc), stamp + 31 * MS))
        msgs.append(("/rgb/camera_info", "sensor_msgs/CameraInfo", camera_info_msg(stamp, 8, 6), stamp + 30 * MS))
    msgs.append(_tf_static(10**18))
    return msgs


def test_colour_and_depth_decode_and_pair(write_mcap: Callable[..., Path], cfg: Config) -> None:
    rec = Recording(write_mcap(_frames(4)), cfg.recording)
    frames = list(rec.frames())
    assert len(frames) == 4
    assert frames[0].colour[0, 0].tolist() == [10, 20, 30]
    assert frames[0].depth_m is not None and frames[0].depth_m[1, 1] == pytest.approx(1.5)
    assert np.isnan(frames[0].depth_m[0, 0])
    assert rec.env_frame == "world"


@pytest.mark.parametrize(("colour_enc", "depth_enc", "bgr"), [("rgb8", "32FC1", [10, 20, 30]), ("mono8", "16UC1", [77, 77, 77])])
def test_other_encodings(write_mcap: Callable[..., Path], cfg: Config, colour_enc: str, depth_enc: str, bgr: list[int]) -> None:
    rec = Recording(write_mcap(_frames(2, colour_enc=colour_enc, depth_enc=depth_enc)), cfg.recording)
    frame = next(rec.frames())
    assert frame.colour[2, 2].tolist() == bgr
    assert frame.depth_m is not None and frame.depth_m[2, 2] == pytest.approx(1.5)


def test_depth_outside_the_tolerance_is_not_paired(write_mcap: Callable[..., Path], cfg: Config) -> None:
    rec = Recording(write_mcap(_frames(3, depth_dt=30 * MS)), cfg.recording)
    assert all(f.depth_m is not None for f in rec.frames())
    rec = Recording(write_mcap(_frames(3, depth_dt=120 * MS), name="far.mcap"), cfg.recording)
    assert all(f.depth_m is None for f in rec.frames())
    assert rec.dropped["colour frame without depth within tolerance"] == 3


def test_compressed_colour_is_found_when_raw_is_missing(write_mcap: Callable[..., Path], cfg: Config) -> None:
    msgs = [m for m in _frames(2) if m[0] != "/rgb/image_raw"]
    ok, png = cv2.imencode(".png", np.full((6, 8, 3), (1, 2, 3), np.uint8))
    msgs.append(("/rgb/image_raw/compressed", "sensor_msgs/CompressedImage",
                 {"header": header(10**18, "rgb_camera_link"), "format": "png", "data": png.tobytes()}, 10**18 + 30 * MS))
    rec = Recording(write_mcap(msgs), cfg.recording)
    assert rec.topic("colour") == "/rgb/image_raw/compressed"
    assert next(rec.frames()).colour[0, 0].tolist() == [1, 2, 3]


def test_roles_found_by_type_and_encoding(write_mcap: Callable[..., Path], cfg: Config) -> None:
    rec = Recording(write_mcap(_frames(2, colour_topic="/cam/color", depth_topic="/cam/aligned_depth")), cfg.recording)
    assert (rec.roles["colour"].topic, rec.roles["colour"].how) == ("/cam/color", "by type")
    assert (rec.roles["depth"].topic, rec.roles["depth"].how) == ("/cam/aligned_depth", "by type")
    with pytest.raises(MissingTopicError, match=r"no skeleton topic .*--set recording.topics.skeleton="):
        rec.topic("skeleton")


def test_several_candidates_are_refused_with_the_key_to_set(write_mcap: Callable[..., Path], cfg: Config) -> None:
    msgs = _frames(2, depth_topic="/a/depth") + [(t.replace("/a/", "/b/"), ty, m, lt) for t, ty, m, lt in _frames(2, depth_topic="/a/depth") if t == "/a/depth"]
    rec = Recording(write_mcap(msgs), cfg.recording)
    with pytest.raises(AmbiguousTopicError, match=r"/a/depth, /b/depth; choose one with --set recording.topics.depth=TOPIC"):
        rec.topic("depth")


def test_bad_images_are_dropped_and_counted(write_mcap: Callable[..., Path], cfg: Config) -> None:
    msgs = _frames(3)
    short = dict(msgs[0][2], data=msgs[0][2]["data"][:10])
    msgs[0] = (msgs[0][0], msgs[0][1], short, msgs[0][3])
    weird = dict(msgs[3][2], encoding="yuv422_wat")
    msgs[3] = (msgs[3][0], msgs[3][1], weird, msgs[3][3])
    rec = Recording(write_mcap(msgs), cfg.recording)
    assert len(list(rec.frames())) == 1
    assert sum(n for reason, n in rec.dropped.items() if reason.startswith("colour frame dropped")) == 2


def test_depth_of_another_size_is_left_out(write_mcap: Callable[..., Path], cfg: Config) -> None:
    msgs = _frames(2)
    small = image_msg(10**18, np.full((3, 4), 1000, np.uint16), "16UC1")
    msgs[1] = (msgs[1][0], msgs[1][1], small, msgs[1][3])
    rec = Recording(write_mcap(msgs), cfg.recording)
    frames = list(rec.frames())
    assert frames[0].depth_m is None and frames[1].depth_m is not None
    assert rec.dropped["depth image of another size than the colour image"] == 1


def test_camera_info_of_zeros_is_a_clear_error(write_mcap: Callable[..., Path], cfg: Config) -> None:
    msgs = []
    for topic, ty, msg, log in _frames(2):
        if topic == "/rgb/camera_info":
            msg = dict(msg, k=[0.0] * 9, d=[0.0] * 5)
        msgs.append((topic, ty, msg, log))
    rec = Recording(write_mcap(msgs), cfg.recording)
    with pytest.raises(RecordingError, match="no usable intrinsics"):
        _ = rec.camera


def _skeleton_msgs(bodies: dict[int, float], n: int = 5, bad: bool = False) -> list[Any]:
    msgs = []
    for i in range(n):
        stamp = 10**18 + i * 66 * MS
        markers = []
        for body, z in bodies.items():
            for j in range(32):
                x = float("nan") if bad and j == 16 and i == 2 else 0.01 * j
                markers.append({"header": header(stamp, "rgb_camera_link"), "id": body * 100 + j, "action": 0,
                                "pose": {"position": {"x": x, "y": 0.1 * i, "z": z}}})
        msgs.append(("/body_tracking_data", "visualization_msgs/MarkerArray", {"markers": markers}, stamp + 40 * MS))
    return msgs


def test_skeleton_takes_the_nearest_body_or_the_configured_one(write_mcap: Callable[..., Path], cfg: Config) -> None:
    path = write_mcap(_frames(1) + _skeleton_msgs({1: 2.5, 2: 1.2}, bad=True))
    sk = Recording(path, cfg.recording).skeleton()
    assert sk.body_id == 2 and sk.joints.shape == (5, 32, 3)
    # rgb_camera_link sits 1 m along world x, 0.5 m up: TF applied.
    assert sk.joint(0)[0] == pytest.approx([1.0, 0.0, 0.5 + 1.2])
    assert np.isnan(sk.joint(16)[2]).all()
    rec_cfg = dataclasses.replace(cfg.recording, body_id=1)
    assert Recording(path, rec_cfg).skeleton().body_id == 1
    with pytest.raises(RecordingError, match="body 7 is not tracked"):
        Recording(path, dataclasses.replace(cfg.recording, body_id=7)).skeleton()


def test_skeleton_sampling_interpolates_and_respects_gaps(write_mcap: Callable[..., Path], cfg: Config) -> None:
    sk = Recording(write_mcap(_frames(1) + _skeleton_msgs({1: 2.0})), cfg.recording).skeleton()
    mid = sk.stamps_ns[0] + 33 * MS
    y = sk.sample(0, np.array([mid]), max_gap_ns=200 * MS)[0, 1]
    assert y == pytest.approx(0.05, abs=1e-6)
    assert np.isnan(sk.sample(0, np.array([mid]), max_gap_ns=10 * MS)).all()


def test_rosbag2_folder_is_one_recording(write_mcap: Callable[..., Path], cfg: Config, tmp_path: Path) -> None:
    folder = tmp_path / "bag"
    folder.mkdir()
    msgs = _frames(4)
    first = write_mcap([m for m in msgs if m[3] < 10**18 + 300 * MS], name="bag/bag_0.mcap")
    second = write_mcap([m for m in msgs if m[3] >= 10**18 + 300 * MS], name="bag/bag_1.mcap")
    (folder / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": {
        "version": 5, "storage_identifier": "mcap", "relative_file_paths": [first.name, second.name]}}))
    rec = Recording(folder, cfg.recording)
    assert rec.name == "bag" and len(rec.files) == 2
    assert len(list(rec.frames())) == 4
    # Each file numbers its schemas from 1 (the first file's 1 is TF, the second's an Image): decoding the TF
    # first must not hand the second file's images a TF decoder.
    rec = Recording(folder, cfg.recording)
    assert rec.tf.frames and len(list(rec.frames())) == 4 and not rec.decoder.failures


def test_positions_agree_with_the_truth_within_1cm(synth_recording: Callable[..., Any], cfg: Config) -> None:
    path, truth = synth_recording("pick-place", "spatial", seed=4, width=320, height=180)
    rec = Recording(path, cfg.recording)
    assert rec.env_frame == "world"
    sk = rec.skeleton()
    tip = JOINT_NAMES.index(f"HANDTIP_{truth['hand'].upper()}")
    stamps = np.array(truth["handtip"]["stamps_ns"], dtype=np.int64)
    got = sk.sample(tip, stamps, max_gap_ns=int(0.25e9))
    # The truth is the true fingertip; the tracker's hand tip sits tip_offset_m from it (and jitters).
    expected = np.array(truth["handtip"]["xyz"]) + np.array(truth["kinematics"]["tip_offset_m"])
    err = np.linalg.norm(got - expected, axis=1)
    assert np.nanmedian(err) < 0.01
    # The skeleton is in depth_camera_link: read it as if it were rgb_camera_link and it is off by centimetres.
    raw_tf = rec.to_env("rgb_camera_link", int(stamps[0])) @ np.linalg.inv(rec.to_env("depth_camera_link", int(stamps[0])))
    assert np.nanmedian(np.linalg.norm(apply(raw_tf, got) - got, axis=1)) > 0.03
    # Depth through the intrinsics (with distortion) and TF lands on the objects' surfaces.
    frame = next(rec.frames())
    env_T_cam = rec.to_env(frame.frame_id, frame.stamp_ns)
    for obj in truth["objects"]:
        centre = np.array(obj["position"])
        uv = rec.camera.project(apply(np.linalg.inv(env_T_cam), centre[None]))[0]
        u, v = int(round(uv[0])), int(round(uv[1]))
        window = frame.depth_m[v - 1 : v + 2, u - 1 : u + 2]
        z = float(np.nanmedian(window))
        x, y = rec.camera.pixel_rays(np.array([float(u)]), np.array([float(v)]))
        point = apply(env_T_cam, np.array([[x[0] * z, y[0] * z, z]]))[0]
        assert _distance_to_surface(obj["class_id"], centre, point) < 0.01


def _distance_to_surface(klass: str, centre: np.ndarray, p: np.ndarray) -> float:
    from foa_cli.synth.demo import KINDS

    shape, size, _, _ = KINDS[klass]
    if shape == "sphere":
        return abs(float(np.linalg.norm(p - centre)) - size[0])
    r, h = size
    radial = float(np.hypot(*(p - centre)[:2]))
    side = abs(radial - r) if abs(p[2] - centre[2]) <= h / 2 + 0.005 else np.inf
    top = abs(p[2] - (centre[2] + h / 2)) if radial <= r + 0.005 else np.inf
    return min(side, top)


def test_tf_lookup_interpolates_dynamic_transforms() -> None:
    from foa_cli.recording.tf import TfBuffer

    buf = TfBuffer()
    buf.add("world", "base", 0, np.zeros(3), np.array([0, 0, 0, 1.0]), static=False)
    buf.add("world", "base", 10, np.array([1.0, 0, 0]), np.array([0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]), static=False)
    buf.add("base", "cam", 0, np.array([0, 1.0, 0]), np.array([0, 0, 0, 1.0]), static=True)
    t = buf.lookup("world", "cam", 5)
    expected = make_transform(np.array([0.5, 0, 0]), np.array([0, 0, np.sin(np.pi / 8), np.cos(np.pi / 8)]))
    assert apply(t, np.zeros(3)) == pytest.approx(apply(expected, np.array([0, 1.0, 0])))
    assert buf.lookup("cam", "world", 5) == pytest.approx(np.linalg.inv(t))
    assert not buf.can_transform("world", "elsewhere")
