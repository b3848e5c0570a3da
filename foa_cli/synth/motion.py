"""The demonstrator's motion: the kinematics drawn per recording, key-framed tracks, and the body around the hands.

Times are seconds; positions metres in ``world`` (z up).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from foa_cli.geometry import Array, min_jerk


@dataclass(frozen=True)
class Kinematics:
    """How this demonstrator's hand meets and leaves the object, drawn per recording (the truth records it).

    - ``at-rest``: the reach ends on the object's surface; contact is where the hand stops (and, at the
      release, where it starts to leave).
    - ``decelerating``: the fingertip meets the surface while the hand still decelerates and goes on
      ``overshoot_m`` past it as the fingers close, and holds it so; at the release the hand starts to
      move that far inside the grip, and contact ends once it is out.
    The object first moves ``grasp_pause_s`` after contact; the hand lets go ``release_pause_s`` after
    the object comes to rest. Having let go, it withdraws in one movement of about ``withdrawal_s`` (each
    withdrawal within 20% of it): some demonstrators draw the hand back briskly, some slowly.
    """

    contact: str
    overshoot_m: float
    grasp_pause_s: float
    release_pause_s: float
    skeleton_hz: float
    tip_offset_m: tuple[float, float, float]  # where the tracker's hand-tip joint sits from the true fingertip
    withdrawal_s: float  # the demonstrator's pace of withdrawal, s

    @staticmethod
    def draw(rng: np.random.Generator, skeleton_hz: float = 0.0, cap_m: float = 0.04) -> Kinematics:
        contact = str(rng.choice(["at-rest", "decelerating"]))
        over = float(rng.uniform(0.01, cap_m)) if contact == "decelerating" else 0.0
        pauses = rng.uniform(0.1, 0.6, 2)
        hz = float(skeleton_hz) if skeleton_hz > 0 else float(rng.choice([15.0, 30.0]))
        # A few cm, in any direction: the body tracker's hand tip is not the fingertip.
        direction = rng.normal(0, 1, 3)
        offset = direction / np.linalg.norm(direction) * rng.uniform(0.005, 0.025)
        # Drawn last, so that what is drawn before is as it was. Real hands leaving a hold (the Kinect v2
        # gestures of shared/fixtures/real; python -m foa_cli.synth.tracker) go from 4 to 8 cm away in 0.051 s
        # (median of 19 departures). Ours, measured the same way at 30 Hz (80 withdrawals): 0.064-0.125 s at
        # 1.0-1.5 s, the one pace before (median 0.096); 0.047-0.124 s at this one (median 0.073).
        withdrawal = float(rng.uniform(0.7, 1.3))
        return Kinematics(contact, over, float(pauses[0]), float(pauses[1]), hz,
                          (float(offset[0]), float(offset[1]), float(offset[2])), withdrawal)


@dataclass
class Track:
    """A piecewise min-jerk path through keyframes (time s, position m).

    A segment may arc: it rises ``arc`` metres at its middle, as a hand that
    reaches over a table does, without stopping on the way. Or it may follow
    a path (position at time t), as a hand that holds a door's handle moves
    with the handle: the path must meet the segment's keyframes at its ends.
    A path may arc too (demo.clear_paths lifts a withdrawal over what stands in its way).
    """

    times: list[float] = field(default_factory=list)
    points: list[Array] = field(default_factory=list)
    arcs: list[float] = field(default_factory=list)
    paths: list[Optional[Callable[[float], Array]]] = field(default_factory=list)

    def key(self, t: float, p: Array, arc: float = 0.0, path: Optional[Callable[[float], Array]] = None) -> None:
        self.times.append(float(t))
        self.points.append(np.asarray(p, dtype=np.float64))
        self.arcs.append(float(arc))
        self.paths.append(path)

    def at(self, t: float) -> Array:
        ts = self.times
        if t <= ts[0]:
            return self.points[0].copy()
        if t >= ts[-1]:
            return self.points[-1].copy()
        i = int(np.searchsorted(ts, t, side="right"))
        follow = self.paths[i]
        s = (t - ts[i - 1]) / max(ts[i] - ts[i - 1], 1e-9)
        a = float(min_jerk(np.array(s)))
        if follow is not None:
            out = np.asarray(follow(t), dtype=np.float64).copy()
        else:
            out = (1 - a) * self.points[i - 1] + a * self.points[i]
        if self.arcs[i]:
            out[2] += self.arcs[i] * np.sin(np.pi * a)
        return out


def body_joints(person: Array, tips: dict[str, Array]) -> Array:
    """32 Kinect joints (world) of a person standing at ``person`` facing -x."""
    fwd, left, up = np.array([-1.0, 0, 0]), np.array([0, -1.0, 0]), np.array([0, 0, 1.0])
    base = person + np.array([-0.08, 0, 0])  # a slight lean over the table
    j = np.zeros((32, 3))

    def at(f: float, side: float, u: float) -> Array:
        result: Array = base + f * fwd + side * left + u * up
        return result

    j[0], j[1], j[2], j[3] = at(0.08, 0, 0.95), at(0.1, 0, 1.12), at(0.12, 0, 1.30), at(0.13, 0, 1.47)
    j[26], j[27] = at(0.15, 0, 1.60), at(0.25, 0, 1.60)
    j[28], j[29], j[30], j[31] = at(0.23, 0.03, 1.64), at(0.16, 0.07, 1.61), at(0.23, -0.03, 1.64), at(0.16, -0.07, 1.61)
    for side, sign, (clav, sh, el, wr, hd, tip, th, hip, kn, an, ft) in (
        ("left", 1.0, (4, 5, 6, 7, 8, 9, 10, 18, 19, 20, 21)),
        ("right", -1.0, (11, 12, 13, 14, 15, 16, 17, 22, 23, 24, 25)),
    ):
        j[clav] = at(0.12, sign * 0.04, 1.43)
        j[sh] = at(0.12, sign * 0.19, 1.40)
        j[hip], j[kn] = at(0.08, sign * 0.1, 0.92), at(0.05, sign * 0.1, 0.5)
        j[an], j[ft] = at(0.0, sign * 0.1, 0.08), at(0.12, sign * 0.1, 0.02)
        tip_p = tips[side]
        to_tip = tip_p - j[sh]
        dist = np.linalg.norm(to_tip)
        direction = to_tip / max(dist, 1e-6)
        j[tip] = tip_p
        j[hd] = tip_p - direction * 0.08
        j[wr] = j[hd] - direction * 0.07
        reach = np.linalg.norm(j[wr] - j[sh])
        upper, fore = 0.29, 0.26
        a = float(np.clip((upper ** 2 - fore ** 2 + reach ** 2) / (2 * max(float(reach), 1e-6)), 0, upper))
        bend = np.sqrt(max(upper ** 2 - a ** 2, 0.0))
        outward = sign * left - direction * float(np.dot(sign * left, direction))
        outward = outward / max(np.linalg.norm(outward), 1e-6)
        down = -up - direction * float(np.dot(-up, direction))
        down = down / max(np.linalg.norm(down), 1e-6)
        elbow_dir = outward * 0.5 + down * 0.87
        j[el] = j[sh] + (j[wr] - j[sh]) / max(reach, 1e-6) * a + elbow_dir / np.linalg.norm(elbow_dir) * bend
        j[th] = j[hd] + sign * left * 0.03 + up * 0.01
    return j
