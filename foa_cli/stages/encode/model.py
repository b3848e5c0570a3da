"""The task model (paper III-C): task templates filled from the verbal FoA, and the encoder that fills them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from foa_cli import __version__
from foa_cli.config import EncodeConfig
from foa_cli.geometry import Array
from foa_cli.stages.detect.stage import Detected, Event, StepEvents
from foa_cli.stages.encode.templates import position_parameters
from foa_cli.stages.parse.parser import ParseResult, Target


@dataclass(frozen=True)
class Where:
    """Where and when the hand held the target: a grasp or a release (env frame, m; seconds from the start)."""

    stamp_ns: int
    t: float
    location: tuple[int, int, int]  # the voxel
    position: tuple[float, float, float]

    def to_doc(self) -> dict[str, Any]:
        return {"stamp_ns": self.stamp_ns, "t": self.t, "location": list(self.location), "position": list(self.position)}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> Where:
        loc, pos = d["location"], d["position"]
        return cls(int(d["stamp_ns"]), float(d["t"]), (int(loc[0]), int(loc[1]), int(loc[2])),
                   (float(pos[0]), float(pos[1]), float(pos[2])))

    @classmethod
    def of(cls, event: Event) -> Where:
        return cls(event.stamp_ns, event.t, event.voxel, event.position)


@dataclass(frozen=True)
class Task:
    """One task of the instruction: its template (type), the verbs that said it, and its object; the task on the
    target is filled with the hand, the grasp, the release and the template's position parameters."""

    type: str
    verbs: tuple[str, ...]
    object: Optional[Target]
    hand: Optional[str] = None
    grasp: Optional[Where] = None
    release: Optional[Where] = None
    parameters: dict[str, Any] = field(default_factory=dict)  # pick-place: waypoints; rotate-linkage: circle; slide: direction, distance

    def to_doc(self) -> dict[str, Any]:
        doc: dict[str, Any] = {"type": self.type, "verbs": list(self.verbs), "object": self.object.to_dict() if self.object else None}
        if self.grasp is not None and self.release is not None:
            doc.update(hand=self.hand, grasp=self.grasp.to_doc(), release=self.release.to_doc(), **self.parameters)
        return doc

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> Task:
        obj = Target.from_dict(d["object"]) if d.get("object") else None
        if "grasp" not in d:
            return cls(str(d["type"]), tuple(d["verbs"]), obj)
        params = {k: v for k, v in d.items() if k not in ("type", "verbs", "object", "hand", "grasp", "release")}
        return cls(str(d["type"]), tuple(d["verbs"]), obj, str(d["hand"]), Where.from_doc(d["grasp"]),
                   Where.from_doc(d["release"]), params)


@dataclass(frozen=True)
class TaskModel:
    """task_model.yaml: the instruction's tasks, in its order, in the environment frame."""

    inputs_sha256: str
    recording: str
    instruction: str
    frame: str
    tasks: tuple[Task, ...]
    foa_version: str = __version__
    units: str = "m"  # px in the image plane (a recording without depth): x, y the colour image's pixels, z 0

    def to_doc(self, schema: str) -> dict[str, Any]:
        doc = {"schema": schema, "foa_version": self.foa_version, "inputs_sha256": self.inputs_sha256,
               "recording": self.recording, "instruction": self.instruction, "frame": self.frame}
        if self.units != "m":
            doc.update(units=self.units, note=IMAGE_PLANE_NOTE)
        return {**doc, "tasks": [t.to_doc() for t in self.tasks]}

    @classmethod
    def from_doc(cls, d: dict[str, Any]) -> TaskModel:
        return cls(str(d["inputs_sha256"]), str(d["recording"]), str(d["instruction"]), str(d["frame"]),
                   tuple(Task.from_doc(t) for t in d["tasks"]), str(d.get("foa_version", "")), str(d.get("units", "m")))


IMAGE_PLANE_NOTE = ("image plane: positions and waypoints are pixels of the colour image (z 0), with no depth; a robot "
                    "needs them lifted to 3D (a depth camera, or a known table plane and the camera's calibration)")


def task_list(parsed: ParseResult) -> list[Task]:
    """The instruction's tasks, not yet filled: its steps (parser.steps_of), in the order they begin."""
    return [Task(st.type, st.verbs, st.object) for st in parsed.steps]


def step_events(detected: Detected) -> tuple[StepEvents, ...]:
    """The steps' events of detect.json; one written before steps were: its grasp and release, the target's."""
    return detected.steps or (StepEvents(detected.target, detected.grasp, detected.release),)


def encode(parsed: ParseResult, detected: Detected, paths: dict[int, Array], cfg: EncodeConfig,
           inputs_sha256: str, plane_scale: Optional[float] = None) -> TaskModel:
    """The task model: the parse's steps as tasks, each filled with its step's grasp-release FoA and the hand's
    path between grasp and release (``paths`` by step index, env frame, m); a step without both stays unfilled.
    With ``plane_scale`` (an image-plane recording's metres per pixel) every position, the path and the waypoint
    spacing are in pixels."""
    spacing, units = cfg.waypoint_spacing_m, "m"
    if plane_scale is not None:  # (the events are in pixels already: detect.json's)
        paths = {k: np.column_stack([p[:, :2] / plane_scale, np.zeros(len(p))]) for k, p in paths.items()}
        spacing, units = spacing / plane_scale, "px"
    events = step_events(detected)
    tasks: list[Task] = []
    for k, task in enumerate(task_list(parsed)):
        st = events[k] if k < len(events) and detected.steps else None
        if st is None and not detected.steps and task.object is not None and task.object.name == detected.target.name \
                and not any(t.grasp for t in tasks):
            st, k = events[0], 0  # detect.json of one target: its first task
        if st is not None and st.grasp is not None and st.release is not None and k in paths:
            task = dataclasses.replace(task, hand=st.grasp.hand, grasp=Where.of(st.grasp), release=Where.of(st.release),
                                       parameters=position_parameters(task.type, paths[k], spacing))
        tasks.append(task)
    return TaskModel(inputs_sha256, detected.recording, parsed.text, detected.frame, tuple(tasks), units=units)
