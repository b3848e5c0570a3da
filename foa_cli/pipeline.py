"""Stage runners: read a recording and earlier artifacts, call a stage, write its artifact.

The stages' cores (parse.py, select.py, detect.py, encode.py) take and return
typed data; this module does their I/O.
"""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Optional

import numpy as np
import yaml

from foa_cli import __version__, artifacts
from foa_cli.config import Config
from foa_cli.detect import DEFINITION, Candidate, Locations, candidates, choose, surface_of
from foa_cli.encode import position_parameters, task_group
from foa_cli.errors import ArtifactError, DetectionError, NoTargetError, UsageError
from foa_cli.measure import DetectionTable, Progress, classes_of, detector_name, measure_recording
from foa_cli.parse import LanguageParser, ParseResult, Target
from foa_cli.recording.reader import Recording
from foa_cli.select import match_class, select_target


def parse_document(result: ParseResult, cfg: Config, **extra: Any) -> dict[str, Any]:
    """parse.json's content: the same on stdout and on disk."""
    doc = result.to_dict()
    head = {"schema": doc.pop("schema"), "foa_version": __version__, "config_sha256": cfg.digest("parse")}
    return {**head, **extra, **doc}


def parse_text(lp: LanguageParser, cfg: Config, text: str) -> dict[str, Any]:
    """The parse of one instruction as its JSON document."""
    return parse_document(lp.parse(text), cfg)


def parse_lines(lp: LanguageParser, cfg: Config, path: Path) -> Iterator[str]:
    """JSON Lines: one parse per non-empty line of ``path``, the model loaded once."""
    try:
        lines = [line.strip() for line in path.read_text(encoding="utf-8").splitlines()]
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except UnicodeDecodeError as err:
        raise UsageError(f"{path}: not UTF-8 text ({err.reason}); give one instruction a line") from err
    texts = [line for line in lines if line]
    for start in range(0, len(texts), 512):
        for result in lp.parse_many(texts[start:start + 512]):
            yield json.dumps(parse_document(result, cfg), ensure_ascii=False)


def parse_recording(make_parser: Callable[[], LanguageParser], backend: str, cfg: Config, recording: Path, out: Path,
                    text: Optional[str], force: bool = False) -> tuple[Path, dict[str, Any], bool]:
    """Parse the recording's transcript (or ``text``) into OUT/NAME/parse.json.

    Returns the path, the document, and whether it was rerun (False: cached).
    """
    rec = shared_recording(recording, cfg)
    source = "--text"
    if text is None:
        text, source = rec.transcript(), "transcript"
        if text is None:
            raise NoTargetError(f"{recording}: no transcript ({cfg.recording.topics.transcript} is missing or empty); "
                                'give the instruction with --text "..."')
    key = artifacts.digest("parse", __version__, text, backend, dataclasses.asdict(cfg.parse))
    path = artifacts.stage_dir(out, rec.name) / artifacts.PARSE_JSON
    cached = _cached(path, key, force)
    if cached is not None:
        return path, cached, False
    doc = parse_document(make_parser().parse(text), cfg, recording=rec.name, source=source, inputs_sha256=key)
    artifacts.write_atomic(path, (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode())
    return path, doc, True


# -- caching -------------------------------------------------------------------------------
def _cached(path: Path, key: str, force: bool) -> Optional[dict[str, Any]]:
    """The artifact at ``path`` when it was made from the same inputs (key), else None."""
    if force or not path.exists():
        return None
    try:
        if path.suffix == ".npz":
            meta = json.loads(str(artifacts.read_npz(path)["meta"]))
        elif path.suffix == ".yaml":
            meta = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        else:
            meta = json.loads(path.read_text(encoding="utf-8"))
    except (ArtifactError, OSError, ValueError, KeyError, yaml.YAMLError):
        return None
    return meta if isinstance(meta, dict) and meta.get("inputs_sha256") == key else None


SOURCE_JSON = "source.json"
_OPEN: dict[tuple[str, Any], tuple[Recording, str]] = {}  # (path, recording config) -> the Recording, its fingerprint


def shared_recording(recording: Path, cfg: Config) -> Recording:
    """One Recording per path and recording config in this process: stages share what it has read.

    A file changed on disk since (another fingerprint) is opened afresh.
    """
    key = (str(Path(recording).resolve()), cfg.recording)
    held = _OPEN.get(key)
    if held is not None and held[0].fingerprint() == held[1]:
        return held[0]
    _OPEN.clear()
    rec = Recording(recording, cfg.recording)
    _OPEN[key] = (rec, rec.fingerprint())
    return rec


def _note_source(rec: Recording, out: Path) -> None:
    """OUT/NAME/source.json: which recording made the artifacts (for foa plot); not an artifact of the method."""
    path = artifacts.stage_dir(out, rec.name) / SOURCE_JSON
    doc = {"recording": str(rec.path.resolve()), "fingerprint": rec.fingerprint()}
    if not path.exists() or json.loads(path.read_text(encoding="utf-8") or "{}") != doc:
        artifacts.write_atomic(path, (json.dumps(doc, indent=2) + "\n").encode())


def source_of(folder: Path) -> Path:
    """The recording that made the artifacts in ``folder``."""
    try:
        return Path(json.loads((folder / SOURCE_JSON).read_text(encoding="utf-8"))["recording"])
    except (FileNotFoundError, KeyError, ValueError):
        raise ArtifactError(f"{folder}: no {SOURCE_JSON}; give the recording with --recording REC") from None


def _t(rec: Recording, stamp: int) -> float:
    return round(float(rec.t(stamp)), 6)


# -- select ------------------------------------------------------------------------------------
# select settings that do not change what is detected and measured, only what the FoA keeps
DETECTIONS_SCHEMA = "foa.detections/v2"  # v2: a sample of each detection's surface points, and the camera's origin
_FOA_ONLY = ("synonyms", "detector", "confusions", "weak_radius_m", "weak_radius_extent", "weak_gap_s")


def detections_key(rec: Recording, cfg: Config, detector: str) -> str:
    """What detections.npz depends on: the recording, the detector and the measurement settings."""
    sel = {k: v for k, v in dataclasses.asdict(cfg.select).items() if k not in _FOA_ONLY}
    return artifacts.digest("detections", DETECTIONS_SCHEMA, __version__, rec.fingerprint(), detector, dataclasses.asdict(cfg.recording), sel)


def measured_detections(rec: Recording, cfg: Config, detector: Optional[str], out: Path, force: bool,
                        progress: Progress = None) -> tuple[DetectionTable, dict[str, Any], str]:
    """detections.npz: every detection measured, cached by recording and detector."""
    name = detector_name(cfg, rec, detector)
    key = detections_key(rec, cfg, name)
    path = artifacts.stage_dir(out, rec.name) / artifacts.DETECTIONS_NPZ
    cached = _cached(path, key, force)
    if cached is not None:
        return DetectionTable.from_arrays(artifacts.read_npz(path)), cached, key
    table = measure_recording(rec, cfg, name, progress)
    meta = {"schema": DETECTIONS_SCHEMA, "foa_version": __version__, "inputs_sha256": key, "detector": name,
            "recording": rec.name, "dropped": dict(sorted(rec.dropped.items())),
            "undecodable": dict(sorted(rec.decoder.failures.items()))}
    artifacts.write_npz(path, {**table.arrays(), "meta": np.array(json.dumps(meta, sort_keys=True))})
    return table, meta, key


def select_recording(cfg: Config, recording: Path, out: Path, detector: Optional[str] = None, force: bool = False,
                     progress: Progress = None) -> dict[str, Any]:
    """select.npz and select.json: the target-object-location FoA (paper III-B-2)."""
    rec = shared_recording(recording, cfg)
    parse_doc = artifacts.read_json(artifacts.stage_dir(out, rec.name) / artifacts.PARSE_JSON, "foa.parse/v1")
    target = _target_of(rec, parse_doc)
    _note_source(rec, out)
    table, det_meta, det_key = measured_detections(rec, cfg, detector, out, force, progress)
    det_name = det_meta["detector"]
    key = artifacts.digest("select", det_key, parse_doc.get("inputs_sha256"), dataclasses.asdict(cfg.select))
    path = artifacts.stage_dir(out, rec.name) / artifacts.SELECT_JSON
    cached = _cached(path, key, force)
    if cached is not None:
        return cached
    classes = classes_of(det_name, rec, cfg)
    target_class = match_class(target, classes, cfg.select.synonyms)
    if target_class is None:
        raise NoTargetError(f"{recording}: the detector ({det_name}) has no class for {target.name!r}; "
                            f"add a synonym with --set select.synonyms.{target.name.replace(' ', '_')}=CLASS (classes: {', '.join(classes[:30])})")
    sel = select_target(table, target, target_class, cfg.select)
    _require_target(recording, target, target_class, table, sel)
    doc = _select_summary(rec, table, sel, target, det_meta, key, cfg.select.min_score)
    arrays = {**table.arrays(), "t": rec.t(table.stamp_ns), "voxel": sel.voxel, "name_mask": sel.name_mask,
              "color_mask": sel.color_mask, "target_mask": sel.target_mask, "kept": sel.kept}
    artifacts.write_npz(artifacts.stage_dir(out, rec.name) / artifacts.SELECT_NPZ, arrays)
    artifacts.write_json(path, "foa.select/v1", doc)
    return {"schema": "foa.select/v1", **doc}


def _target_of(rec: Recording, parse_doc: dict[str, Any]) -> Target:
    target = parse_doc.get("target")
    if not target:
        verbs = parse_doc.get("verbs") or []
        why = "no task verb" if not verbs else f"no object for {', '.join(verbs)}"
        raise NoTargetError(f"{rec.path}: the instruction {parse_doc.get('text')!r} has {why}; "
                            "say what is manipulated (or add the verb to parse.verbs), or give --text")
    return Target(target["name"], target.get("attributes") or {}, target.get("part"))


def _require_target(recording: Path, target: Target, klass: str, table: DetectionTable, sel: Any) -> None:
    if not sel.name_mask.any():
        raise NoTargetError(f"{recording}: no frame shows a {klass} (the target {target.name!r}); check the detector or the instruction")
    if not sel.target_mask.any():
        seen = Counter(table.color[sel.name_mask].tolist())
        colours = ", ".join(f"{c or 'unknown'} x{n}" for c, n in seen.most_common())
        raise NoTargetError(f"{recording}: no {target.attributes.get('color')} {klass} in any frame "
                            f"(the {klass}s seen: {colours}); check the colour said")


def _select_summary(rec: Recording, table: DetectionTable, sel: Any, target: Target, det_meta: dict[str, Any], key: str,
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


# -- detect --------------------------------------------------------------------------------------
def _locations(arrays: dict[str, Any], cfg: Config) -> Locations:
    """The target's observations for Eq. 1: occupied voxels (points) or mean positions (centroid)."""
    target = np.flatnonzero(arrays["target_mask"])
    index = np.full(len(arrays["target_mask"]), -1, dtype=np.int64)
    index[target] = np.arange(len(target))
    if cfg.detect.location == "centroid":
        obs_det, obs_voxel, obs_centroid = np.arange(len(target)), arrays["voxel"][target], arrays["xyz"][target]
    else:
        keep = (index[arrays["occ_det"]] >= 0) & (arrays["occ_count"] >= cfg.detect.min_voxel_points)
        obs_det = index[arrays["occ_det"][keep]]
        obs_voxel, obs_centroid = arrays["occ_voxel"][keep], arrays["occ_centroid"][keep]
    return Locations(arrays["stamp_ns"][target], arrays["extent"][target], obs_det, obs_voxel, obs_centroid,
                     *surface_of(arrays, index))


def _event(rec: Recording, c: Optional[Candidate]) -> Optional[dict[str, Any]]:
    if c is None:
        return None
    stamp = c.event_ns
    return {"stamp_ns": stamp, "t": _t(rec, stamp), "hand": c.hand, "voxel": list(c.voxel),
            "position": [round(x, 4) for x in c.position], "closest_ns": c.stamp_ns,
            "contact": [c.contact_start_ns, c.contact_end_ns], "rule": c.rule,
            "window": [_t(rec, c.window_ns[0]), _t(rec, c.window_ns[1])]}


def _candidate_doc(rec: Recording, c: Candidate, klass: str) -> dict[str, Any]:
    return {"t": _t(rec, c.stamp_ns), "stamp_ns": c.stamp_ns, "voxel": list(c.voxel), "hand": c.hand,
            "distance": round(c.distance_m, 4), "p_before": round(c.p_before, 4), "p_after": round(c.p_after, 4),
            "kind": c.kind, "class": klass, "detections": c.detections,
            "contact": [_t(rec, c.contact_start_ns), _t(rec, c.contact_end_ns)]}


def detect_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> dict[str, Any]:
    """detect.json: the grasp-release FoA (paper III-B-3). Raises DetectionError without both."""
    rec = shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    sel_doc = artifacts.read_json(folder / artifacts.SELECT_JSON, "foa.select/v1")
    key = artifacts.digest("detect", sel_doc.get("inputs_sha256"), dataclasses.asdict(cfg.detect),
                           rec.fingerprint(), dataclasses.asdict(cfg.recording))
    path = folder / artifacts.DETECT_JSON
    doc = _cached(path, key, force)
    if doc is None:
        arrays = artifacts.read_npz(folder / artifacts.SELECT_NPZ)
        skeleton = rec.skeleton()
        tips = {"left": skeleton.joint(cfg.recording.handtip_left), "right": skeleton.joint(cfg.recording.handtip_right)}
        loc = _locations(arrays, cfg)
        result = choose(candidates(loc, arrays["frame_stamp_ns"], skeleton.stamps_ns, tips, cfg.detect))
        klass = sel_doc["target_class"]
        doc = {"foa_version": __version__, "inputs_sha256": key, "recording": rec.name, "frame": rec.env_frame,
               "target": sel_doc["target"], "definition": DEFINITION, "contact_rule": cfg.detect.contact,
               "grasp": _event(rec, result.grasp), "release": _event(rec, result.release),
               "candidates": [_candidate_doc(rec, c, klass) for c in sorted(result.candidates, key=lambda c: (c.stamp_ns, c.hand, c.voxel))],
               "closest_m": _closest(loc, tips)}
        artifacts.write_json(path, "foa.detect/v1", doc)
        doc = {"schema": "foa.detect/v1", **doc}
    _require_events(recording, doc, cfg)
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


def _require_events(recording: Path, doc: dict[str, Any], cfg: Config) -> None:
    if doc["grasp"] and doc["release"]:
        return
    if not doc["candidates"]:
        raise DetectionError(f"{recording}: no hand comes within {cfg.detect.max_hand_distance_m} m of the target "
                             f"(closest: {doc.get('closest_m')} m); check the skeleton and the target")
    missing = " and ".join(k for k in ("grasp", "release") if not doc[k])
    raise DetectionError(f"{recording}: no {missing} found among {len(doc['candidates'])} candidates "
                         "(see detect.json); the target's existence probability never changed as a grasp or release would")


# -- encode ----------------------------------------------------------------------------------------
def encode_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> dict[str, Any]:
    """task_model.yaml: the task templates filled from the verbal FoA (paper III-C)."""
    rec = shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    parse_doc = artifacts.read_json(folder / artifacts.PARSE_JSON, "foa.parse/v1")
    det = artifacts.read_json(folder / artifacts.DETECT_JSON, "foa.detect/v1")
    _require_events(recording, det, cfg)
    key = artifacts.digest("encode", det.get("inputs_sha256"), parse_doc.get("inputs_sha256"), dataclasses.asdict(cfg.encode))
    path = folder / artifacts.TASK_MODEL_YAML
    cached = _cached(path, key, force)
    if cached is not None:
        return cached
    skeleton = rec.skeleton()
    hand = det["grasp"]["hand"]
    joint = cfg.recording.handtip_left if hand == "left" else cfg.recording.handtip_right
    span = (skeleton.stamps_ns >= det["grasp"]["stamp_ns"]) & (skeleton.stamps_ns <= det["release"]["stamp_ns"])
    hand_path = skeleton.joint(joint)[span]
    target_name = det["target"]["name"]
    tasks: list[dict[str, Any]] = []
    for group in task_group(parse_doc["tasks"]):
        task: dict[str, Any] = {"type": group["type"], "verbs": group["verbs"], "object": group["object"]}
        if group["object"] and group["object"]["name"] == target_name and not any("grasp" in t for t in tasks):
            task.update(hand=hand, grasp=_where(det["grasp"]), release=_where(det["release"]),
                        **position_parameters(group["type"], hand_path, cfg.encode.waypoint_spacing_m))
        tasks.append(task)
    doc = {"schema": "foa.task_model/v1", "foa_version": __version__, "inputs_sha256": key, "recording": rec.name,
           "instruction": parse_doc["text"], "frame": det["frame"], "tasks": tasks}
    artifacts.write_atomic(path, yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120).encode())
    return doc


def _where(event: dict[str, Any]) -> dict[str, Any]:
    return {"stamp_ns": event["stamp_ns"], "t": event["t"], "location": event["voxel"], "position": event["position"]}
