"""Azure Kinect recordings as the SDK's recorder writes them (Matroska): tracks, tags and the factory calibration.

``k4arecorder`` and the record API (and Orbbec's K4A wrapper) write one
Matroska file: a COLOR, DEPTH, IR and IMU track, each tagged with its mode
(``K4A_COLOR_MODE`` MJPG_720P...), and ``calibration.json`` attached. PyAV
reads it. The calibration holds each camera's intrinsics at its sensor's full
resolution (depth 1024x1024, colour 4096x3072), unitized and 0-cornered;
:func:`mode_camera` derives a recording mode's pixel intrinsics as the SDK
does (transformation_get_mode_specific_*_camera_calibration: scale to the
mode's binned resolution, subtract its crop offset, then half a pixel).
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np
from numpy.typing import NDArray

from foa_cli.errors import RecordingError
from foa_cli.geometry import Array

# (binned resolution, crop offset, output resolution) per mode, as the SDK's transformation.c gives them.
DEPTH_MODES: dict[str, tuple[tuple[int, int], tuple[int, int], tuple[int, int]]] = {
    "NFOV_2X2BINNED": ((512, 512), (96, 90), (320, 288)),
    "NFOV_UNBINNED": ((1024, 1024), (192, 180), (640, 576)),
    "WFOV_2X2BINNED": ((512, 512), (0, 0), (512, 512)),
    "WFOV_UNBINNED": ((1024, 1024), (0, 0), (1024, 1024)),
    "PASSIVE_IR": ((1024, 1024), (0, 0), (1024, 1024)),
}
COLOUR_RESOLUTIONS: dict[str, tuple[tuple[int, int], tuple[int, int], tuple[int, int]]] = {
    "720P": ((1280, 960), (0, 120), (1280, 720)),
    "1080P": ((1920, 1440), (0, 180), (1920, 1080)),
    "1440P": ((2560, 1920), (0, 240), (2560, 1440)),
    "1536P": ((2048, 1536), (0, 0), (2048, 1536)),
    "2160P": ((3840, 2880), (0, 360), (3840, 2160)),
    "3072P": ((4096, 3072), (0, 0), (4096, 3072)),
}
COLOUR_FORMATS = ("MJPG", "BGRA", "NV12", "YUY2")


@dataclass(frozen=True)
class CameraCalibration:
    """One camera at one mode: pixel intrinsics (0-centred, OpenCV's convention), the rational Brown-Conrady
    distortion in OpenCV's order (k1, k2, p1, p2, k3, k4, k5, k6), and its pose from the depth camera (m)."""

    width: int
    height: int
    k: Array  # 3 x 3
    d: Array  # 8
    depth_R: Array  # 3 x 3: x_camera = depth_R @ x_depth + depth_t
    depth_t: Array  # 3, m
    metric_radius: float  # the distortion model holds within this normalized radius (0: everywhere)


@dataclass(frozen=True)
class RawCamera:
    """A camera's calibration as calibration.json gives it: unitized, 0-cornered, at the sensor's full resolution."""

    params: tuple[float, ...]  # cx, cy, fx, fy, k1..k6, codx, cody, p2, p1
    sensor: tuple[int, int]
    rotation: Array
    translation: Array  # m
    metric_radius: float


def mode_camera(raw: RawCamera, mode: tuple[tuple[int, int], tuple[int, int], tuple[int, int]]) -> CameraCalibration:
    """The camera's calibration at a recording mode (binned resolution, crop offset, output resolution)."""
    (bw, bh), (ox, oy), (w, h) = mode
    cx, cy, fx, fy, k1, k2, k3, k4, k5, k6, _codx, _cody, p2, p1 = raw.params[:14]
    k = np.array([[fx * bw, 0.0, cx * bw - ox - 0.5], [0.0, fy * bh, cy * bh - oy - 0.5], [0.0, 0.0, 1.0]])
    return CameraCalibration(w, h, k, np.array([k1, k2, p1, p2, k3, k4, k5, k6]), raw.rotation, raw.translation,
                             raw.metric_radius)


def colour_mode_camera(raw: RawCamera, resolution: str) -> CameraCalibration:
    """The colour camera at ``resolution`` (720P...); a legacy 16:9 calibration is first brought to 4:3, as the SDK does."""
    w, h = raw.sensor
    if w * 9 // 16 == h:  # legacy: unitized over 4096x2304; re-unitize over 4096x3072 (crop offset -384)
        cx, cy, fx, fy, *rest = raw.params
        raw = RawCamera((cx, (cy * 2304 + 384) / 3072, fx, fy * 2304 / 3072, *rest), (4096, 3072), raw.rotation,
                        raw.translation, raw.metric_radius)
    elif w * 3 // 4 != h:
        raise ValueError(f"colour sensor {w}x{h}: neither 4:3 nor 16:9")
    return mode_camera(raw, COLOUR_RESOLUTIONS[resolution])


def parse_calibration(text: bytes, where: Path) -> dict[str, RawCamera]:
    """calibration.json's depth and colour cameras ("depth", "colour")."""
    try:
        cams = json.loads(text)["CalibrationInformation"]["Cameras"]
        out = {}
        for cam in cams:
            purpose = {"CALIBRATION_CameraPurposeDepth": "depth", "CALIBRATION_CameraPurposePhotoVideo": "colour"}.get(cam["Purpose"])
            if purpose is None:
                continue
            rt = cam["Rt"]
            out[purpose] = RawCamera(tuple(float(x) for x in cam["Intrinsics"]["ModelParameters"]),
                                     (int(cam["SensorWidth"]), int(cam["SensorHeight"])),
                                     np.array(rt["Rotation"], dtype=np.float64).reshape(3, 3),
                                     np.array(rt["Translation"], dtype=np.float64), float(cam.get("MetricRadius", 0.0)))
    except (ValueError, KeyError, TypeError) as err:
        raise RecordingError(f"{where}: its calibration.json is not an Azure Kinect calibration ({err}); "
                             "record with k4arecorder, or attach the device's calibration") from err
    if set(out) != {"depth", "colour"}:
        raise RecordingError(f"{where}: calibration.json lacks the {'depth' if 'depth' not in out else 'colour'} camera")
    return out


def parse_accelerometer(text: bytes) -> Optional[tuple[Array, Array]]:
    """calibration.json's accelerometer extrinsics (R, t: x_accel = R x_depth + t, m), or None without them."""
    try:
        for sensor in json.loads(text)["CalibrationInformation"].get("InertialSensors", []):
            if sensor.get("SensorType") == "CALIBRATION_InertialSensorType_Accelerometer":
                rt = sensor["Rt"]
                return (np.array(rt["Rotation"], dtype=np.float64).reshape(3, 3),
                        np.array(rt["Translation"], dtype=np.float64).reshape(3))
    except (ValueError, KeyError, TypeError, AttributeError):
        return None
    return None


@dataclass
class Capture:
    """One frame of one track: its device timestamp (ns), and its data."""

    stamp_ns: int
    track: str  # COLOR | DEPTH | IR
    data: Any  # MJPG: the JPEG bytes; else the decoded image


@dataclass
class ImuSample:
    stamp_ns: int  # the accelerometer's device timestamp
    accel: tuple[float, float, float]  # m/s^2
    gyro: tuple[float, float, float]  # rad/s


@dataclass(frozen=True)
class K4aRecording:
    """What an Azure Kinect Matroska file holds, checked."""

    path: Path
    colour_format: str  # MJPG | BGRA | NV12 | YUY2
    colour_resolution: str
    depth_mode: Optional[str]
    colour: CameraCalibration
    depth: Optional[CameraCalibration]
    start_offset_ns: int
    tags: dict[str, str]
    accel: Optional[tuple[Array, Array]] = None  # the accelerometer's pose from the depth camera: x_accel = R x_depth + t


def open_k4a(path: Path) -> tuple[Any, K4aRecording]:
    """The open container and what it holds; RecordingError, in one line, for a file that is not one."""
    import av

    try:
        container = av.open(str(path))
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except (av.error.InvalidDataError, av.error.FFmpegError, OSError) as err:
        raise RecordingError(f"{path}: not a Matroska file ({err}); give an Azure Kinect recording (.mkv)") from err
    if "matroska" not in container.format.name:
        container.close()
        raise RecordingError(f"{path}: a {container.format.name} file, not Matroska; give an Azure Kinect recording (.mkv)")
    try:
        return container, _describe(path, container)
    except RecordingError:
        container.close()
        raise


def _track(container: Any, title: str) -> Any:
    return next((s for s in container.streams if s.metadata.get("title") == title), None)


def _describe(path: Path, container: Any) -> K4aRecording:
    colour = _track(container, "COLOR")
    if colour is None:
        raise RecordingError(f"{path}: no COLOR track; foa needs the colour camera (record with --color-mode)")
    mode = colour.metadata.get("K4A_COLOR_MODE", "")
    fmt, _, res = mode.partition("_")
    if fmt not in COLOUR_FORMATS or res not in COLOUR_RESOLUTIONS:
        raise RecordingError(f"{path}: unknown colour mode {mode!r} (K4A_COLOR_MODE); foa reads "
                             f"{', '.join(COLOUR_FORMATS)} at {', '.join(COLOUR_RESOLUTIONS)}")
    width, height = COLOUR_RESOLUTIONS[res][2]
    if (colour.codec_context.width, colour.codec_context.height) != (width, height):
        raise RecordingError(f"{path}: the COLOR track is {colour.codec_context.width}x{colour.codec_context.height}, "
                             f"its mode {mode} is {width}x{height}; the file is damaged")
    depth = _track(container, "DEPTH")
    depth_mode = depth.metadata.get("K4A_DEPTH_MODE") if depth is not None else None
    if depth is not None:
        if depth_mode not in DEPTH_MODES:
            raise RecordingError(f"{path}: unknown depth mode {depth_mode!r} (K4A_DEPTH_MODE); foa reads {', '.join(DEPTH_MODES)}")
        dw, dh = DEPTH_MODES[depth_mode][2]
        if (depth.codec_context.width, depth.codec_context.height) != (dw, dh):
            raise RecordingError(f"{path}: the DEPTH track is {depth.codec_context.width}x{depth.codec_context.height}, "
                                 f"its mode {depth_mode} is {dw}x{dh}; the file is damaged")
    attachment = next((s for s in container.streams if s.type == "attachment" and s.name == "calibration.json"), None)
    if attachment is None:
        raise RecordingError(f"{path}: no calibration.json attachment (K4A_CALIBRATION_FILE); foa needs the device's "
                             "calibration to place the depth: record with k4arecorder")
    cams = parse_calibration(bytes(attachment.data), path)
    try:
        colour_cal = colour_mode_camera(cams["colour"], res)
    except ValueError as err:
        raise RecordingError(f"{path}: calibration.json: {err}") from err
    depth_cal = mode_camera(cams["depth"], DEPTH_MODES[depth_mode]) if depth_mode else None
    tags = {str(k): str(v) for k, v in container.metadata.items()}
    return K4aRecording(path, fmt, res, depth_mode, colour_cal, depth_cal, int(tags.get("K4A_START_OFFSET_NS", "0") or 0), tags,
                        parse_accelerometer(bytes(attachment.data)))


def captures(container: Any, info: K4aRecording) -> Iterator[Capture | ImuSample]:
    """Every colour and depth frame and IMU sample, in file order; device timestamps (ns)."""
    titles = {s.index: s.metadata.get("title") for s in container.streams}
    for packet in container.demux():
        if packet.size == 0 or packet.pts is None:
            continue
        title = titles.get(packet.stream.index)
        stamp = info.start_offset_ns + int(round(float(packet.pts * packet.time_base) * 1e9))
        if title == "IMU":
            data = bytes(packet)
            for off in range(0, len(data) - 39, 40):
                at, ax, ay, az, _gt, gx, gy, gz = struct.unpack_from("<Q3fQ3f", data, off)
                yield ImuSample(int(at), (ax, ay, az), (gx, gy, gz))
        elif title == "COLOR":
            if info.colour_format == "MJPG":
                yield Capture(stamp, "COLOR", bytes(packet))
            else:
                for frame in packet.decode():
                    yield Capture(stamp, "COLOR", frame.to_ndarray(format="bgra"))
        elif title == "DEPTH":
            for frame in packet.decode():
                yield Capture(stamp, "DEPTH", np.ascontiguousarray(frame.to_ndarray()).astype(np.uint16))


def depth_points(depth_mm: NDArray[np.uint16], cam: CameraCalibration) -> tuple[Array, NDArray[np.bool_]]:
    """Every depth pixel's 3D point in the depth camera (m, H*W x 3), and which pixels have a reading."""
    h, w = depth_mm.shape
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    px = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
    eye = np.eye(3)
    rays = cv2.undistortPointsIter(px, cam.k, cam.d, eye, eye, (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-9))
    rays = rays.reshape(-1, 2)
    z = depth_mm.ravel().astype(np.float64) / 1000.0
    ok = z > 0
    if cam.metric_radius > 0:
        ok &= (rays ** 2).sum(axis=1) <= cam.metric_radius ** 2
    return np.stack([rays[:, 0] * z, rays[:, 1] * z, z], axis=1), ok


def register_depth(depth_mm: NDArray[np.uint16], depth_cam: CameraCalibration, colour_cam: CameraCalibration) -> NDArray[np.uint16]:
    """Depth registered to the colour camera (16UC1 mm, the colour image's size), as /depth_to_rgb/image_raw.

    Each depth pixel is lifted to 3D with the depth camera's intrinsics and
    distortion, moved into the colour camera, projected with its intrinsics
    and distortion, and drawn over the colour pixels around where it lands,
    nearest first (a z-buffer), so that a foreground object hides what is behind.
    """
    pts, ok = depth_points(depth_mm, depth_cam)
    x = pts[ok] @ colour_cam.depth_R.T + colour_cam.depth_t
    x = x[x[:, 2] > 0.05]
    uv, _ = cv2.projectPoints(x.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), colour_cam.k, colour_cam.d)
    uv = uv.reshape(-1, 2)
    z = np.round(x[:, 2] * 1000.0)
    out = np.full(colour_cam.height * colour_cam.width, np.iinfo(np.uint16).max, dtype=np.float64)
    # A depth pixel covers about (colour f / depth f)^2 colour pixels: splat it on the 2x2 around where it lands.
    base = np.floor(uv - 0.5).astype(np.int64)
    for du in (0, 1):
        for dv in (0, 1):
            cu, cv_ = base[:, 0] + du, base[:, 1] + dv
            inside = (cu >= 0) & (cu < colour_cam.width) & (cv_ >= 0) & (cv_ < colour_cam.height) & (z < 65535)
            np.minimum.at(out, cv_[inside] * colour_cam.width + cu[inside], z[inside])
    out[out >= np.iinfo(np.uint16).max] = 0
    return out.reshape(colour_cam.height, colour_cam.width).astype(np.uint16)
