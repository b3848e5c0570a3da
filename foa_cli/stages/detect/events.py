"""The grasp-release detector (paper III-B-3): the grasp-release FoA.

For every voxel holding more than one target detection, Eq. 1 gives the
moment T_i each hand tip comes nearest to the target's position there; the
target's existence probability in the voxel before and after T_i says whether
that moment is a grasp, a release, or unrelated.

Beyond the paper:
- Eq. 1's argmin falls anywhere in the dwell while the hand holds a still
  object. The grasp is taken where contact begins: where the hand's reach
  into its dwell near T_i ends, by a minimum-jerk fit of the deceleration;
  the release where the departure from its dwell begins.
- ``location: points`` (the default) places the target by the voxels its depth
  points occupy, not only by the voxel of their mean, so a large object (a
  fridge) is near the handle the hand holds, and a door that swings away
  empties the voxel it left. ``location: centroid`` is the paper's rule; then
  the distance threshold grows by the object's extent.
- Several grasp candidates: candidates of one hand that share a dwell are
  one event; within it, the one where the hand held still nearest
  (among those with ``strong_share`` of the best credibility) stands for it.
  Credibility (:func:`credibility`) weighs Eq. 1's evidence by the dwell, by
  the distance at which the hand held, and by the existence probability's
  change near the dwell itself. The release
  is chosen with the grasp: the same hand, its dwell beginning after the
  grasp's ends (one dwell is never both); of such pairs, the best-evidenced
  wins. Without a pair, the best grasp and the best release stand alone (and
  foa run refuses the task).
- Places (``places``): the existence is also measured where the target's
  centre stood, free of the grid, since a short move can leave an object in
  the voxels it occupied. A target that vanishes (or appears) with no hand
  near it was hidden, not carried (``hidden_ends``): the frames after (before)
  say nothing.
- Several steps (an instruction of several manipulations): each step's
  candidates over its own object's detections, the pairs assigned jointly,
  in time order (:func:`choose_sequence`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import DetectConfig, ShapeConfig
from foa_cli.geometry import Array
from foa_cli.stages.detect.contact import (
    dwell,
    hand_motion,
    hand_travel,
    median_filter,
    near_run,
    surface_crossing,
    surface_reach,
)
from foa_cli.stages.detect.locations import Locations

HANDS = ("left", "right")
DEFINITION = "grasp: the first moment the hand touches the target; release: the last moment it touches it"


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
    rule: str = "approach"  # how the event was timed: window, surface or approach (see DetectConfig.contact)
    window_ns: tuple[int, int] = (0, 0)  # the event lies in this span: from the surface's reach to the approach's end
    centre: Optional[tuple[float, float, float]] = None  # the object's centre, from its round shape (None: not round)
    shape: str = "points"  # what placed the centre: cylinder or sphere, or points (not round: position stands for it)
    hold_distance_m: float = float("nan")  # the hand tip's distance to Obj_i where it held still (a passing hand holds farther off)
    change: float = 1.0  # the existence probability's change across the dwell (or visit), within one window of it (see credibility)
    where: str = "voxel"  # what the target's existence was measured in: a voxel, or a place (see places)
    hold_motion_m: float = 0.0  # how far the hand moved across its stillest moment (still_by): a hand that passes never held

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


def existence_window(frame_stamps: NDArray[np.int64], cfg: DetectConfig, steps: int = 1) -> float:
    """The smoothing window (s): 10% of the demonstration (paper Fig. 4), at most window_max_s; of ``steps``
    manipulations in one recording, 10% of each one's share of it (the paper's demonstrations showed one).

    In time, not in frames: a network detector looks sparsely where no hand
    is near an object (select.measure.look), so the frames it looked at are
    not evenly spaced. The cap is beyond the paper: in a long recording
    where one manipulation takes a few seconds, 10% of the whole would blur
    it away.
    """
    if len(frame_stamps) < 2:
        return 0.0
    n = len(frame_stamps)
    span = (int(frame_stamps[-1]) - int(frame_stamps[0])) / 1e9 * n / (n - 1)  # the frames' span, one frame's share included
    return min(cfg.window_fraction * span / max(steps, 1), cfg.window_max_s)


def frame_weights(stamps_ns: NDArray[np.int64]) -> Array:
    """The time each frame looked at stands for: half the gaps to its neighbours (an end frame: its one gap).

    Equal where the frames are evenly spaced. Where a network detector
    looked sparsely (no hand near an object) one frame stands for seconds of
    a scene that nothing changed, and the frames it took densely (a hand
    near, often hiding the object) do not outvote them.
    """
    if len(stamps_ns) < 2:
        return np.ones(len(stamps_ns))
    gap = np.diff(stamps_ns.astype(np.float64)) / 1e9
    before = np.concatenate([[gap[0]], gap])
    after = np.concatenate([gap, [gap[-1]]])
    result: Array = 0.5 * (before + after)
    return result


def counted_frames(frame_stamps: NDArray[np.int64], det_stamps: NDArray[np.int64], cfg: DetectConfig,
                   hidden: tuple[bool, bool] = (False, False)) -> tuple[NDArray[np.int64], Array]:
    """The frames the existence probability is measured over (``detect.existence_frames``), and the time each
    stands for (:func:`frame_weights`, of all the frames: a frame left out does not lend its share to those kept).
    Every frame looked at (``all``, the paper's), or (``detected``) all but those between two sightings of the
    target that found it nowhere. Such a frame says nothing of where it is (the detector missed it, a hand hid
    it). Before the target is first seen and after it is last seen, it is not there (carried out of view), unless
    ``hidden`` says (for the frames before, and after) that it appeared or vanished with no hand near it
    (:func:`hidden_ends`): then it stood there unseen, and those frames say nothing either."""
    weights = frame_weights(frame_stamps)
    seen = np.isin(frame_stamps, det_stamps)
    if cfg.existence_frames != "detected" or seen.sum() < 2:
        return frame_stamps, weights
    first, last = np.flatnonzero(seen)[[0, -1]]
    at = np.arange(len(seen))
    keep = seen | ((at < first) & (not hidden[0])) | ((at > last) & (not hidden[1]))
    return frame_stamps[keep], weights[keep]


def hidden_ends(loc: Locations, hand_stamps: NDArray[np.int64], hands: dict[str, Array],
                cfg: DetectConfig) -> tuple[bool, bool]:
    """Whether the target appeared (first sighting) and vanished (last sighting) with no hand near it.

    An object carried out of view vanishes in the hand, and one brought into
    view appears in it; one that vanishes where no hand is near was hidden
    (an object set down in front of it, the demonstrator standing before it),
    and one that appears so was there unseen (a door opened on it). Near:
    within ``max_hand_distance_m`` of its points, at a hand tip known within
    ``hidden_hand_s`` of the sighting; with no hand tip known then, it is not
    hidden (the paper's reading). ``hidden_hand_s`` <= 0: never hidden.
    """
    if cfg.hidden_hand_s <= 0 or len(loc.det_stamp_ns) == 0:
        return False, False
    half = int(cfg.hidden_hand_s * 1e9)

    def hidden(stamp: int) -> bool:
        dets = np.flatnonzero(loc.det_stamp_ns == stamp)
        points = loc.surf_xyz[np.isin(loc.surf_det, dets)]
        if not len(points):
            points = loc.obs_centroid[np.isin(loc.obs_det, dets)]
        if not len(points):
            return False
        near = np.abs(hand_stamps.astype(np.int64) - stamp) <= half
        known = False
        for tips in hands.values():
            at = tips[near]
            at = at[np.all(np.isfinite(at), axis=1)]
            if len(at):
                known = True
                d = np.sqrt(((at[:, None, :] - points[None, ::max(1, len(points) // 200), :]) ** 2).sum(-1)).min()
                if d <= cfg.max_hand_distance_m:
                    return False
        return known

    return hidden(int(loc.det_stamp_ns.min())), hidden(int(loc.det_stamp_ns.max()))


def smooth_existence(exists: Array, stamps_ns: NDArray[np.int64], window_s: float, weights: Optional[Array] = None) -> Array:
    """Mean of a 0/1 series over the frames within ``window_s`` centred on each, weighted by the time each
    stands for (``weights``, by default :func:`frame_weights`; edges renormalised)."""
    x = exists.astype(np.float64)
    if window_s <= 0 or len(x) < 2:
        return x
    t = (stamps_ns - stamps_ns[0]) / 1e9
    w = frame_weights(stamps_ns) if weights is None else weights
    half = window_s / 2 + 1e-6  # a frame exactly half a window away counts (and rounding does not decide it)
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    total = np.concatenate([[0.0], np.cumsum(x * w)])
    weight = np.concatenate([[0.0], np.cumsum(w)])
    result: Array = (total[hi] - total[lo]) / (weight[hi] - weight[lo])
    return result


def candidates(loc: Locations, frame_stamps: NDArray[np.int64], hand_stamps: NDArray[np.int64],
               hands: dict[str, Array], cfg: DetectConfig, shape: Optional[ShapeConfig],
               level: Optional[Array] = None, steps: int = 1) -> list[Candidate]:
    """Every T_i of Eq. 1, for both hands and every voxel with more than one target detection.

    ``shape``: how the target's round shape is fitted (the surface rule's); None where up is not known, and then
    no shape is fitted (the window rule). ``level``: the rotation that takes the environment frame to one whose z
    is up (Recording.levelling); the shape is fitted there, its centre given back in the environment frame.
    ``steps``: how many manipulations the recording shows (the smoothing window is each one's share).
    """
    out: list[Candidate] = []
    if len(loc.obs_det) == 0 or len(frame_stamps) == 0:
        return out
    window = existence_window(frame_stamps, cfg, steps)
    span_ns = int(window * 1e9)
    frame_stamps, weights = counted_frames(frame_stamps, loc.det_stamp_ns, cfg, hidden_ends(loc, hand_stamps, hands, cfg))
    frame_index = {int(s): i for i, s in enumerate(frame_stamps)}
    voxels, inverse = np.unique(loc.obs_voxel, axis=0, return_inverse=True)
    where: list[tuple[tuple[int, ...], NDArray[np.int64], Array, str]] = []
    for v, voxel in enumerate(voxels):
        rows = np.flatnonzero(inverse.ravel() == v)
        where.append((tuple(int(x) for x in voxel), np.unique(loc.obs_det[rows]), np.median(loc.obs_centroid[rows], axis=0), "voxel"))
    if cfg.places:
        where += [(_place_key(obj, cfg), dets, obj, "place") for dets, obj in places(loc, cfg)]
    for key, dets, obj, kind_of in where:
        if len(dets) < cfg.min_detections:
            continue
        exists = np.zeros(len(frame_stamps))
        for d in dets:
            idx = frame_index.get(int(loc.det_stamp_ns[d]))
            if idx is not None:
                exists[idx] = 1.0
        prob = smooth_existence(exists, frame_stamps, window, weights)
        limit = cfg.max_hand_distance_m + (float(np.nanmedian(loc.det_extent[dets])) if cfg.location == "centroid" else 0.0)
        for hand in HANDS:
            out += [dataclasses.replace(c, where=kind_of)
                    for c in _candidates(key, hand, obj, dets, loc, hand_stamps, hands[hand], frame_stamps, prob,
                                         weights, limit, cfg, shape, span_ns, level, steps)]
    return out


def _place_key(obj: Array, cfg: DetectConfig) -> tuple[int, ...]:
    """A place's cell, as its candidates' ``voxel``: its centre's, in cells of twice the place's radius (at the
    defaults, the voxel that holds it)."""
    return tuple(int(x) for x in np.floor(obj / max(2 * cfg.place_radius_m, 1e-9)))


def places(loc: Locations, cfg: DetectConfig) -> list[tuple[NDArray[np.int64], Array]]:
    """Where the target stood, free of the voxel grid: its detections' centres gathered into places
    (``place_radius_m``), each with the detections whose centre lies within that radius of its median.

    An object moved less than a voxel's width, or along the camera's line of sight (its depth points are its
    front alone), may occupy the same voxels before and after: no voxel's existence changes, and the move has no
    grasp or release. Its centre moves by the whole move. Small objects only (``place_max_extent_m``): a door's
    centre moves as it swings."""
    if len(loc.obs_det) == 0 or cfg.place_radius_m <= 0:
        return []
    n = len(loc.det_stamp_ns)
    order = np.argsort(loc.obs_det, kind="stable")
    dets_sorted = loc.obs_det[order]
    bounds = np.searchsorted(dets_sorted, np.arange(n + 1))
    centre = np.full((n, 3), np.nan)
    for d in range(n):
        rows = order[bounds[d]:bounds[d + 1]]
        if len(rows) and loc.det_extent[d] <= cfg.place_max_extent_m:
            centre[d] = np.median(loc.obs_centroid[rows], axis=0)
    ok = np.flatnonzero(np.all(np.isfinite(centre), axis=1))
    seeds: list[Array] = []
    members: list[list[int]] = []
    for d in ok[np.argsort(loc.det_stamp_ns[ok], kind="stable")]:
        if seeds:
            dist = np.linalg.norm(np.array(seeds) - centre[d], axis=1)
            k = int(np.argmin(dist))
            if dist[k] <= cfg.place_radius_m:
                members[k].append(int(d))
                seeds[k] = np.median(centre[members[k]], axis=0)
                continue
        seeds.append(centre[d].copy())
        members.append([int(d)])
    out = []
    for seed in seeds:
        dets = ok[np.linalg.norm(centre[ok] - seed, axis=1) <= cfg.place_radius_m]
        if len(dets) >= cfg.min_detections:
            out.append((dets.astype(np.int64), np.median(centre[dets], axis=0)))
    return out


def _candidates(voxel: tuple[int, ...], hand: str, obj: Array, dets: NDArray[np.int64], loc: Locations,
                stamps: NDArray[np.int64], tips: Array, frame_stamps: NDArray[np.int64], prob: Array, weights: Array, limit: float,
                cfg: DetectConfig, shape_cfg: Optional[ShapeConfig], span_ns: int, level: Optional[Array] = None,
                steps: int = 1) -> list[Candidate]:
    """Eq. 1's T_i of one hand at one voxel: the closest approach (``visits: closest``, the paper's), or the
    closest approach of every visit, every run of samples within the distance limit (``visits: every``: a
    recording of several steps may bring the hand to one place more than once, and the manipulation there need
    not be the nearest visit). ``visits: auto``: every visit when the instruction has several steps."""
    ok = np.all(np.isfinite(tips), axis=1)
    if ok.sum() < 2:
        return []
    st, pos = stamps[ok], tips[ok]
    d = median_filter(np.linalg.norm(pos - obj, axis=1), cfg.smooth_samples)
    i = int(np.argmin(d))  # Eq. 1
    if d[i] > limit:
        return []
    if cfg.visits == "closest" or (cfg.visits == "auto" and steps <= 1):
        seeds = [i]
    else:
        near = np.flatnonzero(d <= limit)
        runs = np.split(near, np.flatnonzero(np.diff(near) > 1) + 1)
        seeds = [k for r in runs if len(r) for k in approaches(d, r, cfg.visit_rise_m)]
    return [_candidate(voxel, hand, obj, dets, loc, st, pos, d, i, frame_stamps, prob, weights, limit, cfg, shape_cfg, span_ns, level)
            for i in seeds]


def approaches(d: Array, run: NDArray[np.int64], rise: float) -> list[int]:
    """The closest approaches within one run of samples ``run`` of the distance ``d``: its minima, each kept where
    the hand drew back from it by more than ``rise`` before it came close again (a hand that grasps an object and
    sets it down near its old place never leaves Eq. 1's distance limit between the two). ``rise`` <= 0: the run's
    one closest approach."""
    if rise <= 0:
        return [int(run[np.argmin(d[run])])]
    out: list[int] = []
    low, high, falling = int(run[0]), int(run[0]), True
    for k in run:
        k = int(k)
        if falling:
            if d[k] < d[low]:
                low = k
            elif d[k] > d[low] + rise:
                out.append(low)
                high, falling = k, False
        elif d[k] > d[high]:
            high = k
        elif d[k] < d[high] - rise:
            low, falling = k, True
    if falling:
        out.append(low)
    return out


def _candidate(voxel: tuple[int, ...], hand: str, obj: Array, dets: NDArray[np.int64], loc: Locations,
               st: NDArray[np.int64], pos: Array, d: Array, i: int, frame_stamps: NDArray[np.int64], prob: Array, weights: Array,
               limit: float, cfg: DetectConfig, shape_cfg: Optional[ShapeConfig], span_ns: int,
               level: Optional[Array] = None) -> Candidate:
    visit = near_run(d, i, limit - d[i])  # the samples of this visit: within the distance limit
    secs = (st - st[0]) / 1e9
    start, end, still = dwell(secs, pos, i, visit, cfg)
    t = int(st[i])
    pb, pa = _mean(prob, weights, frame_stamps < t), _mean(prob, weights, frame_stamps > t)
    th = cfg.existence_threshold
    kind, rule = "unrelated", "approach"
    if pb >= th and pa < th:
        kind = "grasp"
    elif pb < th and pa >= th:
        kind = "release"
    kin = start if kind == "grasp" else end
    window = (kin, kin)
    centre: Optional[tuple[float, float, float]] = None
    shape = "points"
    if kind != "unrelated" and cfg.contact != "stillness":
        # The object at rest: before a grasp, after a release (the paper's assumption 2: it does not move by itself).
        side = dets[loc.det_stamp_ns[dets] < t] if kind == "grasp" else dets[loc.det_stamp_ns[dets] > t]
        touch, rule = None, cfg.contact
        if cfg.contact == "surface" and shape_cfg is not None and (crossing := surface_crossing(secs, pos, still, kin, side, loc, kind == "grasp", cfg, shape_cfg, level)):
            touch, fitted = crossing
            c3 = np.array(fitted.centre_3d) if level is None else level.T @ np.array(fitted.centre_3d)
            centre, shape = (float(c3[0]), float(c3[1]), float(c3[2])), fitted.kind
        if touch is None:
            # Not round where the hand holds it (a door, a handle): the fingertip meets it between reaching the
            # surface and the hand's rest; which, the recording cannot tell (see the README): the middle.
            touch = surface_reach(secs, pos, still, side, loc, kind == "grasp", cfg)
            if touch is None and cfg.travel_fallback:
                # The surface says nothing (the tip stays on a door's silhouette as the hand leaves it): the hand's own
                # travel of closure_m from where it rested, as if it left along the surface's normal.
                touch = hand_travel(secs, pos, kin, kind == "grasp", cfg)
            if touch is not None:
                # The fingers close (or open) within closure_max_s of the hand's rest, on the side of it where contact
                # lies (it begins no later than the rest and ends no earlier than the departure): a crossing is cut to that.
                lo, hi = (kin - cfg.closure_max_s, kin) if kind == "grasp" else (kin, kin + cfg.closure_max_s)
                touch = float(np.clip(touch, lo, hi))
                window = (min(touch, kin), max(touch, kin))
                touch, rule = touch + cfg.window_at * (kin - touch), "window"
        else:
            window = (min(touch, kin), max(touch, kin))
        if touch is not None:
            if kind == "grasp":
                start = min(touch, float(secs[still]))
            else:
                end = max(touch, float(secs[still]))
        else:
            rule = "approach"
    base = int(st[0])
    span = (base + int(round(window[0] * 1e9)), base + int(round(window[1] * 1e9)))
    start_ns, end_ns = base + int(round(start * 1e9)), base + int(round(end * 1e9))
    before_ns, after_ns = start_ns, end_ns
    if cfg.change_across == "visit":
        if kind == "grasp":
            after_ns = max(end_ns, int(st[visit[1]]))
        elif kind == "release":
            before_ns = min(start_ns, int(st[visit[0]]))
    near_before = _mean(prob, weights, (frame_stamps >= before_ns - span_ns) & (frame_stamps < before_ns))
    near_after = _mean(prob, weights, (frame_stamps > after_ns) & (frame_stamps <= after_ns + span_ns))
    # No frame counted on one side (none looked at, or none that saw the target anywhere): on the side where the
    # object is away (after a grasp, before a release) it was seen nowhere, as it is when carried; on the side
    # where it stands, there is no evidence that it does, and so none of a change.
    if not np.isfinite(near_after) and kind == "grasp":
        near_after = 0.0
    if not np.isfinite(near_before) and kind == "release":
        near_before = 0.0
    change = 0.0
    if np.isfinite(near_before) and np.isfinite(near_after):
        change = near_before - near_after if kind == "grasp" else near_after - near_before
    return Candidate((voxel[0], voxel[1], voxel[2]), hand, t, start_ns, end_ns, float(d[i]), pb, pa, kind,
                     (float(obj[0]), float(obj[1]), float(obj[2])), len(dets), rule, span, centre, shape, float(d[still]),
                     change, hold_motion_m=hand_motion(secs, pos, still, cfg))


def _mean(prob: Array, weights: Array, where: NDArray[np.bool_]) -> float:
    """The existence probability's mean over the frames ``where``, each weighted by the time it stands for; NaN over none."""
    w = weights[where]
    return float((prob[where] * w).sum() / w.sum()) if len(w) and w.sum() > 0 else float("nan")


def credibility(c: Candidate, cfg: DetectConfig) -> float:
    """Evidence, discounted when the hand did not dwell (a passing hand closes on nothing); by how far from
    the target it held still (nothing at ``max_hand_distance_m``, where Eq. 1 stops looking); and by the existence
    probability's change across the dwell, within one smoothing window of it (Eq. 1's before and after span the
    whole recording: a hand that lingers by a fridge seconds before it opens the door has them too); on the side
    where the object is away, measured from where the hand left the place or came to it (``change_across: visit``).
    A hand that moved more than ``contact_margin_m`` across its stillest moment (``still_by``) never held still
    there: it passed, and the candidate has none (in the image plane, a hand mid-swing on a door's silhouette)."""
    if c.hold_motion_m > cfg.contact_margin_m:
        return 0.0
    dwell_s = (c.contact_end_ns - c.contact_start_ns) / 1e9
    near = 1.0 if not np.isfinite(c.hold_distance_m) else max(0.0, 1.0 - c.hold_distance_m / cfg.max_hand_distance_m)
    return c.evidence * min(1.0, dwell_s / cfg.credible_dwell_s) * near * max(0.0, min(1.0, c.change))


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


def _best(group: list[Candidate], cfg: DetectConfig) -> tuple[Candidate, float]:
    """The member where the hand held nearest, among the well-evidenced ones (the contact itself), and the event's credibility.

    Nearest where the hand held still, not where it passed: on its way to a
    fridge's handle the hand sweeps across the door, nearer to some of its
    voxels than to the handle's, but it stops at the handle. The event is as
    credible as its best-evidenced member, whichever member stands for it.
    """
    top = max(credibility(c, cfg) for c in group)
    strong = [c for c in group if credibility(c, cfg) >= cfg.strong_share * top]
    return min(strong, key=lambda c: (round(c.hold_distance_m, 4), round(c.distance_m, 4), -round(credibility(c, cfg), 6), c.stamp_ns)), top


Scored = tuple[Candidate, float]  # an event (the member standing for a cluster) and its credibility


def events(cands: list[Candidate], cfg: DetectConfig) -> tuple[list[Scored], list[Scored]]:
    """The grasp events and the release events: candidates that share a dwell are one, each with its credibility."""
    grasps = [_best(g, cfg) for g in _clusters([c for c in cands if c.kind == "grasp"])]
    releases = [_best(g, cfg) for g in _clusters([c for c in cands if c.kind == "release"])]
    return grasps, releases


def pairs(grasps: list[Scored], releases: list[Scored], cfg: DetectConfig) -> list[tuple[Scored, Scored]]:
    """Grasp-release pairs that may be one manipulation: the same hand, and the release's dwell begins after the
    grasp's ends (one dwell is never both)."""
    overlap_ns = int(round(cfg.pair_overlap_s * 1e9))
    return [(g, r) for g in grasps for r in releases
            if r[0].hand == g[0].hand and r[0].contact_start_ns >= g[0].contact_end_ns - overlap_ns
            and r[0].contact_end_ns > g[0].contact_start_ns]


def _pair_key(p: tuple[Scored, Scored]) -> tuple[float, float]:
    return round(p[0][1] + p[1][1], 6), -p[0][0].distance_m - p[1][0].distance_m


def choose(cands: list[Candidate], cfg: DetectConfig) -> GraspRelease:
    """The grasp and release that the evidence supports best, consistently ordered (see module doc)."""
    grasps, releases = events(cands, cfg)
    paired = pairs(grasps, releases, cfg)
    if paired:
        g, r = max(paired, key=_pair_key)
        return GraspRelease(g[0], r[0], cands)

    def best(group: list[Scored]) -> Optional[Candidate]:
        return max(group, key=lambda c: (round(c[1], 6), -c[0].distance_m))[0] if group else None

    return GraspRelease(best(grasps), best(releases), cands)


def said_factor(p: tuple[Scored, Scored], said_ns: Optional[int], cfg: DetectConfig) -> float:
    """How a pair's evidence is weighed by when its step was said (a soft prior, never a window): 1 where the
    grasp is at that moment, falling smoothly with their distance d to 1 - ``said_prior`` far from it,
    1 - w (1 - exp(-(d / said_scale_s)^2)). A step said as it is done is said as it begins, give or take
    (people speak before, during and after); the grasp, not the pair's span, since a span from one
    manipulation's grasp to a later one's release holds every moment between."""
    if said_ns is None or cfg.said_prior <= 0:
        return 1.0
    d = abs(p[0][0].contact_start_ns - said_ns) / 1e9
    return 1.0 - cfg.said_prior * (1.0 - float(np.exp(-((d / max(cfg.said_scale_s, 1e-9)) ** 2))))


def choose_sequence(per_step: list[list[Candidate]], cfg: DetectConfig,
                    said_ns: Optional[list[Optional[int]]] = None) -> list[GraspRelease]:
    """Each step's grasp and release, solved jointly: step k+1's grasp comes after step k's release.

    Of every assignment of one grasp-release pair (or none) to each step, in
    order, the one that fills the most steps wins, then the one with the most
    evidence (the sum of the pairs' credibilities, as :func:`choose` weighs
    one). Greedy choice could give the first step the second's manipulation
    of the same object; the joint one cannot. One step alone is :func:`choose`.
    A step left without a consistent pair has neither event. ``said_ns``: when each step was said (its own
    message's log time, where the transcript came as several; :func:`said_factor`).
    """
    if len(per_step) == 1:
        return [choose(per_step[0], cfg)]
    options = [sorted(pairs(*events(c, cfg), cfg), key=lambda p: (p[0][0].contact_start_ns, p[1][0].contact_end_ns))
               for c in per_step]
    overlap_ns = int(round(cfg.pair_overlap_s * 1e9))
    memo: dict[tuple[int, int], tuple[tuple[int, float, float], list[Optional[tuple[Scored, Scored]]]]] = {}

    def best(k: int, after_ns: int) -> tuple[tuple[int, float, float], list[Optional[tuple[Scored, Scored]]]]:
        if k == len(options):
            return (0, 0.0, 0.0), []
        if (k, after_ns) in memo:
            return memo[(k, after_ns)]
        score, rest = best(k + 1, after_ns)
        result: tuple[tuple[int, float, float], list[Optional[tuple[Scored, Scored]]]] = (score, [None, *rest])
        for p in options[k]:
            if p[0][0].contact_start_ns < after_ns - overlap_ns:
                continue
            s, r = best(k + 1, p[1][0].contact_end_ns)
            here = _pair_key(p)
            if said_ns is not None and k < len(said_ns):
                here = (round(here[0] * said_factor(p, said_ns[k], cfg), 6), here[1])
            total = (s[0] + 1, round(s[1] + here[0], 6), round(s[2] + here[1], 6))
            if total > result[0]:
                result = (total, [p, *r])
        memo[(k, after_ns)] = result
        return result

    _, chosen = best(0, -(1 << 62))
    return [GraspRelease(p[0][0], p[1][0], c) if p else GraspRelease(None, None, c) for p, c in zip(chosen, per_step)]
