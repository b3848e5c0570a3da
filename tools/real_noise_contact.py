"""Contact timing under a real tracker's noise (not foa's tracker model): the grasp rule on reaches that carry
the residuals of real Kinect v2 hand tips.

Each trial is a cup (radius 4 cm, its front as depth points) and a hand that reaches it from behind in one
minimum-jerk movement (0.9 to 1.5 s, 0.35 to 0.6 m), ending ``overshoot`` past first touch, held 0.5 s, and
then carried off. The tracker's hand tip is the true fingertip plus an offset of 0.5 to 2.5 cm in a random
direction plus a stretch of real residuals: a hand tip's deviation from its local quadratic fit (0.4 s) in
shared/fixtures/real/kinect-v2-skeleton/, samples the real tracker marked inferred included, taken at 30 Hz
or every other one for 15 Hz. The kinematics are ours; the noise is not.

    python tools/real_noise_contact.py [DIR] [--trials N] [--seed S] [--rule surface ...] [--set detect.KEY=VALUE ...]

Prints, per overshoot and rule (detect.contact), the grasp's median absolute error and the share within
0.1 and 0.2 s of the true first touch.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from foa_cli.config import load_config
from foa_cli.geometry import min_jerk
from foa_cli.stages.detect.events import candidates, choose
from foa_cli.stages.detect.locations import Locations
from foa_cli.synth.tracker import HANDTIPS_V2, local_fit, read_v2_csv

S = 1_000_000_000
ROOT = Path(__file__).resolve().parent.parent


def residuals(folder: Path) -> list[np.ndarray]:
    """Every hand tip's residual track (N x 3, m) at 30 Hz."""
    out = []
    for path in sorted(folder.glob("*.csv")):
        t, joints, _ = read_v2_csv(path)
        for j in HANDTIPS_V2:
            out.append(joints[:, j] - local_fit(t, joints[:, j]))
    return out


def trial(rng: np.random.Generator, noise: list[np.ndarray], overshoot: float, hz: float):  # type: ignore[no-untyped-def]
    centre, radius = np.array([1.0, 0.0, 0.8]), 0.04
    theta = np.linspace(-1.3, 1.3, 9)
    front = np.array([[centre[0] - radius * np.cos(a), radius * np.sin(a), z] for a in theta for z in (0.76, 0.8, 0.84)])
    frames = np.arange(0, 6 * S, S // 5)
    t0, dur, dist = 1.5, rng.uniform(0.9, 1.5), rng.uniform(0.35, 0.6)
    t_rest = t0 + dur
    stamps = frames[frames / S < t_rest + 0.5]  # the cup at rest until it is carried off
    n = len(stamps)
    loc = Locations(stamps, np.full(n, radius), np.arange(n), np.tile(np.floor(centre / 0.15).astype(np.int64), (n, 1)),
                    np.tile(centre - np.array([radius * 0.8, 0, 0]), (n, 1)), np.repeat(np.arange(n), len(front)),
                    np.tile(front, (n, 1)) + rng.normal(0, 0.002, (n * len(front), 3)), np.zeros((n, 3)))  # each frame's own depth noise
    hand_t = np.arange(0, 6 * S, int(S / hz))
    rest_x = centre[0] + radius - overshoot
    s = np.clip((hand_t / S - t0) / dur, 0, 1)
    x = rest_x + dist * (1 - min_jerk(s))
    true = np.stack([x, np.zeros_like(x), np.full_like(x, 0.8)], axis=1)
    true[hand_t / S > t_rest + 0.5] = [1.5, 0.3, 1.0]
    touch = float(hand_t[np.argmax(x <= centre[0] + radius + 1e-4)] / S)
    track = noise[int(rng.integers(len(noise)))]
    step = 2 if hz < 20 else 1
    track = track[::step]
    start = int(rng.integers(0, max(len(track) - len(hand_t), 0) + 1))
    chunk = np.resize(track[start:], (len(hand_t), 3))
    direction = rng.normal(0, 1, 3)
    offset = direction / np.linalg.norm(direction) * rng.uniform(0.005, 0.025)
    seen = true + offset + chunk
    left = np.tile(np.array([1.4, -0.4, 0.9]), (len(hand_t), 1))
    return loc, frames, hand_t, {"left": left, "right": seen}, touch


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", type=Path, default=ROOT.parent / "shared/fixtures/real/kinect-v2-skeleton")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rule", action="append", choices=["window", "surface", "stillness"], dest="rules",
                    help="the rules (detect.contact) to run; all three unless given")
    ap.add_argument("--set", action="append", default=[], dest="overrides", help="a config override, KEY=VALUE")
    args = ap.parse_args()
    noise = residuals(args.folder)
    if not noise:
        raise SystemExit(f"{args.folder}: no Kinect v2 skeleton CSVs here; pass the folder that holds "
                         "shared/fixtures/real/kinect-v2-skeleton's files")
    cfg = load_config(None, tuple(args.overrides))
    print("| overshoot | rule | n | found | grasp med abs (s) | <=0.1 s | <=0.2 s |\n|---|---|---|---|---|---|---|")
    for overshoot in (0.0, 0.01, 0.02, 0.03, 0.04):
        for rule in args.rules or ("window", "surface", "stillness"):
            rng = np.random.default_rng([args.seed, int(overshoot * 1000)])
            detect = dataclasses.replace(cfg.detect, contact=rule)
            errs = []
            for k in range(args.trials):
                loc, frames, hand_t, hands, touch = trial(rng, noise, overshoot, 15.0 if k % 2 else 30.0)
                g = choose(candidates(loc, frames, hand_t, hands, detect, cfg.select.shape), detect).grasp
                if g is not None:
                    errs.append(g.event_ns / S - touch)
            e = np.abs(np.array(errs))
            print(f"| {100 * overshoot:.0f} cm | {rule} | {args.trials} | {len(e)} | {np.median(e):.3f} | "
                  f"{100 * np.mean(e <= 0.1):.0f}% | {100 * np.mean(e <= 0.2):.0f}% |")


if __name__ == "__main__":
    main()
