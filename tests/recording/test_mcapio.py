"""The raw MCAP layer on the conformance suite, the rosbag2 bags and broken files."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.records import Message
from mcap.stream_reader import StreamReader

from foa_cli.errors import RecordingError, TruncatedRecordingError
from foa_cli.recording import mcapio
from foa_cli.recording.ros2 import Ros2Decoder
from tests.conftest import CONFORMANCE, ROSBAG2, SAMPLES, needs_shared

CONFORMANCE_FILES = sorted(CONFORMANCE.rglob("*.mcap"))
ROSBAG2_FILES = sorted(ROSBAG2.rglob("*.mcap"))


def _streaming_counts(path: Path) -> dict[int, int]:
    counts: dict[int, int] = {}
    with path.open("rb") as f:
        for record in StreamReader(f).records:
            if isinstance(record, Message):
                counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
    return counts


@needs_shared
def test_fixtures_are_present() -> None:
    assert CONFORMANCE.is_dir(), f"MCAP conformance fixtures not found at {CONFORMANCE}; set FOA_SHARED"
    assert len(CONFORMANCE_FILES) == 416
    assert len(ROSBAG2_FILES) == 20


@needs_shared
@pytest.mark.parametrize("path", CONFORMANCE_FILES + ROSBAG2_FILES, ids=lambda p: p.name)
def test_scan_counts_agree_with_a_streaming_count(path: Path) -> None:
    scan = mcapio.scan(path)
    counts = {cid: ch.count for cid, ch in scan.channels.items() if ch.count}
    assert counts == _streaming_counts(path)
    assert len(list(mcapio.iter_messages(path, None))) == sum(counts.values())


def test_seeking_reader_is_used_where_the_summary_allows(tmp_path: Path) -> None:
    sample = SAMPLES / "pick-place-spatial.mcap"
    assert mcapio.scan(sample).from_summary
    skeleton = list(mcapio.iter_messages(sample, {"/body_tracking_data"}))
    assert skeleton and {m.topic for m in skeleton} == {"/body_tracking_data"}
    times = [m.log_time_ns for m in skeleton]
    assert times == sorted(times)


def test_channel_rates_come_from_message_indexes() -> None:
    scan = mcapio.scan(SAMPLES / "pick-place-spatial.mcap")
    colour = next(ch for ch in scan.channels.values() if ch.topic == "/rgb/image_raw/compressed")
    assert colour.first_log_ns is not None and colour.last_log_ns is not None
    rate = (colour.count - 1) / ((colour.last_log_ns - colour.first_log_ns) / 1e9)
    assert rate == pytest.approx(5.0, rel=0.03)


def test_not_mcap_empty_and_missing(tmp_path: Path) -> None:
    text = tmp_path / "notes.mcap"
    text.write_text("hello, this is not a recording\n")
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(RecordingError, match="not an MCAP file"):
        mcapio.scan(text)
    with pytest.raises(RecordingError, match="empty"):
        mcapio.scan(empty)
    with pytest.raises(RecordingError, match="no such file"):
        mcapio.scan(tmp_path / "missing.mcap")


def test_truncated_file_is_refused_with_where_it_ends(tmp_path: Path) -> None:
    data = (SAMPLES / "pick-place-spatial.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(TruncatedRecordingError, match=r"readable up to byte \d+ of \d+.*--salvage"):
        mcapio.scan(cut)
    with pytest.raises(TruncatedRecordingError, match="--salvage"):
        list(mcapio.iter_messages(cut, None))
    salvaged = mcapio.scan(cut, salvage=True)
    assert salvaged.truncated_at is not None and 0 < salvaged.message_count
    assert len(list(mcapio.iter_messages(cut, None, salvage=True))) == salvaged.message_count


def test_bit_flip_in_a_chunk_is_a_clear_error(tmp_path: Path) -> None:
    data = bytearray((SAMPLES / "pick-place-spatial.mcap").read_bytes())
    data[len(data) // 3] ^= 0xFF
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(RecordingError, match=str(bad)):
        list(mcapio.iter_messages(bad, None))


@needs_shared
def test_decoder_counts_what_it_cannot_decode() -> None:
    bag = ROSBAG2 / "rosbag2_cpp/test/rosbag2_cpp/bags/topics_and_services.mcap"
    decoder = Ros2Decoder()
    decoded = [decoder.decode(m) for m in mcapio.iter_messages(bag, None)]
    assert any(m is not None for m in decoded)
    assert sum(decoder.failures.values()) == sum(m is None for m in decoded)
