"""The ``recorded`` detector: the recording's own /detections, matched to each colour frame by stamp."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.recording.types import Box, Detection, Frame


class RecordedDetector:
    """The recorded boxes within ``tolerance_s`` of a frame's stamp: those the frame brings from the one pass over
    the recording, else those of ``detections()``, read when first needed."""

    def __init__(self, detections: Callable[[], list[Detection]], tolerance_s: float) -> None:
        self._read = detections
        self.detections: Optional[list[Detection]] = None
        self.stamps = np.zeros(0, dtype=np.int64)
        self.tolerance_ns = int(tolerance_s * 1e9)

    def detect(self, frame: Frame, hands_px: NDArray[np.float64], coarse: bool = True) -> list[Box]:
        near: Sequence[Detection]
        if frame.recorded is None:
            if self.detections is None:
                self.detections = sorted(self._read(), key=lambda d: d.stamp_ns)
                self.stamps = np.array([d.stamp_ns for d in self.detections], dtype=np.int64)
            near, stamps = self.detections, self.stamps
        else:
            near = frame.recorded
            stamps = np.array([d.stamp_ns for d in near], dtype=np.int64)
        lo, hi = np.searchsorted(stamps, [frame.stamp_ns - self.tolerance_ns, frame.stamp_ns + self.tolerance_ns + 1])
        return [d.box for d in near[lo:hi]]
