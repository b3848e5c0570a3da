"""One pass over a recording: the frames, and the skeleton, /tf and recorded detections from the same read.

The small topics sit in the same chunks as the images, so reading them alone
decompresses the whole file. The pass reads every topic once, in log-time
order. It builds the skeleton, the transforms and the detections as they
come, and holds each colour frame (a short lag, at most ``HOLD_NS`` of log
time) until those streams have passed its stamp. So a frame comes out with
what the select stage needs at its stamp: the camera's pose
(``env_T_cam``), the pose of every tracked body, and the recorded boxes near
it. When the pass ends, the recording keeps all it read, and the later stages
read nothing again.
"""

from __future__ import annotations

import bisect
from collections import deque
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, Optional

import numpy as np

from foa_cli.recording import decode
from foa_cli.recording.records import RawMessage
from foa_cli.recording.skeleton import Bodies
from foa_cli.recording.tf import TfBuffer
from foa_cli.recording.types import IMAGE_PLANE, Detection, Frame

if TYPE_CHECKING:
    from foa_cli.recording.reader import Recording

HOLD_NS = 1_000_000_000  # a frame waits at most 1 s of log time for its depth, skeleton, transforms and boxes
BOXES_NS = 250_000_000  # recorded boxes handed with a frame: those within 0.25 s of its stamp


class Pass:
    """The frames of a recording, paired with their depth. ``live``: the small topics have not been read, so they
    are read in the same pass, and what the dense ones (skeleton, /tf, detections) have given so far is its state."""

    def __init__(self, rec: Recording, live: bool) -> None:
        self.rec = rec
        roles = rec.roles
        self.live = live
        self.colour = rec.topic("colour")
        self.depth = roles["depth"].topic
        self.skeleton = roles["skeleton"].topic if live and rec.skeleton_from_topic() else None
        self.tf_topic = roles["tf"].topic if live else None
        self.detections_topic = roles["detections"].topic if live else None
        self.camera_info = roles["camera_info"].topic
        self.small = rec.small_topics() if live else set()
        self.cache: dict[str, list[RawMessage]] = {t: [] for t in self.small}
        self.tf = rec.static_tf() if live else TfBuffer()
        self.tf_latest = -(2**62)
        self.bodies = Bodies()
        self.boxes: list[Detection] = []
        self.box_stamps: list[int] = []
        self.box_latest = -(2**62)
        self.gap = int(rec.cfg.skeleton_max_gap_s * 1e9)

    def frames(self) -> Iterator[Frame]:
        rec, colour_t, depth_t = self.rec, self.colour, self.depth
        compressed = rec.colour_compressed()
        tol = int(rec.cfg.depth_pair_tolerance_s * 1e9)
        colours: deque[tuple[int, int, Any]] = deque()
        depths: deque[tuple[int, Any]] = deque()
        last_depth = -(2**62)
        topics = {colour_t} | ({depth_t} if depth_t else set()) | set(self.small)
        log = 0
        for raw in rec.raw_messages(topics):
            log = raw.log_time_ns
            if raw.topic in self.cache:  # a small topic (never colour or depth)
                self._small(raw)
                while colours and self._ready(colours[0], depth_t, last_depth, tol, log):
                    yield from self._emit(colours.popleft(), depths, tol, compressed)
                continue
            msg = rec.decoder.decode(raw)
            if msg is None:
                continue
            stamp = decode.stamp_ns(msg.header)
            if raw.topic == colour_t:
                colours.append((stamp, raw.log_time_ns, msg))
            else:
                depths.append((stamp, msg))
                last_depth = max(last_depth, stamp)
            while colours and self._ready(colours[0], depth_t, last_depth, tol, log):
                yield from self._emit(colours.popleft(), depths, tol, compressed)
        while colours:
            yield from self._emit(colours.popleft(), depths, tol, compressed)
        if self.live:
            self._finish()

    def _ready(self, item: tuple[int, int, Any], depth_t: Optional[str], last_depth: int, tol: int, log: int) -> bool:
        stamp, logged, _ = item
        if log - logged > HOLD_NS:
            return True
        return ((depth_t is None or stamp + tol < last_depth)
                and (self.skeleton is None or self.bodies.latest >= stamp)
                and (self.tf_topic is None or self.tf_latest >= stamp)
                and (self.detections_topic is None or self.box_latest > stamp + BOXES_NS))

    def _small(self, raw: RawMessage) -> None:
        """A message of a small topic: kept for the recording, and decoded now when the frames need it."""
        rec = self.rec
        if raw.topic == self.skeleton:
            for joints in rec.marker_joints([raw]):
                self.bodies.add(joints)
            return  # the skeleton is built from the bodies at the end; its raw bytes are not kept
        kept = self.cache[raw.topic]
        if raw.topic not in (self.tf_topic, self.detections_topic) and (raw.topic != self.camera_info or len(kept) < 64):
            kept.append(raw)  # (what is decoded here is kept decoded, not as bytes too; of the intrinsics, the first)
        if raw.topic == self.tf_topic:
            msg = rec.decoder.decode(raw)
            if msg is not None:
                for tr in msg.transforms:
                    p, q = tr.transform.translation, tr.transform.rotation
                    stamp = decode.stamp_ns(tr.header)
                    self.tf.add(tr.header.frame_id, tr.child_frame_id, stamp, np.array([p.x, p.y, p.z]),
                                np.array([q.x, q.y, q.z, q.w]), False)
                    self.tf_latest = max(self.tf_latest, stamp)
        elif raw.topic == self.detections_topic:
            msg = rec.decoder.decode(raw)
            if msg is not None:
                self.box_latest = max(self.box_latest, decode.stamp_ns(msg.header))  # (an empty array moves it too)
                for d in decode.detections(msg):
                    i = bisect.bisect_right(self.box_stamps, d.stamp_ns)
                    self.box_stamps.insert(i, d.stamp_ns)
                    self.boxes.insert(i, d)
                    self.box_latest = max(self.box_latest, d.stamp_ns)

    def _emit(self, item: tuple[int, int, Any], depths: deque[tuple[int, Any]], tol: int, compressed: bool) -> Iterator[Frame]:
        rec = self.rec
        frame = pair(rec, item, depths, tol, compressed)
        if frame is None or not self.live:
            yield from (frame,) if frame is not None else ()
            return
        if "env_frame" not in rec.__dict__:
            rec.__dict__["env_frame"] = rec.env_frame_in(self.tf)
        try:
            frame.env_T_cam = self.tf.lookup(rec.env_frame, frame.frame_id, frame.stamp_ns)
        except KeyError:  # rec.camera_pose asks TF then, and says what is missing
            pass
        if self.skeleton is not None:
            frame.bodies = self.bodies.poses_at(rec, self.tf, frame.stamp_ns, self.gap)
        if self.detections_topic is not None:
            lo = bisect.bisect_left(self.box_stamps, frame.stamp_ns - BOXES_NS)
            hi = bisect.bisect_right(self.box_stamps, frame.stamp_ns + BOXES_NS)
            frame.recorded = tuple(self.boxes[lo:hi])
        yield frame

    def _finish(self) -> None:
        """Hand the recording what the pass read: its small topics, transforms, detections and skeleton."""
        rec = self.rec
        decoded = (self.tf_topic, self.detections_topic)
        rec.keep_small({t: raws for t, raws in self.cache.items() if t not in decoded}, self.tf, self.boxes)
        if self.skeleton is not None and self.bodies.rows:  # (none: the skeleton's reader will say so, when asked)
            if self.bodies.not_finite:
                rec.dropped["skeleton joint not finite"] += self.bodies.not_finite
            rec.keep_skeleton(self.bodies.skeleton(rec, self.tf, self.skeleton, rec.cfg.body_id))


def pair(rec: Recording, item: tuple[int, int, Any], depths: deque[tuple[int, Any]], tol: int,
         compressed: bool) -> Optional[Frame]:
    """A colour image (stamp, log time, message) as a Frame with the depth image nearest in stamp, within ``tol``.

    A colour image that cannot be decoded is dropped and counted; a depth image of another size than the colour
    image is left out and counted.
    """
    stamp, _, msg = item
    while depths and depths[0][0] < stamp - tol:
        depths.popleft()
    try:
        colour = decode.compressed_image(msg) if compressed else decode.colour_image(msg)
    except decode.BadImage as err:
        rec.dropped[f"colour frame dropped: {err}"] += 1
        return None
    depth = None
    near = [(abs(s - stamp), i) for i, (s, _) in enumerate(depths) if abs(s - stamp) <= tol]
    if rec.image_plane:  # every pixel at the plane's unit depth (Recording.camera)
        return Frame(stamp, colour, _unit_depth(colour.shape[:2]), IMAGE_PLANE)
    if near:
        _, i = min(near)
        try:
            depth = decode.depth_image(depths[i][1])
        except decode.BadImage as err:
            rec.dropped[f"depth image dropped: {err}"] += 1
        if depth is not None and depth.shape != colour.shape[:2]:
            rec.dropped["depth image of another size than the colour image"] += 1
            depth = None
    else:
        rec.dropped["colour frame without depth within tolerance"] += 1
    return Frame(stamp, colour, depth, str(msg.header.frame_id).lstrip("/"))


_UNIT: dict[tuple[int, int], Any] = {}


def _unit_depth(shape: tuple[int, int]) -> Any:
    """A read-only image of ones (one per size, shared by every frame)."""
    if shape not in _UNIT:
        ones = np.ones(shape, np.float32)
        ones.flags.writeable = False
        _UNIT[shape] = ones
    return _UNIT[shape]
