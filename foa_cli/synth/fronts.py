"""The drawn fridge, for scenes that a COCO detector should recognise.

No photograph of a fridge is to be had offline, so its door and the inside
behind it are drawn: a tall white door with a freezer line and bar handles,
shelves and a few packs inside. (A microwave drawn the same way, a dark window
and a control panel, was never called a microwave, so there is none.) The
pictures are deterministic. Each is laid on a box face (render.Primitive's
texture) as seen from the front: the hinge, at the box's -x edge, on the right.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

PX_PER_M = 400


def _canvas(width_m: float, height_m: float, bgr: tuple[int, int, int]) -> NDArray[np.uint8]:
    w, h = max(8, int(width_m * PX_PER_M)), max(8, int(height_m * PX_PER_M))
    return np.full((h, w, 3), bgr, np.uint8)


@lru_cache(maxsize=8)
def door(width_m: float, height_m: float) -> NDArray[np.uint8]:
    """The outside of the door."""
    return np.ascontiguousarray(_door(width_m, height_m)[:, ::-1])


@lru_cache(maxsize=8)
def inside(width_m: float, height_m: float) -> NDArray[np.uint8]:
    """What the open door shows: the face behind it."""
    return np.ascontiguousarray(_inside(width_m, height_m)[:, ::-1])


def _door(width_m: float, height_m: float) -> NDArray[np.uint8]:
    # drawn with the hinge on the left, then mirrored
    img = _canvas(width_m, height_m, (222, 224, 226))
    h, w = img.shape[:2]
    split = int(0.3 * h)  # freezer above, fridge below
    cv2.line(img, (0, split), (w, split), (120, 120, 125), max(2, h // 150))
    cv2.rectangle(img, (0, 0), (w - 1, h - 1), (160, 160, 165), max(2, h // 200))
    bar = (150, 150, 155)
    x0, x1 = int(0.86 * w), int(0.91 * w)
    cv2.rectangle(img, (x0, int(0.08 * h)), (x1, split - int(0.04 * h)), bar, -1)
    cv2.rectangle(img, (x0, split + int(0.04 * h)), (x1, int(0.62 * h)), bar, -1)
    cv2.rectangle(img, (int(0.1 * w), int(0.03 * h)), (int(0.3 * w), int(0.05 * h)), (90, 90, 95), -1)  # badge
    shade = np.linspace(1.0, 0.9, w)[None, :, None]
    return (img * shade).astype(np.uint8)


def _inside(width_m: float, height_m: float) -> NDArray[np.uint8]:
    img = _canvas(width_m, height_m, (235, 238, 240))
    h, w = img.shape[:2]
    split = int(0.3 * h)
    cv2.rectangle(img, (0, split - 4), (w, split + 4), (200, 200, 205), -1)
    for frac in (0.48, 0.66, 0.82):
        y = int(frac * h)
        cv2.line(img, (int(0.05 * w), y), (int(0.95 * w), y), (185, 190, 195), max(2, h // 180))
    colours = ((40, 40, 200), (50, 170, 40), (30, 210, 225), (200, 70, 30))
    for i, c in enumerate(colours):
        x = int((0.12 + 0.2 * i) * w)
        cv2.rectangle(img, (x, int(0.40 * h)), (x + int(0.12 * w), int(0.48 * h)), c, -1)
    cv2.rectangle(img, (0, 0), (w - 1, h - 1), (150, 150, 155), max(3, w // 40))
    return img
