"""``foa inspect``: what a recording holds, and which topic fills each role."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from foa_cli.recording.reader import Recording


@dataclass(frozen=True)
class TopicRow:
    """One topic: type, encoding, message count, rate (Hz) and role."""

    topic: str
    type: str
    encoding: str
    count: int
    rate_hz: Optional[float]
    role: Optional[str]


@dataclass(frozen=True)
class Inspection:
    """Summary of a recording for people and scripts."""

    path: str
    files: list[str]
    profile: str
    library: str
    message_count: int
    start_ns: Optional[int]
    end_ns: Optional[int]
    attachments: int
    metadata: int
    compressions: list[str]
    truncated: bool
    topics: list[TopicRow]
    roles: dict[str, dict[str, Any]]

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / 1e9

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": "foa.inspect/v1", "path": self.path, "files": self.files, "profile": self.profile,
            "library": self.library, "message_count": self.message_count, "start_ns": self.start_ns,
            "end_ns": self.end_ns, "duration_s": round(self.duration_s, 6), "attachments": self.attachments,
            "metadata": self.metadata, "compressions": self.compressions, "truncated": self.truncated,
            "topics": [row.__dict__ for row in self.topics], "roles": self.roles,
        }


def inspect(rec: Recording) -> Inspection:
    """Topics with counts and rates, and the roles resolved against the config."""
    counts: dict[str, list[Any]] = {}
    for scan in rec.scans:
        for ch in scan.channels.values():
            row = counts.setdefault(ch.topic, [ch.schema_name, ch.message_encoding, 0, None, None])
            row[2] += ch.count
            if ch.first_log_ns is not None:
                row[3] = ch.first_log_ns if row[3] is None else min(row[3], ch.first_log_ns)
                row[4] = ch.last_log_ns if row[4] is None else max(row[4], ch.last_log_ns)
    role_of = {r.topic: name for name, r in rec.roles.items() if r.topic}
    rows = []
    for topic in sorted(counts):
        schema, enc, n, first, last = counts[topic]
        span = (last - first) / 1e9 if first is not None and last is not None else 0.0
        rate = round((n - 1) / span, 3) if n > 1 and span > 0 else None
        rows.append(TopicRow(topic, schema, enc, n, rate, role_of.get(topic)))
    span = rec.span_ns
    first_scan = rec.scans[0]
    return Inspection(
        path=str(rec.path), files=[str(f) for f in rec.files], profile=first_scan.profile,
        library=first_scan.library, message_count=sum(s.message_count for s in rec.scans),
        start_ns=span[0] if span else None, end_ns=span[1] if span else None,
        attachments=sum(s.attachments for s in rec.scans), metadata=sum(s.metadata for s in rec.scans),
        compressions=sorted({c or "none" for s in rec.scans for c in s.compressions}),
        truncated=rec.truncated, topics=rows,
        roles={name: {"topic": r.topic, "how": r.how, "candidates": r.candidates} for name, r in rec.roles.items()},
    )
