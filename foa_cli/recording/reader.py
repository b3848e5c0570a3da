"""A recording: one MCAP file or a rosbag2 folder, read streaming as typed data.

Positions come out in one environment frame through the TF tree; times are
header stamps (capture time) in integer nanoseconds, with ``t`` in seconds
from the recording's first message.
"""

from __future__ import annotations

import hashlib
import struct
from collections import Counter, deque
from collections.abc import Iterator
from functools import cached_property
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli.config import RecordingConfig
from foa_cli.errors import RecordingError
from foa_cli.geometry import apply
from foa_cli.recording import decode, fastcdr, mcapio
from foa_cli.recording.files import file_fingerprint, recording_files, recording_name
from foa_cli.recording.prefetch import prefetched
from foa_cli.recording.records import RawMessage
from foa_cli.recording.roles import COMPRESSED, Role, normalise_type, require, resolve_roles
from foa_cli.recording.ros2 import Ros2Decoder
from foa_cli.recording.tf import TfBuffer
from foa_cli.recording.types import NUM_JOINTS, CameraModel, Detection, Frame, Skeleton

_EMIT_LAG_NS = 1_000_000_000  # a colour image waits at most 1 s of log time for its depth


class Recording:
    """Typed, streaming access to one recording under a RecordingConfig."""

    def __init__(self, path: Path, cfg: RecordingConfig, salvage: Optional[bool] = None) -> None:
        self.path = Path(path)
        self.cfg = cfg
        self.salvage = cfg.salvage if salvage is None else salvage
        self.files = recording_files(self.path)
        self.scans = [mcapio.scan(f, self.salvage) for f in self.files]
        self.decoder = Ros2Decoder()
        self.dropped: Counter[str] = Counter()
        self._skeleton: Optional[Skeleton] = None
        self._small: Optional[dict[str, list[RawMessage]]] = None
        self._check_encodings()

    # -- summary ---------------------------------------------------------------
    @property
    def name(self) -> str:
        return recording_name(self.path)

    @property
    def truncated(self) -> bool:
        return any(s.truncated_at is not None for s in self.scans)

    @property
    def span_ns(self) -> Optional[tuple[int, int]]:
        """The earliest and the latest message log time (ns) over the recording's files; None without messages."""
        starts = [s.start_ns for s in self.scans if s.start_ns is not None]
        ends = [s.end_ns for s in self.scans if s.end_ns is not None]
        return (min(starts), max(ends)) if starts and ends else None

    @property
    def start_ns(self) -> int:
        """The recording's start: the earliest message log time (ns)."""
        span = self.span_ns
        return span[0] if span else 0

    def fingerprint(self) -> str:
        """A content fingerprint of the recording's files (keys the stages' caches).

        A file up to FULL_HASH_BYTES is hashed whole, so any edit changes it.
        A larger one by its size, its head, its tail (the MCAP summary: chunk
        indexes, statistics) and FINGERPRINT_BLOCKS blocks spread evenly
        between, so that a cached run on a recording of many gigabytes does not
        read all of it again. Memoised per file state (size, mtime, inode).
        """
        h = hashlib.sha256()
        for f in self.files:
            h.update(file_fingerprint(f).encode())
        return h.hexdigest()[:16]

    def t(self, stamp_ns: Any) -> Any:
        """Seconds from the recording's start of stamp(s) in ns."""
        return (np.asarray(stamp_ns, dtype=np.int64) - self.start_ns) / 1e9

    @cached_property
    def topic_types(self) -> dict[str, str]:
        out: dict[str, str] = {}
        for s in self.scans:
            for ch in s.channels.values():
                if ch.topic != "?":
                    out.setdefault(ch.topic, normalise_type(ch.schema_name))
        return out

    def _check_encodings(self) -> None:
        for s in self.scans:
            if s.profile != "ros2":
                continue
            for ch in s.channels.values():
                if ch.message_encoding != "cdr":
                    raise RecordingError(
                        f"{s.path}: topic {ch.topic} declares message encoding {ch.message_encoding!r}; "
                        "ROS 2 recordings use cdr: re-record with the default rosbag2 serialization"
                    )

    @cached_property
    def roles(self) -> dict[str, Role]:
        """Every role's topic, resolved against the config."""
        return resolve_roles(self.topic_types, self.cfg.topics, self._peek_encoding)

    def topic(self, role: str) -> str:
        """The topic of ``role``; raises MissingTopicError or AmbiguousTopicError."""
        return require(str(self.path), self.roles[role], getattr(self.cfg.topics, role))

    def has(self, role: str) -> bool:
        return self.roles[role].topic is not None

    # -- raw iteration ---------------------------------------------------------
    _SMALL_ROLES = ("skeleton", "tf", "tf_static", "transcript", "detections", "camera_info")

    def raw_messages(self, topics: set[str]) -> Iterator[RawMessage]:
        """Undecoded messages of ``topics``, file after file.

        The small topics (skeleton, TF, transcript, detections, intrinsics) sit
        in the same chunks as the images, so reading any of them decompresses
        the whole file: they are read together, once, and kept (the skeleton's
        only until it is decoded: it is most of their bytes).
        """
        if "roles" in self.__dict__:  # (not while the roles are being resolved)
            small: set[str] = {t for r in self._SMALL_ROLES if (t := self.roles[r].topic)}
            if topics and topics <= small and (self._small is None or topics <= self._small.keys()):
                if self._small is None:
                    cache: dict[str, list[RawMessage]] = {t: [] for t in small}
                    for f in self.files:
                        for raw in mcapio.iter_messages(f, small, self.salvage):
                            cache[raw.topic].append(raw)
                    self._small = cache
                merged = [m for t in sorted(topics) for m in self._small[t]]
                merged.sort(key=lambda m: m.log_time_ns)
                yield from merged
                return
        for f in self.files:
            yield from mcapio.iter_messages(f, topics, self.salvage)

    def messages(self, topics: set[str]) -> Iterator[tuple[RawMessage, Any]]:
        """(raw, decoded) messages of ``topics``; undecodable ones are counted."""
        for raw in self.raw_messages(topics):
            msg = self.decoder.decode(raw)
            if msg is not None:
                yield raw, msg

    def _marker_joints(self, topic: str) -> Iterator[list[fastcdr.Joint]]:
        """Each MarkerArray's joints: the fast decoder where the schema allows, else the generic one."""
        layouts: dict[int, Optional[str]] = {}
        for raw in self.raw_messages({topic}):
            sid = raw.schema.id if raw.schema else 0
            if sid not in layouts:
                layouts[sid] = fastcdr.layout(raw.schema.data.decode("utf-8", "replace")) if raw.schema else None
            kind = layouts[sid]
            if kind is not None and raw.message_encoding == "cdr":
                try:
                    yield fastcdr.decode_markers(raw.data, kind)
                    continue
                except (struct.error, ValueError, UnicodeDecodeError):
                    self.decoder.failures[topic] = self.decoder.failures.get(topic, 0) + 1
                    continue
            msg = self.decoder.decode(raw)
            if msg is not None:
                yield decode.markers(msg)

    def _peek_encoding(self, topic: str) -> str:
        for _, msg in self.messages({topic}):
            return decode.image_encoding(msg)
        return ""

    # -- TF ----------------------------------------------------------------------
    @cached_property
    def tf(self) -> TfBuffer:
        """Every transform of /tf_static and /tf."""
        buf = TfBuffer()
        topics = {r: self.roles[r].topic for r in ("tf", "tf_static")}
        wanted = {t for t in topics.values() if t}
        for raw, msg in self.messages(wanted):
            static = raw.topic == topics["tf_static"]
            for tr in msg.transforms:
                p, q = tr.transform.translation, tr.transform.rotation
                buf.add(tr.header.frame_id, tr.child_frame_id, decode.stamp_ns(tr.header),
                        np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]), static)
        return buf

    @cached_property
    def camera(self) -> CameraModel:
        """Intrinsics of the colour camera: the first usable CameraInfo."""
        topic = self.topic("camera_info")
        seen = 0
        for _, msg in self.messages({topic}):
            seen += 1
            model = decode.camera_model(msg)
            if model is not None:
                return model
        if seen:
            raise RecordingError(
                f"{self.path}: {topic} holds no usable intrinsics (fx, fy or the size are zero in all "
                f"{seen} messages); record the camera's calibration"
            )
        raise RecordingError(f"{self.path}: {topic} has no message that can be decoded")

    @cached_property
    def env_frame(self) -> str:
        """The environment frame: the configured one when TF links it, else the camera's."""
        cam = self.camera.frame_id
        if self.tf.can_transform(self.cfg.env_frame, cam):
            return self.cfg.env_frame
        return cam

    def to_env(self, frame_id: str, stamp_ns: int) -> np.ndarray:
        """env_T_frame at ``stamp_ns``; RecordingError when TF does not link them."""
        try:
            return self.tf.lookup(self.env_frame, frame_id, stamp_ns)
        except KeyError:
            raise RecordingError(
                f"{self.path}: no TF path from {frame_id!r} to the environment frame "
                f"{self.env_frame!r}; record /tf_static with the camera's frames"
            ) from None

    # -- streams -----------------------------------------------------------------
    def transcript(self) -> Optional[str]:
        """The spoken instruction: every String joined in log-time order, or None."""
        if not self.has("transcript"):
            return None
        parts = sorted((raw.log_time_ns, str(msg.data)) for raw, msg in self.messages({self.topic("transcript")}))
        text = " ".join(p.strip() for _, p in parts if p.strip())
        return text or None

    def detections(self) -> list[Detection]:
        """Every recorded 2D detection, in stamp order."""
        out: list[Detection] = []
        for _, msg in self.messages({self.topic("detections")}):
            out.extend(decode.detections(msg))
        out.sort(key=lambda d: d.stamp_ns)
        return out

    def skeleton(self) -> Skeleton:
        """The followed body's 32 joints over time, in the environment frame (read once)."""
        if self._skeleton is None:
            if self.cfg.hands == "mediapipe" or (self.cfg.hands == "auto" and not self.has("skeleton")):
                from foa_cli.detectors.hands import hands_skeleton

                self._skeleton = hands_skeleton(self)
                return self._skeleton
            self._skeleton = self._read_skeleton()
            if self._small is not None:  # decoded: its raw messages are not needed again
                self._small.pop(self.topic("skeleton"), None)
        return self._skeleton

    def _read_skeleton(self) -> Skeleton:
        topic = self.topic("skeleton")
        bodies: dict[int, dict[int, np.ndarray]] = {}
        frames: dict[str, Any] = {}
        cam_pos: dict[int, list[float]] = {}
        for marker_joints in self._marker_joints(topic):
            for body, joint, frame_id, stamp, x, y, z in marker_joints:
                if joint >= NUM_JOINTS:
                    continue
                row = bodies.setdefault(body, {}).setdefault(stamp, np.full((NUM_JOINTS, 3), np.nan))
                if not np.all(np.isfinite((x, y, z))):
                    self.dropped["skeleton joint not finite"] += 1
                    continue
                row[joint] = self._joint_to_env(frames, frame_id, stamp, (x, y, z))
                cam_pos.setdefault(body, []).append(float(np.sqrt(x * x + y * y + z * z)))
        if not bodies:
            raise RecordingError(f"{self.path}: {topic} holds no skeleton joints; record the body tracker")
        body = self._choose_body(bodies, cam_pos)
        stamps = np.array(sorted(bodies[body]), dtype=np.int64)
        joints = np.stack([bodies[body][s] for s in stamps])
        return Skeleton(body, stamps, joints, self.env_frame)

    def _joint_to_env(self, cache: dict[Any, Any], frame_id: str, stamp: int, xyz: tuple[float, float, float]) -> np.ndarray:
        # A static path is looked up once; a moving one once per stamp (a message's joints share it).
        static = cache.get(("static", frame_id))
        if static is None:
            static = cache[("static", frame_id)] = self.tf.is_static_path(self.env_frame, frame_id)
        key = (frame_id, 0 if static else stamp)
        tf = cache.get(key)
        if tf is None:
            if len(cache) > 256:
                cache.clear()
            tf = cache[key] = self.to_env(frame_id, stamp)
        return apply(tf, np.array(xyz))

    def _choose_body(self, bodies: dict[int, Any], dist: dict[int, list[float]]) -> int:
        if self.cfg.body_id is not None:
            if self.cfg.body_id not in bodies:
                raise RecordingError(
                    f"{self.path}: body {self.cfg.body_id} is not tracked (bodies: "
                    f"{', '.join(map(str, sorted(bodies)))}); set recording.body_id to one of them"
                )
            return self.cfg.body_id
        return min(bodies, key=lambda b: (float(np.median(dist[b])) if dist.get(b) else np.inf, b))

    def frames(self, prefetch: int = 4) -> Iterator[Frame]:
        """Colour frames with their depth, decoded ``prefetch`` frames ahead in a thread.

        Decompression and decoding release the GIL, so reading overlaps with
        what the caller does with each frame; at most ``prefetch`` frames wait.
        """
        if prefetch <= 0:
            yield from self._frames()
            return
        yield from prefetched(self._frames(), prefetch)

    def _frames(self) -> Iterator[Frame]:
        """Colour frames in stamp order, each with the depth nearest in stamp.

        A frame whose colour cannot be decoded is dropped and counted; a depth
        image of another size than the colour image is left out and counted.
        """
        colour_t = self.topic("colour")
        depth_t = self.roles["depth"].topic
        compressed = self.topic_types.get(colour_t) == COMPRESSED
        tol = int(self.cfg.depth_pair_tolerance_s * 1e9)
        colours: deque[tuple[int, int, Any]] = deque()
        depths: deque[tuple[int, Any]] = deque()
        last_depth = -(2**62)
        topics = {colour_t} | ({depth_t} if depth_t else set())
        for raw, msg in self.messages(topics):
            stamp = decode.stamp_ns(msg.header)
            if raw.topic == colour_t:
                colours.append((stamp, raw.log_time_ns, msg))
            else:
                depths.append((stamp, msg))
                last_depth = max(last_depth, stamp)
            while colours and (depth_t is None or colours[0][0] + tol < last_depth
                               or raw.log_time_ns - colours[0][1] > _EMIT_LAG_NS):
                frame = self._pair(colours.popleft(), depths, tol, compressed)
                if frame is not None:
                    yield frame
        while colours:
            frame = self._pair(colours.popleft(), depths, tol, compressed)
            if frame is not None:
                yield frame

    def _pair(self, item: tuple[int, int, Any], depths: deque[tuple[int, Any]], tol: int, compressed: bool) -> Optional[Frame]:
        stamp, _, msg = item
        while depths and depths[0][0] < stamp - tol:
            depths.popleft()
        try:
            colour = decode.compressed_image(msg) if compressed else decode.colour_image(msg)
        except decode.BadImage as err:
            self.dropped[f"colour frame dropped: {err}"] += 1
            return None
        depth = None
        near = [(abs(s - stamp), i) for i, (s, _) in enumerate(depths) if abs(s - stamp) <= tol]
        if near:
            _, i = min(near)
            try:
                depth = decode.depth_image(depths[i][1])
            except decode.BadImage as err:
                self.dropped[f"depth image dropped: {err}"] += 1
            if depth is not None and depth.shape != colour.shape[:2]:
                self.dropped["depth image of another size than the colour image"] += 1
                depth = None
        else:
            self.dropped["colour frame without depth within tolerance"] += 1
        return Frame(stamp, colour, depth, str(msg.header.frame_id).lstrip("/"))


