"""How far the surface rule can tell an at-rest hand from a decelerating one, in a noiseless model of the
synthesizer's own draws (foa_cli/synth/motion.py's Kinematics): no tracker jitter, no detector, no fit.

    python tools/contact_ambiguity.py [--n 20000] [--seed 0] [--share 0 0.3 0.5]

Each trial is one grasp along the approach's line: a minimum-jerk reach over 1.0-1.4 s (as the synthesizer draws
it) and of 25-60 cm (about the synthesizer's, from the hand's rest to the table, which it does not draw) that ends at
the surface (at-rest) or 1-4 cm past it (decelerating, the fingers closing), with the tracker's hand tip 0.5-2.5 cm
off the fingertip in a random direction (its component along the approach counts). The truth is where the true
fingertip meets the surface. The rule: if the tracked tip rests inside the surface, contact is where it was
``share`` of its resting depth inside (0: where it crossed the surface), cut to detect.closure_max_s (0.3 s)
before the rest; else the rest. Prints, per variant, the share of grasps within 0.2 s and the median error.

An at-rest hand whose tip sits a centimetre or two into the object along the approach rests as deep as a
decelerating hand whose fingers closed that far past first touch; the two have the same deceleration, so no rule
on the tip's path tells them apart. This is what the rule gets right in the model, before any noise.
"""

from __future__ import annotations

import argparse

import numpy as np

from foa_cli.config import load_config
from foa_cli.geometry import Array, min_jerk


def time_before_rest(depth: Array, length: Array, duration: Array) -> Array:
    """When, before it rests, a minimum-jerk reach of ``length`` over ``duration`` still has ``depth`` to go (s)."""
    u = np.linspace(0.0, 1.0, 4001)
    remaining = 1.0 - min_jerk(u)  # falls from 1 to 0
    frac = np.clip(depth / length, 0.0, 1.0)
    at = np.interp(-frac, -remaining, u)  # np.interp needs rising abscissae
    out: Array = (1.0 - at) * duration
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--share", type=float, nargs="+", default=[0.0, 0.3, 0.5])
    ap.add_argument("--closure-max", type=float, default=load_config().detect.closure_max_s,
                    help="the crossing is cut to this before the rest (default: detect.closure_max_s)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    n = args.n
    length, duration = rng.uniform(0.25, 0.6, n), rng.uniform(1.0, 1.4, n)
    decel = rng.random(n) < 0.5
    over = np.where(decel, rng.uniform(0.01, 0.04, n), 0.0)
    direction = rng.normal(0, 1, (n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    along = direction[:, 0] * rng.uniform(0.005, 0.025, n)  # the tip's offset along the approach (+: deeper)
    rest_depth = over + along
    truth = time_before_rest(over, length, duration)  # 0 for an at-rest hand
    inside = rest_depth > 0
    print(f"{n} grasps, seed {args.seed} (noiseless model of our synthesizer's draws)")
    for share in args.share:
        found = np.where(inside, time_before_rest((1.0 - share) * np.maximum(rest_depth, 0.0), length, duration), 0.0)
        found = np.minimum(found, args.closure_max)
        err = np.abs(found - truth)
        cells = []
        for name, rows in (("at-rest", ~decel), ("decelerating", decel)):
            cells.append(f"{name} {np.mean(err[rows] <= 0.2):.1%} within 0.2 s, median {np.median(err[rows]):.3f} s")
        print(f"share {share:g}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
