"""Writing ROS 2 recordings: mcap-ros2-support's writer, real message definitions."""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any, Optional

from mcap.writer import CompressionType
from mcap_ros2.writer import Writer

from foa_cli.recording.msgdefs import msgdef, schema_name


def header(stamp_ns: int, frame_id: str) -> dict[str, Any]:
    """A std_msgs/Header dict."""
    return {"stamp": {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000}, "frame_id": frame_id}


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
