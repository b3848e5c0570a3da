"""foa import: Azure Kinect Matroska recordings, checked against the SDK's own answers and a plane's geometry."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np
import pytest

from foa_cli.recording import k4a
from foa_cli.recording.k4a_import import import_k4a
from tests.conftest import SHARED, needs_shared
from tests.test_cli import run

MKV = SHARED / "fixtures" / "real" / "azure-kinect-mkv" / "recording.mkv"
ORACLE = Path(__file__).resolve().parent.parent / "data" / "k4a_oracle.json"  # tools/k4a_oracle.py, the SDK's libk4a


def _calibration_json() -> bytes:
    import av

    with av.open(str(MKV)) as c:
        return bytes(next(s for s in c.streams if s.type == "attachment").data)


def make_mkv(path: Path, calibration: Optional[bytes], mode: str = "MJPG_720P", depth_size: tuple[int, int] = (640, 576),
             depth_mm: Optional[np.ndarray] = None) -> Path:
    """A small recording in the recorder's layout: a COLOR track (MJPEG) and a DEPTH track (16-bit, lossless), tagged."""
    import av

    raw = {"YUY2": "yuyv422", "NV12": "nv12"}.get(mode.partition("_")[0])  # as the recorder writes them: raw, FOURCC
    with av.open(str(path), "w", format="matroska") as c:
        colour = c.add_stream("rawvideo" if raw else "mjpeg", rate=5)
        colour.width, colour.height, colour.pix_fmt = 1280, 720, raw or "yuvj420p"
        colour.metadata.update({"title": "COLOR", "K4A_COLOR_MODE": mode})
        depth = c.add_stream("ffv1", rate=5)  # FFmpeg's Matroska muxer writes no raw 16-bit video; ffv1 is lossless
        depth.width, depth.height, depth.pix_fmt = depth_size[0], depth_size[1], "gray16le"
        depth.metadata.update({"title": "DEPTH", "K4A_DEPTH_MODE": "NFOV_UNBINNED"})
        if calibration is not None:
            c.add_attachment("calibration.json", "application/octet-stream", calibration)
        image = np.zeros((720, 1280, 3), np.uint8)
        image[300:420, 560:720] = (200, 30, 30)
        frame = av.VideoFrame.from_ndarray(image, format="rgb24")
        for p in colour.encode(frame.reformat(format=raw) if raw else frame):
            c.mux(p)
        for p in colour.encode():
            c.mux(p)
        d = depth_mm if depth_mm is not None else np.full(depth_size[::-1], 1000, np.uint16)
        for p in depth.encode(av.VideoFrame.from_ndarray(d.astype(np.uint16), format="gray16le")):
            c.mux(p)
        for p in depth.encode():
            c.mux(p)
    return path


@needs_shared
def test_mode_intrinsics_are_the_sdks() -> None:
    """The colour (720P) and depth (NFOV unbinned) cameras' matrices and distortion, as libk4a gives them."""
    oracle = json.loads(ORACLE.read_text())
    container, info = k4a.open_k4a(MKV)
    container.close()
    for cam, name in ((info.colour, "colour"), (info.depth, "depth")):
        assert cam is not None
        assert cam.k == pytest.approx(np.array(oracle[name]["k"]), abs=1e-3)
        assert cam.d == pytest.approx(np.array(oracle[name]["d"]), abs=1e-6)


@needs_shared
def test_depth_pixels_land_where_the_sdk_puts_them() -> None:
    """Each depth pixel's 3D point in the colour camera within 1 mm of libk4a's, and its colour pixel within 0.5 px."""
    oracle = json.loads(ORACLE.read_text())
    container, info = k4a.open_k4a(MKV)
    container.close()
    assert info.depth is not None
    grid = oracle["grid"]
    assert len(grid) > 300
    depth = np.zeros((info.depth.height, info.depth.width), np.uint16)
    for g in grid:
        depth[g["depth_px"][1], g["depth_px"][0]] = g["depth_mm"]
    pts, ok = k4a.depth_points(depth, info.depth)
    index = np.array([g["depth_px"][1] * info.depth.width + g["depth_px"][0] for g in grid])
    x = pts[index] @ info.colour.depth_R.T + info.colour.depth_t
    assert ok[index].all()
    assert np.abs(x - np.array([g["colour_m"] for g in grid])).max() < 0.001
    uv, _ = cv2.projectPoints(x.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), info.colour.k, info.colour.d)
    assert np.abs(uv.reshape(-1, 2) - np.array([g["colour_px"] for g in grid])).max() < 0.5


@needs_shared
def test_the_real_recording_imports_with_every_role_but_the_skeleton(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "mug.mcap"
    code, _, err = run(capsys, monkeypatch, "import", str(MKV), "-o", str(out))
    assert code == 0, err
    code, text, err = run(capsys, monkeypatch, "inspect", "--json", str(out))
    assert code == 0, err
    roles = json.loads(text)["roles"]
    missing = {name for name, role in roles.items() if not role["topic"]}
    assert missing == {"skeleton", "transcript", "tf", "detections"}
    # Its one IMU sample, through the calibration's accelerometer extrinsics (imu_link): the mug stands on a
    # table, the camera upright and pitched down a little, so up is the colour camera's -y, tilted toward +z.
    g = _gravity(out, "rgb_camera_link")
    assert np.linalg.norm(g) == pytest.approx(9.8, abs=0.3)
    assert g[1] / np.linalg.norm(g) < -0.95 and g[2] > 0


@needs_shared
def test_select_finds_the_mug_where_the_sdk_places_it(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """The mug is the target, in the colour camera's frame, within 2 cm of where libk4a's own registration puts
    the nearest surface in the same box (tests/data/k4a_oracle.json)."""
    out = tmp_path / "mug.mcap"
    import_k4a(MKV, out, "Pick up the cup.")
    for stage in ("parse", "select"):
        code, _, err = run(capsys, monkeypatch, stage, str(out), "-o", str(tmp_path / "out"))
        assert code == 0, err
    sel = json.loads((tmp_path / "out" / "mug" / "select.json").read_text())
    assert sel["target_class"] == "cup" and sel["frame"] == "rgb_camera_link" and len(sel["voxels"]) == 1
    sdk = np.array(json.loads(ORACLE.read_text())["median_m"])
    assert np.linalg.norm(np.array(sel["voxels"][0]["position"]) - sdk) < 0.02


@needs_shared
def test_registered_depth_of_a_plane_matches_its_geometry(tmp_path: Path) -> None:
    """A wall 1 m in front of the depth camera, registered to colour: each colour pixel's depth is where its ray
    meets the wall, within 1 cm in at least 99% of the pixels away from the wall's edges."""
    src = make_mkv(tmp_path / "wall.mkv", _calibration_json())
    container, info = k4a.open_k4a(src)
    container.close()
    assert info.depth is not None
    reg = k4a.register_depth(np.full((576, 640), 1000, np.uint16), info.depth, info.colour).astype(np.float64) / 1000
    n = info.colour.depth_R @ np.array([0.0, 0.0, 1.0])  # the wall's normal in the colour camera
    d = 1.0 + n @ info.colour.depth_t
    u, v = np.meshgrid(np.arange(1280.0), np.arange(720.0))
    rays = cv2.undistortPointsIter(np.stack([u.ravel(), v.ravel()], 1).reshape(-1, 1, 2), info.colour.k, info.colour.d,
                                   np.eye(3), np.eye(3), (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-9)).reshape(-1, 2)
    expected = (d / (rays @ n[:2] + n[2])).reshape(720, 1280)
    covered = reg > 0
    interior = cv2.erode(covered.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    assert interior.mean() > 0.5
    assert (np.abs(reg - expected)[interior] <= 0.01).mean() >= 0.99


@pytest.mark.parametrize("mode", ["YUY2_720P", "NV12_720P"])
def test_raw_colour_modes_become_images(mode: str, tmp_path: Path) -> None:
    """YUY2 and NV12 colour, raw in the file as the recorder writes it (V_MS/VFW/FOURCC), becomes a bgra8
    sensor_msgs/Image: the red patch is red, where it was drawn."""
    from foa_cli.config import load_config
    from foa_cli.recording.reader import Recording
    from foa_cli.synth import k4a_mkv

    k = np.array([[610.0, 0.0, 640.0], [0.0, 610.0, 360.0], [0.0, 0.0, 1.0]])
    calibration = k4a_mkv.calibration_json(k, np.zeros(8), np.eye(4))  # (no shared fixtures needed)
    src = make_mkv(tmp_path / "raw.mkv", calibration, mode=mode)
    out = tmp_path / "raw.mcap"
    import_k4a(src, out, "Pick up the red box.", hands="none")
    rec = Recording(out, load_config().recording)
    assert rec.topic("colour") == "/rgb/image_raw"
    frame = next(iter(rec.frames()))
    b, g, r = (int(v) for v in frame.colour[360, 640])
    assert r > 170 and g < 60 and b < 60, (b, g, r)  # drawn (200, 30, 30) in RGB; chroma subsampling blurs a little
    assert tuple(int(v) for v in frame.colour[100, 100]) == (0, 0, 0)


def _one_line(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, src: Path, tmp_path: Path) -> str:
    out = tmp_path / "x.mcap"
    code, _, err = run(capsys, monkeypatch, "import", str(src), "-o", str(out))
    assert code == 3 and err.count("\n") == 1 and str(src) in err and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob(".*.part"))
    return err


def test_a_file_that_is_not_matroska(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    bad = tmp_path / "notes.mkv"
    bad.write_text("not a recording\n")
    assert "not a Matroska file" in _one_line(capsys, monkeypatch, bad, tmp_path)


@needs_shared
@pytest.mark.parametrize(("kwargs", "says"), [
    ({"calibration": None}, "no calibration.json attachment"),
    ({"mode": "MJPG_900P"}, "unknown colour mode 'MJPG_900P'"),
    ({"depth_size": (320, 288)}, "the DEPTH track is 320x288, its mode NFOV_UNBINNED is 640x576"),
], ids=["no-calibration", "colour-mode", "depth-size"])
def test_bad_recordings_get_one_line(kwargs: dict[str, Any], says: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    args = {"calibration": _calibration_json(), **kwargs}
    src = make_mkv(tmp_path / "bad.mkv", **args)
    assert says in _one_line(capsys, monkeypatch, src, tmp_path)


def test_a_synthesized_k4a_recording_comes_back_where_the_synthesizer_put_it(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """foa synth --format k4a-mkv, foa import, foa select: the depth registered to colour agrees with the
    synthesizer's own colour-camera depth within 1 cm in at least 99% of the pixels away from depth edges, and the
    target at rest is placed within 1 cm of where the same pipeline places it from the synthesizer's MCAP, whose
    depth is rendered in the colour camera (the import adds less than 1 cm)."""
    from foa_cli.synth import demo as demo_mod
    from foa_cli.synth import k4a_mkv

    mkv, direct = tmp_path / "k.mkv", tmp_path / "direct.mcap"
    args = ("--scenario", "pick-place", "--condition", "clean", "--seed", "3", "--width", "1280", "--height", "720",
            "--photos", "--no-detections", "--colour", "jpeg", "--rate", "2")
    for fmt, path in (("k4a-mkv", mkv), ("mcap", direct)):
        code, _, err = run(capsys, monkeypatch, "synth", "--format", fmt, *args, "-o", str(path))
        assert code == 0, err
    truth = json.loads((tmp_path / "k.truth.json").read_text())
    imported = tmp_path / "k.mcap"
    import_k4a(mkv, imported)

    # the registered depth of the first capture against the synthesizer's noise-free depth in the colour camera
    container, info = k4a.open_k4a(mkv)
    first = next(c for c in k4a.captures(container, info) if isinstance(c, k4a.Capture) and c.track == "DEPTH")
    container.close()
    assert info.depth is not None
    reg = k4a.register_depth(first.data, info.depth, info.colour).astype(np.float64) / 1000
    d = demo_mod.build("pick-place", "clean", 3, True, 0.0, 0.0)
    colour_cam, _, _ = k4a_mkv.cameras("pick-place", True)
    buf = k4a_mkv.render(d, colour_cam, 0.0)
    z = np.where(np.isfinite(buf.t), buf.t * colour_cam.z_per_t, 0.0)
    gy, gx = np.gradient(np.where(z > 0, z, 5.0))
    edges = cv2.dilate((np.hypot(gx, gy) > 0.01).astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
    away = (reg > 0) & (z > 0) & ~edges
    assert away.mean() > 0.5
    assert (np.abs(reg - z)[away] <= 0.01).mean() >= 0.99

    # the target at rest, both ways, in the world frame
    text = "Pick up the red cup and put it down."
    rest: list[np.ndarray] = []
    centres: list[np.ndarray] = []
    for rec in (imported, direct):
        for stage in ("parse", "select"):
            extra = ("--text", text) if stage == "parse" else ("--detector", "ssd-coco")
            # every frame (2 Hz): the test is of the geometry, and the cup is looked at where it stands before the grasp
            code, _, err = run(capsys, monkeypatch, "--set", "select.measure.look.every_s=0", stage, str(rec), "-o",
                               str(tmp_path / "out"), *extra)
            assert code == 0, err
        from foa_cli import artifacts

        a = artifacts.read_npz(tmp_path / "out" / rec.stem / "select.npz")
        at_rest = a["target_mask"] & (a["t"] < truth["grasp"]["t"] - 0.3)
        assert at_rest.sum() >= 2
        rest.append(np.median(a["xyz"][at_rest], axis=0))
        voxels = json.loads((tmp_path / "out" / rec.stem / "select.json").read_text())["voxels"]
        centres.append([v["centre"] for v in voxels if v["centre"] is not None])
    world_T_colour = np.array(truth["k4a"]["world_T_colour"])
    via_mkv = world_T_colour[:3, :3] @ rest[0] + world_T_colour[:3, 3]  # the import's frame is the colour camera's
    assert np.linalg.norm(via_mkv - rest[1]) < 0.01
    # The cup's centre, from the cylinder fitted to its depth points where up is known: the truth's within 1 cm,
    # both ways. The MCAP's frame is the synthesizer's world (z up); the import's is the colour camera's, levelled
    # with the IMU's gravity (through imu_link), the centre given back in the camera's frame.
    assert centres[0] and centres[1]
    truth_centre = np.array(truth["target"]["grasp_position"])
    assert min(np.linalg.norm(np.array(c) - truth_centre) for c in centres[1]) < 0.01
    in_world = [world_T_colour[:3, :3] @ np.array(c) + world_T_colour[:3, 3] for c in centres[0]]
    assert min(np.linalg.norm(c - truth_centre) for c in in_world) < 0.01

    # The IMU track: its accelerometer, through /tf_static's imu_link and the camera's pose, points up in the world.
    g = _gravity(imported, "rgb_camera_link")
    up = world_T_colour[:3, :3] @ g
    assert np.linalg.norm(up) == pytest.approx(9.81, abs=0.05)
    assert up[2] / np.linalg.norm(up) > np.cos(np.radians(0.5))


def _gravity(rec_path: Path, frame: str) -> np.ndarray:
    """The mean of /imu's linear acceleration (at rest: the reaction to gravity, up), in ``frame`` through TF."""
    from foa_cli import pipeline
    from foa_cli.config import load_config

    rec = pipeline.shared_recording(rec_path, load_config())
    samples = [(m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z, m.header.frame_id)
               for _, m in rec.messages({"/imu"})]
    assert samples and {s[3] for s in samples} == {"imu_link"}
    rotation = rec.tf.lookup(frame, "imu_link", 0)[:3, :3]
    result: np.ndarray = rotation @ np.mean([s[:3] for s in samples], axis=0)
    return result


@needs_shared
def test_without_a_skeleton_the_hands_come_from_the_images(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """recording.hands: auto looks for the hands in the colour frames when there is no skeleton topic (the real mug
    recording shows none, and says so); none asks for the body tracker."""
    rec = tmp_path / "mug.mcap"
    import_k4a(MKV, rec, "Pick up the cup.", hands="none")
    code, _, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(tmp_path / "out"))
    assert code == 3 and err.count("\n") == 1 and "MediaPipe found no hand with depth in any of its 1 colour frames" in err
    code, _, err = run(capsys, monkeypatch, "--set", "recording.hands=none", "run", str(rec), "-o", str(tmp_path / "out"))
    assert code == 3 and "skeleton" in err and "MediaPipe" not in err


@needs_shared
def test_a_recording_cut_short_gets_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    cut = tmp_path / "cut.mkv"
    cut.write_bytes(MKV.read_bytes()[:400_000])  # the header and calibration, and part of the first capture
    code, _, err = run(capsys, monkeypatch, "import", str(cut), "-o", str(tmp_path / "x.mcap"))
    assert code == 3 and err.count("\n") == 1 and str(cut) in err and "1 colour frames but 0 depth frames" in err
    assert not (tmp_path / "x.mcap").exists() and not list(tmp_path.glob(".*.part"))
