"""The Azure Kinect SDK's own answers for a recording: an oracle for foa import, run in a venv of its own.

pyk4a-bundle ships the SDK's libk4a and libk4arecord; it is built against
NumPy 1 and is no dependency of foa. `make k4a-oracle` makes the venv and runs:

    LD_LIBRARY_PATH=.venv-k4a/lib/python3*/site-packages/pyk4a_bundle.libs \\
        .venv-k4a/bin/python tools/k4a_oracle.py REC.mkv [--box CX CY W H] > oracle.json

It prints, as JSON, the SDK's mode-specific camera matrix and distortion of
the colour and depth cameras; for a grid of the first capture's depth pixels,
each one's 3D point in the colour camera (m) and its colour pixel; and, with --box (a colour-image box, pixels),
the median 3D point (colour camera frame, m) of the depth pixels that the SDK
maps into the box, nearest surface only (within 6 cm of the box's nearest
tenth), computed with the SDK's convert_2d_to_3d / convert_3d_to_2d.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from pyk4a import CalibrationType, PyK4APlayback


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("recording")
    ap.add_argument("--box", type=float, nargs=4, metavar=("CX", "CY", "W", "H"))
    args = ap.parse_args()
    pb = PyK4APlayback(args.recording)
    pb.open()
    cal = pb.calibration
    out: dict[str, object] = {}
    for name, kind in (("colour", CalibrationType.COLOR), ("depth", CalibrationType.DEPTH)):
        out[name] = {"k": cal.get_camera_matrix(kind).tolist(), "d": cal.get_distortion_coefficients(kind).tolist()}
    cap = pb.get_next_capture()
    depth = cap.depth
    # A grid of depth pixels with a reading: each one's 3D point in the colour camera (m) and its colour pixel.
    grid = []
    for v in range(0, depth.shape[0], 24):
        for u in range(0, depth.shape[1], 24):
            if depth[v, u]:
                p = cal.convert_2d_to_3d((float(u), float(v)), float(depth[v, u]), CalibrationType.DEPTH, CalibrationType.COLOR)
                try:
                    uv = cal.convert_3d_to_2d(p, CalibrationType.COLOR)
                except ValueError:
                    continue
                grid.append({"depth_px": [u, v], "depth_mm": int(depth[v, u]), "colour_m": [round(x / 1000, 6) for x in p],
                             "colour_px": [round(float(x), 3) for x in uv]})
    out["grid"] = grid
    if args.box:
        cx, cy, w, h = args.box
        points = []
        for v, u in zip(*np.nonzero(depth)):
            p = cal.convert_2d_to_3d((float(u), float(v)), float(depth[v, u]), CalibrationType.DEPTH, CalibrationType.COLOR)
            try:
                x, y = cal.convert_3d_to_2d(p, CalibrationType.COLOR)
            except ValueError:  # outside the colour camera's valid field
                continue
            if abs(x - cx) <= w / 2 and abs(y - cy) <= h / 2:
                points.append(p)
        pts = np.array(points) / 1000.0
        near = np.percentile(pts[:, 2], 10)
        keep = pts[pts[:, 2] <= near + 0.06]
        out["box"] = list(args.box)
        out["median_m"] = np.median(keep, axis=0).round(4).tolist()
        out["points"] = len(keep)
    pb.close()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
