"""The instruction-free half of the object selector: detect and measure every object.

Runs once per recording and detector; the result (detections.npz) does not
depend on the instruction, so changing the instruction reruns only the
filtering in select.py.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli import detectors
from foa_cli.config import Config, LookConfig
from foa_cli.detectors import Box, overlap
from foa_cli.errors import RecordingError
from foa_cli.geometry import Array, apply, invert
from foa_cli.recording.reader import Recording
from foa_cli.recording.types import NUM_JOINTS, Frame, Skeleton
from foa_cli.stages.select.measure import UNMEASURED, body_points, measure, silhouette_sides

Progress = Optional[Callable[[int], None]]


@dataclass
class DetectionTable:
    """Every detection of a recording with its measurement, as column arrays."""

    stamp_ns: NDArray[np.int64]
    class_id: NDArray[np.str_]
    score: NDArray[np.float64]
    box: NDArray[np.float64]  # N x 4: cx, cy, w, h (pixels)
    color: NDArray[np.str_]
    xyz: NDArray[np.float64]  # N x 3, env frame, NaN without depth
    n_points: NDArray[np.int64]
    extent: NDArray[np.float64]
    occ_det: NDArray[np.int64]  # M: detection index of each occupied voxel
    occ_voxel: NDArray[np.int64]  # M x 3
    occ_count: NDArray[np.int64]  # M
    occ_centroid: NDArray[np.float64]  # M x 3
    surf_det: NDArray[np.int64]  # S: detection index of each surface point
    surf_xyz: NDArray[np.float32]  # S x 3, env frame: a sample of each detection's depth points
    cam_xyz: NDArray[np.float64]  # N x 3: the camera's origin (env frame) when each detection was seen
    frame_stamp_ns: NDArray[np.int64]  # every frame the detector looked at

    def arrays(self) -> dict[str, NDArray[Any]]:
        return dict(self.__dict__)

    @classmethod
    def from_arrays(cls, data: dict[str, NDArray[Any]]) -> DetectionTable:
        return cls(**{k: data[k] for k in cls.__dataclass_fields__})


def _hands_px(rec: Recording, poses: Array, cam_T_env: NDArray[np.float64]) -> NDArray[np.float64]:
    """The hand tips of ``poses`` (B x 32 x 3) in colour pixels."""
    tips = poses[:, [rec.cfg.handtip_left, rec.cfg.handtip_right]].reshape(-1, 3)
    pts = tips[np.all(np.isfinite(tips), axis=1)]
    return rec.camera.project(apply(cam_T_env, pts)) if len(pts) else np.zeros((0, 2))


_BODY = "person"  # the demonstrator's own box holds their hands: never a reason to look


def inner_boxes(box: Box, boxes: list[Box], share: float) -> Array:
    """The boxes of other objects inside ``box`` (K x 4: cx, cy, w, h): of another class, their centre within it,
    their area at most ``share`` of its own (a cup before a microwave, a bottle on a table)."""
    out = [(b.cx, b.cy, b.w, b.h) for b in boxes
           if b is not box and b.class_id != box.class_id and b.w * b.h <= share * box.w * box.h
           and abs(b.cx - box.cx) <= box.w / 2 and abs(b.cy - box.cy) <= box.h / 2]
    return np.array(out, dtype=np.float64).reshape(-1, 4)


def overlapping_boxes(box: Box, boxes: list[Box], area: float, max_iou: float) -> Array:
    """The boxes of other detections that overlap ``box`` (K x 4: cx, cy, w, h) and may stand in front of it:
    of another class (a detector's looser second box of the same object is the object), not the demonstrator's,
    at most ``area`` times its area (a table's box that runs under a cup toward the camera is nearer where it
    covers the cup, and hides nothing of it), and overlapping it by less than ``max_iou`` (intersection over
    union): a box that much the same is the same object under another class (COCO's SSD boxes an orange as a
    sports ball too), nearer than the background beside it as the object is. select.measure.in_front judges by
    depth; ``area`` 0: none."""
    if area <= 0:
        return np.zeros((0, 4), dtype=np.float64)
    out = [(b.cx, b.cy, b.w, b.h) for b in boxes
           if b is not box and b.class_id not in (_BODY, box.class_id) and b.w * b.h <= area * box.w * box.h
           and 0 < overlap(b, box) < max_iou]
    return np.array(out, dtype=np.float64).reshape(-1, 4)


def near_box(hands_px: NDArray[np.float64], boxes: list[Box], size: tuple[int, int], cfg: LookConfig,
             classes: Optional[frozenset[str]] = None) -> Optional[bool]:
    """Whether a hand tip's pixel lies in one of ``boxes`` (of ``classes``, when given: the ones the target may be),
    scaled by ``near_scale`` about its centre: None when in none, True when in a large one (``coarse_share`` of
    the frame's width or height), False when in small ones only."""
    near: Optional[bool] = None
    if not len(hands_px):
        return near
    for b in boxes:
        if b.score < cfg.near_score or b.class_id == _BODY or (classes is not None and b.class_id not in classes):
            continue
        half = 0.5 * cfg.near_scale * np.array([b.w, b.h])
        if bool(np.any(np.all(np.abs(hands_px - np.array([b.cx, b.cy])) <= half, axis=1))):
            if b.w >= cfg.coarse_share * size[0] or b.h >= cfg.coarse_share * size[1]:
                return True
            near = False
    return near


def remembered(recent: list[tuple[int, list[Box]]], stamp_ns: int, cfg: LookConfig) -> list[tuple[int, list[Box]]]:
    """Of the frames looked at (stamp, boxes), those within ``remember_s`` of ``stamp_ns``: their boxes count for
    :func:`near_box` (a detector's score flickers; one look without the target's box must not leave a reaching hand
    unwatched). The last frame looked at is kept however old."""
    keep_ns = int(cfg.remember_s * 1e9)
    return [(t, b) for t, b in recent if stamp_ns - t <= keep_ns] or recent[-1:]


def worth_a_look(stamp_ns: int, last_ns: Optional[int], near: Optional[bool], last_near: Optional[tuple[int, bool]],
                 cfg: LookConfig) -> Optional[bool]:
    """Whether a network detector looks at the frame at ``stamp_ns`` (select.measure.look), and how.

    With every pass when it has not looked for ``every_s`` (``last_ns``: when
    it last did). Also where a hand is near an object it found in the frames
    it looked at within ``remember_s`` (``near``, from :func:`near_box`): where and when a
    manipulation can begin; with the coarse passes only when that object is
    large, since they are for objects too large for the native pass. And so
    for ``linger_s`` after a hand was last near (``last_near``: when, and
    whether a large one): a released object is seen where the hand left it.
    Returns None (no look), True (every pass) or False (the native pass).
    """
    if cfg.every_s <= 0 or last_ns is None or stamp_ns - last_ns >= int(cfg.every_s * 1e9) - 1_000_000:
        return True
    if near is not None:
        return near
    if last_near is not None and stamp_ns - last_near[0] <= int(cfg.linger_s * 1e9):
        return last_near[1]
    return None


def _poses(rec: Recording, skeleton: Optional[Skeleton], frame: Frame, gap: int) -> Array:
    """The bodies at the frame's stamp: every tracked body's, from the one pass; else the followed body's."""
    if frame.bodies is not None:
        return frame.bodies
    if skeleton is None:
        return np.zeros((0, NUM_JOINTS, 3))
    return skeleton.pose_at(frame.stamp_ns, gap)[None]


def measure_recording(rec: Recording, cfg: Config, detector: str, progress: Progress = None,
                      classes: Optional[frozenset[str]] = None) -> DetectionTable:
    """Detect every object in every frame looked at (a network detector's: :func:`worth_a_look`; recorded
    detections: every frame) and measure colour and 3D (paper III-B-2); with ``classes``, the 3D of those classes'
    detections only (the others: their box alone; the FoA never asks their colour), and only their boxes are a
    reason to look."""
    rec.dropped.clear()  # counts of this pass only
    cam = rec.camera
    u, v = np.meshgrid(np.arange(cam.width, dtype=np.float64), np.arange(cam.height, dtype=np.float64))
    rx, ry = cam.pixel_rays(u, v)
    rays = np.stack([rx, ry], axis=-1)
    floor = cfg.select.measure.min_score
    found = detectors.make(detector, rec, cfg, floor)
    crops = detector == "ssd-coco" and cfg.select.measure.ssd.hand_crops  # only ssd-coco looks around the hands
    scheduled = detectors.kind(detector).network and cfg.select.measure.look.every_s > 0
    last_ns: Optional[int] = None
    recent: list[tuple[int, list[Box]]] = []  # the frames looked at within look.remember_s, and their boxes
    last_near: Optional[tuple[int, bool]] = None  # when a hand was last near a box, and whether a large one
    # The recording's own skeleton comes with each frame, from the pass that reads the frames; MediaPipe's is
    # found first, in a pass of its own.
    skeleton = None if rec.skeleton_from_topic() else _optional_skeleton(rec)
    gap = int(cfg.recording.skeleton_max_gap_s * 1e9)
    level = None if rec.image_plane else rec.levelling
    up = None if level is None else level[2]  # the environment frame's up: the levelling's third row
    rows: list[tuple[Any, ...]] = []
    occ: list[tuple[int, Any, Any, Any]] = []
    surf: list[tuple[int, Any]] = []
    frames: list[int] = []

    def look(frame: Frame, env_T_cam: NDArray[np.float64], poses: Array, hands: NDArray[np.float64], coarse: bool) -> list[Box]:
        frames.append(frame.stamp_ns)
        boxes = found.detect(frame, hands if crops else np.zeros((0, 2)), coarse)
        body: Optional[Array] = None  # the bodies' points, made when a box is first measured in 3D
        kept = [b for b in boxes if b.score >= floor]
        for box in boxes:
            if box.score < floor:
                continue
            points_too = classes is None or box.class_id in classes
            if points_too and body is None and len(poses) and not rec.image_plane:  # (in the plane a hand covers what it holds)
                body = np.concatenate([body_points(p) for p in poses])
            m = measure(frame.colour, frame.depth_m, rays, np.array([box.cx, box.cy, box.w, box.h]), env_T_cam,
                        float(cam.k[0, 0]), cfg.select.measure, body, inner_boxes(box, kept, cfg.select.measure.inner_share),
                        up, overlapping_boxes(box, kept, cfg.select.measure.occluder_area,
                                          cfg.select.measure.occluder_max_iou) if frame.depth_m is not None else None) \
                if points_too else UNMEASURED
            if rec.image_plane and cfg.select.measure.plane_cells == "sides":
                m = silhouette_sides(m, cfg.detect.min_voxel_points)
            occ.append((len(rows), m.voxels, m.voxel_counts, m.voxel_centroids))
            surf.append((len(rows), m.surface))
            rows.append((frame.stamp_ns, box.class_id, box.score, (box.cx, box.cy, box.w, box.h), m.color, m.xyz, m.n_points, m.extent,
                         env_T_cam[:3, 3]))
        return boxes

    skipped: Optional[tuple[Frame, NDArray[np.float64], Array, NDArray[np.float64]]] = None
    for i, frame in enumerate(_frames(rec)):
        env_T_cam = rec.camera_pose(frame)
        if frame.bodies is None and skeleton is None and rec.skeleton_from_topic() and i == 0:
            skeleton = _optional_skeleton(rec)  # frames not from a pass: the skeleton was read before
        poses = _poses(rec, skeleton, frame, gap)
        hands = _hands_px(rec, poses, invert(env_T_cam)) if crops or scheduled else np.zeros((0, 2))
        coarse: Optional[bool] = True
        if scheduled:
            recent = remembered(recent, frame.stamp_ns, cfg.select.measure.look)
            boxes = [b for _, bs in recent for b in bs]
            near = near_box(hands, boxes, (cam.width, cam.height), cfg.select.measure.look, classes)
            coarse = worth_a_look(frame.stamp_ns, last_ns, near, last_near, cfg.select.measure.look)
            if coarse is None and rec.image_plane:  # every frame, with the native pass at least: in the image
                coarse = False  # plane the boxes are all there is to go on (the paper's 2D run looked at every frame)
            last_near = (frame.stamp_ns, near) if near is not None else last_near
        if coarse is None:
            skipped = (frame, env_T_cam, poses, hands)
        else:
            last_ns, skipped = frame.stamp_ns, None
            recent.append((frame.stamp_ns, look(frame, env_T_cam, poses, hands, coarse)))
        if progress:
            progress(i + 1)
    if skipped is not None:  # the last frame is always looked at: the existence after a release late in the recording needs it
        look(*skipped, True)
    return _table(rows, occ, surf, frames)


def _optional_skeleton(rec: Recording) -> Optional[Skeleton]:
    try:
        return rec.skeleton() if rec.has("skeleton") else None
    except RecordingError:
        return None


def _frames(rec: Recording) -> Iterator[Frame]:
    cam = rec.camera
    for frame in rec.frames():
        if frame.colour.shape[:2] != (cam.height, cam.width):
            raise RecordingError(f"{rec.path}: colour images are {frame.colour.shape[1]}x{frame.colour.shape[0]}, "
                                 f"the camera info says {cam.width}x{cam.height}; record the info of this stream")
        yield frame


def _table(rows: list[tuple[Any, ...]], occ: list[tuple[int, Any, Any, Any]], surf: list[tuple[int, Any]],
           frames: list[int]) -> DetectionTable:
    n = len(rows)
    col = list(zip(*rows)) if rows else [()] * 9
    counts = [len(c) for _, _, c, _ in occ]
    return DetectionTable(
        stamp_ns=np.array(col[0], dtype=np.int64), class_id=np.array(col[1], dtype="<U32").reshape(n),
        score=np.array(col[2], dtype=np.float64), box=np.array(col[3], dtype=np.float64).reshape(n, 4),
        color=np.array(col[4], dtype="<U8").reshape(n), xyz=np.array(col[5], dtype=np.float64).reshape(n, 3),
        n_points=np.array(col[6], dtype=np.int64), extent=np.array(col[7], dtype=np.float64),
        occ_det=np.repeat(np.array([d for d, *_ in occ], dtype=np.int64), counts) if occ else np.zeros(0, np.int64),
        occ_voxel=np.concatenate([v for _, v, _, _ in occ]).astype(np.int64).reshape(-1, 3) if occ else np.zeros((0, 3), np.int64),
        occ_count=np.concatenate([c for _, _, c, _ in occ]).astype(np.int64) if occ else np.zeros(0, np.int64),
        occ_centroid=np.concatenate([p for *_, p in occ]).reshape(-1, 3) if occ else np.zeros((0, 3)),
        surf_det=np.repeat(np.array([d for d, _ in surf], dtype=np.int64), [len(p) for _, p in surf]) if surf else np.zeros(0, np.int64),
        surf_xyz=np.concatenate([p for _, p in surf]).astype(np.float32).reshape(-1, 3) if surf else np.zeros((0, 3), np.float32),
        cam_xyz=np.array(col[8], dtype=np.float64).reshape(n, 3),
        frame_stamp_ns=np.array(frames, dtype=np.int64),
    )
