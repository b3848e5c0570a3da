"""Decoded ROS 2 messages to numpy: images, depth, intrinsics, markers, detections."""

from __future__ import annotations

from typing import Any, Optional

import cv2
import numpy as np
from numpy.typing import NDArray

from foa_cli.recording.types import Box, CameraModel, Detection

COLOUR_ENCODINGS = {"bgra8": 4, "bgr8": 3, "rgb8": 3, "rgba8": 4, "mono8": 1}
DEPTH_ENCODINGS = {"16UC1": 2, "32FC1": 4, "mono16": 2}


class BadImage(ValueError):
    """An image message that cannot be turned into pixels; the frame is dropped."""


def stamp_ns(header: Any) -> int:
    """A std_msgs/Header stamp in integer nanoseconds."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _rows(msg: Any, bpp: int) -> NDArray[np.uint8]:
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if h <= 0 or w <= 0:
        raise BadImage(f"image of size {w}x{h}")
    if step < w * bpp:
        raise BadImage(f"step {step} is less than width {w} x {bpp} bytes")
    data = msg.data
    if len(data) < h * step:
        raise BadImage(f"data holds {len(data)} bytes, height x step needs {h * step}")
    buf = np.frombuffer(data, dtype=np.uint8, count=h * step).reshape(h, step)
    return buf[:, : w * bpp]


def colour_image(msg: Any) -> NDArray[np.uint8]:
    """sensor_msgs/Image as H x W x 3 BGR uint8, read-only.

    bgr8 and bgra8 (the Azure Kinect's) are views of the message's bytes,
    not copies: a frame is measured only inside its boxes, and OpenCV copies
    what it needs of a strided view.
    """
    enc = str(msg.encoding).lower()
    if enc not in COLOUR_ENCODINGS:
        raise BadImage(f"unknown colour encoding {msg.encoding!r}")
    bpp = COLOUR_ENCODINGS[enc]
    px = _rows(msg, bpp).reshape(int(msg.height), int(msg.width), bpp)
    if enc in ("bgr8", "bgra8"):
        return px[:, :, :3]
    if enc == "rgb8":
        return np.asarray(cv2.cvtColor(px, cv2.COLOR_RGB2BGR), dtype=np.uint8)
    if enc == "rgba8":
        return np.asarray(cv2.cvtColor(px, cv2.COLOR_RGBA2BGR), dtype=np.uint8)
    return np.asarray(cv2.cvtColor(px, cv2.COLOR_GRAY2BGR), dtype=np.uint8)


def compressed_image(msg: Any) -> NDArray[np.uint8]:
    """sensor_msgs/CompressedImage (jpeg, png) as H x W x 3 BGR uint8."""
    fmt = str(msg.format).lower()
    if "compresseddepth" in fmt:
        raise BadImage(f"compressed depth ({msg.format!r}) is not a colour image")
    img = cv2.imdecode(np.frombuffer(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if img is None:
        raise BadImage(f"cannot decode compressed image of format {msg.format!r}")
    return np.asarray(img, dtype=np.uint8)


def depth_image(msg: Any) -> NDArray[np.float32]:
    """sensor_msgs/Image 16UC1 (mm) or 32FC1 (m) as metres, NaN where no reading."""
    enc = str(msg.encoding)
    if enc not in DEPTH_ENCODINGS:
        raise BadImage(f"unknown depth encoding {msg.encoding!r}; expected 16UC1 or 32FC1")
    h, w = int(msg.height), int(msg.width)
    rows = _rows(msg, DEPTH_ENCODINGS[enc])
    if enc == "32FC1":
        dtype = ">f4" if msg.is_bigendian else "<f4"
        depth = rows.view(dtype).reshape(h, w).astype(np.float32)
        depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
        return depth
    dtype = ">u2" if msg.is_bigendian else "<u2"
    mm = rows.view(dtype).reshape(h, w)
    depth = mm.astype(np.float32) * np.float32(0.001)
    depth[mm == 0] = np.nan
    return depth


def image_encoding(msg: Any) -> str:
    """The encoding of an Image message, or the format of a CompressedImage."""
    return str(getattr(msg, "encoding", getattr(msg, "format", "")))


def camera_model(msg: Any) -> Optional[CameraModel]:
    """CameraInfo as a CameraModel, or None when its intrinsics are unusable."""
    k = np.asarray(msg.k, dtype=np.float64).reshape(3, 3)
    d = np.asarray(msg.d, dtype=np.float64)
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(d))):
        return None
    if k[0, 0] <= 0 or k[1, 1] <= 0 or int(msg.width) <= 0 or int(msg.height) <= 0:
        return None
    model = str(msg.distortion_model)
    if model not in ("plumb_bob", "rational_polynomial", "") or d.size not in (0, 4, 5, 8, 12, 14):
        d = np.zeros(0)
    return CameraModel(int(msg.width), int(msg.height), k, d, model, str(msg.header.frame_id).lstrip("/"))


def markers(msg: Any) -> list[tuple[int, int, str, int, float, float, float]]:
    """MarkerArray joints: (body_id, joint, frame_id, stamp_ns, x, y, z) in metres."""
    out = []
    for m in msg.markers:
        if int(m.action) in (2, 3):  # DELETE, DELETEALL
            continue
        ident = int(m.id)
        p = m.pose.position
        out.append((ident // 100, ident % 100, str(m.header.frame_id).lstrip("/"), stamp_ns(m.header),
                    float(p.x), float(p.y), float(p.z)))
    return out


def detections(msg: Any) -> list[Detection]:
    """Detection2DArray as Detections, best hypothesis of each, in pixels."""
    out = []
    array_stamp = stamp_ns(msg.header)
    for det in msg.detections:
        if not det.results:
            continue
        best = max(det.results, key=lambda r: float(r.hypothesis.score))
        stamp = stamp_ns(det.header) or array_stamp
        box = det.bbox
        values = (float(best.hypothesis.score), float(box.center.position.x),
                  float(box.center.position.y), float(box.size_x), float(box.size_y))
        if not all(np.isfinite(values)) or values[3] <= 0 or values[4] <= 0:
            continue
        out.append(Detection(stamp, Box(str(best.hypothesis.class_id), *values)))
    return out
