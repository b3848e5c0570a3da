"""A recording of several steps: each step detected on its own object, assigned jointly in time order, written
as its own task; moved distractors; the evaluation per step."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from foa_cli import artifacts
from foa_cli.config import Config
from foa_cli.eval.outcome import Outcome, sequence_rows
from foa_cli.stages.detect.events import Candidate, choose, choose_sequence
from tests.test_cli import run

S = 1_000_000_000


def _event(kind: str, start_s: float, end_s: float, evidence: float) -> Candidate:
    """A grasp or release whose dwell is [start_s, end_s] with the given evidence (credibility, as it dwelt long)."""
    pb, pa = (1.0, 1.0 - evidence) if kind == "grasp" else (1.0 - evidence, 1.0)
    return Candidate((0, 0, 0), "right", int((start_s + end_s) / 2 * S), int(start_s * S), int(end_s * S), 0.05, pb, pa, kind,
                     (0.0, 0.0, 0.0), 5, hold_distance_m=0.02)


def test_the_steps_are_assigned_jointly_not_each_greedily(cfg: Config) -> None:
    """The same object manipulated twice ("pick up the book, put it on the bed, pick it up again, put it back"):
    alone, each step would take the better-evidenced second manipulation; jointly, the first step takes the first."""
    first = [_event("grasp", 1.0, 1.5, 0.6), _event("release", 3.0, 3.5, 0.6)]
    second = [_event("grasp", 6.0, 6.5, 0.9), _event("release", 8.0, 8.5, 0.9)]
    cands = first + second
    alone = choose(cands, cfg.detect)
    assert alone.grasp is second[0] and alone.release is second[1]
    one, two = choose_sequence([cands, cands], cfg.detect)
    assert (one.grasp, one.release) == (first[0], first[1])
    assert (two.grasp, two.release) == (second[0], second[1])
    # One step alone is choose's answer.
    assert choose_sequence([cands], cfg.detect)[0].grasp is second[0]


def test_a_step_with_no_manipulation_after_the_one_before_is_left_empty(cfg: Config) -> None:
    """Step 2's only manipulation comes before step 1's: the order is kept, and step 2 has neither event."""
    late = [_event("grasp", 6.0, 6.5, 0.9), _event("release", 8.0, 8.5, 0.9)]
    early = [_event("grasp", 1.0, 1.5, 0.9), _event("release", 3.0, 3.5, 0.9)]
    one, two = choose_sequence([late, early], cfg.detect)
    assert one.grasp is late[0] or two.grasp is early[0]
    assert (one.grasp is None) != (two.grasp is None)  # the most steps filled in order: one of them


def test_when_a_step_was_said_weighs_its_evidence_softly(cfg: Config) -> None:
    """Two steps of one object, each manipulation as well evidenced: the second step said at 7 s takes the one
    around it, the first the one before; said far from every manipulation, a step still gets one (never a window)."""
    import dataclasses

    first = [_event("grasp", 1.0, 1.5, 0.8), _event("release", 3.0, 3.5, 0.8)]
    second = [_event("grasp", 6.0, 6.5, 0.8), _event("release", 8.0, 8.5, 0.8)]
    third = [_event("grasp", 11.0, 11.5, 0.8), _event("release", 13.0, 13.5, 0.8)]
    cands = first + second + third
    prior = dataclasses.replace(cfg.detect, said_prior=0.5)
    one, two = choose_sequence([cands, cands], prior, [int(0.5 * S), int(7.0 * S)])
    assert (one.grasp, two.grasp) == (first[0], second[0])
    one, two = choose_sequence([cands, cands], prior, [int(0.5 * S), int(12.0 * S)])
    assert (one.grasp, two.grasp) == (first[0], third[0])
    far = choose_sequence([first, first + second], prior, [int(60 * S), int(60 * S)])
    assert far[0].grasp is first[0] and far[1].grasp is second[0]


@pytest.fixture(scope="module")
def two_steps(synth_recording: Callable[..., tuple[Path, dict[str, Any]]]) -> tuple[Path, dict[str, Any]]:
    # Our synthesizer: a pick-place, then another object's, after the demonstrator moved an object never named.
    return synth_recording("pick-place", "moved", 3, steps=2, width=320, height=180)


def test_the_synthesizers_truth_lists_the_steps_and_the_moved_distractor(two_steps: tuple[Path, dict[str, Any]]) -> None:
    _, truth = two_steps
    steps, moved = truth["steps"], truth["moved"]
    assert len(steps) == 2 and len(moved) == 1
    assert steps[0]["grasp"] == truth["grasp"] and steps[0]["class_id"] == truth["target"]["class_id"]
    assert moved[0]["release"]["t"] < steps[0]["grasp"]["t"] < steps[0]["release"]["t"] < steps[1]["grasp"]["t"]
    said = truth["instruction"].lower()
    assert steps[1]["class_id"] in said or any(n in said for n in ("mug", "cup"))
    # The distractor is never named by its colour and class together.
    assert f"{moved[0]['color']} {moved[0]['class_id']}" not in said


def test_a_two_step_recording_gives_two_filled_tasks_in_order(two_steps: tuple[Path, dict[str, Any]], tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    rec, truth = two_steps
    code, out, err = run(capsys, monkeypatch, "run", str(rec), "-o", str(tmp_path))
    assert code == 0, err
    folder = tmp_path / rec.stem
    detected = json.loads((folder / "detect.json").read_text())
    assert len(detected["steps"]) == 2
    for found, want in zip(detected["steps"], truth["steps"]):
        assert found["missing"] is None
        assert abs(found["grasp"]["t"] - want["grasp"]["t"]) <= 0.2, (found, want)
        assert abs(found["release"]["t"] - want["release"]["t"]) <= 0.2, (found, want)
    # The top level is the first step's (not the moved distractor's, which came first in time).
    assert detected["grasp"] == detected["steps"][0]["grasp"]
    model = yaml.safe_load((folder / "task_model.yaml").read_text())
    assert [t["type"] for t in model["tasks"]] == ["pick-place", "pick-place"]
    assert all("grasp" in t for t in model["tasks"])
    assert model["tasks"][0]["release"]["t"] < model["tasks"][1]["grasp"]["t"]


def test_a_step_whose_object_is_never_seen_is_named_and_the_rest_written(two_steps: tuple[Path, dict[str, Any]], tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str],
                                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    rec, truth = two_steps
    first = truth["steps"][0]
    colour = f"{first['color']} " if first["color"] != first["class_id"] else ""
    text = f"Pick up the {colour}{first['class_id']} and put it over there. Then open the fridge."
    code, out, err = run(capsys, monkeypatch, "run", str(rec), "--text", text, "-o", str(tmp_path))
    assert code == 8, (out, err)
    line = err.strip()
    assert "\n" not in line and "step 2 (fridge)" in line and "task_model.yaml" in line, line
    model = yaml.safe_load((tmp_path / rec.stem / "task_model.yaml").read_text())
    filled, empty = model["tasks"]
    assert "grasp" in filled and abs(filled["grasp"]["t"] - first["grasp"]["t"]) <= 0.2
    assert empty["type"] == "rotate-linkage" and "grasp" not in empty
    selected = json.loads((tmp_path / rec.stem / "select.json").read_text())
    assert selected["steps"][1]["missing"].startswith("the detector (recorded) has no class for 'fridge'")


def test_a_step_whose_object_is_seen_only_after_it_was_put_down_says_so(two_steps: tuple[Path, dict[str, Any]],
                                                                          tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """An object that stood out of view until it was put down (behind the demonstrator, or hidden by another): its
    step has no grasp, and detect.json says when the object was first seen, not only that no grasp was found."""
    rec, truth = two_steps
    for stage in ("parse", "select"):
        code, _, err = run(capsys, monkeypatch, stage, str(rec), "-o", str(tmp_path))
        assert code == 0, err
    npz = tmp_path / rec.stem / artifacts.SELECT_NPZ
    arrays = artifacts.read_npz(npz)
    arrays["step_mask"][1] &= arrays["t"] > truth["steps"][1]["release"]["t"]  # the camera sees it only once put down
    artifacts.write_npz(npz, arrays)
    code, _, err = run(capsys, monkeypatch, "detect", str(rec), "-o", str(tmp_path))
    assert code == 0, err
    second = json.loads((tmp_path / rec.stem / "detect.json").read_text())["steps"][1]
    assert second["grasp"] is None and second["missing"].startswith("no grasp among"), second
    assert re.search(r"\(the \w+ is seen in 0 of the \d+ frames before it was put down at [\d.]+ s: where it stood, "
                     r"it was not seen\)$", second["missing"]), second["missing"]
    # Seen until just after it was taken, and nowhere after: no release, and where it was put, it was not seen.
    code, _, err = run(capsys, monkeypatch, "select", str(rec), "-o", str(tmp_path), "--force")
    assert code == 0, err
    arrays = artifacts.read_npz(npz)
    arrays["step_mask"][1] &= arrays["t"] < truth["steps"][1]["grasp"]["t"] + 0.5  # ... and not after its grasp
    artifacts.write_npz(npz, arrays)
    code, _, err = run(capsys, monkeypatch, "detect", str(rec), "-o", str(tmp_path))
    assert code == 0, err
    second = json.loads((tmp_path / rec.stem / "detect.json").read_text())["steps"][1]
    assert second["missing"] and "it was not seen" in second["missing"] and "after it was taken" in second["missing"], second


def test_a_whole_sequence_is_right_only_when_every_step_is() -> None:
    def o(rec: str, step: int, g: float, r: float, method: str = "verbal-foa") -> Outcome:
        return Outcome(rec, "pick-place", "moved", method, g, r, True, None, step=step, steps=2)

    rows = sequence_rows([o("a", 1, 0.05, 0.02), o("a", 2, 0.1, -0.1),   # right
                          o("b", 1, 0.05, 0.02), o("b", 2, 0.5, 0.0)])   # step 2 late
    (row,) = rows
    assert row["recordings"] == 2 and row["sequence_within_0.2"] == 0.5 and row["step_within_0.2"] == [1.0, 0.5]
