"""A recording: one MCAP file or a rosbag2 folder, read streaming as typed data.

Positions come out in one environment frame through the TF tree; times are
header stamps (capture time) in integer nanoseconds, with ``t`` in seconds
from the recording's first message.
"""

from __future__ import annotations

import hashlib
import struct
from collections import Counter
from collections.abc import Iterable, Iterator
from functools import cached_property
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli.config import RecordingConfig
from foa_cli.errors import RecordingError
from foa_cli.geometry import rotation_to_z
from foa_cli.recording import decode, fastcdr, mcapio
from foa_cli.recording.files import file_fingerprint, recording_files, recording_name
from foa_cli.recording.prefetch import prefetched
from foa_cli.recording.records import RawMessage
from foa_cli.recording.roles import COMPRESSED, Role, normalise_type, require, resolve_roles
from foa_cli.recording.ros2 import Ros2Decoder
from foa_cli.recording.skeleton import Bodies
from foa_cli.recording.tf import TfBuffer
from foa_cli.recording.types import IMAGE_PLANE, CameraModel, Detection, Frame, Skeleton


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
        self._detections: Optional[list[Detection]] = None
        self._layouts: dict[bytes, Optional[str]] = {}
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
            small = self.small_topics()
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

    def messages(self, topics: set[str], direct: bool = False) -> Iterator[tuple[RawMessage, Any]]:
        """(raw, decoded) messages of ``topics``; undecodable ones are counted. ``direct``: while the small topics
        are not yet read, read just these (their chunks alone), not all of them (camera info, static TF, transcript:
        a few chunks, while the skeleton's are all)."""
        if not topics:  # (an empty set would still visit the chunks that have no message index)
            return
        raws: Iterable[RawMessage] = self.raw_messages(topics)
        if direct and self._small is None:
            raws = (m for f in self.files for m in mcapio.iter_messages(f, topics, self.salvage))
        for raw in raws:
            msg = self.decoder.decode(raw)
            if msg is not None:
                yield raw, msg

    def marker_joints(self, raws: Iterable[RawMessage], as_recorded: bool = False) -> Iterator[list[fastcdr.Joint]]:
        """Each MarkerArray's joints: the fast decoder where the schema allows, else the generic one. In the image
        plane (unless ``as_recorded``) a joint's pixel (u, v) is the plane's point (u, v, 1) * plane_scale."""
        if self.image_plane and not as_recorded:
            s = self.plane_scale
            for joints in self.marker_joints(raws, as_recorded=True):
                yield [(b, j, IMAGE_PLANE, t, x * s, y * s, 1.0) for b, j, _, t, x, y, _ in joints]
            return
        layouts = self._layouts
        for raw in raws:
            topic = raw.topic
            sid = raw.schema.data if raw.schema else b""  # (ids repeat across a rosbag2 folder's files)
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
        return self._tf_of({r: self.roles[r].topic for r in ("tf", "tf_static")})

    def static_tf(self) -> TfBuffer:
        """The transforms of /tf_static alone (its own chunks)."""
        return self._tf_of({"tf": None, "tf_static": self.roles["tf_static"].topic}, direct=True)

    def _tf_of(self, topics: dict[str, Optional[str]], direct: bool = False) -> TfBuffer:
        buf = TfBuffer()
        wanted = {t for t in topics.values() if t}
        for raw, msg in self.messages(wanted, direct):
            static = raw.topic == topics["tf_static"]
            for tr in msg.transforms:
                p, q = tr.transform.translation, tr.transform.rotation
                buf.add(tr.header.frame_id, tr.child_frame_id, decode.stamp_ns(tr.header),
                        np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]), static)
        return buf

    @cached_property
    def image_plane(self) -> bool:
        """Whether the recording is a plain video's (no depth, and an uncalibrated camera: no CameraInfo, or one
        whose K is zero, as foa import writes it): its positions are then in the image plane (README: the
        image-plane mode), the colour image's pixels scaled by :attr:`plane_scale`, at z = 1."""
        if self.has("depth"):
            return False
        if not self.has("camera_info"):
            return True
        for _, msg in self.messages({self.topic("camera_info")}, direct=True):
            return decode.camera_model(msg) is None
        return True

    @cached_property
    def plane_scale(self) -> float:
        """Metres per pixel in the image plane: ``recording.plane_hand_length_m`` over the hand's median apparent
        length (wrist to middle knuckle, px), so that every length is in units of the hand's own size."""
        topic = self.roles["skeleton"].topic
        bodies = Bodies()  # in pixels, as recorded
        if topic:
            for f in self.files:
                for joints in self.marker_joints(mcapio.iter_messages(f, {topic}, self.salvage), as_recorded=True):
                    bodies.add(joints)
        medians = {b: bodies.hand_length(b) for b in bodies.rows if self.cfg.body_id in (None, b)}
        if not medians or max(medians.values()) <= 1.0:
            raise RecordingError(f"{self.path}: no depth, and no hand (wrist and knuckle) in its skeleton to give the "
                                 "image plane a scale; import the video with --hands mediapipe, or record depth")
        return float(self.cfg.plane_hand_length_m / max(medians.values()))  # the nearest body's: the followed one

    @cached_property
    def camera(self) -> CameraModel:
        """Intrinsics of the colour camera: the first usable CameraInfo. In the image plane, a camera that maps a
        pixel (u, v) to the plane's point (u, v) * plane_scale at unit depth (its K: 1 / plane_scale, no centre)."""
        if self.image_plane:
            return self._plane_camera()
        topic = self.topic("camera_info")
        seen = 0
        for _, msg in self.messages({topic}, direct=True):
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

    def reported(self, xyz: Any) -> tuple[float, float, float]:
        """A position as the artifacts give it: env frame, m (to 0.1 mm); in the image plane, the colour image's
        pixel (to 0.1 px) with z 0."""
        x, y, z = (float(v) for v in xyz)
        if self.image_plane:
            s = self.plane_scale
            return round(x / s, 1), round(y / s, 1), 0.0
        return round(x, 4), round(y, 4), round(z, 4)

    def env_position(self, reported: Any) -> np.ndarray:
        """A position as the artifacts give it (:meth:`reported`) back in the environment frame."""
        p = np.asarray(reported, dtype=np.float64)
        if self.image_plane:
            return np.array([p[0] * self.plane_scale, p[1] * self.plane_scale, 1.0])
        return p

    def _plane_camera(self) -> CameraModel:
        size = None
        if self.has("camera_info"):
            for _, msg in self.messages({self.topic("camera_info")}, direct=True):
                size = (int(msg.width), int(msg.height))
                break
        if not size or min(size) <= 0:
            for raw in (m for f in self.files for m in mcapio.iter_messages(f, {self.topic("colour")}, self.salvage)):
                msg = self.decoder.decode(raw)
                if msg is None:
                    continue
                img = decode.compressed_image(msg) if self.colour_compressed() else decode.colour_image(msg)
                size = (img.shape[1], img.shape[0])
                break
        if not size:
            raise RecordingError(f"{self.path}: no colour image can be decoded; record the camera")
        f = 1.0 / self.plane_scale
        return CameraModel(size[0], size[1], np.array([[f, 0.0, 0.0], [0.0, f, 0.0], [0.0, 0.0, 1.0]]), np.zeros(0), "",
                           IMAGE_PLANE)

    @cached_property
    def env_frame(self) -> str:
        """The environment frame: the configured one when TF links it, else the camera's."""
        return self.env_frame_in(self.tf)

    @property
    def upright(self) -> bool:
        """Whether the environment frame's z is up: the configured frame (a world, map or base frame is, by ROS's
        REP 103), not the camera's own, whose z is its line of sight."""
        return self.env_frame == self.cfg.env_frame

    @cached_property
    def levelling(self) -> Optional[np.ndarray]:
        """A rotation that takes the environment frame to one whose z is up: the identity where it is
        (:attr:`upright`); else from the IMU's gravity (the mean of its first second of linear acceleration, the
        reaction to gravity, up, taken into the environment frame through TF); None without either."""
        if self.upright:
            return np.eye(3)
        if not self.has("imu"):
            return None
        samples, frame, first = [], "", None
        try:
            for raw, msg in self.messages({self.roles["imu"].topic or ""}, direct=True):
                a = msg.linear_acceleration
                samples.append((float(a.x), float(a.y), float(a.z)))
                frame = frame or str(msg.header.frame_id)
                first = raw.log_time_ns if first is None else first
                if raw.log_time_ns - first > 1_000_000_000:
                    break
            rotation = self.tf.lookup(self.env_frame, frame, int(first or 0))[:3, :3]
        except (KeyError, RecordingError, AttributeError):
            return None
        up = rotation @ np.mean(samples, axis=0) if samples else np.zeros(3)
        if not 5.0 < float(np.linalg.norm(up)) < 15.0:  # not gravity at rest (a moving camera, or not m/s^2)
            return None
        return rotation_to_z(up / np.linalg.norm(up))

    def env_frame_in(self, tf: TfBuffer) -> str:
        if self.image_plane:
            return IMAGE_PLANE
        cam = self.camera.frame_id
        return self.cfg.env_frame if tf.can_transform(self.cfg.env_frame, cam) else cam

    def to_env(self, frame_id: str, stamp_ns: int) -> np.ndarray:
        """env_T_frame at ``stamp_ns``; RecordingError when TF does not link them."""
        try:
            return self.tf.lookup(self.env_frame, frame_id, stamp_ns)
        except KeyError:
            raise self.no_tf_path(frame_id) from None

    def camera_pose(self, frame: Frame) -> np.ndarray:
        """env_T_cam of a frame: what the one pass handed with it, else from TF. (Asking TF while a pass runs
        would read the file a second time, beside it.)"""
        return frame.env_T_cam if frame.env_T_cam is not None else self.to_env(frame.frame_id, frame.stamp_ns)

    def no_tf_path(self, frame_id: str) -> RecordingError:
        return RecordingError(f"{self.path}: no TF path from {frame_id!r} to the environment frame "
                              f"{self.env_frame!r}; record /tf_static with the camera's frames")

    # -- streams -----------------------------------------------------------------
    def transcript(self) -> Optional[str]:
        """The spoken instruction: every String joined in log-time order, or None."""
        text = " ".join(p for _, p in self.transcript_messages())
        return text or None

    def transcript_messages(self) -> list[tuple[int, str]]:
        """The transcript's messages (log time ns, text), in log-time order, empty ones left out."""
        if not self.has("transcript"):
            return []
        parts = sorted((raw.log_time_ns, str(msg.data)) for raw, msg in self.messages({self.topic("transcript")}, direct=True))
        return [(t, p.strip()) for t, p in parts if p.strip()]

    def detections(self) -> list[Detection]:
        """Every recorded 2D detection, in stamp order."""
        if self._detections is not None:
            return list(self._detections)
        out: list[Detection] = []
        for _, msg in self.messages({self.topic("detections")}):
            out.extend(decode.detections(msg))
        out.sort(key=lambda d: d.stamp_ns)
        return out

    def skeleton(self) -> Skeleton:
        """The followed body's 32 joints over time, in the environment frame (read once)."""
        if self._skeleton is None:
            if not self.skeleton_from_topic():
                from foa_cli.detectors.hands import hands_skeleton

                self._skeleton = hands_skeleton(self)
                return self._skeleton
            self._skeleton = self._read_skeleton()
            if self._small is not None:  # decoded: its raw messages are not needed again
                self._small.pop(self.topic("skeleton"), None)
        return self._skeleton

    def skeleton_from_topic(self) -> bool:
        """Whether the skeleton is the recording's own (not MediaPipe's, from the colour frames)."""
        return not (self.cfg.hands == "mediapipe" or (self.cfg.hands == "auto" and not self.has("skeleton")))

    def _read_skeleton(self) -> Skeleton:
        bodies = Bodies()
        for joints in self.marker_joints(self.raw_messages({self.topic("skeleton")})):
            bodies.add(joints)
        if bodies.not_finite:
            self.dropped["skeleton joint not finite"] += bodies.not_finite
        return bodies.skeleton(self, self.tf, self.topic("skeleton"), self.cfg.body_id)

    def env_T(self, cache: dict[Any, Any], frame_id: str, stamp: int, tf: TfBuffer) -> np.ndarray:
        """env_T_frame at ``stamp`` in ``tf``: a static path looked up once, a moving one once per stamp."""
        static = cache.get(("static", frame_id))
        if static is None:
            static = cache[("static", frame_id)] = tf.is_static_path(self.env_frame, frame_id)
        key = (frame_id, 0 if static else stamp)
        env_T = cache.get(key)
        if env_T is None:
            if len(cache) > 256:
                cache.clear()
            try:
                env_T = cache[key] = tf.lookup(self.env_frame, frame_id, stamp)
            except KeyError:
                raise self.no_tf_path(frame_id) from None
        return env_T

    def frames(self, prefetch: int = 4) -> Iterator[Frame]:
        """Colour frames with their depth, decoded ``prefetch`` frames ahead in a thread.

        When nothing has been read yet, this is the one pass over the file
        (recording/onepass.py): the small topics come from the same read, and
        each frame brings its camera pose, the bodies and its recorded boxes.
        Decompression and decoding release the GIL, so reading overlaps with
        what the caller does with each frame; at most ``prefetch`` frames wait.
        """
        from foa_cli.recording.onepass import Pass

        source = Pass(self, live=self._small is None and "tf" not in self.__dict__).frames()  # live: nothing read yet
        if prefetch <= 0:
            yield from source
            return
        yield from prefetched(source, prefetch)

    def small_topics(self) -> set[str]:
        return {t for r in self._SMALL_ROLES if (t := self.roles[r].topic)}

    def colour_compressed(self) -> bool:
        return self.topic_types.get(self.topic("colour")) == COMPRESSED

    def keep_small(self, cache: dict[str, list[RawMessage]], tf: TfBuffer, detections: list[Detection]) -> None:
        """What a pass read: the small topics' messages, every transform and the detections, so none is read again."""
        self._small = cache
        self.__dict__["tf"] = tf
        self._detections = detections

    def keep_skeleton(self, skeleton: Skeleton) -> None:
        self._skeleton = skeleton
