"""Object detectors for the object selector: recorded, the built-in SSD, a user's ONNX model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Box:
    """One 2D detection in colour pixels: class, score, centre and size."""

    class_id: str
    score: float
    cx: float
    cy: float
    w: float
    h: float


def nms(boxes: list[Box], iou: float) -> list[Box]:
    """Per-class non-maximum suppression, best score first; deterministic order."""
    kept: list[Box] = []
    for box in sorted(boxes, key=lambda b: (-b.score, b.class_id, b.cx, b.cy)):
        if all(k.class_id != box.class_id or overlap(k, box) <= iou for k in kept):
            kept.append(box)
    return kept


def overlap(a: Box, b: Box) -> float:
    """Intersection over union of two boxes."""
    ax0, ay0, ax1, ay1 = a.cx - a.w / 2, a.cy - a.h / 2, a.cx + a.w / 2, a.cy + a.h / 2
    bx0, by0, bx1, by1 = b.cx - b.w / 2, b.cy - b.h / 2, b.cx + b.w / 2, b.cy + b.h / 2
    iw = max(0.0, min(ax1, bx1) - max(ax0, bx0))
    ih = max(0.0, min(ay1, by1) - max(ay0, by0))
    inter = iw * ih
    union = a.w * a.h + b.w * b.h - inter
    return inter / union if union > 0 else 0.0


def crop_origins(points: NDArray[np.float64], side: int, width: int, height: int) -> list[tuple[int, int]]:
    """Top-left corners of ``side`` squares centred on image points, inside the image, merged when close."""
    out: list[tuple[int, int]] = []
    s = min(side, width, height)
    for u, v in points:
        if not (np.isfinite(u) and np.isfinite(v)) or not (-s / 2 <= u < width + s / 2 and -s / 2 <= v < height + s / 2):
            continue
        x0 = int(np.clip(u - s / 2, 0, width - s))
        y0 = int(np.clip(v - s / 2, 0, height - s))
        if all(abs(x0 - a) > s // 3 or abs(y0 - b) > s // 3 for a, b in out):
            out.append((x0, y0))
    return out
