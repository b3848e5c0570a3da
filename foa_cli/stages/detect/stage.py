"""The detect stage's I/O: detect.json from select.npz and the skeleton."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli import __version__, artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import ArtifactError, DetectionError
from foa_cli.recording.reader import Recording
from foa_cli.stages.detect.events import (
    DEFINITION,
    Candidate,
    GraspRelease,
    Scored,
    candidates,
    choose_sequence,
    events,
    pairs,
)
from foa_cli.stages.detect.locations import Locations, locations
from foa_cli.stages.parse.parser import Target
from foa_cli.stages.parse.stage import read_parsed
from foa_cli.stages.select.stage import Selected, read_selected


def _xyz(v: Any) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _ijk(v: Any) -> tuple[int, int, int]:
    return int(v[0]), int(v[1]), int(v[2])


@dataclass(frozen=True)
class Event:
    """The grasp or the release as detect.json gives it: when (stamp, and seconds from the recording's start),
    which hand, where (its voxel, and the target's position there, env frame, m, or pixels in the image plane: its
    round shape's centre, else
    the median of its seen points; ``located_by`` says which), and how it was timed."""

    stamp_ns: int
    t: float
    hand: str
    voxel: tuple[int, int, int]
    position: tuple[float, float, float]
    closest_ns: int  # Eq. 1's T_i
    contact: tuple[int, int]  # the hand's dwell (ns)
    rule: str  # how the moment was timed (detect.contact)
    window: tuple[float, float]  # s: the span the moment lies in
    located_by: str = "points"  # cylinder | sphere (the fitted shape's centre) | points (the seen points' median)
    existence_in: str = "voxel"  # voxel | place: what the existence probability was measured in (events.places)

    def to_doc(self) -> dict[str, Any]:
        return {"stamp_ns": self.stamp_ns, "t": self.t, "hand": self.hand, "voxel": list(self.voxel),
                "position": list(self.position), "closest_ns": self.closest_ns, "contact": list(self.contact),
                "rule": self.rule, "window": list(self.window), "located_by": self.located_by, "existence_in": self.existence_in}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> Event:
        return cls(int(d["stamp_ns"]), float(d["t"]), str(d["hand"]), _ijk(d["voxel"]), _xyz(d["position"]), int(d["closest_ns"]),
                   (int(d["contact"][0]), int(d["contact"][1])), str(d["rule"]), (float(d["window"][0]), float(d["window"][1])),
                   str(d.get("located_by", "points")), str(d.get("existence_in", "voxel")))

    @classmethod
    def of(cls, rec: Recording, c: Candidate) -> Event:
        stamp = c.event_ns
        where = c.centre if c.centre is not None else c.position
        return cls(stamp, pipeline.stamp_t(rec, stamp), c.hand, c.voxel, rec.reported(where),
                   c.stamp_ns, (c.contact_start_ns, c.contact_end_ns), c.rule,
                   (pipeline.stamp_t(rec, c.window_ns[0]), pipeline.stamp_t(rec, c.window_ns[1])), c.shape, c.where)


@dataclass(frozen=True)
class CandidateRow:
    """One grasp-release candidate (Eq. 1's T_i) as detect.json lists it; times in seconds from the start."""

    t: float
    stamp_ns: int
    voxel: tuple[int, int, int]
    hand: str
    distance: float  # m
    p_before: float
    p_after: float
    kind: str  # grasp | release | unrelated
    klass: str  # the target's detector class ("class" in the document)
    detections: int
    contact: tuple[float, float]

    def to_doc(self) -> dict[str, Any]:
        return {"t": self.t, "stamp_ns": self.stamp_ns, "voxel": list(self.voxel), "hand": self.hand, "distance": self.distance,
                "p_before": self.p_before, "p_after": self.p_after, "kind": self.kind, "class": self.klass,
                "detections": self.detections, "contact": list(self.contact)}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> CandidateRow:
        return cls(float(d["t"]), int(d["stamp_ns"]), _ijk(d["voxel"]), str(d["hand"]), float(d["distance"]), float(d["p_before"]),
                   float(d["p_after"]), str(d["kind"]), str(d["class"]), int(d["detections"]),
                   (float(d["contact"][0]), float(d["contact"][1])))

    @classmethod
    def of(cls, rec: Recording, c: Candidate, klass: str) -> CandidateRow:
        return cls(pipeline.stamp_t(rec, c.stamp_ns), c.stamp_ns, c.voxel, c.hand, round(c.distance_m, 4), round(c.p_before, 4),
                   round(c.p_after, 4), c.kind, klass, c.detections,
                   (pipeline.stamp_t(rec, c.contact_start_ns), pipeline.stamp_t(rec, c.contact_end_ns)))


@dataclass(frozen=True)
class StepEvents:
    """One step's grasp and release (None where not found), and why it has none (``missing``)."""

    object: Target
    grasp: Optional[Event]
    release: Optional[Event]
    missing: Optional[str] = None

    def to_doc(self) -> dict[str, Any]:
        return {"object": self.object.to_dict(), "grasp": self.grasp.to_doc() if self.grasp else None,
                "release": self.release.to_doc() if self.release else None, "missing": self.missing}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> StepEvents:
        return cls(Target.from_dict(d["object"]), Event.from_doc(d["grasp"]) if d.get("grasp") else None,
                   Event.from_doc(d["release"]) if d.get("release") else None,
                   str(d["missing"]) if d.get("missing") is not None else None)


@dataclass(frozen=True)
class Detected:
    """detect.json: the grasp-release FoA's result (paper III-B-3)."""

    inputs_sha256: str
    recording: str
    frame: str
    target: Target
    definition: str
    contact_rule: str
    grasp: Optional[Event]
    release: Optional[Event]
    candidates: tuple[CandidateRow, ...]
    closest_m: Optional[float]  # the nearest any hand tip came to the target
    steps: tuple[StepEvents, ...] = ()  # every step's events, in the instruction's order (grasp, release: the target's)
    foa_version: str = __version__

    def to_doc(self) -> dict[str, Any]:
        return {"foa_version": self.foa_version, "inputs_sha256": self.inputs_sha256, "recording": self.recording,
                "frame": self.frame, "target": self.target.to_dict(), "definition": self.definition,
                "contact_rule": self.contact_rule, "grasp": self.grasp.to_doc() if self.grasp else None,
                "release": self.release.to_doc() if self.release else None,
                "candidates": [c.to_doc() for c in self.candidates], "closest_m": self.closest_m,
                "steps": [st.to_doc() for st in self.steps]}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> Detected:
        return cls(str(d["inputs_sha256"]), str(d["recording"]), str(d["frame"]), Target.from_dict(d["target"]),
                   str(d["definition"]), str(d["contact_rule"]), Event.from_doc(d["grasp"]) if d["grasp"] else None,
                   Event.from_doc(d["release"]) if d["release"] else None,
                   tuple(CandidateRow.from_doc(c) for c in d["candidates"]), d.get("closest_m"),
                   tuple(StepEvents.from_doc(st) for st in d.get("steps") or ()), str(d.get("foa_version", "")))


def read_detected(folder: Path) -> Detected:
    """FOLDER/detect.json, checked against its schema."""
    path = folder / artifacts.DETECT_JSON
    try:
        return Detected.from_doc(artifacts.read_json(path, artifacts.DETECT_SCHEMA))
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise ArtifactError(f"{path}: a field is missing or malformed ({err}); rerun foa detect --force") from err


_DETECT_DEPS = (artifacts.SELECT_JSON, artifacts.SELECT_NPZ)


def detect_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> Detected:
    """detect.json: the grasp-release FoA (paper III-B-3). Raises DetectionError without both."""
    rec = pipeline.shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    selected = read_selected(folder)
    key = artifacts.digest("detect", selected.inputs_sha256, dataclasses.asdict(cfg.detect),
                           rec.fingerprint(), dataclasses.asdict(cfg.recording))
    path = folder / artifacts.DETECT_JSON
    if pipeline.fresh(folder, "detect", key, force, _DETECT_DEPS):
        detected = read_detected(folder)
    else:
        arrays = artifacts.read_npz(folder / artifacts.SELECT_NPZ, artifacts.SELECT_SCHEMA)
        if artifacts.npz_meta(arrays).get("inputs_sha256") != selected.inputs_sha256:
            raise ArtifactError(f"{folder / artifacts.SELECT_NPZ}: not written with {artifacts.SELECT_JSON} beside it "
                                "(another run); rerun foa select --force")
        masks = arrays["step_mask"] if "step_mask" in arrays else arrays["target_mask"][None, :]
        said = _said_ns(rec, folder, len(masks)) if cfg.detect.said_prior > 0 else None
        results, loc, tips = grasp_release_steps(rec, arrays, masks, cfg, said)
        steps = _step_events(rec, selected, results, cfg, arrays, masks)
        # The top level: the first step found whole, else the first whose object is seen (select.json's target).
        seen = [k for k, st in enumerate(steps) if not (selected.steps and selected.steps[k].missing)] or [0]
        top = next((k for k in seen if results[k].grasp and results[k].release), seen[0])
        result = results[top]
        klass = (selected.steps[top].target_class if selected.steps else None) or selected.target_class
        rows = tuple(CandidateRow.of(rec, c, klass) for c in sorted(result.candidates, key=lambda c: (c.stamp_ns, c.hand, c.voxel)))
        detected = Detected(key, rec.name, rec.env_frame, steps[top].object, DEFINITION, cfg.detect.contact,
                            Event.of(rec, result.grasp) if result.grasp else None,
                            Event.of(rec, result.release) if result.release else None, rows, _closest(loc, tips), steps)
        artifacts.write_json(path, artifacts.DETECT_SCHEMA, detected.to_doc())
        pipeline.record(folder, "detect", key, (artifacts.DETECT_JSON,), _DETECT_DEPS, config_sha256=cfg.digest("recording", "detect"))
    require_events(recording, detected, cfg)
    return detected


def grasp_release(rec: Recording, arrays: dict[str, Any], mask: NDArray[np.bool_],
                  cfg: Config) -> tuple[GraspRelease, Locations, dict[str, NDArray[np.float64]]]:
    """Eq. 1's candidates over the detections ``mask`` of a detections or select table, and the choice among them;
    with the target's locations and the hand tips. A round shape stands on the vertical, so it is fitted only where
    up is known (Recording.levelling: the world's z, or the IMU's gravity)."""
    results, loc, tips = grasp_release_steps(rec, arrays, mask[None, :], cfg)
    return results[0], loc, tips


def _said_ns(rec: Recording, folder: Path, steps: int) -> Optional[list[Optional[int]]]:
    """When each step was said (parse.json's said_t, stamps), where the transcript came as several messages."""
    said = read_parsed(folder).said_t
    if said is None or len(said) != steps:
        return None
    return [None if t is None else rec.start_ns + int(round(t * 1e9)) for t in said]


def grasp_release_steps(rec: Recording, arrays: dict[str, Any], masks: NDArray[np.bool_], cfg: Config,
                        said_ns: Optional[list[Optional[int]]] = None) -> tuple[list[GraspRelease], Locations, dict[str, NDArray[np.float64]]]:
    """:func:`grasp_release` for each step's detections (``masks``: steps x detections), the steps' events
    assigned jointly in time order (events.choose_sequence; ``said_ns``: when each step was said, its soft
    prior); the locations are the first step's with any."""
    skeleton = rec.skeleton()
    tips = {"left": skeleton.joint(cfg.recording.handtip_left), "right": skeleton.joint(cfg.recording.handtip_right)}
    level = rec.levelling
    shape = cfg.select.shape if level is not None else None
    # One object's steps share their detections (a book taken up twice; the no-FoA baseline's every step): its
    # locations and candidates are found once.
    found: dict[bytes, tuple[Locations, list[Candidate]]] = {}
    for mask in masks:
        if mask.tobytes() not in found:
            loc = locations(arrays, mask, cfg.select.measure.voxel_size_m, cfg.detect)
            found[mask.tobytes()] = (loc, candidates(loc, arrays["frame_stamp_ns"], skeleton.stamps_ns, tips, cfg.detect, shape,
                                                     level, len(masks)) if mask.any() else [])
    per_step = [found[mask.tobytes()] for mask in masks]
    loc = next((loc for (loc, _), mask in zip(per_step, masks) if mask.any()), per_step[-1][0])
    return choose_sequence([c for _, c in per_step], cfg.detect, said_ns), loc, tips


def _out_of_view(rec: Recording, arrays: dict[str, Any], mask: NDArray[np.bool_], grasps: list[Scored],
                 releases: list[Scored], name: str, lacking: str, cfg: Config) -> str:
    """Why the camera could not show the missing event, where the target's detections say, in parentheses ("" where
    they do not): no grasp, and the target seen in fewer than ``existence_threshold`` of the frames before its
    best-evidenced release (it stood out of view: behind the demonstrator or another object); no release, and
    seen that seldom after its best-evidenced grasp (put down out of view: an object at rest stays seen). A
    share of the frames, so that a stray detection far off does not make it seen. ``grasps``, ``releases``: the
    step's events (:func:`events`)."""
    frames = arrays["frame_stamp_ns"]
    seen = np.isin(frames, arrays["stamp_ns"][mask])
    notes = []

    def rarely(where: NDArray[np.bool_]) -> Optional[str]:
        n = int(where.sum())
        return f"{int(seen[where].sum())} of the {n} frames" if n and seen[where].mean() < cfg.detect.existence_threshold else None

    if "grasp" in lacking and releases:
        put = max(releases, key=lambda e: e[1])[0].contact_start_ns  # the best-evidenced release
        if k := rarely(frames < put):
            notes.append(f"the {name} is seen in {k} before it was put down at {pipeline.stamp_t(rec, put):.1f} s: "
                         "where it stood, it was not seen")
    if "release" in lacking and grasps:
        taken = max(grasps, key=lambda e: e[1])[0].contact_end_ns
        if k := rarely(frames > taken):
            notes.append(f"the {name} is seen in {k} after it was taken at {pipeline.stamp_t(rec, taken):.1f} s: "
                         "where it was put, it was not seen")
    return f" ({'; '.join(notes)})" if notes else ""


def _step_events(rec: Recording, selected: Selected, results: list[GraspRelease], cfg: Config,
                 arrays: dict[str, Any], masks: NDArray[np.bool_]) -> tuple[StepEvents, ...]:
    """Each step's events as detect.json lists them, with why a step has none."""
    out = []
    for k, result in enumerate(results):
        st = selected.steps[k] if k < len(selected.steps) else None
        obj = st.object if st is not None else selected.target
        missing = st.missing if st is not None else None
        if missing is None and not (result.grasp and result.release):
            grasps, releases = events(result.candidates, cfg.detect)
            if len(results) > 1 and pairs(grasps, releases, cfg.detect):
                missing = "its grasps and releases all overlap another step's in time"
            else:
                lacking = " and ".join(n for n, e in (("grasp", grasps or result.grasp), ("release", releases or result.release)) if not e) \
                    or "grasp and release of one hand in order"
                missing = f"no {lacking} among {len(result.candidates)} candidates" + _out_of_view(
                    rec, arrays, masks[k], grasps, releases, obj.name, lacking, cfg)
        out.append(StepEvents(obj, Event.of(rec, result.grasp) if result.grasp else None,
                              Event.of(rec, result.release) if result.release else None, missing))
    return tuple(out)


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


def require_events(recording: Path, detected: Detected, cfg: Config) -> tuple[Event, Event]:
    """The grasp and the release; DetectionError, saying why, without both."""
    if detected.grasp and detected.release:
        return detected.grasp, detected.release
    if not detected.candidates:
        raise DetectionError(f"{recording}: no hand comes within {cfg.detect.max_hand_distance_m} m of the target "
                             f"(closest: {detected.closest_m} m); check the skeleton and the target")
    missing = " and ".join(k for k, e in (("grasp", detected.grasp), ("release", detected.release)) if not e)
    # The target's step says why, where the camera could not show it (_out_of_view).
    why = next((m.group(1) for st in detected.steps if st.object == detected.target and st.missing
                and (m := re.search(r" candidates \((.+)\)$", st.missing))), None)
    raise DetectionError(f"{recording}: no {missing} found among {len(detected.candidates)} candidates (see detect.json); "
                         + (why or "the target's existence probability never changed as a grasp or release would"))
