"""Drawn fronts of the appliances, for scenes that a COCO detector should recognise.

No photograph of a fridge or a microwave is to be had offline, so their doors
and the insides behind them are drawn: a tall white door with a freezer line
and bar handles, shelves inside; a microwave's dark window, control panel and
cavity. The pictures are deterministic (the same pixels for the same size).
Each is laid on the face that the door covers (render.Primitive's texture),
as seen from the front: the hinge, at the box's -x edge, on the right.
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
def door(klass: str, width_m: float, height_m: float) -> NDArray[np.uint8]:
    """The outside of the door."""
    return np.ascontiguousarray(_door(klass, width_m, height_m)[:, ::-1])


@lru_cache(maxsize=8)
def inside(klass: str, width_m: float, height_m: float) -> NDArray[np.uint8]:
    """What the open door shows: the face behind it."""
    return np.ascontiguousarray(_inside(klass, width_m, height_m)[:, ::-1])


def _door(klass: str, width_m: float, height_m: float) -> NDArray[np.uint8]:
    # drawn with the hinge on the left, then mirrored
    img = _canvas(width_m, height_m, (222, 224, 226) if klass == "refrigerator" else (60, 60, 62))
    h, w = img.shape[:2]
    if klass == "refrigerator":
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
    # microwave: a window over most of the door, the control panel at its free edge
    frame = max(3, w // 25)
    panel = int(0.72 * w)
    cv2.rectangle(img, (frame, frame), (panel - frame, h - frame), (25, 22, 20), -1)
    for x in range(frame, panel - frame, max(3, w // 60)):  # the window's mesh
        cv2.line(img, (x, frame), (x, h - frame), (40, 38, 35), 1)
    cv2.rectangle(img, (panel, 0), (w - 1, h - 1), (175, 175, 178), -1)
    cv2.rectangle(img, (panel + frame, frame), (w - frame, int(0.22 * h)), (40, 90, 40), -1)  # display
    for row in range(4):
        for col in range(3):
            bx = panel + frame + col * (w - panel - 2 * frame) // 3
            by = int(0.32 * h) + row * int(0.14 * h)
            cv2.rectangle(img, (bx + 2, by), (bx + (w - panel - 2 * frame) // 3 - 2, by + int(0.09 * h)), (110, 110, 115), -1)
    return img


def _inside(klass: str, width_m: float, height_m: float) -> NDArray[np.uint8]:
    if klass == "refrigerator":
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
    img = _canvas(width_m, height_m, (70, 70, 72))
    h, w = img.shape[:2]
    cv2.rectangle(img, (w // 12, h // 8), (int(0.68 * w), h - h // 8), (140, 150, 155), -1)  # the cavity
    cv2.ellipse(img, (int(0.38 * w), int(0.8 * h)), (int(0.25 * w), h // 12), 0, 0, 360, (190, 200, 205), -1)
    cv2.rectangle(img, (int(0.72 * w), 0), (w - 1, h - 1), (175, 175, 178), -1)
    return img
