"""A simulated demonstration as the Azure Kinect recorder writes it (``foa synth --format k4a-mkv``).

One Matroska file: a COLOR track (MJPG at 720P, each frame a JPEG) and a
DEPTH track (NFOV unbinned, 640x576, 16-bit millimetres) rendered from the
depth camera's own pose (tilted 6 degrees from the colour camera and 32 mm
beside it, as on the device), tagged as k4arecorder tags them, with a
``calibration.json`` attachment: both cameras' intrinsics unitized at their
sensors' full resolution, their rational Brown-Conrady distortion, and the
colour camera's pose from the depth camera. ``foa import`` brings it back.

One difference from the recorder: FFmpeg's Matroska muxer writes no raw
16-bit video, so the depth track is FFV1 (lossless) where the recorder writes
``b16g``; PyAV decodes both to the same millimetres. And it writes no track of
raw bytes, so the IMU track (the accelerometer's reaction to gravity in its
own frame, and a still gyroscope, at 200 Hz, in the recorder's 40-byte
records; the calibration has the accelerometer's extrinsics) is an ASS
subtitle track whose blocks pass through as they are, where the recorder's
is ``S_K4A/IMU``.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from foa_cli.geometry import Array, invert
from foa_cli.recording.k4a import COLOUR_RESOLUTIONS, DEPTH_MODES
from foa_cli.synth import demo as demo_mod
from foa_cli.synth.record import (
    BASE_NS,
    SynthOptions,
    dynamic_prims,
    paste_photos,
    rig,
    static_scene,
    truth,
    view_of,
)
from foa_cli.synth.render import Buffers, Camera, draw, empty_buffers, shade

COLOUR_MODE, DEPTH_MODE = "720P", "NFOV_UNBINNED"
# The depth camera at NFOV unbinned: a real device's figures, rounded (tests/data/k4a_oracle.json).
DEPTH_K = np.array([[504.6, 0.0, 322.8], [0.0, 504.7, 338.8], [0.0, 0.0, 1.0]])
DEPTH_D = np.array([0.55, -0.02, 2e-5, -7e-5, -0.003, 0.89, 0.086, -0.014])
START_OFFSET_NS = 336_277_000
# The accelerometer's pose from the depth camera (x_accel = R x_depth + t), a real device's (the fixture's), rounded.
ACCEL_R = np.array([[0.0019, 0.1085, -0.9941], [-1.0, -0.0026, -0.0022], [-0.0029, 0.9941, 0.1085]])
ACCEL_T = np.array([-0.051, 0.0035, 0.0013])
IMU_HZ = 200.0  # the device samples at 1.6 kHz; a tenth of that is plenty for gravity
GRAVITY = 9.80665
# FFmpeg's Matroska muxer writes no track of raw bytes, but an ASS subtitle track's blocks pass through as they
# are: the IMU track is written as one (the recorder's own is S_K4A/IMU), and PyAV reads its blocks back the same.
_ASS_HEADER = (b"[Script Info]\nScriptType: v4.00+\n\n[Events]\n"
               b"Format: Layer, Start, End, Style, Name, MarginL, MarginR, MarginV, Effect, Text\n")


def _unitize(k: Array, d: Array, mode: tuple[tuple[int, int], tuple[int, int], tuple[int, int]]) -> list[float]:
    """ModelParameters (cx, cy, fx, fy, k1..k6, codx, cody, p2, p1) of pixel intrinsics at a mode: the inverse of
    the SDK's mode derivation (k4a.mode_camera)."""
    (bw, bh), (ox, oy), _ = mode
    k1, k2, p1, p2, k3, k4, k5, k6 = (float(x) for x in d)
    return [(k[0, 2] + 0.5 + ox) / bw, (k[1, 2] + 0.5 + oy) / bh, k[0, 0] / bw, k[1, 1] / bh,
            k1, k2, k3, k4, k5, k6, 0.0, 0.0, p2, p1]


def calibration_json(colour_k: Array, colour_d: Array, colour_T_depth: Array) -> bytes:
    """calibration.json as the device stores it, for these cameras (the depth camera's are DEPTH_K, DEPTH_D)."""
    def camera(purpose: str, location: str, params: list[float], size: tuple[int, int], rt: Array) -> dict[str, Any]:
        return {"Intrinsics": {"ModelParameterCount": 14, "ModelParameters": [float(p) for p in params],
                               "ModelType": "CALIBRATION_LensDistortionModelBrownConrady"},
                "Location": location, "Purpose": purpose, "MetricRadius": 1.74 if purpose.endswith("Depth") else 0.0,
                "Rt": {"Rotation": [float(x) for x in rt[:3, :3].ravel()], "Translation": [float(x) for x in rt[:3, 3]]},
                "SensorHeight": size[1], "SensorWidth": size[0], "Shutter": "CALIBRATION_ShutterTypeUndefined"}

    cams = [camera("CALIBRATION_CameraPurposeDepth", "CALIBRATION_CameraLocationD0",
                   _unitize(DEPTH_K, DEPTH_D, DEPTH_MODES[DEPTH_MODE]), (1024, 1024), np.eye(4)),
            camera("CALIBRATION_CameraPurposePhotoVideo", "CALIBRATION_CameraLocationPV0",
                   _unitize(colour_k, colour_d, COLOUR_RESOLUTIONS[COLOUR_MODE]), (4096, 3072), colour_T_depth)]
    def inertial(kind: str, rt: tuple[Array, Array]) -> dict[str, Any]:
        return {"SensorType": f"CALIBRATION_InertialSensorType_{kind}",
                "Rt": {"Rotation": [float(x) for x in rt[0].ravel()], "Translation": [float(x) for x in rt[1]]}}

    imu = [inertial("Gyro", (ACCEL_R, np.zeros(3))), inertial("Accelerometer", (ACCEL_R, ACCEL_T))]
    return json.dumps({"CalibrationInformation": {"Cameras": cams, "InertialSensors": imu}}, indent=1).encode()


def imu_block(t0: float, t1: float, up_depth: Array, rng: np.random.Generator) -> bytes:
    """The IMU samples from t0 to t1 (s) as the recorder's IMU track holds them: each the accelerometer's device
    timestamp (ns), its 3 floats (m/s^2: the reaction to gravity, pointing up), the gyroscope's timestamp and its 3."""
    import struct

    out = []
    for k in range(int(np.ceil(t0 * IMU_HZ - 1e-9)), int(np.ceil(t1 * IMU_HZ - 1e-9))):
        at = START_OFFSET_NS + int(round(k / IMU_HZ * 1e9))
        accel = ACCEL_R @ up_depth * GRAVITY + rng.normal(0.0, 0.02, 3)  # the device's accelerometer noise is about 0.02 m/s^2
        gyro = rng.normal(0.0, 0.002, 3)
        out.append(struct.pack("<Q3fQ3f", at, *accel, at, *gyro))
    return b"".join(out)


def cameras(scenario: str, photos: bool) -> tuple[Camera, Camera, Array]:
    """The colour camera (720P), the depth camera (NFOV unbinned) and colour_T_depth (x_colour = T x_depth)."""
    w, h = COLOUR_RESOLUTIONS[COLOUR_MODE][2]
    r = rig(w, h, view_of(scenario, photos))
    world_T_colour = r["world_T_base"] @ r["base_T_rgb"]
    world_T_depth = r["world_T_base"] @ r["base_T_depth"]
    dw, dh = DEPTH_MODES[DEPTH_MODE][2]
    colour = Camera(w, h, r["k"], r["d"], world_T_colour)
    depth = Camera(dw, dh, DEPTH_K, DEPTH_D, world_T_depth)
    return colour, depth, invert(world_T_colour) @ world_T_depth


def render(d: demo_mod.Demo, cam: Camera, t: float) -> Buffers:
    """The scene at ``t`` through ``cam``: ray distance, normal, albedo and object id of every pixel."""
    buf = empty_buffers(cam)
    for prim in static_scene(d) + dynamic_prims(d, t):
        draw(cam, buf, prim)
    return buf


def write_k4a_mkv(scenario: str, condition: str, seed: int, out: Path, opts: SynthOptions) -> dict[str, Any]:
    """Write the demonstration to ``out`` (.mkv, atomically) and its truth beside it; returns the truth."""
    import av

    d = demo_mod.build(scenario, condition, seed, opts.photos, opts.duration, opts.skeleton_hz, opts.steps)
    colour_cam, depth_cam, colour_T_depth = cameras(scenario, opts.photos)
    rng = np.random.default_rng([seed, 31])
    imu_rng = np.random.default_rng([seed, 37])  # its own: the images do not change with the IMU's samples
    tmp = out.with_name(f".{out.name}.part")
    try:
        with av.open(str(tmp), "w", format="matroska") as c:
            c.metadata.update({"title": "Azure Kinect", "K4A_START_OFFSET_NS": str(START_OFFSET_NS),
                               "K4A_DEPTH_DELAY_NS": "0", "K4A_WIRED_SYNC_MODE": "STANDALONE"})
            colour = c.add_stream("mjpeg", rate=int(round(opts.rate_hz)))
            colour.width, colour.height, colour.pix_fmt = colour_cam.width, colour_cam.height, "yuvj420p"
            colour.metadata.update({"title": "COLOR", "K4A_COLOR_MODE": f"MJPG_{COLOUR_MODE}"})
            depth = c.add_stream("ffv1", rate=int(round(opts.rate_hz)))
            depth.width, depth.height, depth.pix_fmt = depth_cam.width, depth_cam.height, "gray16le"
            depth.metadata.update({"title": "DEPTH", "K4A_DEPTH_MODE": DEPTH_MODE})
            imu = c.add_stream("ass")
            imu.codec_context.extradata = _ASS_HEADER
            imu.metadata.update({"title": "IMU", "K4A_IMU_MODE": "ON"})
            up_depth = depth_cam.pose[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # the world's up, in the depth camera
            c.add_attachment("calibration.json", "application/octet-stream",
                             calibration_json(colour_cam.k, colour_cam.d, colour_T_depth))
            n = int(d.duration * opts.rate_hz)
            for i in range(n + 1):
                t = i / opts.rate_hz
                buf = render(d, colour_cam, t)
                bgr, _ = shade(colour_cam, buf, rng)
                if opts.photos:
                    paste_photos(bgr, colour_cam, buf, d, t)
                frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(bgr[..., ::-1]), format="rgb24")
                frame.pts = i
                for p in colour.encode(frame):
                    c.mux(p)
                _, mm = shade(depth_cam, render(d, depth_cam, t), rng)
                dframe = av.VideoFrame.from_ndarray(mm, format="gray16le")
                dframe.pts = i
                for p in depth.encode(dframe):
                    c.mux(p)
                block = imu_block(t, t + 1 / opts.rate_hz, up_depth, imu_rng)
                if block:
                    packet = av.Packet(block)
                    packet.stream, packet.time_base = imu, Fraction(1, 1000)
                    packet.pts = packet.dts = int(round(t * 1000))
                    packet.duration = int(round(1000 / opts.rate_hz))
                    c.mux(packet)
            for stream in (colour, depth):
                for p in stream.encode():
                    c.mux(p)
        data = truth(d, out.stem, seed, opts)
        data["k4a"] = {"colour_T_depth": colour_T_depth.round(9).tolist(),
                       "world_T_colour": colour_cam.pose.round(9).tolist(),
                       "stamp_ns": "device time: the frame's index / rate + K4A_START_OFFSET_NS", "base_ns": BASE_NS}
        truth_path = out.with_name(f"{out.stem}.truth.json")
        truth_path.with_name(truth_path.name + ".part").write_text(json.dumps(data, indent=1) + "\n")
        tmp.replace(out)
        truth_path.with_name(truth_path.name + ".part").replace(truth_path)
    finally:
        tmp.unlink(missing_ok=True)
    return data
