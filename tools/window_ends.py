"""Where the truth lies in the span each chosen event was timed in (detect.json's "window": from where the tip
reached the target's surface to where the approach ended, for a grasp; mirrored for a release), per kinematic
variant, on a dataset that ``foa eval`` has already run (its runs/ folder holds every recording's select.npz).

    python tools/window_ends.py DATA RUNS [--scenario open] [--set detect.KEY=VALUE ...]

For each event kind, contact variant and skeleton rate: how many events, the median signed error of the moment
taken, of the window's two ends (s, against the truth), the window's median length, and how many are within
0.2 s. An end whose median error is near 0 for one variant and the other's near 0 for the other says which end
each variant's contact lies at. Single-step recordings only (the first step of a sequence is scored).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Optional

import numpy as np
from detect_only import detect_alone  # tools/, beside this script

from foa_cli.eval.outcome import truth_of
from foa_cli.recording.files import find_recordings

Row = tuple[str, str, float, float, float, float]  # kind, variant, error, window start and end errors, length


def one(over: tuple[str, ...], rec_path: Path, runs: Path) -> list[Row]:
    truth = truth_of(rec_path)
    found = detect_alone(over, rec_path, runs) if truth is not None else None
    if truth is None or found is None:
        return []
    result = found[1][0]
    kin = truth.get("kinematics") or {}
    variant = f"{kin.get('contact', '?')} {kin.get('skeleton_hz', 0):.0f} Hz"
    start = int(truth["start_ns"])
    rows: list[Row] = []
    for kind, c in (("grasp", result.grasp), ("release", result.release)):
        if c is None:
            continue
        t = float(truth[kind]["t"])
        w0, w1 = ((w - start) / 1e9 - t for w in c.window_ns)
        rows.append((kind, variant, (c.event_ns - start) / 1e9 - t, w0, w1, w1 - w0))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("data", type=Path)
    ap.add_argument("runs", type=Path)
    ap.add_argument("--scenario", default=None, help="only recordings whose name begins so (open, pick-place)")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    scenario: Optional[str] = args.scenario
    recs = [r for r in find_recordings(args.data) if scenario is None or r.name.startswith(scenario)]
    over = tuple(args.overrides)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = [row for per in pool.map(one, [over] * len(recs), recs, [args.runs] * len(recs)) for row in per]
    print("| event | variant | n | error (median, s) | window start | window end | length | within 0.2 s |")
    print("|---|---|---|---|---|---|---|---|")
    for kind in ("grasp", "release"):
        for variant in sorted({r[1] for r in rows}):
            sel = np.array([r[2:] for r in rows if r[0] == kind and r[1] == variant])
            if not len(sel):
                continue
            med = np.median(sel, axis=0)
            print(f"| {kind} | {variant} | {len(sel)} | {med[0]:+.3f} | {med[1]:+.3f} | {med[2]:+.3f} | {med[3]:.3f} "
                  f"| {int((np.abs(sel[:, 0]) <= 0.2).sum())} |")


if __name__ == "__main__":
    main()
