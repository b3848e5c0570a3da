"""Hostile input, tried as a hostile user would: one clear line, or a documented degradation."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foa_cli.config import load_config
from foa_cli.errors import FoaError
from foa_cli.recording import mcapio
from foa_cli.recording.reader import Recording
from foa_cli.stages.parse.backends import SpacyBackend
from foa_cli.stages.parse.parser import LanguageParser
from tests.conftest import SAMPLES
from tests.test_cli import run

SAMPLE = SAMPLES / "pick-place-spatial.mcap"


def _run_fails(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, rec: Path, out: Path, code: int) -> str:
    got, _, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(out))
    assert got == code, err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err and str(rec) in err
    assert not list(out.rglob("task_model.yaml")) and not list(out.rglob("*.part"))
    return err


def test_truncated_recording_is_refused_by_run(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    data = SAMPLE.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    assert "--salvage" in _run_fails(capsys, monkeypatch, cut, tmp_path / "out", 3)


def _chunk_offsets(path: Path) -> list[int]:
    from mcap.reader import make_reader

    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return [ci.chunk_start_offset for ci in summary.chunk_indexes]


def test_bit_flips_in_chunks_are_crc_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    data = bytearray(SAMPLE.read_bytes())
    start = _chunk_offsets(SAMPLE)[2]
    for k in range(200, 260, 7):
        data[start + k] ^= 0x5A
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    err = _run_fails(capsys, monkeypatch, bad, tmp_path / "out", 3)
    assert "corrupt" in err or "cannot read" in err


def test_a_chunk_with_a_wrong_compression(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    data = bytearray(SAMPLE.read_bytes())
    start = _chunk_offsets(SAMPLE)[1]
    at = data.index(b"zstd", start)
    data[at:at + 4] = b"lz5x"
    bad = tmp_path / "compression.mcap"
    bad.write_bytes(bytes(data))
    _run_fails(capsys, monkeypatch, bad, tmp_path / "out", 3)


def test_cdr_that_does_not_match_its_schema_is_counted(write_mcap, cfg) -> None:  # type: ignore[no-untyped-def]
    from tests.recording.test_reader import _frames

    rec = Recording(_write_with_garbage(write_mcap, _frames(3), "/rgb/image_raw", 1), cfg.recording)
    assert len(list(rec.frames())) == 2  # the garbled frame is dropped, the others read
    assert rec.decoder.failures == {"/rgb/image_raw": 1}


def _write_with_garbage(write_mcap, msgs, topic: str, index: int) -> Path:  # type: ignore[no-untyped-def]
    """Write ``msgs``, then replace the ``index``-th message of ``topic`` with random bytes of a CDR header."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    src = write_mcap(msgs, name="src.mcap")
    dst = src.with_name("garbage.mcap")
    with src.open("rb") as f, dst.open("wb") as g:
        reader, writer = make_reader(f), Writer(g)
        writer.start(profile="ros2", library="test")
        summary = reader.get_summary()
        sids = {sid: writer.register_schema(s.name, s.encoding, s.data) for sid, s in summary.schemas.items()}
        cids = {cid: writer.register_channel(c.topic, c.message_encoding, sids[c.schema_id]) for cid, c in summary.channels.items()}
        seen = 0
        for _, channel, message in reader.iter_messages():
            data = message.data
            if channel.topic == topic:
                if seen == index:
                    data = b"\x00\x01\x00\x00" + bytes(range(7))
                seen += 1
            writer.add_message(cids[channel.id], message.log_time, data, message.publish_time)
        writer.finish()
    return dst


def test_transcripts_in_another_language_or_huge(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run(capsys, monkeypatch, "parse", "--text", "Nimm die rote Tasse und stell sie ins Regal.")
    assert code == 0 and json.loads(out)["verbs"] == []
    huge = "Okay so. " * 12000 + "Pick up the red cup."
    assert len(huge) > 100_000
    code, out, _ = run(capsys, monkeypatch, "parse", "--text", huge)
    doc = json.loads(out)
    assert code == 0 and doc["target"] == {"name": "cup", "attributes": {"color": "red"}}


# -- fuzzing --------------------------------------------------------------------------------------
_SMALL = None


def _small_recording() -> bytes:
    global _SMALL
    if _SMALL is None:
        import tempfile

        from foa_cli.synth.record import SynthOptions, synthesize

        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "fuzz.mcap"
            synthesize("pick-place", "clean", 1, path, SynthOptions(width=32, height=18, rate_hz=2.0, skeleton_hz=3.0))
            _SMALL = path.read_bytes()
    return _SMALL


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)), min_size=1, max_size=12), st.floats(0.2, 1.0))
def test_fuzz_the_reader(tmp_path_factory: pytest.TempPathFactory, flips: list[tuple[float, int]], keep: float) -> None:
    data = bytearray(_small_recording())
    for where, value in flips:
        data[int(where * (len(data) - 1))] = value
    data = data[: max(8, int(len(data) * keep))]
    path = tmp_path_factory.mktemp("fuzz") / "x.mcap"
    path.write_bytes(bytes(data))
    cfg = load_config()
    for salvage in (False, True):
        try:
            rec = Recording(path, cfg.recording, salvage=salvage)
            for _ in rec.frames():
                pass
            if rec.has("skeleton"):
                rec.skeleton()
            rec.transcript()
            list(mcapio.iter_messages(path, None, salvage=salvage))
        except FoaError as err:
            assert str(path) in str(err), err


@pytest.fixture(scope="module")
def parser() -> LanguageParser:
    return LanguageParser(SpacyBackend(), load_config().parse)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=300) | st.lists(st.sampled_from(["pick", "up", "the", "red", "cup", "it", "and", "put", "of", "set",
                                                           "two", "not", "blue", "one", ",", ".", "please", "chips", "can",
                                                           "door", "fridge", "open", "that", "is", "a"]), max_size=30).map(" ".join))
def test_fuzz_the_parser(parser: LanguageParser, text: str) -> None:
    doc = parser.parse(text).to_dict()
    # one instruction alone and in a batch parse the same, and the document is JSON (parse.json, foa parse --from-file)
    assert parser.parse_many([text, "Pick up the red cup."])[0].to_dict() == doc
    assert json.loads(json.dumps(doc)) == doc
    if doc["target"] is not None:  # the target is named from the instruction's own words
        words = set(re.findall(r"\w+", text.lower()))  # its words as a tokenizer splits them: "*S)" holds "s"
        assert all(any(w.startswith(part[:3]) for w in words) for part in doc["target"]["name"].split()), doc
