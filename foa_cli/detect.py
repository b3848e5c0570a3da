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
  one event; within it, the one where the hand came nearest
  (among those with 60% of the best credibility) stands for it. The release
  is chosen with the grasp: the same hand, its dwell beginning after the
  grasp's ends (one dwell is never both); of such pairs, the best-evidenced
  wins. Without a pair, the best grasp and the best release stand alone (and
  foa run refuses the task).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import DetectConfig
from foa_cli.geometry import Array, min_jerk

HANDS = ("left", "right")
DEFINITION = "grasp: the first moment the hand touches the target; release: the last moment it touches it"


@dataclass(frozen=True)
class Locations:
    """Where the target was seen: per observation, its detection, voxel, centroid (env, m)."""

    det_stamp_ns: NDArray[np.int64]  # per target detection
    det_extent: Array  # per target detection, m
    obs_det: NDArray[np.int64]  # per observation: index into the detections
    obs_voxel: NDArray[np.int64]  # per observation, 3
    obs_centroid: Array  # per observation, 3
    surf_det: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))  # per surface point: its detection
    surf_xyz: Array = field(default_factory=lambda: np.zeros((0, 3)))  # a sample of each detection's depth points (env, m)
    det_cam: Array = field(default_factory=lambda: np.zeros((0, 3)))  # per target detection: the camera's origin (env, m)


def surface_of(arrays: dict[str, NDArray[Any]], index: NDArray[np.int64]) -> tuple[NDArray[np.int64], Array, Array]:
    """Locations' surface fields from detections.npz's columns, for the detections that ``index`` numbers (-1: left out)."""
    kept = index[arrays["surf_det"]] >= 0
    return index[arrays["surf_det"][kept]], arrays["surf_xyz"][kept], arrays["cam_xyz"][index >= 0]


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


_SPEED_TOL = 0.05  # m/s: speed jitter tolerated while walking back to the approach's peak speed


def _reach_end(t: Array, e: Array, lo: int, hi: int, start: bool, max_reach_s: float = 2.0) -> float:
    """When the hand's reach into the dwell [lo, hi] ends (or, mirrored, its departure begins).

    ``e`` is the hand's distance from its position in the dwell. The fit
    takes the deceleration, from the approach's peak speed to the end of the
    dwell, as the second half of one minimum-jerk movement, the classical
    model of human reaching (Flash and Hogan, 1985):
    e(t)^2 = c^2 + (D (1 - m(1 + (t - tc)/T)))^2, with m the minimum-jerk
    profile, c the tracker's jitter, D and c^2 solved linearly for each
    (tc, T) on a grid. An abrupt profile, constant speed (x = u) or constant
    deceleration (x = u^2), is taken instead when it fits with less than
    half the residual. The approach's last 0.1-0.2 s move less than the
    tracker's jitter, so any rule on the tail alone fires early; the shape of
    the whole deceleration says when it ends.
    """
    if not start:
        t, e = -t[::-1], e[::-1]
        lo, hi = len(t) - 1 - hi, len(t) - 1 - lo
    guess = float(t[lo])
    # The deceleration: back from the dwell to the approach's peak speed (one min-jerk segment's second half).
    speed = -np.gradient(e, t)
    a = lo
    while a > 0 and t[a - 1] >= guess - max_reach_s and speed[a - 1] >= speed[a] - _SPEED_TOL:
        a -= 1
    ts, es = t[a:hi + 1], e[a:hi + 1]
    if len(ts) < 5 or a == lo:
        return guess if start else -guess
    tcs = np.arange(guess - 0.4, guess + 0.4 + 1e-9, 0.01)
    durs = np.arange(0.4, 2.01, 0.1)
    # x[profile, T, tc, n]: the remaining fraction of the reach at each sample
    u = np.clip((tcs[None, :, None] - ts[None, None, :]) / durs[:, None, None], 0.0, 1.0)
    x = np.stack([1.0 - min_jerk(1.0 - u), u, u * u])
    x2 = x * x
    y = es * es
    n = len(ts)
    sx, sxx = x2.sum(-1), (x2 * x2).sum(-1)
    sy, sxy = y.sum(), (x2 * y).sum(-1)
    det = n * sxx - sx * sx
    with np.errstate(divide="ignore", invalid="ignore"):
        c2 = (sxx * sy - sx * sxy) / det
        d2 = (n * sxy - sx * sy) / det
        d2_0 = sxy / sxx
    neg = c2 < 0
    c2 = np.where(neg, 0.0, c2)
    d2 = np.where(neg, d2_0, d2)
    pred = c2[..., None] + d2[..., None] * x2
    # Judged on e itself, not e^2, so the last centimetres weigh as much as the fast middle of the reach.
    cost = ((np.sqrt(np.maximum(pred, 0.0)) - es) ** 2).sum(-1)
    cost = np.where(np.isfinite(cost) & (d2 > 0), cost, np.inf)
    # Minimum jerk unless an abrupt profile (constant speed or deceleration) fits clearly better.
    best = cost.reshape(len(cost), -1).min(axis=1)
    profile = 1 + int(np.argmin(best[1:])) if best[1:].min() < 0.5 * best[0] else 0
    if not np.isfinite(best[profile]):
        return guess if start else -guess
    k = np.unravel_index(int(np.argmin(cost[profile])), cost[profile].shape)
    tc = float(tcs[k[-1]])
    return tc if start else -tc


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
            c = _candidate(tuple(int(x) for x in voxel), hand, obj, dets, loc, hand_stamps, hands[hand], frame_stamps, prob, limit, cfg)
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


def _dwell(secs: Array, tips: Array, i: int, near: tuple[int, int], cfg: DetectConfig) -> tuple[float, float, int]:
    """The hand's dwell around sample ``i`` (seconds from the first sample).

    Contact is taken from the hand alone (it stays still while it closes on
    or lets go of an object), so the object's size and shape do not bias it:
    the run of samples near the hand's position at ``i``, its ends refined by
    :func:`_reach_end` (``onset: min-jerk``).
    """
    i = _stillest(secs, tips, i, near)
    lo, hi = int(np.searchsorted(secs, secs[i] - 0.1)), int(np.searchsorted(secs, secs[i] + 0.1, side="right")) - 1
    for _ in range(2):  # the dwell's centre, then the dwell around it, twice
        centre = np.median(tips[lo:hi + 1], axis=0)
        e = _median_filter(np.linalg.norm(tips - centre, axis=1), cfg.smooth_samples)
        lo, hi = _contact(e, i, max(cfg.contact_margin_m - e[i], 0.0))
    if cfg.onset == "margin":
        start, end = float(secs[lo]), float(secs[hi])
    else:
        start = _reach_end(secs, e, lo, hi, start=True)
        end = _reach_end(secs, e, lo, hi, start=False)
    return min(start, float(secs[i])), max(end, float(secs[i])), i


def _candidate(voxel: tuple[int, ...], hand: str, obj: Array, dets: NDArray[np.int64], loc: Locations,
               stamps: NDArray[np.int64], tips: Array, frame_stamps: NDArray[np.int64], prob: Array, limit: float,
               cfg: DetectConfig) -> Optional[Candidate]:
    ok = np.all(np.isfinite(tips), axis=1)
    if ok.sum() < 2:
        return None
    st, pos = stamps[ok], tips[ok]
    d = _median_filter(np.linalg.norm(pos - obj, axis=1), cfg.smooth_samples)
    i = int(np.argmin(d))  # Eq. 1
    if d[i] > limit:
        return None
    visit = _contact(d, i, limit - d[i])  # the samples of this visit: within the distance limit
    secs = (st - st[0]) / 1e9
    start, end, still = _dwell(secs, pos, i, visit, cfg)
    t = int(st[i])
    before, after = prob[frame_stamps < t], prob[frame_stamps > t]
    pb = float(before.mean()) if len(before) else float("nan")
    pa = float(after.mean()) if len(after) else float("nan")
    th = cfg.existence_threshold
    kind, rule = "unrelated", "approach"
    if pb >= th and pa < th:
        kind = "grasp"
    elif pb < th and pa >= th:
        kind = "release"
    kin = start if kind == "grasp" else end
    window = (kin, kin)
    if kind != "unrelated" and cfg.contact != "stillness":
        # The object at rest: before a grasp, after a release (the paper's assumption 2: it does not move by itself).
        side = dets[loc.det_stamp_ns[dets] < t] if kind == "grasp" else dets[loc.det_stamp_ns[dets] > t]
        touch = _surface_contact(secs, pos, still, side, loc, kind == "grasp", cfg)
        if touch is not None:
            # The fingertip meets the object between reaching the surface and the hand's rest; which, the
            # recording cannot tell (see the README): surface takes the first, window the middle.
            # The fingers close (or open) within closure_max_s of the hand's rest: a crossing farther off is cut to it.
            touch = float(np.clip(touch, kin - cfg.closure_max_s, kin + cfg.closure_max_s))
            window = (min(touch, kin), max(touch, kin))
            event = touch if cfg.contact == "surface" else 0.5 * (window[0] + window[1])
            rule = cfg.contact
            if kind == "grasp":
                start = min(event, float(secs[still]))
            else:
                end = max(event, float(secs[still]))
    base = int(st[0])
    span = (base + int(round(window[0] * 1e9)), base + int(round(window[1] * 1e9)))
    return Candidate((voxel[0], voxel[1], voxel[2]), hand, t, base + int(round(start * 1e9)), base + int(round(end * 1e9)), float(d[i]), pb, pa, kind,
                     (float(obj[0]), float(obj[1]), float(obj[2])), len(dets), rule, span)


_SURFACE_MAX = 3000  # surface points of one event, evenly subsampled


def completed_surface(points: Array, cam: Array) -> Array:
    """The target's surface: the depth points the camera sees, and their mirror image about the object's vertical axis.

    The camera sees only the object's front; a hand that reaches from the
    other side touches its back. The axis stands half the object's width
    (across the line of sight) behind its nearest points, as for the round
    household objects that are grasped (cups, bottles, fruit); a flat front
    (a fridge's door) gains a back where the body stands, far from any hand.
    """
    if len(points) < 8:
        return points
    v = points[:, :2].mean(axis=0) - cam[:2]
    norm = float(np.linalg.norm(v))
    if norm < 1e-6:
        return points
    v = v / norm
    lat = np.array([-v[1], v[0]])
    rel = points[:, :2] - cam[:2]
    along, side = rel @ v, rel @ lat
    lo, hi = np.percentile(side, [5, 95])
    radius = (hi - lo) / 2
    axis = cam[:2] + v * (np.percentile(along, 5) + radius) + lat * (lo + hi) / 2
    back = points.copy()
    back[:, :2] = 2 * axis - points[:, :2]
    return np.concatenate([points, back])


def signed_distance(tips: Array, surface: Array, cam: Array, ray_radius: float) -> Array:
    """Each tip's distance (m) to the nearest surface point, negative inside the surface.

    Inside: between the surface's near and far side along the camera's line
    of sight through the tip (surface points within ``ray_radius`` of it).
    NaN where the tip is unknown.
    """
    out = np.full(len(tips), np.nan)
    ok = np.flatnonzero(np.all(np.isfinite(tips), axis=1))
    if not len(ok) or not len(surface):
        return out
    x = tips[ok]
    dist = np.sqrt(((x[:, None, :] - surface[None, :, :]) ** 2).sum(-1))  # tips x points
    w = x - cam
    depth = np.linalg.norm(w, axis=1)
    w = w / np.maximum(depth, 1e-9)[:, None]
    rel = surface - cam
    proj = w @ rel.T  # tips x points: depth along each tip's ray
    perp2 = np.maximum((rel * rel).sum(-1)[None, :] - proj * proj, 0.0)
    near = perp2 <= ray_radius * ray_radius
    lo = np.where(near, proj, np.inf).min(axis=1)
    hi = np.where(near, proj, -np.inf).max(axis=1)
    inside = (lo <= depth) & (depth <= hi)
    out[ok] = np.where(inside, -1.0, 1.0) * dist.min(axis=1)
    return out


def _surface_contact(secs: Array, tips: Array, still: int, dets: NDArray[np.int64], loc: Locations, grasp: bool,
                     cfg: DetectConfig) -> Optional[float]:
    """When the tip came within reach of the target's surface before the hold at ``still`` (grasp), or left it after (release).

    ``s`` is the tip's signed distance to the surface. During the hold the
    hand touches the object, so its distance there (``s_hold``) holds
    whatever the tracker's hand tip and the unseen back add: the offset is
    the recording's own. Contact begins where ``s`` first comes within
    ``closure_m`` (or ``noise_k`` times the hold's jitter, when larger) of
    ``s_hold``: the fingers meet the object while the hand still closes in;
    or where it crossed the surface itself, when it rests deeper inside.
    None when the surface is unknown or never crossed that way.
    """
    keep = np.isin(loc.surf_det, dets)
    if keep.sum() < 8 or not len(loc.det_cam):
        return None
    points = loc.surf_xyz[keep].astype(np.float64)
    points = points[np.linspace(0, len(points) - 1, min(len(points), _SURFACE_MAX)).astype(np.int64)]
    cam = np.median(loc.det_cam[dets], axis=0)
    span = np.flatnonzero(np.abs(secs - secs[still]) <= cfg.surface_window_s)
    s = np.full(len(secs), np.nan)
    s[span] = signed_distance(tips[span], completed_surface(points, cam), cam, cfg.surface_ray_m)
    s[span] = _median_filter(s[span], cfg.smooth_samples)
    hold = (np.abs(secs - secs[still]) <= cfg.hold_s) & np.isfinite(s)
    if hold.sum() < 2:
        return None
    s_hold = float(np.median(s[hold]))
    jitter = 1.4826 * float(np.median(np.abs(s[hold] - s_hold)))
    # Within the closure of the hold's distance, but never inside the surface: a tip that rests deeper in it
    # than the closure met the surface where it crossed it.
    level = max(s_hold + max(cfg.closure_m, cfg.noise_k * jitter), 0.0)
    step = -1 if grasp else 1
    k = still
    while 0 <= k + step < len(s) and np.isfinite(s[k + step]) and s[k + step] <= level:
        k += step
    j = k + step
    if not (0 <= j < len(s)) or not np.isfinite(s[j]) or abs(secs[j] - secs[still]) > cfg.surface_window_s:
        return None
    a = (s[j] - level) / max(s[j] - s[k], 1e-9)  # the crossing of the level between the last sample out and the first in
    return float(secs[j] + a * (secs[k] - secs[j]))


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


def _best(group: list[Candidate]) -> tuple[Candidate, float]:
    """The member where the hand came nearest, among the well-evidenced ones (the contact itself), and the event's credibility.

    The event is as credible as its best-evidenced member, whichever member stands for it.
    """
    top = max(credibility(c) for c in group)
    strong = [c for c in group if credibility(c) >= 0.6 * top]
    return min(strong, key=lambda c: (round(c.distance_m, 4), -round(credibility(c), 6), c.stamp_ns)), top


def choose(cands: list[Candidate]) -> GraspRelease:
    """The grasp and release that the evidence supports best, consistently ordered (see module doc)."""
    grasps = [_best(g) for g in _clusters([c for c in cands if c.kind == "grasp"])]
    releases = [_best(g) for g in _clusters([c for c in cands if c.kind == "release"])]
    # The same hand, and the release's dwell begins after the grasp's ends: one dwell is never both.
    pairs = [(g, r) for g in grasps for r in releases
             if r[0].hand == g[0].hand and r[0].contact_start_ns >= g[0].contact_end_ns - 100_000_000
             and r[0].contact_end_ns > g[0].contact_start_ns]
    if pairs:
        g, r = max(pairs, key=lambda p: (round(p[0][1] + p[1][1], 6), -p[0][0].distance_m - p[1][0].distance_m))
        return GraspRelease(g[0], r[0], cands)
    best = lambda group: max(group, key=lambda c: (round(c[1], 6), -c[0].distance_m))[0] if group else None  # noqa: E731
    return GraspRelease(best(grasps), best(releases), cands)
