"""The detect stage's I/O: detect.json from select.npz and the skeleton."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli import __version__, artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import ArtifactError, DetectionError
from foa_cli.recording.reader import Recording
from foa_cli.stages.detect.events import DEFINITION, Candidate, candidates, choose
from foa_cli.stages.detect.locations import Locations, locations


def _event(rec: Recording, c: Optional[Candidate]) -> Optional[dict[str, Any]]:
    if c is None:
        return None
    stamp = c.event_ns
    return {"stamp_ns": stamp, "t": pipeline.stamp_t(rec, stamp), "hand": c.hand, "voxel": list(c.voxel),
            "position": [round(x, 4) for x in c.position], "closest_ns": c.stamp_ns,
            "contact": [c.contact_start_ns, c.contact_end_ns], "rule": c.rule,
            "window": [pipeline.stamp_t(rec, c.window_ns[0]), pipeline.stamp_t(rec, c.window_ns[1])]}


def _candidate_doc(rec: Recording, c: Candidate, klass: str) -> dict[str, Any]:
    return {"t": pipeline.stamp_t(rec, c.stamp_ns), "stamp_ns": c.stamp_ns, "voxel": list(c.voxel), "hand": c.hand,
            "distance": round(c.distance_m, 4), "p_before": round(c.p_before, 4), "p_after": round(c.p_after, 4),
            "kind": c.kind, "class": klass, "detections": c.detections,
            "contact": [pipeline.stamp_t(rec, c.contact_start_ns), pipeline.stamp_t(rec, c.contact_end_ns)]}


_DETECT_DEPS = (artifacts.SELECT_JSON, artifacts.SELECT_NPZ)


def detect_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> dict[str, Any]:
    """detect.json: the grasp-release FoA (paper III-B-3). Raises DetectionError without both."""
    rec = pipeline.shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    sel_doc = artifacts.read_json(folder / artifacts.SELECT_JSON, artifacts.SELECT_SCHEMA)
    key = artifacts.digest("detect", sel_doc.get("inputs_sha256"), dataclasses.asdict(cfg.detect),
                           rec.fingerprint(), dataclasses.asdict(cfg.recording))
    path = folder / artifacts.DETECT_JSON
    if pipeline.fresh(folder, "detect", key, force, _DETECT_DEPS):
        doc = artifacts.read_json(path, artifacts.DETECT_SCHEMA)
    else:
        arrays = artifacts.read_npz(folder / artifacts.SELECT_NPZ, artifacts.SELECT_SCHEMA)
        if artifacts.npz_meta(arrays).get("inputs_sha256") != sel_doc.get("inputs_sha256"):
            raise ArtifactError(f"{folder / artifacts.SELECT_NPZ}: not written with {artifacts.SELECT_JSON} beside it "
                                "(another run); rerun foa select --force")
        skeleton = rec.skeleton()
        tips = {"left": skeleton.joint(cfg.recording.handtip_left), "right": skeleton.joint(cfg.recording.handtip_right)}
        loc = locations(arrays, arrays["target_mask"], cfg.select.measure.voxel_size_m, cfg.detect)
        result = choose(candidates(loc, arrays["frame_stamp_ns"], skeleton.stamps_ns, tips, cfg.detect), cfg.detect)
        klass = sel_doc["target_class"]
        doc = {"foa_version": __version__, "inputs_sha256": key, "recording": rec.name, "frame": rec.env_frame,
               "target": sel_doc["target"], "definition": DEFINITION, "contact_rule": cfg.detect.contact,
               "grasp": _event(rec, result.grasp), "release": _event(rec, result.release),
               "candidates": [_candidate_doc(rec, c, klass) for c in sorted(result.candidates, key=lambda c: (c.stamp_ns, c.hand, c.voxel))],
               "closest_m": _closest(loc, tips)}
        artifacts.write_json(path, artifacts.DETECT_SCHEMA, doc)
        pipeline.record(folder, "detect", key, (artifacts.DETECT_JSON,), _DETECT_DEPS, config_sha256=cfg.digest("recording", "detect"))
        doc = {"schema": artifacts.DETECT_SCHEMA, **doc}
    require_events(recording, doc, cfg)
    return doc


def _closest(loc: Locations, tips: dict[str, Any]) -> Optional[float]:
    if len(loc.obs_centroid) == 0:
        return None
    best = np.inf
    objects = loc.obs_centroid[::max(1, len(loc.obs_centroid) // 500)]
    for path in tips.values():
        ok = path[np.all(np.isfinite(path), axis=1)]
        for k in range(0, len(ok), 256):  # in blocks: memory does not grow with the recording's length
            d = np.linalg.norm(ok[k:k + 256, None, :] - objects[None, :, :], axis=2)
            best = min(best, float(d.min()))
    return round(best, 4) if np.isfinite(best) else None


def require_events(recording: Path, doc: dict[str, Any], cfg: Config) -> None:
    if doc["grasp"] and doc["release"]:
        return
    if not doc["candidates"]:
        raise DetectionError(f"{recording}: no hand comes within {cfg.detect.max_hand_distance_m} m of the target "
                             f"(closest: {doc.get('closest_m')} m); check the skeleton and the target")
    missing = " and ".join(k for k in ("grasp", "release") if not doc[k])
    raise DetectionError(f"{recording}: no {missing} found among {len(doc['candidates'])} candidates "
                         "(see detect.json); the target's existence probability never changed as a grasp or release would")
