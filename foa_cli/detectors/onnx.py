"""A user's own detector exported to ONNX (YOLOv5 or YOLOv8 output layout), through OpenCV's DNN."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from foa_cli.config import OnnxConfig
from foa_cli.detectors import Box, nms
from foa_cli.errors import ConfigError, DetectionError
from foa_cli.recording.types import Frame


class OnnxDetector:
    """Letterboxed square input; boxes decoded from the model's rows, merged by NMS."""

    name = "onnx"

    def __init__(self, cfg: OnnxConfig, min_score: float, nms_iou: float = 0.5) -> None:
        if not cfg.model:
            raise ConfigError("select.measure.detector is onnx but select.measure.onnx.model is empty; set it to your .onnx file")
        if not cfg.classes:
            raise ConfigError("select.measure.onnx.classes is empty; list the model's class names in output order")
        path = Path(cfg.model)
        if not path.exists():
            raise ConfigError(f"{path}: no such ONNX model (select.measure.onnx.model)")
        try:
            self._net = cv2.dnn.readNetFromONNX(str(path))
        except cv2.error as err:
            raise DetectionError(f"{path}: OpenCV cannot load this ONNX model ({str(err).strip().splitlines()[-1]})") from err
        self.cfg, self.min_score, self.nms_iou = cfg, min_score, nms_iou
        self.classes = list(cfg.classes)

    def detect(self, frame: Frame, hands_px: NDArray[np.float64], coarse: bool = True) -> list[Box]:
        """The boxes of one colour frame (the Detector protocol); the hands are not looked at, and it has one pass."""
        return self.detect_image(frame.colour)

    def detect_image(self, image: NDArray[np.uint8]) -> list[Box]:
        """Every box scoring at least ``min_score``, in image pixels."""
        size = self.cfg.input_size
        h, w = image.shape[:2]
        scale = size / max(h, w)
        resized = cv2.resize(image, (round(w * scale), round(h * scale)))
        canvas = np.full((size, size, 3), 114, np.uint8)
        canvas[: resized.shape[0], : resized.shape[1]] = resized
        self._net.setInput(cv2.dnn.blobFromImage(canvas, 1 / 255.0, (size, size), swapRB=True))
        raw = np.asarray(self._net.forward())
        # OpenCV may add trailing unit axes (1 x F x N x 1): fold them away.
        if self.cfg.layout == "yolov8":
            rows = raw.reshape(raw.shape[1], -1).T  # (4 + C) x N -> N x (4 + C)
            boxes, scores = rows[:, :4], rows[:, 4:]
        else:
            rows = raw.reshape(-1, raw.shape[2] if raw.ndim >= 3 else raw.shape[-1])  # N x (5 + C)
            boxes, scores = rows[:, :4], rows[:, 5:] * rows[:, 4:5]
        if scores.shape[1] != len(self.classes):
            raise DetectionError(f"{self.cfg.model}: the model gives {scores.shape[1]} class scores, "
                                 f"select.measure.onnx.classes lists {len(self.classes)}")
        best = scores.argmax(axis=1)
        conf = scores[np.arange(len(best)), best]
        out = []
        for (cx, cy, bw, bh), k, s in zip(boxes[conf >= self.min_score], best[conf >= self.min_score], conf[conf >= self.min_score]):
            out.append(Box(self.classes[int(k)], float(s), float(cx / scale), float(cy / scale), float(bw / scale), float(bh / scale)))
        return nms(out, self.nms_iou)
