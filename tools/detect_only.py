"""The detect stage alone, under config overrides, on a dataset that ``foa eval`` has already run (its runs/
folder holds every recording's select.json and select.npz). For trying a detect setting without running the
detector and select again: a few seconds a recording instead of a minute.

    python tools/detect_only.py DATA RUNS [--set detect.KEY=VALUE ...] [--group condition|kinematics]

Prints the verbal FoA's table as ``foa eval`` does (report.md), and the recordings whose grasp or release is
more than 0.2 s off, with their signed errors.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from foa_cli import artifacts, pipeline
from foa_cli.config import load_config
from foa_cli.eval.outcome import Outcome, markdown_table, outcome, summarise, truth_of
from foa_cli.eval.runner import every_point
from foa_cli.recording.files import find_recordings, recording_name
from foa_cli.stages.detect.stage import Event, grasp_release


def one(cfg_over: tuple[str, ...], rec_path: Path, runs: Path) -> Outcome:
    cfg = every_point(load_config(None, cfg_over))
    truth = truth_of(rec_path)
    assert truth is not None
    name = recording_name(rec_path)
    folder = artifacts.stage_dir(runs, name)
    if not (folder / artifacts.SELECT_NPZ).exists():
        return outcome(name, truth, "verbal-foa", None, None, "no select.npz")
    rec = pipeline.shared_recording(rec_path, cfg)
    arrays = artifacts.read_npz(folder / artifacts.SELECT_NPZ, artifacts.SELECT_SCHEMA)
    result, _, _ = grasp_release(rec, arrays, arrays["target_mask"], cfg)
    g = Event.of(rec, result.grasp).to_doc() if result.grasp else None
    r = Event.of(rec, result.release).to_doc() if result.release else None
    return outcome(name, truth, "verbal-foa", g, r)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("data", type=Path)
    ap.add_argument("runs", type=Path)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    from concurrent.futures import ProcessPoolExecutor

    recs = [r for r in find_recordings(args.data) if truth_of(r) is not None]
    over = tuple(args.overrides)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        outs = list(pool.map(one, [over] * len(recs), recs, [args.runs] * len(recs)))
    print(markdown_table(summarise(outs)))
    print(markdown_table(summarise([o for o in outs if o.kinematics], "kinematics"), "kinematics"))
    for key in ("grasp_err", "release_err"):
        errs = [getattr(o, key) for o in outs]
        within = sum(e is not None and abs(e) <= 0.2 for e in errs)
        med = sorted(abs(e) for e in errs if e is not None)
        print(f"{key}: {within}/{len(errs)} within 0.2 s, median abs {med[len(med) // 2]:.3f} s")
    for o in outs:
        bad = [f"{k} " + ("missing" if v is None else f"{v:+.2f}")
               for k, v in (("grasp", o.grasp_err), ("release", o.release_err)) if v is None or abs(v) > 0.2]
        if bad or o.error:
            print(o.recording, o.kinematics, *bad, o.error)


if __name__ == "__main__":
    main()
