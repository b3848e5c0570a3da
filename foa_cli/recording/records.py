"""What foa reads from an MCAP file: per-file scans (channels, counts, spans) and raw messages."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from mcap.records import Schema


@dataclass
class ChannelStats:
    """One channel of a file, with its message count and log-time span (ns)."""

    id: int
    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    count: int = 0
    first_log_ns: Optional[int] = None
    last_log_ns: Optional[int] = None


@dataclass
class FileScan:
    """What one MCAP file holds, from its summary or a streaming pass."""

    path: Path
    profile: str
    library: str
    channels: dict[int, ChannelStats]
    message_count: int
    start_ns: Optional[int]
    end_ns: Optional[int]
    attachments: int
    metadata: int
    compressions: set[str] = field(default_factory=set)
    from_summary: bool = False
    truncated_at: Optional[int] = None


@dataclass(frozen=True)
class RawMessage:
    """One Message record with its channel's topic and schema."""

    topic: str
    schema_name: str
    message_encoding: str
    log_time_ns: int
    data: bytes
    channel_id: int
    schema: Optional[Schema]
