"""The select stage's I/O: detections.npz (every detection measured, cached) and select.npz / select.json."""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli import __version__, artifacts, detectors, pipeline
from foa_cli.config import Config, SelectConfig
from foa_cli.errors import ArtifactError, NoTargetError
from foa_cli.recording.reader import Recording
from foa_cli.stages.parse.parser import Target
from foa_cli.stages.parse.stage import Parsed, read_parsed
from foa_cli.stages.select.detections import DetectionTable, Progress, measure_recording
from foa_cli.stages.select.foa import Selection, match_class, select_target, target_classes
from foa_cli.stages.select.shape import round_shape


def detections_key(rec: Recording, cfg: Config, detector: str, classes: Optional[frozenset[str]] = None) -> str:
    """What detections.npz depends on: the recording, the detector (resolved), select.measure, and the classes
    whose detections have 3D points (None: all); not select.foa. In the image plane, detect.min_voxel_points too:
    a silhouette's sides are of the cells holding that many of its pixels (measure.silhouette_sides)."""
    measure = {k: v for k, v in dataclasses.asdict(cfg.select.measure).items() if k not in ("detector", "points_for")}
    if rec.image_plane:
        measure["side_points"] = cfg.detect.min_voxel_points
    return artifacts.digest("detections", artifacts.DETECTIONS_SCHEMA, __version__, rec.fingerprint(), detector,
                            dataclasses.asdict(cfg.recording), measure, sorted(classes) if classes is not None else "all")


def measured_detections(rec: Recording, cfg: Config, detector: Optional[str], out: Path, force: bool,
                        progress: Progress = None, targets: tuple[Target, ...] = ()) -> tuple[DetectionTable, dict[str, Any], str]:
    """detections.npz: every detection, measured, cached by recording, detector and which classes have 3D.

    With ``targets`` (every step's object) and ``select.measure.points_for: target``, only the classes they may be
    get their 3D points; a cached table with every detection's 3D serves any target.
    """
    name = detectors.resolve(detector or cfg.select.measure.detector, rec)
    classes = (frozenset().union(*(target_classes(t, cfg.select) for t in targets))
               if targets and cfg.select.measure.points_for == "target" else None)
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.DETECTIONS_NPZ
    for key in dict.fromkeys((detections_key(rec, cfg, name), detections_key(rec, cfg, name, classes))):
        if pipeline.fresh(folder, "detections", key, force):
            arrays = artifacts.read_npz(path, artifacts.DETECTIONS_SCHEMA)
            return DetectionTable.from_arrays(arrays), artifacts.npz_meta(arrays), key
    key = detections_key(rec, cfg, name, classes)
    table = measure_recording(rec, cfg, name, progress, classes)
    meta = {"schema": artifacts.DETECTIONS_SCHEMA, "foa_version": __version__, "inputs_sha256": key, "detector": name,
            "recording": rec.name, "points_for": sorted(classes) if classes is not None else "all",
            "dropped": dict(sorted(rec.dropped.items())), "undecodable": dict(sorted(rec.decoder.failures.items()))}
    artifacts.write_npz(path, {**table.arrays(), "meta": np.array(json.dumps(meta, sort_keys=True))})
    pipeline.record(folder, "detections", key, (artifacts.DETECTIONS_NPZ,), config_sha256=_digest(cfg, "measure"))
    return table, meta, key


_SELECT_DEPS = (artifacts.PARSE_JSON, artifacts.DETECTIONS_NPZ)


@dataclass(frozen=True)
class TargetVoxel:
    """A voxel that holds target detections: its index, how many, their median position (the seen points' means,
    env frame, m), and the object's centre there when it is round (the shape fitted to their depth points)."""

    voxel: tuple[int, int, int]
    detections: int
    position: tuple[float, float, float]
    centre: Optional[tuple[float, float, float]] = None
    shape: str = "points"  # cylinder | sphere | points (not round: no centre)

    def to_doc(self) -> dict[str, Any]:
        return {"voxel": list(self.voxel), "detections": self.detections, "position": list(self.position),
                "centre": list(self.centre) if self.centre is not None else None, "shape": self.shape}

    @classmethod
    def from_doc(cls, doc: dict[str, Any]) -> TargetVoxel:
        v, p, c = doc["voxel"], doc["position"], doc.get("centre")
        return cls((int(v[0]), int(v[1]), int(v[2])), int(doc["detections"]), (float(p[0]), float(p[1]), float(p[2])),
                   (float(c[0]), float(c[1]), float(c[2])) if c is not None else None, str(doc.get("shape", "points")))


@dataclass(frozen=True)
class SelectedStep:
    """One step's object as select found it: its detector class, its detections by name and by colour too; or,
    when no frame shows it, why (``missing``)."""

    object: Target
    target_class: Optional[str]
    name_foa: int
    attribute_foa: int
    missing: Optional[str] = None

    def to_doc(self) -> dict[str, Any]:
        return {"object": self.object.to_dict(), "target_class": self.target_class, "name_foa": self.name_foa,
                "attribute_foa": self.attribute_foa, "missing": self.missing}

    @classmethod
    def from_doc(cls, doc: dict[str, Any]) -> SelectedStep:
        klass, missing = doc.get("target_class"), doc.get("missing")
        return cls(Target.from_dict(doc["object"]), str(klass) if klass is not None else None, int(doc["name_foa"]),
                   int(doc["attribute_foa"]), str(missing) if missing is not None else None)

    @classmethod
    def of(cls, obj: Target, sel: Optional[Selection], err: Optional[NoTargetError], recording: Path) -> SelectedStep:
        if sel is None:
            why = str(err) if err else "not seen"
            return cls(obj, None, 0, 0, why.removeprefix(f"{recording}: "))  # (the file is said once, by who reports it)
        return cls(obj, sel.target_class, int(sel.name_mask.sum()), int(sel.target_mask.sum()))


@dataclass(frozen=True)
class Selected:
    """select.json: the target-object-location FoA's summary (its per-detection masks are in select.npz)."""

    inputs_sha256: str
    recording: str
    frame: str  # the environment frame of every position
    detector: str
    target: Target
    target_class: str
    frames: int  # colour frames the detector looked at
    detections: int  # kept: confident ones of every class, and the target's counted weak ones
    classes: dict[str, int]
    name_foa: int  # detections of the target's class
    attribute_foa: int  # of those, of the colour said: the target's
    weak_counted: int
    voxels: tuple[TargetVoxel, ...]
    dropped: dict[str, int]
    undecodable: dict[str, int]
    steps: tuple[SelectedStep, ...] = ()  # every step's object, in order (the target is the first one seen)
    foa_version: str = __version__

    def to_doc(self) -> dict[str, Any]:
        return {"foa_version": self.foa_version, "inputs_sha256": self.inputs_sha256, "recording": self.recording,
                "frame": self.frame, "detector": self.detector, "target": self.target.to_dict(),
                "target_class": self.target_class, "frames": self.frames, "detections": self.detections,
                "classes": dict(self.classes), "name_foa": self.name_foa, "attribute_foa": self.attribute_foa,
                "weak_counted": self.weak_counted, "voxels": [v.to_doc() for v in self.voxels],
                "dropped": dict(self.dropped), "undecodable": dict(self.undecodable),
                "steps": [st.to_doc() for st in self.steps]}

    @classmethod
    def from_doc(cls, doc: dict[str, Any]) -> Selected:
        return cls(str(doc["inputs_sha256"]), str(doc["recording"]), str(doc["frame"]), str(doc["detector"]),
                   Target.from_dict(doc["target"]), str(doc["target_class"]), int(doc["frames"]), int(doc["detections"]),
                   dict(doc["classes"]), int(doc["name_foa"]), int(doc["attribute_foa"]), int(doc["weak_counted"]),
                   tuple(TargetVoxel.from_doc(v) for v in doc["voxels"]), dict(doc.get("dropped") or {}),
                   dict(doc.get("undecodable") or {}), tuple(SelectedStep.from_doc(st) for st in doc.get("steps") or ()),
                   str(doc.get("foa_version", "")))


def read_selected(folder: Path) -> Selected:
    """FOLDER/select.json, checked against its schema."""
    try:
        return Selected.from_doc(artifacts.read_json(folder / artifacts.SELECT_JSON, artifacts.SELECT_SCHEMA))
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise ArtifactError(f"{folder / artifacts.SELECT_JSON}: a field is missing or malformed ({err}); "
                            "rerun foa select --force") from err


def select_recording(cfg: Config, recording: Path, out: Path, detector: Optional[str] = None, force: bool = False,
                     progress: Progress = None) -> Selected:
    """select.npz and select.json: the target-object-location FoA (paper III-B-2), for every step's object.

    The first step whose object is seen is the target that select.json's top level describes; each step's own
    detections are select.npz's ``step_mask`` rows. A step whose object no frame shows is listed with why, and the
    others go on; NoTargetError when no step's object is seen.
    """
    rec = pipeline.shared_recording(recording, cfg)
    parsed = read_parsed(artifacts.stage_dir(out, rec.name))
    objects = step_objects(rec, parsed)
    pipeline.note_source(rec, out)
    table, det_meta, det_key = measured_detections(rec, cfg, detector, out, force, progress, tuple(objects))
    det_name = det_meta["detector"]
    key = artifacts.digest("select", det_key, parsed.inputs_sha256, dataclasses.asdict(cfg.select))
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.SELECT_JSON
    if pipeline.fresh(folder, "select", key, force, _SELECT_DEPS):
        return read_selected(folder)
    classes = detectors.kind(det_name).classes(rec, cfg)
    found: dict[str, tuple[Optional[Selection], Optional[NoTargetError]]] = {}  # by the object as said: once each
    said = [json.dumps(obj.to_dict(), sort_keys=True) for obj in objects]
    for as_said, obj in zip(said, objects):
        if as_said not in found:
            try:
                found[as_said] = (_selection(recording, obj, classes, table, det_name, cfg.select), None)
            except NoTargetError as err:
                found[as_said] = (None, err)
    per_step = [found[as_said] for as_said in said]
    first = next((k for k, (sel, _) in enumerate(per_step) if sel is not None), None)
    if first is None:
        raise per_step[0][1] or NoTargetError(f"{recording}: no step's object is seen")
    target, sel = objects[first], per_step[first][0]
    assert sel is not None
    steps = tuple(SelectedStep.of(obj, s, err, recording) for obj, (s, err) in zip(objects, per_step))
    selected = _select_summary(rec, table, sel, target, det_meta, key, cfg.select, steps)
    empty = np.zeros(len(table.stamp_ns), bool)
    step_mask = np.stack([s.target_mask if s is not None else empty for s, _ in per_step]).reshape(len(objects), -1)
    arrays = {**table.arrays(), "t": rec.t(table.stamp_ns), "voxel": sel.voxel, "name_mask": sel.name_mask,
              "color_mask": sel.color_mask, "target_mask": sel.target_mask, "kept": sel.kept, "step_mask": step_mask,
              "meta": np.array(json.dumps({"schema": artifacts.SELECT_SCHEMA, "foa_version": __version__, "inputs_sha256": key}))}
    artifacts.write_npz(folder / artifacts.SELECT_NPZ, arrays)
    artifacts.write_json(path, artifacts.SELECT_SCHEMA, selected.to_doc())
    pipeline.record(folder, "select", key, (artifacts.SELECT_JSON, artifacts.SELECT_NPZ), _SELECT_DEPS, config_sha256=cfg.digest("recording", "select"))
    return selected


def step_objects(rec: Recording, parsed: Parsed) -> list[Target]:
    """Each step's object, in the order the instruction says them (the target alone, without steps)."""
    target = _target_of(rec, parsed)
    return [st.object for st in parsed.result.steps] or [target]


def _selection(recording: Path, target: Target, classes: list[str], table: DetectionTable, det_name: str,
               cfg: SelectConfig) -> Selection:
    target_class = match_class(target, classes, cfg.foa.synonyms)
    if target_class is None:
        raise NoTargetError(f"{recording}: the detector ({det_name}) has no class for {target.name!r}; "
                            f"add a synonym with --set select.foa.synonyms.{target.name.replace(' ', '_')}=CLASS (classes: {', '.join(classes[:30])})")
    sel = select_target(table, target, target_class, cfg)
    _require_target(recording, target, target_class, table, sel)
    return sel


def _target_of(rec: Recording, parsed: Parsed) -> Target:
    if parsed.target is None:
        verbs = parsed.result.verbs
        why = "no task verb" if not verbs else f"no object for {', '.join(verbs)}"
        raise NoTargetError(f"{rec.path}: the instruction {parsed.result.text!r} has {why}; "
                            "say what is manipulated (or add the verb to parse.verbs), or give --text")
    return parsed.target


def _require_target(recording: Path, target: Target, klass: str, table: DetectionTable, sel: Selection) -> None:
    if not sel.name_mask.any():
        raise NoTargetError(f"{recording}: no frame shows a {klass} (the target {target.name!r}); check the detector or the instruction")
    if not sel.target_mask.any():
        seen = Counter(table.color[sel.name_mask].tolist())
        colours = ", ".join(f"{c or 'unknown'} x{n}" for c, n in seen.most_common())
        raise NoTargetError(f"{recording}: no {target.attributes.get('color')} {klass} in any frame "
                            f"(the {klass}s seen: {colours}); check the colour said")


def _select_summary(rec: Recording, table: DetectionTable, sel: Selection, target: Target, det_meta: dict[str, Any], key: str,
                    cfg: SelectConfig, steps: tuple[SelectedStep, ...]) -> Selected:
    voxels: dict[tuple[int, int, int], list[int]] = {}
    for i in np.flatnonzero(sel.target_mask):
        v = sel.voxel[i]
        voxels.setdefault((int(v[0]), int(v[1]), int(v[2])), []).append(int(i))

    def median(ix: list[int]) -> tuple[float, float, float]:
        return rec.reported(np.median(table.xyz[ix], axis=0))  # (pixels in the image plane)

    level = rec.levelling  # a round shape stands on the vertical: fitted where up is known (z, or the IMU's gravity)

    def located(v: tuple[int, int, int], ix: list[int]) -> TargetVoxel:
        points = table.surf_xyz[np.isin(table.surf_det, ix)].astype(np.float64)
        if level is None or len(points) < cfg.shape.min_points:
            return TargetVoxel(v, len(ix), median(ix))
        points = points @ level.T
        # The object where it stands: the detections whose top is at the voxel's usual height (a detection of it
        # lifted, as the hand takes it, is left out), and the slice through its middle, halfway up their seen points
        # (the points' median is the top's, seen from above).
        det = table.surf_det[np.isin(table.surf_det, ix)]
        ends = {int(d): (float(points[det == d, 2].min()), float(points[det == d, 2].max())) for d in np.unique(det)}
        top = float(np.sort([hi for _, hi in ends.values()])[len(ends) // 2])  # a detection's own: at least it stands
        standing = [d for d, (_, hi) in ends.items() if abs(hi - top) <= cfg.shape.slice_half_m]
        points = points[np.isin(det, standing)]
        if len(points) < cfg.shape.min_points:
            return TargetVoxel(v, len(ix), median(ix))
        middle = float(np.median([0.5 * (ends[d][0] + ends[d][1]) for d in standing]))
        shape = round_shape(points, level @ np.median(table.cam_xyz[ix], axis=0), middle, cfg.shape)
        if shape is None:
            return TargetVoxel(v, len(ix), median(ix))
        return TargetVoxel(v, len(ix), median(ix), rec.reported(level.T @ np.array(shape.centre_3d)), shape.kind)

    return Selected(
        key, rec.name, rec.env_frame, str(det_meta["detector"]), target, sel.target_class, int(len(table.frame_stamp_ns)),
        int(sel.kept.sum()), dict(sorted(Counter(table.class_id[sel.kept].tolist()).items())), int(sel.name_mask.sum()),
        int(sel.target_mask.sum()), int((sel.target_mask & (table.score < cfg.foa.min_score)).sum()),
        tuple(located(v, ix) for v, ix in sorted(voxels.items())),
        dict(det_meta.get("dropped", {})), dict(det_meta.get("undecodable", {})), steps)


def _digest(cfg: Config, part: str) -> str:
    """The hash of the recording section and one part of the select section (the lock entry's config_sha256)."""
    return artifacts.digest(dataclasses.asdict(cfg.recording), dataclasses.asdict(getattr(cfg.select, part)))
