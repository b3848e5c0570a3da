"""The body tracker's joints, gathered as its MarkerArrays come, and the followed body's skeleton from them.

Joints are kept as the tracker gives them (its sensor frame), one 32 x 3 row per
body and stamp, and mapped to the environment frame when asked: a row at a
time during the one pass (recording/onepass.py), every row of the followed
body at the end.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, Optional

import numpy as np

from foa_cli.errors import RecordingError
from foa_cli.geometry import Array, apply
from foa_cli.recording.tf import TfBuffer
from foa_cli.recording.types import NUM_JOINTS, WRISTS, Skeleton

if TYPE_CHECKING:
    from foa_cli.recording.reader import Recording


class Bodies:
    """Every tracked body's joints, in the tracker's frames: (frame ids, 32 x 3 positions) per body and stamp."""

    def __init__(self) -> None:
        self.rows: dict[int, dict[int, tuple[list[str], Array]]] = {}
        self.stamps: dict[int, list[int]] = {}  # each body's stamps, sorted
        self.latest = -(2**62)
        self.not_finite = 0

    def add(self, marker_joints: Iterable[tuple[int, int, str, int, float, float, float]]) -> None:
        """One MarkerArray's joints: (body, joint, frame id, stamp ns, x, y, z)."""
        for body, joint, frame_id, stamp, x, y, z in marker_joints:
            if joint >= NUM_JOINTS:
                continue
            rows = self.rows.setdefault(body, {})
            if stamp not in rows:
                rows[stamp] = ([""] * NUM_JOINTS, np.full((NUM_JOINTS, 3), np.nan))
                stamps = self.stamps.setdefault(body, [])
                if not stamps or stamp > stamps[-1]:
                    stamps.append(stamp)
                else:
                    bisect.insort(stamps, stamp)
                self.latest = max(self.latest, stamp)
            if not np.all(np.isfinite((x, y, z))):
                self.not_finite += 1
                continue
            frames, xyz = rows[stamp]
            frames[joint] = frame_id
            xyz[joint] = (x, y, z)

    def env_row(self, rec: Recording, tf: TfBuffer, body: int, stamp: int, cache: dict[Any, Any]) -> Array:
        """One body's 32 joints at one of its stamps, in the environment frame (NaN where not tracked)."""
        frames, xyz = self.rows[body][stamp]
        out = np.full((NUM_JOINTS, 3), np.nan)
        ok = np.flatnonzero(np.all(np.isfinite(xyz), axis=1))
        for frame_id in {frames[j] for j in ok}:
            idx = [j for j in ok if frames[j] == frame_id]
            out[idx] = apply(rec.env_T(cache, frame_id, stamp, tf), xyz[idx])
        return out

    def poses_at(self, rec: Recording, tf: TfBuffer, stamp: int, max_gap_ns: int) -> Array:
        """B x 32 x 3: every body's pose at ``stamp`` in the environment frame, as Skeleton.pose_at gives it."""
        poses: list[Array] = []
        cache: dict[Any, Any] = {}
        for body, stamps in self.stamps.items():
            i = bisect.bisect_left(stamps, stamp)
            near = stamps[max(0, i - 2):i + 2]  # around the stamp: the same pair, and the same span's ends, as all
            if near:
                rows = np.stack([self.env_row(rec, tf, body, s, cache) for s in near])
                poses.append(Skeleton(body, np.array(near, dtype=np.int64), rows, rec.env_frame).pose_at(stamp, max_gap_ns))
        return np.stack(poses) if poses else np.zeros((0, NUM_JOINTS, 3))

    def skeleton(self, rec: Recording, tf: TfBuffer, topic: str, body_id: Optional[int]) -> Skeleton:
        """The followed body: ``body_id``, else the one nearest the camera (median over its joints)."""
        if not self.rows:
            raise RecordingError(f"{rec.path}: {topic} holds no skeleton joints; record the body tracker")
        if body_id is not None:
            if body_id not in self.rows:
                raise RecordingError(f"{rec.path}: body {body_id} is not tracked (bodies: "
                                     f"{', '.join(map(str, sorted(self.rows)))}); set recording.body_id to one of them")
            body = body_id
        else:
            # In the image plane there is no range: the nearest body is the one whose hands look largest.
            if rec.image_plane:
                body = min(self.rows, key=lambda b: (-self.hand_length(b), b))
            else:
                body = min(self.rows, key=lambda b: (self._median_range(b), b))
        cache: dict[Any, Any] = {}
        stamps = self.stamps[body]
        joints = np.stack([self.env_row(rec, tf, body, s, cache) for s in stamps])
        return Skeleton(body, np.array(stamps, dtype=np.int64), joints, rec.env_frame)

    def _median_range(self, body: int) -> float:
        xyz = np.concatenate([r for _, r in self.rows[body].values()])
        xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
        return float(np.median(np.sqrt((xyz * xyz).sum(axis=1)))) if len(xyz) else np.inf

    def hand_length(self, body: int) -> float:
        """The body's median hand length (wrist to hand joint, either side, as recorded); 0 without one."""
        sizes = [float(np.linalg.norm(r[w] - r[w + 1])) for _, r in self.rows[body].values() for w in WRISTS]
        sizes = [x for x in sizes if np.isfinite(x)]
        return float(np.median(sizes)) if sizes else 0.0
