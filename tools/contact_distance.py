"""How far the hand tip rests from the target's surface at the grasp, per kinematic variant (issue 12's diagnosis).

    python tools/contact_distance.py DATA/ RUNS/ out.json

DATA: recordings with truth sidecars (foa synth --dataset); RUNS: foa eval's
runs/ folder for them (select.npz per recording). Prints, per recording, the
drawn contact, the closing travel, the tip's median signed distance to the
surface during the hold (s_hold, m) and the grasp's error (s); writes them all.
"""
import json
import sys
from pathlib import Path

import numpy as np

from foa_cli import artifacts
from foa_cli.config import load_config
from foa_cli.recording.files import find_recordings, recording_name
from foa_cli.recording.reader import Recording
from foa_cli.stages.detect import contact, events
from foa_cli.stages.detect.stage import grasp_release

cfg = load_config()
rows: list[dict[str, object]] = []
orig = contact.surface_reach
def spy(secs, tips, still, dets, loc, grasp, c):
    keep = np.isin(loc.surf_det, dets)
    r = orig(secs, tips, still, dets, loc, grasp, c)
    if keep.sum() >= 8 and grasp:
        points = loc.surf_xyz[keep].astype(np.float64)
        cam = np.median(loc.det_cam[dets], axis=0)
        hold = np.abs(secs - secs[still]) <= c.hold_s
        s = contact.signed_distance(tips[hold], contact.completed_surface(points, cam), cam, c.surface_ray_m)
        spy.last = float(np.nanmedian(s))
    return r


events.surface_reach = spy  # measure s_hold where detect computes it, without changing what detect does
data, runs = Path(sys.argv[1]), Path(sys.argv[2])
for rec_path in find_recordings(data):
    name = recording_name(rec_path)
    truth = json.loads(rec_path.with_suffix(".truth.json").read_text())
    folder = runs / name
    if not (folder / "select.npz").exists():
        continue
    arrays = artifacts.read_npz(folder / "select.npz")
    rec = Recording(rec_path, cfg.recording)
    spy.last = None
    res, _, _ = grasp_release(rec, arrays, arrays["target_mask"], cfg)
    k = truth["kinematics"]
    g = res.grasp
    err = None if g is None else (g.event_ns - truth["grasp"]["stamp_ns"]) / 1e9
    rows.append({"name": name, "contact": k["contact"], "over": k["overshoot_m"], "tip": k["tip_offset_m"], "hz": k["skeleton_hz"],
                 "s_hold": spy.last, "err": err, "scenario": truth["scenario"]})
    print(name, k["contact"], round(k["overshoot_m"], 3), None if spy.last is None else round(spy.last, 4), err, flush=True)
json.dump(rows, open(sys.argv[3], "w"))
