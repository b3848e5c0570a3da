"""ROS 2 messages from their CDR bytes, through mcap-ros2-support's decoders, one per schema."""

from __future__ import annotations

import contextlib
import io
from collections.abc import Callable
from typing import Any, Optional

from mcap_ros2.decoder import DecoderFactory

from foa_cli.recording.records import RawMessage


class Ros2Decoder:
    """Decodes CDR messages per schema; a message that fails is counted, not fatal."""

    def __init__(self) -> None:
        self._decoders: dict[tuple[int, str], Optional[Callable[[bytes], Any]]] = {}
        self.failures: dict[str, int] = {}

    def decode(self, message: RawMessage) -> Any:
        """The decoded ROS 2 message, or None when it cannot be decoded."""
        key = (message.schema.id if message.schema else 0, message.schema_name)
        if key not in self._decoders:
            self._decoders[key] = self._make(message)
        decoder = self._decoders[key]
        if decoder is None:
            self._fail(message.topic)
            return None
        try:
            return decoder(message.data)
        except Exception:  # malformed CDR raises struct.error, IndexError, ValueError...
            self._fail(message.topic)
            return None

    def _make(self, message: RawMessage) -> Optional[Callable[[bytes], Any]]:
        if message.message_encoding != "cdr" or message.schema is None:
            return None
        # The vendored rosidl parser prints "Error with:" lines on schemas it
        # cannot parse (service events); keep them off the user's terminal.
        with contextlib.redirect_stderr(io.StringIO()):
            try:
                # A factory of its own: mcap-ros2-support caches decoders by schema id alone, and the files of a
                # rosbag2 folder number their schemas each from 1 (a second file's Image would get the first's TF).
                return DecoderFactory().decoder_for("cdr", message.schema)
            except Exception:
                return None

    def _fail(self, topic: str) -> None:
        self.failures[topic] = self.failures.get(topic, 0) + 1
