"""Object detectors for the object selector, through a protocol and a registry.

A detector gives the boxes in one colour frame; ``KINDS`` names each kind
(``select.measure.detector``, ``--detector``) with how to make it and which classes
it can report. The kinds: ``recorded`` (the recording's /detections),
``ssd-coco`` (the built-in SSD-MobileNetV2, ssd.py) and ``onnx`` (a user's
model, onnx.py). A new kind is one more entry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from foa_cli.errors import DetectionError, RecordingError
from foa_cli.recording.types import Box, Frame

if TYPE_CHECKING:
    from foa_cli.config import Config
    from foa_cli.recording.reader import Recording

__all__ = ["KINDS", "Box", "Detector", "DetectorKind", "crop_origins", "make", "nms", "resolve"]


class Detector(Protocol):
    """Boxes in one colour frame, scoring at least the floor it was made with.

    ``hands_px`` are the hand tips' pixels (N x 2), for a detector that also
    looks closer around them (``select.measure.ssd.hand_crops``). ``coarse``
    False: only the native pass, for a frame looked at because a hand is near
    an object that the native pass sees whole (``select.measure.look``).
    """

    def detect(self, frame: Frame, hands_px: NDArray[np.float64], coarse: bool = True) -> list[Box]: ...


@dataclass(frozen=True)
class DetectorKind:
    """One kind of detector: how to make it (recording, config, score floor), and the classes it can report."""

    make: Callable[[Recording, Config, float], Detector]
    classes: Callable[[Recording, Config], list[str]]
    network: bool = True  # it runs a network on each frame it looks at (select.measure.look schedules it); recorded: False


def _recorded(rec: Recording, cfg: Config, floor: float) -> Detector:
    from foa_cli.detectors.recorded import RecordedDetector

    return RecordedDetector(rec.detections, cfg.select.measure.detection_tolerance_s)


def _ssd(rec: Recording, cfg: Config, floor: float) -> Detector:
    from foa_cli.detectors.ssd import SsdCoco

    return SsdCoco(cfg.select.measure.ssd, floor)


def _onnx(rec: Recording, cfg: Config, floor: float) -> Detector:
    from foa_cli.detectors.onnx import OnnxDetector

    return OnnxDetector(cfg.select.measure.onnx, floor)


def _ssd_classes(rec: Recording, cfg: Config) -> list[str]:
    from foa_cli.detectors.ssd import SsdCoco

    return list(SsdCoco.classes)


KINDS: dict[str, DetectorKind] = {
    "recorded": DetectorKind(_recorded, lambda rec, cfg: sorted({d.box.class_id for d in rec.detections()}), network=False),
    "ssd-coco": DetectorKind(_ssd, _ssd_classes),
    "onnx": DetectorKind(_onnx, lambda rec, cfg: list(cfg.select.measure.onnx.classes)),
}


def resolve(name: str, rec: Recording) -> str:
    """The kind ``name`` stands for: under ``auto``, the recording's /detections when it has them, else ssd-coco."""
    if name == "auto":
        return "recorded" if rec.has("detections") else "ssd-coco"
    if name not in KINDS:
        raise DetectionError(f"unknown detector {name!r}; use auto, {', '.join(KINDS)}")
    if name == "recorded" and not rec.has("detections"):
        raise RecordingError(f"{rec.path}: no /detections to use (--detector recorded); use --detector ssd-coco")
    return name


def kind(name: str) -> DetectorKind:
    """The registered kind ``name`` (resolved: not ``auto``)."""
    try:
        return KINDS[name]
    except KeyError:
        raise DetectionError(f"unknown detector {name!r}; use auto, {', '.join(KINDS)}") from None


def make(name: str, rec: Recording, cfg: Config, floor: float) -> Detector:
    """A detector of kind ``name`` for ``rec``, keeping boxes that score at least ``floor``."""
    return kind(name).make(rec, cfg, floor)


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
