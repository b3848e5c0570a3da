"""The grasp-release detector (paper III-B-3): the grasp-release FoA.

For every voxel holding more than one target detection, Eq. 1 gives the
moment T_i each hand tip comes nearest to the target's position there; the
target's existence probability in the voxel before and after T_i says whether
that moment is a grasp, a release, or unrelated.

Beyond the paper:
- Eq. 1's argmin falls anywhere in the dwell while the hand holds a still
  object. The grasp is taken where contact begins: the start of the run of
  samples around T_i in which the hand stays within ``contact_margin_m`` of its
  closest approach; the release where that run ends.
- ``location: points`` (the default) places the target by the voxels its depth
  points occupy, not only by the voxel of their mean, so a large object (a
  fridge) is near the handle the hand holds, and a door that swings away
  empties the voxel it left. ``location: centroid`` is the paper's rule; then
  the distance threshold grows by the object's extent.
- Several grasp candidates: candidates of one hand that share a dwell are
  one event; within it, the one where the hand came nearest
  (among those with 60% of the best credibility) stands for it. The release
  is chosen with the grasp: the same hand, its dwell beginning after the
  grasp's ends (one dwell is never both); of such pairs, the best-evidenced
  wins. Without a pair, the best grasp and the best release stand alone (and
  foa run refuses the task).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import DetectConfig
from foa_cli.geometry import Array

HANDS = ("left", "right")


@dataclass(frozen=True)
class Locations:
    """Where the target was seen: per observation, its detection, voxel, centroid (env, m)."""

    det_stamp_ns: NDArray[np.int64]  # per target detection
    det_extent: Array  # per target detection, m
    obs_det: NDArray[np.int64]  # per observation: index into the detections
    obs_voxel: NDArray[np.int64]  # per observation, 3
    obs_centroid: Array  # per observation, 3


@dataclass(frozen=True)
class Candidate:
    """One T_i of Eq. 1 with its classification."""

    voxel: tuple[int, int, int]
    hand: str
    stamp_ns: int  # T_i: the closest approach
    contact_start_ns: int
    contact_end_ns: int
    distance_m: float
    p_before: float
    p_after: float
    kind: str  # grasp | release | unrelated
    position: tuple[float, float, float]  # Obj_i: median of the target's positions in the voxel
    detections: int

    @property
    def evidence(self) -> float:
        """How clearly the existence probability changes at T_i, in the direction of its kind."""
        sign = 1.0 if self.kind == "grasp" else -1.0
        return sign * (self.p_before - self.p_after)

    @property
    def event_ns(self) -> int:
        """The grasp's contact start, or the release's contact end."""
        return self.contact_start_ns if self.kind == "grasp" else self.contact_end_ns


@dataclass(frozen=True)
class GraspRelease:
    """The grasp-release FoA: the chosen grasp and release, and every candidate."""

    grasp: Optional[Candidate]
    release: Optional[Candidate]
    candidates: list[Candidate]


def existence_window(frame_stamps: NDArray[np.int64], cfg: DetectConfig) -> int:
    """Frames in the smoothing window: 10% of the demonstration (paper Fig. 4), at most window_max_s.

    The cap is beyond the paper: in a long recording where one manipulation
    takes a few seconds, 10% of the whole would blur it away.
    """
    if len(frame_stamps) < 2:
        return 1
    rate = (len(frame_stamps) - 1) / max((int(frame_stamps[-1]) - int(frame_stamps[0])) / 1e9, 1e-9)
    return max(1, int(round(min(cfg.window_fraction * len(frame_stamps), cfg.window_max_s * rate))))


def smooth_existence(exists: Array, window: int) -> Array:
    """Moving average of a 0/1 series over ``window`` samples (centred, edges renormalised)."""
    if window <= 1:
        return exists.astype(np.float64)
    kernel = np.ones(window)
    num = np.convolve(exists.astype(np.float64), kernel, mode="same")
    den = np.convolve(np.ones(len(exists)), kernel, mode="same")
    return num / den


def _median_filter(x: Array, k: int) -> Array:
    if k <= 1 or len(x) < k:
        return x
    pad = k // 2
    padded = np.pad(x, pad, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, k)
    return np.median(windows, axis=1)


def _contact(d: Array, i: int, margin: float) -> tuple[int, int]:
    """The run of samples around ``i`` within ``margin`` of d[i]."""
    near = d <= d[i] + margin
    lo, hi = i, i
    while lo > 0 and near[lo - 1]:
        lo -= 1
    while hi < len(d) - 1 and near[hi + 1]:
        hi += 1
    return lo, hi


def _onset(t: Array, e: Array, guess: float, start: bool, span: float = 0.5) -> float:
    """Sub-sample time where the hand's approach meets its dwell (or the dwell its departure).

    Fits e(t)^2 = c^2 + (a * max(0, tc - t)^p)^2 (approach; mirrored for a
    departure; c is the tracker's jitter, which adds in quadrature)
    over the samples within ``span`` s of the first guess: a flat dwell joined
    smoothly by a decelerating approach, p in {2, 3}, tc on a fine grid. The
    margin rule alone fires early on a decelerating approach and late on an
    accelerating departure; the fitted joint does not.
    """
    # Only the last centimetres of the approach follow a power law; farther out it is a reach.
    sel = (t >= guess - span) & (t <= guess + span) & (e <= 0.05)
    ts, es = t[sel], e[sel]
    if len(ts) < 5:
        return guess
    best, best_cost = guess, np.inf
    e2 = es * es
    for tc in np.arange(guess - span / 2, guess + span / 2 + 1e-9, 0.01):
        for power in (2.0, 3.0):
            # The tracker's jitter adds in quadrature: e^2 = c^2 + (a (tc - t)^p)^2, linear in (c^2, a^2).
            x = np.maximum(0.0, (tc - ts) if start else (ts - tc)) ** (2 * power)
            a = np.column_stack([np.ones(len(ts)), x])
            coef, *_ = np.linalg.lstsq(a, e2, rcond=None)
            if coef[1] < 0 or coef[0] < 0:
                continue
            cost = float(((a @ coef - e2) ** 2).sum())
            if cost < best_cost:
                best, best_cost = float(tc), cost
    return best


def candidates(loc: Locations, frame_stamps: NDArray[np.int64], hand_stamps: NDArray[np.int64],
               hands: dict[str, Array], cfg: DetectConfig) -> list[Candidate]:
    """Every T_i of Eq. 1, for both hands and every voxel with more than one target detection."""
    out: list[Candidate] = []
    if len(loc.obs_det) == 0 or len(frame_stamps) == 0:
        return out
    window = existence_window(frame_stamps, cfg)
    frame_index = {int(s): i for i, s in enumerate(frame_stamps)}
    voxels, inverse = np.unique(loc.obs_voxel, axis=0, return_inverse=True)
    for v, voxel in enumerate(voxels):
        rows = np.flatnonzero(inverse.ravel() == v)
        dets = np.unique(loc.obs_det[rows])
        if len(dets) < cfg.min_detections:
            continue
        obj = np.median(loc.obs_centroid[rows], axis=0)
        exists = np.zeros(len(frame_stamps))
        for d in dets:
            idx = frame_index.get(int(loc.det_stamp_ns[d]))
            if idx is not None:
                exists[idx] = 1.0
        prob = smooth_existence(exists, window)
        limit = cfg.max_hand_distance_m + (float(np.nanmedian(loc.det_extent[dets])) if cfg.location == "centroid" else 0.0)
        for hand in HANDS:
            c = _candidate(tuple(int(x) for x in voxel), hand, obj, len(dets), hand_stamps, hands[hand], frame_stamps, prob, limit, cfg)
            if c is not None:
                out.append(c)
    return out


def _stillest(secs: Array, tips: Array, i: int, near: tuple[int, int], reach_s: float = 1.0) -> int:
    """The sample near ``i`` where the hand moves least, while it stays near the object.

    Eq. 1's closest approach can fall while the hand still travels (a carried
    object's centre passes the voxel's); the dwell it belongs to is the
    stillest moment of the same visit: within ``near`` (the run of samples
    around ``i`` within the distance limit) and ``reach_s`` of ``i``.
    """
    lo = max(near[0], int(np.searchsorted(secs, secs[i] - reach_s)))
    hi = min(near[1] + 1, int(np.searchsorted(secs, secs[i] + reach_s, side="right")))
    best, best_spread = i, np.inf
    for k in range(lo, hi):
        near = tips[(secs >= secs[k] - 0.15) & (secs <= secs[k] + 0.15)]
        spread = float(np.median(np.linalg.norm(near - np.median(near, axis=0), axis=1))) + 0.002 * abs(secs[k] - secs[i])
        if spread < best_spread:
            best, best_spread = k, spread
    return best


def _dwell(secs: Array, tips: Array, i: int, near: tuple[int, int], cfg: DetectConfig) -> tuple[float, float]:
    """The hand's dwell around sample ``i`` (seconds from the first sample).

    Contact is taken from the hand alone (it stays still while it closes on
    or lets go of an object), so the object's size and shape do not bias it:
    the run of samples near the hand's position at ``i``, its ends refined by
    :func:`_onset`.
    """
    i = _stillest(secs, tips, i, near)
    lo, hi = int(np.searchsorted(secs, secs[i] - 0.1)), int(np.searchsorted(secs, secs[i] + 0.1, side="right")) - 1
    for _ in range(2):  # the dwell's centre, then the dwell around it, twice
        centre = np.median(tips[lo:hi + 1], axis=0)
        e = _median_filter(np.linalg.norm(tips - centre, axis=1), cfg.smooth_samples)
        lo, hi = _contact(e, i, max(cfg.contact_margin_m - e[i], 0.0))
    start = _onset(secs, e, float(secs[lo]), start=True)
    end = _onset(secs, e, float(secs[hi]), start=False)
    return min(start, float(secs[i])), max(end, float(secs[i]))


def _candidate(voxel: tuple[int, ...], hand: str, obj: Array, n: int, stamps: NDArray[np.int64], tips: Array,
               frame_stamps: NDArray[np.int64], prob: Array, limit: float, cfg: DetectConfig) -> Optional[Candidate]:
    ok = np.all(np.isfinite(tips), axis=1)
    if ok.sum() < 2:
        return None
    st, pos = stamps[ok], tips[ok]
    d = _median_filter(np.linalg.norm(pos - obj, axis=1), cfg.smooth_samples)
    i = int(np.argmin(d))  # Eq. 1
    if d[i] > limit:
        return None
    visit = _contact(d, i, limit - d[i])  # the samples of this visit: within the distance limit
    start, end = _dwell((st - st[0]) / 1e9, pos, i, visit, cfg)
    t = int(st[i])
    before, after = prob[frame_stamps < t], prob[frame_stamps > t]
    pb = float(before.mean()) if len(before) else float("nan")
    pa = float(after.mean()) if len(after) else float("nan")
    th = cfg.existence_threshold
    kind = "unrelated"
    if pb >= th and pa < th:
        kind = "grasp"
    elif pb < th and pa >= th:
        kind = "release"
    return Candidate((voxel[0], voxel[1], voxel[2]), hand, t, int(st[0]) + int(round(start * 1e9)), int(st[0]) + int(round(end * 1e9)), float(d[i]), pb, pa, kind,
                     (float(obj[0]), float(obj[1]), float(obj[2])), n)


def credibility(c: Candidate) -> float:
    """Evidence, discounted when the hand did not dwell: a passing hand closes on nothing."""
    dwell_s = (c.contact_end_ns - c.contact_start_ns) / 1e9
    return c.evidence * min(1.0, dwell_s / 0.3)


def _same_dwell(a: Candidate, b: Candidate) -> bool:
    """Two candidates of one hand whose dwells overlap by half the shorter: one event."""
    overlap = min(a.contact_end_ns, b.contact_end_ns) - max(a.contact_start_ns, b.contact_start_ns)
    shorter = min(a.contact_end_ns - a.contact_start_ns, b.contact_end_ns - b.contact_start_ns)
    return a.hand == b.hand and overlap >= 0.5 * max(shorter, 1)


def _clusters(cands: list[Candidate]) -> list[list[Candidate]]:
    """Candidates that share a dwell: one event of an object seen in several voxels."""
    out: list[list[Candidate]] = []
    for c in sorted(cands, key=lambda c: (c.hand, c.contact_start_ns, c.voxel)):
        joined = [g for g in out if any(_same_dwell(m, c) for m in g)]
        for g in joined[1:]:
            joined[0].extend(g)
            out.remove(g)
        if joined:
            joined[0].append(c)
        else:
            out.append([c])
    return out


def _best(group: list[Candidate]) -> Candidate:
    """The member where the hand came nearest, among the well-evidenced ones: the contact itself."""
    top = max(credibility(c) for c in group)
    strong = [c for c in group if credibility(c) >= 0.6 * top]
    return min(strong, key=lambda c: (round(c.distance_m, 4), -round(credibility(c), 6), c.stamp_ns))


def choose(cands: list[Candidate]) -> GraspRelease:
    """The grasp and release that the evidence supports best, consistently ordered (see module doc)."""
    grasps = [_best(g) for g in _clusters([c for c in cands if c.kind == "grasp"])]
    releases = [_best(g) for g in _clusters([c for c in cands if c.kind == "release"])]
    # The same hand, and the release's dwell begins after the grasp's ends: one dwell is never both.
    pairs = [(g, r) for g in grasps for r in releases
             if r.hand == g.hand and r.contact_start_ns >= g.contact_end_ns - 100_000_000 and r.contact_end_ns > g.contact_start_ns]
    if pairs:
        g, r = max(pairs, key=lambda p: (round(credibility(p[0]) + credibility(p[1]), 6), -p[0].distance_m - p[1].distance_m))
        return GraspRelease(g, r, cands)
    best = lambda group: max(group, key=lambda c: (round(credibility(c), 6), -c.distance_m)) if group else None  # noqa: E731
    return GraspRelease(best(grasps), best(releases), cands)
