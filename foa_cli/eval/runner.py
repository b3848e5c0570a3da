"""``foa eval`` and ``foa eval-train``: run the methods over a dataset, in parallel, and report."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli import artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import FoaError, UsageError
from foa_cli.eval import bsn
from foa_cli.eval.outcome import (
    Outcome,
    histogram_figure,
    markdown_table,
    no_foa,
    outcome,
    sequence_rows,
    sequence_table,
    step_outcomes,
    summarise,
    truth_of,
    truth_steps,
)
from foa_cli.recording.files import find_recordings, recording_name
from foa_cli.recording.reader import Recording
from foa_cli.recording.types import Skeleton
from foa_cli.stages.detect.stage import detect_recording
from foa_cli.stages.parse.backends import load_backend, resolve_backend
from foa_cli.stages.parse.parser import LanguageParser
from foa_cli.stages.parse.stage import parse_recording
from foa_cli.stages.select.stage import measured_detections, select_recording

_PARSER: dict[str, LanguageParser] = {}


def _parser(cfg: Config) -> LanguageParser:
    """The language parser of ``parse.backend``, loaded once per worker process."""
    if "lp" not in _PARSER:
        _PARSER["lp"] = LanguageParser(load_backend(cfg.parse.backend), cfg.parse)
    return _PARSER["lp"]


def _one(args: tuple[Config, Path, Path]) -> tuple[list[Outcome], Optional[dict[str, Any]]]:
    """verbal-foa and no-foa on one recording, and the BSN features (computed here, in the worker)."""
    cfg, rec_path, out = args
    truth = truth_of(rec_path)
    assert truth is not None
    name = recording_name(rec_path)
    results: list[Outcome] = []
    n_steps = len(truth_steps(truth))
    try:
        parse_recording(lambda: _parser(cfg), resolve_backend(cfg.parse.backend), cfg, rec_path, out, None)
        select_recording(cfg, rec_path, out)
        det = detect_recording(cfg, rec_path, out)
        # Each step's own events (the instruction's order); detect.json's top level is the first step found whole.
        steps = [(st.grasp.to_doc() if st.grasp else None, st.release.to_doc() if st.release else None) for st in det.steps] or \
            [(det.grasp.to_doc() if det.grasp else None, det.release.to_doc() if det.release else None)]
        results += step_outcomes(name, truth, "verbal-foa", steps)
    except FoaError as err:
        results += step_outcomes(name, truth, "verbal-foa", [], str(err))
    try:
        arrays, rec = _measured(cfg, rec_path, out)
        skeleton = rec.skeleton()
        results += step_outcomes(name, truth, "no-foa", no_foa(arrays, rec, cfg, n_steps))
        seq = {"stamps_ns": skeleton.stamps_ns, "x": _features(cfg, arrays, skeleton, truth)}
    except FoaError as err:
        results += step_outcomes(name, truth, "no-foa", [], str(err))
        seq = None
    return results, seq


def _measured(cfg: Config, rec_path: Path, out: Path) -> tuple[dict[str, Any], Recording]:
    """Every detection, measured (cached in detections.npz), and the recording; what select read is not read again."""
    rec = pipeline.shared_recording(rec_path, cfg)
    table, _, _ = measured_detections(rec, cfg, None, out, False)
    return table.arrays(), rec


def _features(cfg: Config, arrays: dict[str, Any], skeleton: Skeleton, truth: dict[str, Any]) -> np.ndarray:
    """The BSN baseline's per-step features, with the target's class (as the paper gave BSN)."""
    return bsn.features(arrays, skeleton, truth["target"]["class_id"], (cfg.recording.handtip_left, cfg.recording.handtip_right),
                        cfg.select.foa.min_score)


def _recordings(data: Path, condition: Optional[str] = None) -> list[Path]:
    recs = [r for r in find_recordings(data) if (t := truth_of(r)) is not None and condition in (None, t["condition"])]
    if not recs:
        raise UsageError(f"{data}: no recording with a NAME.truth.json beside it")
    return recs


def _map(fn: Callable[[Any], Any], items: list[Any], jobs: int, progress: Optional[Callable[[int], None]]) -> list[Any]:
    out = []
    if jobs <= 1:
        for i, item in enumerate(items):
            out.append(fn(item))
            if progress:
                progress(i + 1)
        return out
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for i, res in enumerate(pool.map(fn, items)):
            out.append(res)
            if progress:
                progress(i + 1)
    return out


def every_point(cfg: Config) -> Config:
    """``cfg`` with every detection's 3D measured: the baselines have no target name, so they need all of them.
    The verbal FoA gives the same artifacts either way (tests/test_select.py)."""
    return dataclasses.replace(cfg, select=dataclasses.replace(
        cfg.select, measure=dataclasses.replace(cfg.select.measure, points_for="all")))


def evaluate_dataset(cfg: Config, data: Path, report: Path, model: Optional[Path], jobs: int = 1,
                     progress: Optional[Callable[[int], None]] = None) -> tuple[list[dict[str, Any]], Path]:
    """Every method on every recording with truth under ``data``; writes report.json, report.md and fig7_errors.png."""
    cfg = every_point(cfg)
    recs = _recordings(data)
    work = report / "runs"
    done = _map(_one, [(cfg, r, work) for r in recs], jobs, progress)
    outcomes: list[Outcome] = [o for results, _ in done for o in results]
    net = bsn.load(model) if model is not None else None
    for rec_path, (_, seq) in zip(recs, done):
        truth = truth_of(rec_path)
        if net is None or truth is None:
            continue
        if seq is None:
            outcomes.append(outcome(recording_name(rec_path), truth, "bsn", None, None, "no features"))
            continue
        x = bsn.with_class(seq["x"], truth["target"]["class_id"], net.classes)
        g, r = bsn.predict(net.net, bsn.Sequence(seq["stamps_ns"], x))
        outcomes.append(outcome(recording_name(rec_path), truth, "bsn", {"stamp_ns": g}, {"stamp_ns": r}))
    firsts = [o for o in outcomes if o.step == 1]  # the per-condition tables: each recording's first step
    rows = summarise(firsts)
    by_kinematics = summarise([o for o in firsts if o.kinematics], "kinematics")
    sequences = sequence_rows([o for o in outcomes if o.method != "bsn"])
    several = any(r["steps"] > 1 or r["condition"] in ("moved", "both") for r in sequences)
    doc = {"schema": "foa.eval/v1", "data": str(data), "model": str(model) if model else None, "rows": rows,
           "by_kinematics": by_kinematics, "sequences": sequences, "outcomes": [o.__dict__ for o in outcomes]}
    artifacts.write_atomic(report / "report.json", (json.dumps(doc, indent=2) + "\n").encode())
    md = markdown_table(rows) + ("\n" + markdown_table(by_kinematics, "kinematics") if by_kinematics else "")
    md += "\n" + sequence_table(sequences) if several else ""
    artifacts.write_atomic(report / "report.md", md.encode())
    figure = report / "fig7_errors.png"
    artifacts.write_atomic(figure, histogram_figure(outcomes))
    return rows, report / "report.json"


def _train_one(args: tuple[Config, Path, Path]) -> Optional[tuple[np.ndarray, np.ndarray, int, int, str]]:
    cfg, rec_path, out = args
    truth = truth_of(rec_path)
    assert truth is not None
    try:
        arrays, rec = _measured(cfg, rec_path, out)
        skeleton = rec.skeleton()
    except FoaError:
        return None
    x = _features(cfg, arrays, skeleton, truth)
    st = skeleton.stamps_ns
    return (st, x, int(np.argmin(np.abs(st - truth["grasp"]["stamp_ns"]))), int(np.argmin(np.abs(st - truth["release"]["stamp_ns"]))),
            truth["target"]["class_id"])


def train_dataset(cfg: Config, data: Path, model: Path, work: Path, jobs: int = 1, epochs: int = 300,
                  progress: Optional[Callable[[int], None]] = None, condition: Optional[str] = "clean") -> int:
    """Train the BSN baseline on the recordings of ``condition`` (clean, as in the paper) under ``data``; the number used."""
    cfg = every_point(cfg)
    recs = _recordings(data, condition)
    got = [g for g in _map(_train_one, [(cfg, r, work) for r in recs], jobs, progress) if g is not None]
    classes = tuple(sorted({klass for *_, klass in got}))  # the vocabulary of the class feature: the training targets'
    net = bsn.train([bsn.Sequence(st, bsn.with_class(x, klass, classes), s, e) for st, x, s, e, klass in got], epochs=epochs)
    bsn.save(bsn.Model(net, classes), model)
    return len(got)
