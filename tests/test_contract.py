"""The stage contract: a stage is skipped only when its inputs match and its outputs stand as written.

Whether a stage reran is told by its artifacts' inodes: every artifact is
written to a temporary file and renamed over the old one.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from foa_cli.config import load_config
from foa_cli.recording.reader import Recording
from tests.conftest import SAMPLES
from tests.golden import GOLDEN
from tests.test_cli import run

REC = SAMPLES / "pick-place-spatial.mcap"
NAME = REC.stem
ARTIFACTS = ("parse.json", "detections.npz", "select.npz", "select.json", "detect.json", "task_model.yaml")


def _inodes(folder: Path) -> dict[str, int]:
    return {f: (folder / f).stat().st_ino for f in ARTIFACTS if (folder / f).exists()}


@pytest.fixture
def ran(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> Path:
    code, _, err = run(capsys, monkeypatch, "run", str(REC), "-o", str(tmp_path))
    assert code == 0, err
    return tmp_path


def _rerun(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, out: Path, *args: str) -> set[str]:
    """foa run again; the artifacts it rewrote."""
    before = _inodes(out / NAME)
    code, _, err = run(capsys, monkeypatch, *args[:1], "run", str(REC), "-o", str(out), *args[1:])
    assert code == 0, err
    after = _inodes(out / NAME)
    return {f for f in ARTIFACTS if before.get(f) != after.get(f)}


def test_an_unchanged_run_rewrites_nothing(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    assert _rerun(capsys, monkeypatch, ran, "--debug") == set()


def test_a_deleted_output_reruns_its_stage(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    (ran / NAME / "select.npz").unlink()
    rewritten = _rerun(capsys, monkeypatch, ran, "--debug")
    assert {"select.npz", "select.json"} <= rewritten and "detections.npz" not in rewritten
    assert (ran / NAME / "select.npz").exists()


def test_an_edited_output_reruns_its_stage(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    path = ran / NAME / "detect.json"
    original = path.read_bytes()
    assert b'"contact_rule": "surface"' in original
    path.write_bytes(original.replace(b'"contact_rule": "surface"', b'"contact_rule": "edited"'))
    rewritten = _rerun(capsys, monkeypatch, ran, "--debug")
    assert "detect.json" in rewritten and not {"select.json", "select.npz", "detections.npz"} & rewritten
    assert path.read_bytes() == original


def test_an_upstream_artifact_rewritten_reruns_what_read_it(ran: Path, capsys: pytest.CaptureFixture[str],
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    folder = ran / NAME
    before = _inodes(folder)
    select_doc = (folder / "select.json").read_bytes()
    (folder / "select.json").write_bytes(select_doc.replace(b'"frames"', b'"frames" ', 1))  # the same content, other bytes
    code, _, err = run(capsys, monkeypatch, "detect", str(REC), "-o", str(ran))
    assert code == 0, err
    assert _inodes(folder)["detect.json"] != before["detect.json"]  # detect read another select.json: it ran again


def test_a_config_change_reruns_the_stages_it_feeds(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    rewritten = _rerun(capsys, monkeypatch, ran, "--set=detect.hold_s=0.2")
    assert rewritten == {"detect.json", "task_model.yaml"}
    rewritten = _rerun(capsys, monkeypatch, ran, "--set=select.foa.weak_gap_s=0.5")
    assert "select.json" in rewritten and "detections.npz" not in rewritten  # the FoA changed, not the measuring
    rewritten = _rerun(capsys, monkeypatch, ran, "--set=select.measure.depth_band_m=0.05")
    assert "detections.npz" in rewritten


def test_force_reruns_every_stage(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    assert _rerun(capsys, monkeypatch, ran, "--debug", "--force") == set(ARTIFACTS)


def test_an_artifact_of_another_schema_is_refused(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    path = ran / NAME / "detect.json"
    doc = json.loads(path.read_text())
    doc["schema"] = "foa.detect/v9"
    path.write_text(json.dumps(doc))
    code, _, err = run(capsys, monkeypatch, "encode", str(REC), "-o", str(ran))
    assert code == 7 and err.count("\n") == 1 and str(path) in err and "--force" in err and "Traceback" not in err


def test_arrays_without_their_metadata_are_refused(ran: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    path = ran / NAME / "select.npz"
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "meta"}
    with path.open("wb") as f:
        np.savez(f, **arrays)
    code, _, err = run(capsys, monkeypatch, "detect", str(REC), "-o", str(ran))
    assert code == 7 and str(path) in err and "no metadata" in err


def test_the_stages_one_by_one_give_what_run_gives(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    for stage in ("parse", "select", "detect", "encode"):
        code, out, err = run(capsys, monkeypatch, stage, str(REC), "-o", str(tmp_path))
        assert code == 0 and stage in out, err
    for f in ("parse.json", "select.json", "detect.json", "task_model.yaml"):
        assert (tmp_path / NAME / f).read_bytes() == (GOLDEN / NAME / f).read_bytes(), f
    code, out, err = run(capsys, monkeypatch, "plot", str(tmp_path / NAME))
    assert code == 0, err
    for png in ("fig3_positions.png", "fig4_grasp_release.png", "frames_grasp_release.png"):
        assert (tmp_path / NAME / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_batch_runs_every_recording_and_reports_failures(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(REC, data / REC.name)
    (data / "broken.mcap").write_bytes(b"not an mcap file")
    code, out, err = run(capsys, monkeypatch, "batch", str(data), "-o", str(tmp_path / "out"), "--jobs", "2")
    assert code != 0 and "1 of 2 ok" in out.replace("\n", " ")
    assert (tmp_path / "out" / NAME / "task_model.yaml").exists()
    assert (tmp_path / "out" / NAME / "detect.json").read_bytes() == (GOLDEN / NAME / "detect.json").read_bytes()


@pytest.mark.parametrize("option", ["detect.location=centroid", "detect.onset=margin", "detect.contact=stillness",
                                    "detect.contact=surface"])
def test_the_other_rules_still_find_the_manipulation(option: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """The paper's own rules (centroid location, dwell-margin onset) and the other contact rules, on a sample."""
    truth = json.loads(REC.with_suffix(".truth.json").read_text())
    code, _, err = run(capsys, monkeypatch, f"--set={option}", "run", str(REC), "-o", str(tmp_path))
    assert code == 0, err
    det = json.loads((tmp_path / NAME / "detect.json").read_text())
    assert det["grasp"]["hand"] == truth["hand"]
    assert abs(det["grasp"]["t"] - truth["grasp"]["t"]) <= 0.4 and abs(det["release"]["t"] - truth["release"]["t"]) <= 0.4
    golden = json.loads((GOLDEN / NAME / "detect.json").read_text())
    if option == "detect.location=centroid":  # the target's positions are its detections' means, not its points' voxels
        assert det["candidates"] != golden["candidates"]
    elif option != "detect.contact=surface":  # surface: the window's start, where its middle may land too
        assert (det["grasp"]["t"], det["release"]["t"]) != (golden["grasp"]["t"], golden["release"]["t"])


def test_without_a_world_frame_the_camera_frame_is_the_environment(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, "--set=recording.env_frame=no_such_frame", "run", str(REC), "-o", str(tmp_path))
    assert code == 0, err
    rec = Recording(REC, load_config().recording)
    for f in ("select.json", "detect.json"):
        assert json.loads((tmp_path / NAME / f).read_text())["frame"] == rec.camera.frame_id


def test_the_fingerprint_changes_when_the_recording_is_edited(tmp_path: Path) -> None:
    copy = tmp_path / REC.name
    shutil.copy(REC, copy)
    cfg = load_config().recording
    before = Recording(copy, cfg).fingerprint()
    data = bytearray(copy.read_bytes())
    data[len(data) // 2] ^= 0xFF  # one byte in the middle of the file: inside a chunk's compressed messages
    copy.write_bytes(bytes(data))
    assert Recording(copy, cfg).fingerprint() != before
    assert Recording(REC, cfg).fingerprint() == Recording(REC, cfg).fingerprint()


@pytest.mark.parametrize("args", [["run", "--bogus", "x"], ["frobnicate"], ["run"]], ids=["option", "command", "argument"])
def test_usage_errors_exit_2_with_the_usage_line(args: list[str], capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, *args)
    assert code == 2 and "Usage: foa" in err and "internal error" not in err and "Traceback" not in err


@pytest.mark.parametrize("name", sorted(p.name for p in GOLDEN.iterdir() if p.is_dir()))
def test_the_typed_results_read_back_their_documents(name: str) -> None:
    """What a cached stage hands on is what it wrote: each artifact read into its type gives the same document."""
    import yaml

    from foa_cli.stages.detect.stage import Detected
    from foa_cli.stages.encode.model import TaskModel
    from foa_cli.stages.parse.stage import Parsed
    from foa_cli.stages.select.stage import Selected

    folder = GOLDEN / name
    parse_doc = json.loads((folder / "parse.json").read_text())
    assert Parsed.from_doc(parse_doc).to_doc() == parse_doc
    for f, kind in (("select.json", Selected), ("detect.json", Detected)):
        doc = json.loads((folder / f).read_text())
        assert {"schema": doc["schema"], **kind.from_doc(doc).to_doc()} == doc, f
    model = yaml.safe_load((folder / "task_model.yaml").read_text())
    assert TaskModel.from_doc(model).to_doc(model["schema"]) == model


def test_a_built_wheel_carries_the_default_config(tmp_path: Path) -> None:
    """pip install of a wheel (not the source tree) finds default.yaml through importlib.resources."""
    import subprocess
    import sys
    import zipfile

    root = Path(__file__).resolve().parent.parent
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(tmp_path),
                    str(root)], check=True, capture_output=True, cwd=tmp_path)
    (wheel,) = tmp_path.glob("foa-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        packaged = zf.read("foa_cli/default.yaml")
    assert packaged == (root / "configs" / "default.yaml").read_bytes()
    assert load_config().source[0].endswith("default.yaml")


def _without_keys(doc: object) -> object:
    """A document with its inputs keys left out (they name the detections' key, which says which classes have 3D)."""
    if isinstance(doc, dict):
        return {k: _without_keys(v) for k, v in doc.items() if k != "inputs_sha256"}
    if isinstance(doc, list):
        return [_without_keys(v) for v in doc]
    return doc


@pytest.mark.parametrize("name", ["pick-place-spatial", "open-temporal", "photo-pick-place"])
def test_measuring_the_targets_classes_alone_gives_the_same_result(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """select.measure.points_for: target (the default) measures 3D only for the classes the target may be; the
    select, detect and encode artifacts are those of measuring every detection, and a full table serves any target."""
    rec = SAMPLES / f"{name}.mcap"
    docs, full_3d = {}, 0
    for mode in ("all", "target"):  # (all first: its count of detections with 3D is the bound for target's)
        out = tmp_path / mode
        code, _, err = run(capsys, monkeypatch, f"--set=select.measure.points_for={mode}", "run", str(rec), "-o", str(out))
        assert code == 0, err
        arrays = np.load(out / name / "detections.npz")
        has_3d = np.all(np.isfinite(arrays["xyz"]), axis=1)
        meta = json.loads(str(arrays["meta"]))
        docs[mode] = {f: _without_keys(json.loads((out / name / f).read_text())) for f in ("select.json", "detect.json")}
        docs[mode]["task_model.yaml"] = _without_keys(yaml.safe_load((out / name / "task_model.yaml").read_text()))
        if mode == "target":
            assert meta["points_for"] != "all" and not has_3d[~np.isin(arrays["class_id"], meta["points_for"])].any()
            assert has_3d.sum() < full_3d  # the other classes' detections were not measured in 3D
        else:
            assert meta["points_for"] == "all"
            full_3d = int(has_3d.sum())
    assert docs["target"] == docs["all"]
    # a table measured in full serves the default too: select reruns, the detections are not measured again
    code, _, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(tmp_path / "all"))
    assert code == 0, err
    assert json.loads(str(np.load(tmp_path / "all" / name / "detections.npz")["meta"]))["points_for"] == "all"
