"""The detect stage alone, under config overrides, on a dataset that ``foa eval`` has already run (its runs/
folder holds every recording's select.json and select.npz). For trying a detect setting without running the
detector and select again: a few seconds a recording instead of a minute.

    python tools/detect_only.py DATA RUNS [--set detect.KEY=VALUE ...] [--group condition|kinematics]

Prints the verbal FoA's table as ``foa eval`` does (report.md); on sequences, every step scored and the whole
sequences right; and the recordings (steps) whose grasp or release is
more than 0.2 s off, with their signed errors.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Optional

from foa_cli import artifacts, pipeline
from foa_cli.config import load_config
from foa_cli.eval.outcome import (
    Outcome,
    markdown_table,
    sequence_rows,
    sequence_table,
    step_outcomes,
    summarise,
    truth_of,
)
from foa_cli.eval.runner import every_point
from foa_cli.recording.files import find_recordings, recording_name
from foa_cli.recording.reader import Recording
from foa_cli.stages.detect.events import GraspRelease
from foa_cli.stages.detect.stage import Event, _said_ns, grasp_release_steps


def detect_alone(cfg_over: tuple[str, ...], rec_path: Path, runs: Path) -> Optional[tuple[Recording, list[GraspRelease]]]:
    """The recording and each step's chosen grasp and release, by detect alone on its selection in ``runs``, as
    foa detect chooses them (each step weighed by when it was said, with ``detect.said_prior``); None without a
    select.npz."""
    cfg = every_point(load_config(None, cfg_over))
    folder = artifacts.stage_dir(runs, recording_name(rec_path))
    if not (folder / artifacts.SELECT_NPZ).exists():
        return None
    rec = pipeline.shared_recording(rec_path, cfg)
    arrays = artifacts.read_npz(folder / artifacts.SELECT_NPZ, artifacts.SELECT_SCHEMA)
    masks = arrays["step_mask"] if "step_mask" in arrays else arrays["target_mask"][None, :]
    said = _said_ns(rec, folder, len(masks)) if cfg.detect.said_prior > 0 else None
    return rec, grasp_release_steps(rec, arrays, masks, cfg, said)[0]


def one(cfg_over: tuple[str, ...], rec_path: Path, runs: Path) -> list[Outcome]:
    """Every step's outcome (one, on a recording of one manipulation), as ``foa eval`` scores them."""
    truth = truth_of(rec_path)
    assert truth is not None
    name = recording_name(rec_path)
    found = detect_alone(cfg_over, rec_path, runs)
    if found is None:
        return step_outcomes(name, truth, "verbal-foa", [], "no select.npz")
    rec, results = found
    return step_outcomes(name, truth, "verbal-foa", [(Event.of(rec, r.grasp).to_doc() if r.grasp else None,
                                                       Event.of(rec, r.release).to_doc() if r.release else None) for r in results])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("data", type=Path)
    ap.add_argument("runs", type=Path)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", type=Path, help="also write every outcome here ({\"outcomes\": [...]}, as report.json has them)")
    args = ap.parse_args()
    from concurrent.futures import ProcessPoolExecutor

    recs = [r for r in find_recordings(args.data) if truth_of(r) is not None]
    over = tuple(args.overrides)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        outs = [o for per in pool.map(one, [over] * len(recs), recs, [args.runs] * len(recs)) for o in per]
    firsts = [o for o in outs if o.step == 1]
    if args.json:
        import dataclasses
        import json

        args.json.write_text(json.dumps({"outcomes": [dataclasses.asdict(o) for o in outs]}, indent=1))
    print(markdown_table(summarise(firsts)))
    if any(o.steps > 1 for o in outs):
        rows = sequence_rows(outs)
        print(sequence_table(rows))

        def whole(label: str, rows: list[dict[str, Any]]) -> str:
            right = round(sum(r["sequence_within_0.2"] * r["recordings"] for r in rows))
            return f"{label} {right}/{sum(r['recordings'] for r in rows)}"

        print("whole sequences right:", ", ".join(
            [whole(f"{n} steps", [r for r in rows if r["steps"] == n]) for n in sorted({r["steps"] for r in rows})]
            + [whole("moved or both", [r for r in rows if r["condition"] in ("moved", "both")])]))
    print(markdown_table(summarise([o for o in firsts if o.kinematics], "kinematics"), "kinematics"))
    for key in ("grasp_err", "release_err"):
        errs = [getattr(o, key) for o in outs]
        within = sum(e is not None and abs(e) <= 0.2 for e in errs)
        med = sorted(abs(e) for e in errs if e is not None)
        print(f"{key}: {within}/{len(errs)} within 0.2 s, median abs {med[len(med) // 2]:.3f} s")
    for o in outs:
        bad = [f"{k} " + ("missing" if v is None else f"{v:+.2f}")
               for k, v in (("grasp", o.grasp_err), ("release", o.release_err)) if v is None or abs(v) > 0.2]
        if bad or o.error:
            print(o.recording, f"step {o.step}/{o.steps}" if o.steps > 1 else "", o.kinematics, *bad, o.error)


if __name__ == "__main__":
    main()
