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
