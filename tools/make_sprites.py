"""Cut the photographs that `foa synth --photos` composites into scenes (run once; output committed).

Sources, installed on a Debian machine with `apt-get install opencv-doc` and
`pip install scikit-image`:
- coffee.png: scikit-image's data.coffee(), a cup of coffee (CC0, Rachel Michetti);
- apple.jpg, orange.jpg: OpenCV's sample data (BSD-3-Clause).

Each is cut out with GrabCut inside a rectangle, cropped to the object and
written as a BGRA PNG of at most 192 px to foa_cli/synth/sprites/.

    python tools/make_sprites.py COFFEE.png APPLE.jpg ORANGE.jpg
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

OUT = Path(__file__).resolve().parent.parent / "foa_cli" / "synth" / "sprites"
# name -> (x0, y0, x1, y1) of the object, as fractions of the photograph
RECTS = {"cup": (0.25, 0.01, 0.86, 0.99), "apple": (0.03, 0.03, 0.92, 0.93), "orange": (0.08, 0.08, 0.97, 0.92)}


def cut(path: Path, rect: tuple[float, float, float, float]) -> np.ndarray:
    img = cv2.imread(str(path))
    h, w = img.shape[:2]
    x0, y0, x1, y1 = int(rect[0] * w), int(rect[1] * h), int(rect[2] * w), int(rect[3] * h)
    mask = np.zeros((h, w), np.uint8)
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    cv2.setRNGSeed(0)
    cv2.grabCut(img, mask, (x0, y0, x1 - x0, y1 - y0), bgd, fgd, 8, cv2.GC_INIT_WITH_RECT)
    alpha = np.where((mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD), 255, 0).astype(np.uint8)
    alpha = cv2.morphologyEx(alpha, cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(alpha)
    if n > 1:  # keep the largest piece: the object, not a stray spoon
        alpha = np.where(labels == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA])), 255, 0).astype(np.uint8)
    ys, xs = np.nonzero(alpha)
    crop = np.dstack([img, alpha])[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
    scale = 192 / max(crop.shape[:2])
    return cv2.resize(crop, (round(crop.shape[1] * scale), round(crop.shape[0] * scale)), interpolation=cv2.INTER_AREA)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, src in zip(("cup", "apple", "orange"), sys.argv[1:4]):
        cv2.imwrite(str(OUT / f"{name}.png"), cut(Path(src), RECTS[name]))
        print("wrote", OUT / f"{name}.png")


if __name__ == "__main__":
    main()
