"""foa eval-train and foa eval on a small synthesized dataset: the report a user reads."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.test_cli import run


def test_eval_reports_every_method_scenario_and_condition(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    data, train = tmp_path / "test", tmp_path / "train"
    for folder, seed in ((data, 5), (train, 6)):
        code, _, err = run(capsys, monkeypatch, "synth", "--dataset", str(folder), "--count", "1", "--seed", str(seed),
                           "--width", "240", "--height", "135", "--jobs", "2")
        assert code == 0, err
    model = tmp_path / "bsn.pt"
    code, out, err = run(capsys, monkeypatch, "eval-train", str(train), "-o", str(model), "--epochs", "3")
    assert code == 0 and "trained on 2 recordings" in out, err
    code, out, err = run(capsys, monkeypatch, "eval", str(data), "-o", str(tmp_path / "report"), "--model", str(model), "--jobs", "2")
    assert code == 0, err
    report = json.loads((tmp_path / "report" / "report.json").read_text())
    groups = {(r["scenario"], r["condition"], r["method"]) for r in report["rows"]}
    assert len(groups) == 2 * 5 * 3  # scenarios, conditions (moved included), methods
    assert {m for _, _, m in groups} == {"verbal-foa", "no-foa", "bsn"}
    foa = [r for r in report["rows"] if r["method"] == "verbal-foa"]
    assert all(r["recordings"] == 1 for r in foa)
    assert sum(r["grasp_within_0.2"] for r in foa) >= 6  # most of the ten recordings
    assert (tmp_path / "report" / "fig7_errors.png").read_bytes()[:4] == b"\x89PNG"
    first, second, third = (tmp_path / "report" / "report.md").read_text().split("\n\n")
    table = first.splitlines()
    assert len(table) == 2 + len(report["rows"]) and table[2].startswith("| open | clean | bsn | 1 |")
    # The second table: timing per kinematic variant, every recording counted once per method.
    variants = second.splitlines()
    assert variants[0].startswith("| scenario | kinematics |") and len(variants) == 2 + len(report["by_kinematics"])
    assert sum(r["recordings"] for r in report["by_kinematics"] if r["method"] == "verbal-foa") == 10
    # The third: whole sequences (one step each here), as moved objects are in the set; BSN scores no sequence.
    sequences = third.splitlines()
    assert sequences[0].startswith("| scenario | condition | steps |") and len(sequences) == 2 + len(report["sequences"]) == 2 + 2 * 5 * 2
