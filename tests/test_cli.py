"""The command line: exit codes, one-line errors, inspect on every fixture."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from foa_cli.cli import main
from foa_cli.recording import mcapio
from tests.conftest import CONFORMANCE, ROSBAG2, SAMPLES, needs_shared

WRONG_ENCODING = "wrong_rmw_test_0.mcap"


def run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, *args: str) -> tuple[int, str, str]:
    """Run ``foa ARGS`` in-process through main(), as the console script does."""
    monkeypatch.setattr(sys, "argv", ["foa", *args])
    code = 0
    try:
        main()
    except SystemExit as exc:
        code = int(exc.code or 0)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@needs_shared
@pytest.mark.parametrize("path", sorted(CONFORMANCE.rglob("*.mcap")) + sorted(ROSBAG2.rglob("*.mcap")), ids=lambda p: p.name)
def test_inspect_reads_every_fixture(path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, err = run(capsys, monkeypatch, "inspect", "--json", str(path))
    if path.name == WRONG_ENCODING:
        assert code == 3
        assert err.count("\n") == 1 and "wrong_format" in err and str(path) in err
        return
    assert code == 0, err
    info = json.loads(out)
    counts = {row["topic"]: row["count"] for row in info["topics"]}
    scan = mcapio.scan(path)
    assert sum(counts.values()) == info["message_count"] == sum(ch.count for ch in scan.channels.values())


def test_inspect_table_names_the_roles(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run(capsys, monkeypatch, "inspect", str(SAMPLES / "pick-place-spatial.mcap"))
    assert code == 0
    for text in ("/body_tracking_data", "skeleton", "/rgb/image_raw/compressed", "colour"):
        assert text in out
    import re

    rates = [float(r) for r in re.findall(r"compressed.*?│\s+\d+\s+│\s+([\d.]+)", out)]
    assert rates and abs(rates[0] - 5.0) < 0.1


@pytest.mark.parametrize(("content", "message"), [
    (b"", "the file is empty"),
    (b"just some text, not a recording", "not an MCAP file"),
    (None, "truncated"),
])
def test_bad_files_get_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
                                content: bytes | None, message: str) -> None:
    bad = tmp_path / "bad.mcap"
    if content is None:
        data = (SAMPLES / "pick-place-spatial.mcap").read_bytes()
        content = data[: len(data) * 2 // 3]
    bad.write_bytes(content)
    code, out, err = run(capsys, monkeypatch, "inspect", str(bad))
    assert code == 3
    assert err.startswith("error: ") and err.count("\n") == 1
    assert message in err and str(bad) in err
    assert "Traceback" not in err


def test_salvage_reads_the_readable_part(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    data = (SAMPLES / "pick-place-spatial.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    code, out, err = run(capsys, monkeypatch, "inspect", "--json", "--salvage", str(cut))
    assert code == 0
    info = json.loads(out)
    assert info["truncated"] and info["message_count"] > 0
    assert "truncated" in err


def test_missing_file_and_folder_without_metadata(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, "inspect", str(tmp_path / "nope.mcap"))
    assert code == 3 and "no such file" in err
    code, _, err = run(capsys, monkeypatch, "inspect", str(tmp_path))
    assert code == 3 and "metadata.yaml" in err


def test_debug_shows_the_traceback() -> None:
    proc = subprocess.run([sys.executable, "-m", "foa_cli", "--debug", "inspect", "/nonexistent.mcap"],
                          capture_output=True, text=True)
    assert proc.returncode == 3 and "Traceback" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "foa_cli", "inspect", "/nonexistent.mcap"], capture_output=True, text=True)
    assert proc.returncode == 3 and "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def test_config_errors_name_the_key(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, "--set", "recording.env_fram=map", "config")
    assert code == 2 and "recording.env_fram" in err and "did you mean recording.env_frame" in err
    code, _, err = run(capsys, monkeypatch, "--set", "recording.depth_pair_tolerance_s=soon", "config")
    assert code == 2 and "recording.depth_pair_tolerance_s" in err
    user = tmp_path / "mine.yaml"
    user.write_text("recording:\n  env_frame: map\n")
    code, out, _ = run(capsys, monkeypatch, "--config", str(user), "--set", "recording.body_id=3", "config")
    assert code == 0 and "env_frame: map" in out and "body_id: 3" in out


def test_synth_is_deterministic_and_writes_truth(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    paths = []
    for name in ("a", "b"):
        path = tmp_path / f"{name}.mcap"
        code, _, err = run(capsys, monkeypatch, "synth", "--scenario", "open", "--condition", "both", "--seed", "9",
                           "--width", "96", "--height", "54", "-o", str(path))
        assert code == 0, err
        paths.append(path)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    truth = json.loads((tmp_path / "a.truth.json").read_text())
    assert truth["schema"] == "foa.truth/v1" and truth["task"] == "rotate-linkage"
    assert truth["grasp"]["stamp_ns"] < truth["release"]["stamp_ns"] and truth["radius"] > 0.2
    assert not list(tmp_path.glob("*.part"))


def test_synth_dataset_layout(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, "synth", "--dataset", str(tmp_path / "ds"), "--count", "1", "--seed", "2",
                       "--width", "64", "--height", "36")
    assert code == 0, err
    folders = sorted(p.name for p in (tmp_path / "ds").iterdir())
    assert folders == sorted(f"{s}-{c}" for s in ("pick-place", "open") for c in ("clean", "spatial", "temporal", "both", "moved"))
    for folder in (tmp_path / "ds").iterdir():
        (mcap,) = folder.glob("*.mcap")
        assert mcap.with_name(mcap.stem + ".truth.json").exists()


def test_synth_dataset_of_one_condition_keeps_what_stands(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    args = ("synth", "--dataset", str(tmp_path / "ds"), "--count", "1", "--seed", "2", "--width", "64", "--height", "36", "--only", "clean")
    code, out, err = run(capsys, monkeypatch, *args)
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "ds").iterdir()) == ["open-clean", "pick-place-clean"]
    first = {p: p.stat().st_mtime_ns for p in (tmp_path / "ds").rglob("*.mcap")}
    code, out, err = run(capsys, monkeypatch, *args, "--keep")
    assert code == 0, err
    assert "wrote 0 recordings" in out and "kept 2" in out
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "ds").rglob("*.mcap")} == first
    # Other options are another recording: it is written again.
    code, out, err = run(capsys, monkeypatch, *args[:-2], "--only", "clean", "--width", "80", "--keep")
    assert code == 0, err
    assert "wrote 2 recordings" in out


def test_synth_into_a_file_standing_for_the_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "out"
    blocker.write_text("a file, not a folder")
    code, _, err = run(capsys, monkeypatch, "synth", "-o", str(blocker / "x.mcap"))
    assert code == 2 and "a file stands there" in err and err.count("\n") == 1
