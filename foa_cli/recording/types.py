"""Typed data read from a recording. Times are integer nanoseconds."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.geometry import Array

# Azure Kinect Body Tracking joint enum (k4abt_joint_id_t), 32 joints.
JOINT_NAMES = (
    "PELVIS", "SPINE_NAVEL", "SPINE_CHEST", "NECK", "CLAVICLE_LEFT",
    "SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT", "HANDTIP_LEFT",
    "THUMB_LEFT", "CLAVICLE_RIGHT", "SHOULDER_RIGHT", "ELBOW_RIGHT",
    "WRIST_RIGHT", "HAND_RIGHT", "HANDTIP_RIGHT", "THUMB_RIGHT", "HIP_LEFT",
    "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT", "HIP_RIGHT", "KNEE_RIGHT",
    "ANKLE_RIGHT", "FOOT_RIGHT", "HEAD", "NOSE", "EYE_LEFT", "EAR_LEFT",
    "EYE_RIGHT", "EAR_RIGHT",
)
NUM_JOINTS = len(JOINT_NAMES)

WRISTS = (7, 14)  # WRIST_LEFT, WRIST_RIGHT; each side's HAND joint is the next

# The frame of a recording without depth (a plain video): positions are pixels of the colour image.
IMAGE_PLANE = "image_plane"


@dataclass(frozen=True)
class CameraModel:
    """Pinhole intrinsics with distortion of the colour camera (pixels)."""

    width: int
    height: int
    k: Array  # 3x3
    d: Array  # distortion coefficients, as CameraInfo.d
    distortion_model: str
    frame_id: str

    def pixel_rays(self, u: Array, v: Array) -> tuple[Array, Array]:
        """Normalised image coordinates (x/z, y/z) of pixels, undistorted."""
        fx, fy, cx, cy = self.k[0, 0], self.k[1, 1], self.k[0, 2], self.k[1, 2]
        if not np.any(self.d):
            return (np.asarray(u, float) - cx) / fx, (np.asarray(v, float) - cy) / fy
        import cv2

        pts = np.stack([np.ravel(u), np.ravel(v)], axis=-1).astype(np.float64)[:, None, :]
        und = cv2.undistortPoints(pts, self.k, self.d)[:, 0, :]
        shape = np.shape(u)
        return np.asarray(und[:, 0], dtype=np.float64).reshape(shape), np.asarray(und[:, 1], dtype=np.float64).reshape(shape)

    def project(self, points: Array) -> Array:
        """Pixel (u, v) of camera-frame points (..., 3) in metres, distorted."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not np.any(self.d):
            z = np.where(pts[:, 2] > 1e-6, pts[:, 2], np.nan)
            uv = np.stack([self.k[0, 0] * pts[:, 0] / z + self.k[0, 2],
                           self.k[1, 1] * pts[:, 1] / z + self.k[1, 2]], axis=-1)
        else:
            import cv2

            uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), self.k, self.d)
            uv = uv[:, 0, :]
            uv[pts[:, 2] <= 1e-6] = np.nan
        return uv.reshape(np.shape(points)[:-1] + (2,))


@dataclass
class Frame:
    """A colour image with the depth image paired to it by stamp."""

    stamp_ns: int
    colour: NDArray[np.uint8]  # H x W x 3, BGR; read-only, perhaps a strided view of the message
    depth_m: Optional[NDArray[np.float32]]  # H x W metres, NaN where no reading
    frame_id: str
    # Given by the one pass over the recording (recording/onepass.py), None otherwise:
    env_T_cam: Optional[Array] = None  # the camera's pose at the stamp, env frame
    bodies: Optional[Array] = None  # B x 32 x 3: every tracked body's pose at the stamp, env frame
    recorded: Optional[tuple[Detection, ...]] = None  # the recorded detections within 0.25 s of the stamp


@dataclass(frozen=True)
class Box:
    """One 2D detection in colour pixels: class, score, centre and size."""

    class_id: str
    score: float
    cx: float
    cy: float
    w: float
    h: float


@dataclass(frozen=True)
class Detection:
    """A recorded 2D detection (vision_msgs/Detection2DArray): its stamp and its box."""

    stamp_ns: int
    box: Box


@dataclass
class Skeleton:
    """One body's joints over time in the environment frame (m).

    ``joints`` is N x 32 x 3, NaN where the tracker gave no position.
    """

    body_id: int
    stamps_ns: NDArray[np.int64]
    joints: Array
    frame: str

    def joint(self, index: int) -> Array:
        """N x 3 positions of one joint."""
        return self.joints[:, index, :]

    def pose_at(self, stamp_ns: int, max_gap_ns: int) -> Array:
        """All 32 joints at one stamp (32 x 3), interpolated; NaN where a joint is not tracked near it."""
        st = self.stamps_ns
        i = int(np.clip(np.searchsorted(st, stamp_ns), 1, max(len(st) - 1, 1)))
        if len(st) < 2:
            return self.joints[0].copy() if len(st) and abs(int(st[0]) - stamp_ns) <= max_gap_ns else np.full((self.joints.shape[1], 3), np.nan)
        t0, t1 = int(st[i - 1]), int(st[i])
        if t1 - t0 > max_gap_ns or stamp_ns < int(st[0]) - max_gap_ns // 2 or stamp_ns > int(st[-1]) + max_gap_ns // 2:
            return np.full((self.joints.shape[1], 3), np.nan)
        a = float(np.clip((stamp_ns - t0) / max(t1 - t0, 1), 0.0, 1.0))
        pose = (1 - a) * self.joints[i - 1] + a * self.joints[i]
        # A joint missing at one end: take the other end's sample.
        result: Array = np.where(np.isnan(pose), np.where(np.isnan(self.joints[i - 1]), self.joints[i], self.joints[i - 1]), pose)
        return result

    def sample(self, index: int, stamps_ns: NDArray[np.int64], max_gap_ns: int) -> Array:
        """Joint positions at ``stamps_ns``, linearly interpolated.

        NaN where the nearest valid samples on either side are more than
        ``max_gap_ns`` apart, or outside the tracked span.
        """
        pos = self.joint(index)
        ok = np.all(np.isfinite(pos), axis=1)
        st, pos = self.stamps_ns[ok], pos[ok]
        out = np.full((len(stamps_ns), 3), np.nan)
        if len(st) == 0:
            return out
        q = np.asarray(stamps_ns, dtype=np.int64)
        i = np.clip(np.searchsorted(st, q), 1, max(len(st) - 1, 1))
        if len(st) == 1:
            near = np.abs(q - st[0]) <= max_gap_ns
            out[near] = pos[0]
            return out
        t0, t1 = st[i - 1], st[i]
        a = np.clip((q - t0) / np.maximum(t1 - t0, 1), 0.0, 1.0)[:, None]
        val = (1 - a) * pos[i - 1] + a * pos[i]
        inside = (q >= st[0] - max_gap_ns // 2) & (q <= st[-1] + max_gap_ns // 2) & (t1 - t0 <= max_gap_ns)
        out[inside] = val[inside]
        return out
