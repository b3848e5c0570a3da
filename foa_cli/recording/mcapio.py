"""Raw MCAP access: the only module of foa that imports ``mcap``.

Files are read streaming, never whole. A file with a complete summary and
chunk indexes is read chunk by chunk from its index, in the order of mcap's
SeekingReader, skipping the chunks that hold none of the wanted topics and
decompressing the next ones in threads; any other file (no summary, no
index, a summary the seeking reader cannot use) through mcap's streaming
reader, which takes every valid MCAP file.
"""

from __future__ import annotations

import heapq
import io
import os
import struct
import zlib
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, BinaryIO, Optional

from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    Header,
    Message,
    MessageIndex,
    Metadata,
    Schema,
    Statistics,
)
from mcap.stream_reader import StreamReader, breakup_chunk

from foa_cli.errors import RecordingError, TruncatedRecordingError
from foa_cli.recording.records import ChannelStats, FileScan, RawMessage

MAGIC = b"\x89MCAP0\r\n"
_SUPPORTED_COMPRESSION = {"", "zstd", "lz4"}


def _wrap(path: Path, err: Exception) -> RecordingError:
    if isinstance(err, (EndOfFile, struct.error)):
        return TruncatedRecordingError(
            f"{path}: the file ends in the middle of a record; "
            "re-record or copy it again, or pass --salvage to use the readable part"
        )
    text = str(err) or type(err).__name__
    if "crc" in text.lower():
        return RecordingError(f"{path}: corrupt MCAP data ({text}); the file is damaged, copy it again")
    return RecordingError(f"{path}: cannot read MCAP data ({text})")


def check_magic(path: Path) -> bool:
    """True when the file ends with MCAP's magic; raises when it is no MCAP at all."""
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            head = f.read(len(MAGIC))
            if size >= 2 * len(MAGIC):
                f.seek(-len(MAGIC), os.SEEK_END)
            tail = f.read(len(MAGIC))
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise RecordingError(f"{path}: is a folder without metadata.yaml; give an .mcap file or a rosbag2 folder") from None
    except OSError as err:
        raise RecordingError(f"{path}: cannot open ({err.strerror})") from err
    if size == 0:
        raise RecordingError(f"{path}: the file is empty; it holds no recording")
    if head != MAGIC:
        raise RecordingError(f"{path}: not an MCAP file (no MCAP magic at its start); give a .mcap recording")
    return tail == MAGIC and size >= 2 * len(MAGIC)


def _seeking_summary(f: BinaryIO) -> Any:
    """The summary when the seeking reader can use it, else None."""
    try:
        summary = SeekingReader(f).get_summary()
    except (McapError, EndOfFile, struct.error, KeyError, ValueError, zlib.error):
        return None
    if summary is None or summary.statistics is None or not summary.chunk_indexes:
        return None
    for chunk_index in summary.chunk_indexes:
        if chunk_index.compression not in _SUPPORTED_COMPRESSION:
            return None
    for channel in summary.channels.values():
        if channel.schema_id != 0 and channel.schema_id not in summary.schemas:
            return None
    if set(summary.statistics.channel_message_counts) - set(summary.channels):
        return None
    return summary


def _schema_name(schemas: dict[int, Schema], channel: Channel) -> tuple[str, str]:
    schema = schemas.get(channel.schema_id)
    return (schema.name, schema.encoding) if schema else ("", "")


def scan(path: Path, salvage: bool = False) -> FileScan:
    """Channels, counts and time span of one file.

    Uses the file's Statistics record when it has a usable summary, else one
    streaming pass that counts every Message record.
    """
    complete = check_magic(path)
    if complete:
        with path.open("rb") as f:
            summary = _seeking_summary(f)
            if summary is not None:
                header = SeekingReader(f).get_header()
                return _scan_from_summary(path, header, summary)
    return _scan_streaming(path, complete, salvage)


def _scan_from_summary(path: Path, header: Header, summary: Any) -> FileScan:
    stats: Statistics = summary.statistics
    channels = {}
    for cid, channel in summary.channels.items():
        name, enc = _schema_name(summary.schemas, channel)
        channels[cid] = ChannelStats(
            cid, channel.topic, channel.message_encoding, name, enc,
            count=stats.channel_message_counts.get(cid, 0),
        )
    _channel_spans(path, summary, channels)
    return FileScan(
        path=path, profile=header.profile, library=header.library, channels=channels,
        message_count=stats.message_count,
        start_ns=stats.message_start_time if stats.message_count else None,
        end_ns=stats.message_end_time if stats.message_count else None,
        attachments=stats.attachment_count, metadata=stats.metadata_count,
        compressions={ci.compression for ci in summary.chunk_indexes}, from_summary=True,
    )


def _channel_spans(path: Path, summary: Any, channels: dict[int, ChannelStats]) -> None:
    """Exact first and last log time per channel from the Message Index records.

    Only the first and last chunk holding each channel are looked at; nothing
    is decompressed.
    """
    firsts: dict[int, Any] = {}
    lasts: dict[int, Any] = {}
    for ci in sorted(summary.chunk_indexes, key=lambda c: c.message_start_time):
        for cid in ci.message_index_offsets:
            firsts.setdefault(cid, ci)
            lasts[cid] = ci
    with path.open("rb") as f:
        for cid, ch in channels.items():
            for ci, pick in ((firsts.get(cid), min), (lasts.get(cid), max)):
                if ci is None:
                    continue
                f.seek(ci.message_index_offsets[cid])
                stream = ReadDataStream(f)
                if stream.read1() != Opcode.MESSAGE_INDEX:
                    continue
                stream.read8()
                times = [t for t, _ in MessageIndex.read(stream).records]
                if not times:
                    continue
                value = pick(times)
                if pick is min:
                    ch.first_log_ns = value if ch.first_log_ns is None else min(ch.first_log_ns, value)
                else:
                    ch.last_log_ns = value if ch.last_log_ns is None else max(ch.last_log_ns, value)


def _scan_streaming(path: Path, complete: bool, salvage: bool) -> FileScan:
    scan_ = FileScan(path, "", "", {}, 0, None, None, 0, 0)
    schemas: dict[int, Schema] = {}
    offset = 0
    with path.open("rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                offset = f.tell()
                for rec in _expand(record, scan_):
                    _count(rec, scan_, schemas)
        except (EndOfFile, struct.error) as err:
            if not salvage:
                raise _truncated(path, offset, scan_) from err
            scan_.truncated_at = offset
        except Exception as err:  # the mcap library raises many kinds on corrupt data
            raise _wrap(path, err) from err
    if not complete and scan_.truncated_at is None:
        if not salvage:
            raise _truncated(path, offset, scan_)
        scan_.truncated_at = offset
    return scan_


def _expand(record: Any, scan_: FileScan) -> Iterable[Any]:
    if isinstance(record, Chunk):
        scan_.compressions.add(record.compression)
        return _chunk_records(record)
    return (record,)


def _chunk_records(chunk: Chunk) -> list[Any]:
    if chunk.compression not in _SUPPORTED_COMPRESSION:
        raise RecordingError(f"a chunk uses unknown compression {chunk.compression!r}")
    return breakup_chunk(chunk, validate_crc=True)


def _count(record: Any, scan_: FileScan, schemas: dict[int, Schema]) -> None:
    if isinstance(record, Message):
        ch = scan_.channels.get(record.channel_id)
        if ch is None:
            ch = scan_.channels[record.channel_id] = ChannelStats(record.channel_id, "?", "", "", "")
        ch.count += 1
        t = record.log_time
        ch.first_log_ns = t if ch.first_log_ns is None else min(ch.first_log_ns, t)
        ch.last_log_ns = t if ch.last_log_ns is None else max(ch.last_log_ns, t)
        scan_.message_count += 1
        scan_.start_ns = t if scan_.start_ns is None else min(scan_.start_ns, t)
        scan_.end_ns = t if scan_.end_ns is None else max(scan_.end_ns, t)
    elif isinstance(record, Schema):
        schemas[record.id] = record
    elif isinstance(record, Channel):
        name, enc = _schema_name(schemas, record)
        old = scan_.channels.get(record.id)
        ch = ChannelStats(record.id, record.topic, record.message_encoding, name, enc)
        if old is not None:
            ch.count, ch.first_log_ns, ch.last_log_ns = old.count, old.first_log_ns, old.last_log_ns
        scan_.channels[record.id] = ch
    elif isinstance(record, Header):
        scan_.profile, scan_.library = record.profile, record.library
    elif isinstance(record, Attachment):
        scan_.attachments += 1
    elif isinstance(record, Metadata):
        scan_.metadata += 1


def _truncated(path: Path, offset: int, scan_: FileScan) -> TruncatedRecordingError:
    size = path.stat().st_size
    end = ""
    if scan_.end_ns is not None and scan_.start_ns is not None:
        end = f", {(scan_.end_ns - scan_.start_ns) / 1e9:.2f} s after its first message"
    return TruncatedRecordingError(
        f"{path}: truncated: readable up to byte {offset} of {size}{end}; "
        "pass --salvage to process the readable part"
    )


def iter_messages(path: Path, topics: Optional[set[str]], salvage: bool = False) -> Iterator[RawMessage]:
    """Message records of ``topics`` (all when None), in log-time order when indexed.

    A truncated file raises TruncatedRecordingError unless ``salvage``, which
    yields what can be read and stops there.
    """
    complete = check_magic(path)
    if not complete and not salvage:
        raise TruncatedRecordingError(
            f"{path}: truncated: the file does not end with MCAP's footer; "
            "pass --salvage to process the readable part"
        )
    with path.open("rb") as f:
        summary = _seeking_summary(f) if complete else None
        try:
            if summary is not None:
                yield from _iter_seeking(f, summary, topics)
            else:
                f.seek(0)
                yield from _iter_streaming(f, topics)
        except (EndOfFile, struct.error) as err:
            if not salvage:
                raise _wrap(path, err) from err
        except RecordingError:
            raise
        except Exception as err:
            raise _wrap(path, err) from err


_LOOKAHEAD = 4  # chunks decompressed ahead of the one being read
_WORKERS = 2  # threads decompressing chunks (zstd, lz4 and crc32 release the GIL)


def _wanted_chunks(summary: Any, topics: Optional[set[str]]) -> list[Any]:
    """Chunk indexes that may hold ``topics``, in the order the library's seeking reader visits them."""
    out = []
    for ci in summary.chunk_indexes:
        if topics is None or not ci.message_index_offsets or any(
                cid in summary.channels and summary.channels[cid].topic in topics for cid in ci.message_index_offsets):
            out.append(ci)
    return sorted(out, key=lambda ci: (ci.message_start_time, ci.chunk_start_offset))


def _load_chunk(fd: int, ci: Any) -> list[Any]:
    """One chunk's records: read at its offset, decompressed, its CRC checked."""
    body = os.pread(fd, ci.chunk_length - 9, ci.chunk_start_offset + 9)  # past the opcode and length
    if len(body) != ci.chunk_length - 9:
        raise EndOfFile()
    return breakup_chunk(Chunk.read(ReadDataStream(io.BytesIO(body))), validate_crc=True)


def _iter_seeking(f: BinaryIO, summary: Any, topics: Optional[set[str]]) -> Iterator[RawMessage]:
    """Messages in log-time order (ties by chunk offset, then position), as mcap's SeekingReader gives them.

    The chunks are decompressed and checked ahead, in threads, while the
    caller works on the messages of the current one. A chunk of another
    compression than it says fails its CRC, not silently.
    """
    if not summary.chunk_indexes:
        f.seek(0)
        yield from _iter_streaming(f, topics)
        return
    chunks = _wanted_chunks(summary, topics)
    heap: list[tuple[int, int, int, Message]] = []
    pending: deque[Any] = deque()
    with ThreadPoolExecutor(_WORKERS, thread_name_prefix="foa-chunk") as pool:
        try:
            for ci in chunks[:_LOOKAHEAD]:
                pending.append(pool.submit(_load_chunk, f.fileno(), ci))
            k = 0
            while k < len(chunks) or heap:
                if k < len(chunks) and (not heap or (chunks[k].message_start_time, chunks[k].chunk_start_offset) <= heap[0][:2]):
                    records = pending.popleft().result()
                    if k + _LOOKAHEAD < len(chunks):
                        pending.append(pool.submit(_load_chunk, f.fileno(), chunks[k + _LOOKAHEAD]))
                    offset = chunks[k].chunk_start_offset
                    for index, record in enumerate(records):
                        if isinstance(record, Message):
                            channel = summary.channels.get(record.channel_id)
                            if channel is not None and (topics is None or channel.topic in topics):
                                heapq.heappush(heap, (record.log_time, offset, index, record))
                    k += 1
                    continue
                _, _, _, record = heapq.heappop(heap)
                channel = summary.channels[record.channel_id]
                schema = summary.schemas.get(channel.schema_id) if channel.schema_id else None
                yield RawMessage(channel.topic, schema.name if schema else "", channel.message_encoding,
                                 record.log_time, record.data, channel.id, schema)
        finally:
            for fut in pending:
                fut.cancel()


def _iter_streaming(f: BinaryIO, topics: Optional[set[str]]) -> Iterator[RawMessage]:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    for record in StreamReader(f, validate_crcs=True).records:
        if isinstance(record, Message):
            channel = channels.get(record.channel_id)
            if channel is None or (topics is not None and channel.topic not in topics):
                continue
            schema = schemas.get(channel.schema_id)
            yield RawMessage(
                channel.topic, schema.name if schema else "", channel.message_encoding,
                record.log_time, record.data, channel.id, schema,
            )
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record


