"""The ``recorded`` detector: the recording's own /detections, matched to each colour frame by stamp."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from foa_cli.recording.types import Box, Detection, Frame


class RecordedDetector:
    """The recorded boxes within ``tolerance_s`` of a frame's stamp."""

    def __init__(self, detections: list[Detection], tolerance_s: float) -> None:
        self.detections = sorted(detections, key=lambda d: d.stamp_ns)
        self.stamps = np.array([d.stamp_ns for d in self.detections], dtype=np.int64)
        self.tolerance_ns = int(tolerance_s * 1e9)

    def detect(self, frame: Frame, hands_px: NDArray[np.float64]) -> list[Box]:
        lo, hi = np.searchsorted(self.stamps, [frame.stamp_ns - self.tolerance_ns, frame.stamp_ns + self.tolerance_ns + 1])
        return [d.box for d in self.detections[lo:hi]]
