"""The select stage's I/O: detections.npz (every detection measured, cached) and select.npz / select.json."""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli import __version__, artifacts, detectors, pipeline
from foa_cli.config import Config
from foa_cli.errors import NoTargetError
from foa_cli.recording.reader import Recording
from foa_cli.stages.parse.parser import Target
from foa_cli.stages.select.detections import DetectionTable, Progress, measure_recording
from foa_cli.stages.select.foa import Selection, match_class, select_target


def detections_key(rec: Recording, cfg: Config, detector: str) -> str:
    """What detections.npz depends on: the recording, the detector (resolved) and select.measure; not select.foa."""
    measure = {k: v for k, v in dataclasses.asdict(cfg.select.measure).items() if k != "detector"}  # resolved: ``detector``
    return artifacts.digest("detections", artifacts.DETECTIONS_SCHEMA, __version__, rec.fingerprint(), detector,
                            dataclasses.asdict(cfg.recording), measure)


def measured_detections(rec: Recording, cfg: Config, detector: Optional[str], out: Path, force: bool,
                        progress: Progress = None) -> tuple[DetectionTable, dict[str, Any], str]:
    """detections.npz: every detection measured, cached by recording and detector."""
    name = detectors.resolve(detector or cfg.select.measure.detector, rec)
    key = detections_key(rec, cfg, name)
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.DETECTIONS_NPZ
    if pipeline.fresh(folder, "detections", key, force):
        arrays = artifacts.read_npz(path, artifacts.DETECTIONS_SCHEMA)
        return DetectionTable.from_arrays(arrays), artifacts.npz_meta(arrays), key
    table = measure_recording(rec, cfg, name, progress)
    meta = {"schema": artifacts.DETECTIONS_SCHEMA, "foa_version": __version__, "inputs_sha256": key, "detector": name,
            "recording": rec.name, "dropped": dict(sorted(rec.dropped.items())),
            "undecodable": dict(sorted(rec.decoder.failures.items()))}
    artifacts.write_npz(path, {**table.arrays(), "meta": np.array(json.dumps(meta, sort_keys=True))})
    pipeline.record(folder, "detections", key, (artifacts.DETECTIONS_NPZ,), config_sha256=_digest(cfg, "measure"))
    return table, meta, key


_SELECT_DEPS = (artifacts.PARSE_JSON, artifacts.DETECTIONS_NPZ)


def select_recording(cfg: Config, recording: Path, out: Path, detector: Optional[str] = None, force: bool = False,
                     progress: Progress = None) -> dict[str, Any]:
    """select.npz and select.json: the target-object-location FoA (paper III-B-2)."""
    rec = pipeline.shared_recording(recording, cfg)
    parse_doc = artifacts.read_json(artifacts.stage_dir(out, rec.name) / artifacts.PARSE_JSON, artifacts.PARSE_SCHEMA)
    target = _target_of(rec, parse_doc)
    pipeline.note_source(rec, out)
    table, det_meta, det_key = measured_detections(rec, cfg, detector, out, force, progress)
    det_name = det_meta["detector"]
    key = artifacts.digest("select", det_key, parse_doc.get("inputs_sha256"), dataclasses.asdict(cfg.select))
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.SELECT_JSON
    if pipeline.fresh(folder, "select", key, force, _SELECT_DEPS):
        return artifacts.read_json(path, artifacts.SELECT_SCHEMA)
    classes = detectors.kind(det_name).classes(rec, cfg)
    target_class = match_class(target, classes, cfg.select.foa.synonyms)
    if target_class is None:
        raise NoTargetError(f"{recording}: the detector ({det_name}) has no class for {target.name!r}; "
                            f"add a synonym with --set select.foa.synonyms.{target.name.replace(' ', '_')}=CLASS (classes: {', '.join(classes[:30])})")
    sel = select_target(table, target, target_class, cfg.select)
    _require_target(recording, target, target_class, table, sel)
    doc = _select_summary(rec, table, sel, target, det_meta, key, cfg.select.foa.min_score)
    arrays = {**table.arrays(), "t": rec.t(table.stamp_ns), "voxel": sel.voxel, "name_mask": sel.name_mask,
              "color_mask": sel.color_mask, "target_mask": sel.target_mask, "kept": sel.kept,
              "meta": np.array(json.dumps({"schema": artifacts.SELECT_SCHEMA, "foa_version": __version__, "inputs_sha256": key}))}
    artifacts.write_npz(folder / artifacts.SELECT_NPZ, arrays)
    artifacts.write_json(path, artifacts.SELECT_SCHEMA, doc)
    pipeline.record(folder, "select", key, (artifacts.SELECT_JSON, artifacts.SELECT_NPZ), _SELECT_DEPS, config_sha256=cfg.digest("recording", "select"))
    return {"schema": artifacts.SELECT_SCHEMA, **doc}


def _target_of(rec: Recording, parse_doc: dict[str, Any]) -> Target:
    target = parse_doc.get("target")
    if not target:
        verbs = parse_doc.get("verbs") or []
        why = "no task verb" if not verbs else f"no object for {', '.join(verbs)}"
        raise NoTargetError(f"{rec.path}: the instruction {parse_doc.get('text')!r} has {why}; "
                            "say what is manipulated (or add the verb to parse.verbs), or give --text")
    return Target(target["name"], target.get("attributes") or {}, target.get("part"))


def _require_target(recording: Path, target: Target, klass: str, table: DetectionTable, sel: Selection) -> None:
    if not sel.name_mask.any():
        raise NoTargetError(f"{recording}: no frame shows a {klass} (the target {target.name!r}); check the detector or the instruction")
    if not sel.target_mask.any():
        seen = Counter(table.color[sel.name_mask].tolist())
        colours = ", ".join(f"{c or 'unknown'} x{n}" for c, n in seen.most_common())
        raise NoTargetError(f"{recording}: no {target.attributes.get('color')} {klass} in any frame "
                            f"(the {klass}s seen: {colours}); check the colour said")


def _select_summary(rec: Recording, table: DetectionTable, sel: Selection, target: Target, det_meta: dict[str, Any], key: str,
                    min_score: float) -> dict[str, Any]:
    voxels: dict[tuple[int, ...], list[int]] = {}
    for i in np.flatnonzero(sel.target_mask):
        voxels.setdefault(tuple(int(x) for x in sel.voxel[i]), []).append(int(i))
    return {
        "foa_version": __version__, "inputs_sha256": key, "recording": rec.name, "frame": rec.env_frame,
        "detector": det_meta["detector"], "target": target.to_dict(), "target_class": sel.target_class,
        "frames": int(len(table.frame_stamp_ns)), "detections": int(sel.kept.sum()),
        "classes": dict(sorted(Counter(table.class_id[sel.kept].tolist()).items())),
        "name_foa": int(sel.name_mask.sum()), "attribute_foa": int(sel.target_mask.sum()),
        "weak_counted": int((sel.target_mask & (table.score < min_score)).sum()),
        "voxels": [{"voxel": list(v), "detections": len(ix),
                    "position": [round(float(x), 4) for x in np.median(table.xyz[ix], axis=0)]}
                   for v, ix in sorted(voxels.items())],
        "dropped": det_meta.get("dropped", {}), "undecodable": det_meta.get("undecodable", {}),
    }


def _digest(cfg: Config, part: str) -> str:
    """The hash of the recording section and one part of the select section (the lock entry's config_sha256)."""
    return artifacts.digest(dataclasses.asdict(cfg.recording), dataclasses.asdict(getattr(cfg.select, part)))
