"""``foa import``: an Azure Kinect Matroska recording rewritten as the MCAP that foa reads (the ROS 2 driver's layout).

Topics, as the Azure Kinect ROS driver publishes them:
- /rgb/image_raw/compressed (MJPG frames as they are, no re-encoding) or
  /rgb/image_raw (BGRA32, NV12, YUY2 decoded to bgra8), and /rgb/camera_info;
- /depth/image_raw (16UC1 mm, the depth camera's own) and /depth/camera_info;
- /depth_to_rgb/image_raw (16UC1 mm, registered to the colour camera) and /depth_to_rgb/camera_info;
- /imu (sensor_msgs/Imu, in imu_link), /tf_static (camera_base, depth_camera_link, rgb_camera_link, and imu_link when
  the calibration has the accelerometer's extrinsics), /transcript with --text;
- with ``hands="mediapipe"``, /body_tracking_data: the hands MediaPipe finds in the colour images, lifted to 3D
  with the registered depth, as the driver's joints (wrist, hand, hand tip, thumb of each side; body id 1).

Stamps are the device's timestamps (ns): each block's time plus the
recording's K4A_START_OFFSET_NS.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np

from foa_cli.config import RecordingConfig, load_config
from foa_cli.errors import RecordingError
from foa_cli.geometry import invert, make_transform, matrix_to_quat
from foa_cli.recording.k4a import CameraCalibration, Capture, ImuSample, captures, open_k4a, register_depth
from foa_cli.recording.writer import (
    BASE_R_OPTICAL,
    atomic_recording,
    camera_info,
    header,
    image,
    joint_marker,
    transform_stamped,
)


def _camera_info(cam: CameraCalibration, stamp_ns: int, frame_id: str) -> dict[str, Any]:
    return camera_info(cam.width, cam.height, cam.k, cam.d, stamp_ns, frame_id)


def static_transforms(colour: CameraCalibration, stamp: int, accel: Optional[tuple[np.ndarray, np.ndarray]] = None) -> dict[str, Any]:
    """/tf_static: camera_base at the depth camera (its optical axis forward), the colour camera from the calibration,
    and imu_link (the accelerometer's frame, which /imu's samples are in) when the calibration has it."""
    base_T_depth = make_transform(np.zeros(3), matrix_to_quat(BASE_R_OPTICAL))

    def from_depth(r: np.ndarray, t: np.ndarray) -> np.ndarray:  # base_T_sensor of a sensor at x_sensor = R x_depth + t
        sensor_T_depth = np.eye(4)
        sensor_T_depth[:3, :3], sensor_T_depth[:3, 3] = r, t
        result: np.ndarray = base_T_depth @ invert(sensor_T_depth)
        return result

    frames = [transform_stamped("camera_base", "depth_camera_link", base_T_depth, stamp),
              transform_stamped("camera_base", "rgb_camera_link", from_depth(colour.depth_R, colour.depth_t), stamp)]
    if accel is not None:
        frames.append(transform_stamped("camera_base", "imu_link", from_depth(*accel), stamp))
    return {"transforms": frames}


def import_k4a(src: Path, dst: Path, text: Optional[str] = None, hands: str = "none",
               cfg: Optional[RecordingConfig] = None) -> dict[str, int]:
    """Write ``dst`` (MCAP) from the Matroska recording ``src``; the number of messages per topic.

    ``hands``: ``mediapipe`` finds the hands in the colour images (frames without a hand are counted as
    ``hands: none found``), ``none`` writes no skeleton; ``cfg`` gives the hands' settings (recording.hands_*).

    ``dst`` appears whole or not at all: the file is written beside it and renamed.
    """
    if hands not in ("none", "mediapipe"):
        raise RecordingError(f"{src}: unknown --hands {hands!r}; use mediapipe or none")
    settings = cfg or load_config().recording
    finder = _hand_finder(settings) if hands == "mediapipe" else None
    container, info = open_k4a(src)
    colour_of: dict[int, np.ndarray] = {}  # a colour image waiting for its depth (same capture)
    import av

    try:
        with container, atomic_recording(dst) as out:
            put, counts = out.put, out.counts
            first: Optional[int] = None
            for item in captures(container, info):
                if first is None:
                    first = item.stamp_ns
                    put("/tf_static", "tf2_msgs/TFMessage", static_transforms(info.colour, first, info.accel), first)
                    if text:
                        put("/transcript", "std_msgs/String", {"data": text}, first)
                if isinstance(item, ImuSample):
                    put("/imu", "sensor_msgs/Imu", _imu(item), item.stamp_ns)
                else:
                    registered = _frame(put, item, info.colour, info.depth, info.colour_format)
                    if finder is not None:
                        _hands(put, finder, item, registered, colour_of, info.colour, counts)
            if first is None:
                raise RecordingError(f"{src}: no colour, depth or IMU sample in the file; record some frames")
            colour_n = counts.get("/rgb/camera_info", 0)
            depth_n = counts.get("/depth/image_raw", 0)
            if info.depth is not None and (depth_n == 0 or abs(colour_n - depth_n) > 2):
                raise RecordingError(f"{src}: {colour_n} colour frames but {depth_n} depth frames could be read; the file "
                                     "ends early or is damaged: record it again")
    except av.error.FFmpegError as err:
        raise RecordingError(f"{src}: damaged, it cannot be read past a point ({err}); record it again") from err
    finally:
        if finder is not None:
            finder.close()
    return counts


def _frame(put: Any, item: Capture, colour: CameraCalibration, depth: Optional[CameraCalibration],
           fmt: str) -> Optional[np.ndarray]:
    """Write one capture's colour or depth messages; the registered depth (mm) of a depth capture."""
    stamp = item.stamp_ns
    if item.track == "COLOR":
        put("/rgb/camera_info", "sensor_msgs/CameraInfo", _camera_info(colour, stamp, "rgb_camera_link"), stamp)
        if fmt == "MJPG":
            put("/rgb/image_raw/compressed", "sensor_msgs/CompressedImage",
                {"header": header(stamp, "rgb_camera_link"), "format": "jpeg", "data": item.data}, stamp)
        else:
            put("/rgb/image_raw", "sensor_msgs/Image", image(stamp, "rgb_camera_link", item.data, "bgra8"), stamp)
    elif item.track == "DEPTH" and depth is not None:
        put("/depth/camera_info", "sensor_msgs/CameraInfo", _camera_info(depth, stamp, "depth_camera_link"), stamp)
        put("/depth/image_raw", "sensor_msgs/Image", image(stamp, "depth_camera_link", item.data, "16UC1"), stamp)
        registered = register_depth(item.data, depth, colour)
        put("/depth_to_rgb/camera_info", "sensor_msgs/CameraInfo", _camera_info(colour, stamp, "rgb_camera_link"), stamp)
        put("/depth_to_rgb/image_raw", "sensor_msgs/Image", image(stamp, "rgb_camera_link", registered, "16UC1"), stamp)
        return registered
    return None


def _hand_finder(cfg: RecordingConfig) -> Any:
    from foa_cli.detectors.hands import BodyFinder

    return BodyFinder(cfg)


def _hands(put: Any, finder: Any, item: Capture, registered: Optional[np.ndarray], colour_of: dict[int, np.ndarray],
           cam: CameraCalibration, counts: dict[str, int]) -> None:
    """/body_tracking_data for a capture once both its colour image and its registered depth are read."""
    if item.track == "COLOR":
        img = item.data if isinstance(item.data, np.ndarray) else cv2.imdecode(np.frombuffer(item.data, np.uint8), cv2.IMREAD_COLOR)
        if img is not None:
            colour_of[item.stamp_ns] = cv2.cvtColor(img, cv2.COLOR_BGRA2RGB if img.shape[2] == 4 else cv2.COLOR_BGR2RGB)
        return
    if registered is None:
        return
    near = [s for s in colour_of if abs(s - item.stamp_ns) <= 20_000_000]
    if not near:
        return
    stamp = min(near, key=lambda s: abs(s - item.stamp_ns))
    rgb = colour_of.pop(stamp)
    for old in [s for s in colour_of if s < stamp]:
        del colour_of[old]
    depth_m = registered.astype(np.float32) / 1000.0
    joints = finder.joints(rgb, depth_m, cam.k, cam.d)
    if finder.found_hand(joints):
        markers = [joint_marker(stamp, 100 + j, p, "rgb_camera_link") for j, p in sorted(joints.items())]
        put("/body_tracking_data", "visualization_msgs/MarkerArray", {"markers": markers}, stamp)
    else:
        counts["hands: none found"] = counts.get("hands: none found", 0) + 1


def _imu(s: ImuSample) -> dict[str, Any]:
    zero9 = [0.0] * 9
    return {"header": header(s.stamp_ns, "imu_link"), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            "orientation_covariance": [-1.0] + [0.0] * 8,  # no orientation estimate (REP 145)
            "angular_velocity": dict(zip("xyz", map(float, s.gyro))), "angular_velocity_covariance": zero9,
            "linear_acceleration": dict(zip("xyz", map(float, s.accel))), "linear_acceleration_covariance": zero9}
