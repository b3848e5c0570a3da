"""Writing ROS 2 recordings: mcap-ros2-support's writer, real message definitions."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from typing import Any, Optional

import numpy as np
from mcap.writer import CompressionType
from mcap_ros2.writer import Writer

from foa_cli.errors import ArtifactError
from foa_cli.geometry import matrix_to_quat
from foa_cli.recording.msgdefs import msgdef, schema_name


def header(stamp_ns: int, frame_id: str) -> dict[str, Any]:
    """A std_msgs/Header dict."""
    return {"stamp": {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000}, "frame_id": frame_id}


# camera_base (x forward, y left, z up) to an optical frame (z forward, x right, y down), as the driver's frames are
BASE_R_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def transform_stamped(parent: str, child: str, t: Any, stamp_ns: int) -> dict[str, Any]:
    """A geometry_msgs/TransformStamped dict: ``t`` (4 x 4) is parent_T_child."""
    q = matrix_to_quat(t[:3, :3])
    return {"header": header(stamp_ns, parent), "child_frame_id": child,
            "transform": {"translation": dict(zip("xyz", map(float, t[:3, 3]))), "rotation": dict(zip("xyzw", map(float, q)))}}


def camera_info(width: int, height: int, k: Any, d: Any, stamp_ns: int, frame_id: str) -> dict[str, Any]:
    """A sensor_msgs/CameraInfo dict, rational_polynomial distortion (k1, k2, p1, p2, k3, k4, k5, k6), unrectified."""
    return {"header": header(stamp_ns, frame_id), "height": height, "width": width,
            "distortion_model": "rational_polynomial", "d": [float(x) for x in d], "k": [float(x) for x in np.ravel(k)],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [float(k[0, 0]), 0.0, float(k[0, 2]), 0.0, 0.0, float(k[1, 1]), float(k[1, 2]), 0.0, 0.0, 0.0, 1.0, 0.0],
            "binning_x": 0, "binning_y": 0, "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


def uncalibrated_camera_info(width: int, height: int, stamp_ns: int) -> dict[str, Any]:
    """CameraInfo of an uncalibrated camera (K all zero, as ROS's camera_info_manager publishes one): its size only,
    in the frame of a recording without depth (a plain video), image_plane."""
    zeros9 = [0.0] * 9
    return {"header": header(stamp_ns, "image_plane"), "height": height, "width": width, "distortion_model": "",
            "d": [], "k": zeros9, "r": zeros9, "p": [0.0] * 12, "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


def image(stamp_ns: int, frame_id: str, img: Any, encoding: str) -> dict[str, Any]:
    """A sensor_msgs/Image dict of ``img`` (H x W or H x W x C), its rows as they lie in memory."""
    img = np.ascontiguousarray(img)
    h, w = img.shape[:2]
    return {"header": header(stamp_ns, frame_id), "height": h, "width": w, "encoding": encoding, "is_bigendian": 0,
            "step": int(img.strides[0]), "data": img.tobytes()}


def joint_marker(stamp_ns: int, ident: int, p: Any, frame_id: str) -> dict[str, Any]:
    """One body-tracking joint as the Azure Kinect ROS driver publishes it: a sphere marker, id body * 100 + joint."""
    return {"header": header(stamp_ns, frame_id), "ns": "", "id": ident, "type": 2, "action": 0,
            "pose": {"position": dict(zip("xyz", map(float, p))), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "scale": {"x": 0.05, "y": 0.05, "z": 0.05}, "color": {"r": 0.0, "g": 1.0, "b": 0.0, "a": 1.0},
            "lifetime": {"sec": 0, "nanosec": 250_000_000}, "frame_locked": False, "points": [], "colors": [],
            "texture_resource": "", "texture": {"header": header(0, ""), "format": "", "data": b""},
            "uv_coordinates": [], "text": "", "mesh_resource": "", "mesh_file": {"filename": "", "data": b""},
            "mesh_use_embedded_materials": False}


class RecordingWriter:
    """Writes CDR messages in zstd chunks, profile ros2, as ``ros2 bag record`` does."""

    def __init__(self, path: Path, chunk_size: int = 1024 * 1024) -> None:
        self._file = open(path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._schemas: dict[str, Any] = {}
        self._sequence: dict[str, int] = {}

    def write(self, topic: str, msg_type: str, message: dict[str, Any], log_time_ns: int) -> None:
        """Write ``message`` of ``msg_type`` (``pkg/Name``) on ``topic``."""
        schema = self._schemas.get(msg_type)
        if schema is None:
            schema = self._schemas[msg_type] = self._writer.register_msgdef(schema_name(msg_type), msgdef(msg_type))
        seq = self._sequence.get(topic, 0)
        self._sequence[topic] = seq + 1
        self._writer.write_message(topic, schema, message, log_time=log_time_ns, publish_time=log_time_ns, sequence=seq)

    def close(self) -> None:
        self._writer.finish()  # type: ignore[no-untyped-call]  # mcap-ros2-support declares no types
        self._file.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, exc_type: Optional[type], exc: Optional[BaseException], tb: Optional[TracebackType]) -> None:
        if exc_type is None:
            self.close()
        else:
            self._file.close()


class CountingWriter:
    """A RecordingWriter's ``put``, counting the messages written per topic (``counts``)."""

    def __init__(self, writer: RecordingWriter) -> None:
        self._writer = writer
        self.counts: dict[str, int] = {}

    def put(self, topic: str, msg_type: str, msg: dict[str, Any], stamp: int) -> None:
        self._writer.write(topic, msg_type, msg, stamp)
        self.counts[topic] = self.counts.get(topic, 0) + 1


@contextlib.contextmanager
def atomic_recording(dst: Path) -> Iterator[CountingWriter]:
    """Write the MCAP ``dst`` whole or not at all (foa import): beside it as ``.NAME.part``, renamed when the block
    ends, removed when it raises. A folder that cannot be written gets ArtifactError."""
    tmp = dst.with_name(f".{dst.name}.part")
    try:
        dst.parent.mkdir(parents=True, exist_ok=True)
        writer = RecordingWriter(tmp)
    except OSError as err:
        raise ArtifactError(f"{dst}: cannot write there ({err.strerror}); choose another -o") from None
    try:
        with writer:
            yield CountingWriter(writer)
        os.replace(tmp, dst)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
