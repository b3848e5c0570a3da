"""The onnx detector on a real ONNX model: exported from torch here, run by OpenCV's DNN."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from foa_cli.config import Config, OnnxConfig
from foa_cli.errors import DetectionError

torch = pytest.importorskip("torch")
pytest.importorskip("onnx", reason="torch.onnx.export needs the onnx package (make setup installs it)")

from foa_cli.detectors.onnx import OnnxDetector  # noqa: E402

SIZE = 320
# torch's TorchScript-based exporter (the one that needs no onnxscript) warns that it is deprecated.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


class RedBlob(torch.nn.Module):  # type: ignore[misc]
    """A YOLOv8-layout detector (1 x (4 + 2) x 1) of one thing: the box around the red pixels, class 0 (cup)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        red = torch.relu(x[:, 0] - 0.5 * (x[:, 1] + x[:, 2]) - 0.3)  # the input is RGB (swapRB)
        mass = red.sum(dim=(1, 2)) + 1e-6
        h, w = x.shape[2], x.shape[3]
        ys = torch.arange(h, dtype=torch.float32).view(1, h, 1)
        xs = torch.arange(w, dtype=torch.float32).view(1, 1, w)
        cx, cy = (red * xs).sum(dim=(1, 2)) / mass, (red * ys).sum(dim=(1, 2)) / mass
        # a uniform square of side L has standard deviation L / sqrt(12)
        sx = torch.sqrt((red * (xs - cx.view(-1, 1, 1)) ** 2).sum(dim=(1, 2)) / mass) * 12 ** 0.5
        sy = torch.sqrt((red * (ys - cy.view(-1, 1, 1)) ** 2).sum(dim=(1, 2)) / mass) * 12 ** 0.5
        score = torch.clamp(mass / 50.0, 0, 1) * 0.9
        return torch.stack([cx, cy, sx, sy, score, 0.1 * score], dim=1).unsqueeze(2)


@pytest.fixture(scope="module")
def model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("onnx") / "red.onnx"
    torch.onnx.export(RedBlob().eval(), torch.zeros(1, 3, SIZE, SIZE), str(path), input_names=["images"],
                      output_names=["out"], dynamo=False, opset_version=12)
    return path


def _onnx(model: Path, classes: tuple[str, ...] = ("cup", "ball")) -> OnnxConfig:
    return OnnxConfig(model=str(model), classes=classes, input_size=SIZE, layout="yolov8")


def test_boxes_come_back_in_image_pixels_through_the_letterbox(model: Path, cfg: Config) -> None:
    image = np.full((72, 128, 3), 90, np.uint8)  # wider than tall: letterboxed at the top of the square input
    image[20:52, 40:72] = (30, 30, 220)  # a red square, 32 px
    det = OnnxDetector(_onnx(model), cfg.select.foa.min_score)
    (box,) = det.detect_image(image)
    assert box.class_id == "cup" and box.score == pytest.approx(0.9, abs=0.01)
    assert (box.cx, box.cy) == (pytest.approx(55.5, abs=1.5), pytest.approx(35.5, abs=1.5))
    assert (box.w, box.h) == (pytest.approx(32, abs=3), pytest.approx(32, abs=3))


def test_nothing_red_gives_no_box(model: Path, cfg: Config) -> None:
    assert OnnxDetector(_onnx(model), cfg.select.foa.min_score).detect_image(np.full((72, 128, 3), 90, np.uint8)) == []


def test_a_class_list_of_the_wrong_length_is_refused_in_one_line(model: Path, cfg: Config) -> None:
    det = OnnxDetector(_onnx(model, ("cup", "ball", "bowl")), cfg.select.foa.min_score)
    image = np.full((72, 128, 3), 90, np.uint8)
    with pytest.raises(DetectionError, match="gives 2 class scores, select.measure.onnx.classes lists 3"):
        det.detect_image(image)


def test_a_file_that_is_not_onnx_is_refused_in_one_line(tmp_path: Path, cfg: Config) -> None:
    bad = tmp_path / "model.onnx"
    bad.write_bytes(b"not a model")
    with pytest.raises(DetectionError, match="OpenCV cannot load this ONNX model"):
        OnnxDetector(dataclasses.replace(_onnx(bad)), cfg.select.foa.min_score)


def test_foa_run_with_the_onnx_detector_finds_the_red_apple(model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """The sample's red apple is its only red object: the red-blob model is a detector of it, end to end."""
    import json

    from tests.test_cli import run

    from .conftest import SAMPLES

    rec = SAMPLES / "pick-place-spatial.mcap"
    truth = json.loads((SAMPLES / "pick-place-spatial.truth.json").read_text())
    code, _, err = run(capsys, monkeypatch, "--set", f"select.measure.onnx.model={model}", "--set", "select.measure.onnx.classes=[apple, ball]",
                       "--set", f"select.measure.onnx.input_size={SIZE}", "run", str(rec), "-o", str(tmp_path), "--detector", "onnx")
    assert code == 0, err
    detect = json.loads((tmp_path / rec.stem / "detect.json").read_text())
    assert detect["grasp"]["hand"] == truth["hand"]
    assert abs(detect["grasp"]["t"] - truth["grasp"]["t"]) <= 0.2
    assert abs(detect["release"]["t"] - truth["release"]["t"]) <= 0.2
