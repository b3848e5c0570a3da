"""foa run end to end on the samples: against the truth, the golden artifacts, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import Writer

from tests.conftest import SAMPLES
from tests.golden import FILES, GOLDEN, run_sample
from tests.golden import SAMPLES as GOLDEN_SAMPLES
from tests.test_cli import run


@pytest.fixture(scope="module")
def sample_runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """foa run on every sample, once for the module."""
    out = tmp_path_factory.mktemp("runs")
    for name in GOLDEN_SAMPLES:
        assert run_sample(name, out) == 0, name
    return out


@pytest.mark.parametrize("name", list(GOLDEN_SAMPLES))
def test_samples_match_their_truth(sample_runs: Path, name: str) -> None:
    truth = json.loads((SAMPLES / f"{name}.truth.json").read_text())
    det = json.loads((sample_runs / name / "detect.json").read_text())
    assert det["grasp"]["hand"] == truth["hand"]
    assert abs(det["grasp"]["t"] - truth["grasp"]["t"]) <= 0.2
    assert abs(det["release"]["t"] - truth["release"]["t"]) <= 0.2
    sel = json.loads((sample_runs / name / "select.json").read_text())
    if "grasp_position" in truth["target"]:
        assert sel["target_class"] == truth["target"]["class_id"]
        assert abs(det["grasp"]["position"][0] - truth["target"]["grasp_position"][0]) < 0.15
    model = yaml.safe_load((sample_runs / name / "task_model.yaml").read_text())
    assert model["schema"] == "foa.task_model/v1" and model["tasks"][0]["type"] == truth["task"]
    assert model["tasks"][0]["hand"] == truth["hand"]
    # Every step of a sample of several (a truth written before steps were has one).
    assert len(model["tasks"]) == len(truth.get("steps") or [truth])
    for found, want in zip(det["steps"], truth.get("steps") or []):
        assert abs(found["grasp"]["t"] - want["grasp"]["t"]) <= 0.2 and abs(found["release"]["t"] - want["release"]["t"]) <= 0.2


@pytest.mark.parametrize("name", list(GOLDEN_SAMPLES))
def test_samples_match_their_golden_artifacts(sample_runs: Path, name: str) -> None:
    for f in FILES:
        got, want = (sample_runs / name / f).read_text(), (GOLDEN / name / f).read_text()
        assert got == want, f"{name}/{f} differs from tests/golden; if the change is meant, run `make golden`"


def test_the_open_task_model_has_the_door_circle(sample_runs: Path) -> None:
    truth = json.loads((SAMPLES / "open-temporal.truth.json").read_text())
    task = yaml.safe_load((sample_runs / "open-temporal" / "task_model.yaml").read_text())["tasks"][0]
    circle = task["circle"]
    assert task["type"] == "rotate-linkage"
    # The hand tip's path, not the handle's: the tracker's offset and noise on a 72-degree arc. On our synthesizer's
    # seed 0 and 1 open sets the fitted radius is 1.4-1.5 cm off (median), 3.6-3.9 cm at p90; this sample is 6.7 cm off.
    assert circle["radius"] == pytest.approx(truth["radius"], abs=0.08)
    assert abs(circle["axis"][2]) > 0.9
    hinge = truth["hinge"]["point"]
    assert ((circle["centre"][0] - hinge[0]) ** 2 + (circle["centre"][1] - hinge[1]) ** 2) ** 0.5 < 0.08


def test_runs_are_deterministic_and_cached(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
                                           sample_runs: Path) -> None:
    rec = str(SAMPLES / "pick-place-spatial.mcap")
    code, out, err = run(capsys, monkeypatch, "run", rec, "-o", str(tmp_path))
    assert code == 0, err
    for f in (*FILES, "select.npz", "detections.npz"):
        assert (tmp_path / "pick-place-spatial" / f).read_bytes() == (sample_runs / "pick-place-spatial" / f).read_bytes(), f
    code, out, _ = run(capsys, monkeypatch, "run", rec, "-o", str(tmp_path))
    assert code == 0 and "(cached)" in out
    code, out, _ = run(capsys, monkeypatch, "run", rec, "-o", str(tmp_path), "--text", "Grab the red apple and put it down.")
    assert code == 0 and "(cached)" not in out


def _fails(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, out: Path, rec: Path, *args: str) -> tuple[int, str]:
    code, _, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(out), *args)
    assert err.count("\n") == 1 and str(rec) in err and "Traceback" not in err
    assert not (out / rec.stem / "task_model.yaml").exists()
    return code, err


def test_no_task_verb(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, err = _fails(capsys, monkeypatch, tmp_path, SAMPLES / "pick-place-spatial.mcap", "--text", "Hello, how are you?")
    assert code == 5 and "no task verb" in err


def test_a_target_no_frame_shows(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    rec = SAMPLES / "pick-place-spatial.mcap"
    code, err = _fails(capsys, monkeypatch, tmp_path, rec, "--text", "Pick up the banana.")
    assert code == 5 and "banana" in err
    code, err = _fails(capsys, monkeypatch, tmp_path, rec, "--text", "Pick up the blue apple.")
    assert code == 5 and "no blue apple" in err and "red" in err
    code, err = _fails(capsys, monkeypatch, tmp_path, rec, "--text", "Pick up the giraffe statue.")
    assert code == 5 and "no class" in err


def test_a_hand_that_never_comes_near(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    truth = json.loads((SAMPLES / "pick-place-spatial.truth.json").read_text())
    target = truth["target"]
    other = next(o for o in truth["objects"] if (o["class_id"], o["color"]) != (target["class_id"], target["color"])
                 and o["color"] in ("red", "yellow", "green", "cyan", "blue", "magenta", "black", "white"))
    code, err = _fails(capsys, monkeypatch, tmp_path, SAMPLES / "pick-place-spatial.mcap", "--text",
                       f"Pick up the {other['color']} {other['class_id']}.")
    assert code == 6


def _without(src: Path, dst: Path, topic: str) -> Path:
    with src.open("rb") as f, dst.open("wb") as g:
        reader, writer = make_reader(f), Writer(g)
        writer.start(profile="ros2", library="test")
        summary = reader.get_summary()
        assert summary is not None
        ids = {}
        for sid, schema in summary.schemas.items():
            ids[sid] = writer.register_schema(schema.name, schema.encoding, schema.data)
        chans = {cid: writer.register_channel(c.topic, c.message_encoding, ids[c.schema_id])
                 for cid, c in summary.channels.items() if c.topic != topic}
        for _, channel, message in reader.iter_messages():
            if channel.id in chans:
                writer.add_message(chans[channel.id], message.log_time, message.data, message.publish_time)
        writer.finish()
    return dst


def test_no_skeleton(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    rec = _without(SAMPLES / "pick-place-spatial.mcap", tmp_path / "noskel.mcap", "/body_tracking_data")
    code, err = _fails(capsys, monkeypatch, tmp_path / "out", rec)
    assert code == 3 and "skeleton" in err


def test_an_output_folder_that_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "out"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, monkeypatch, "run", str(SAMPLES / "pick-place-spatial.mcap"), "-o", str(blocker))
    assert code == 7 and "a file stands there" in err and err.count("\n") == 1


