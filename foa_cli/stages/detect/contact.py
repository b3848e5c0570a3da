"""When the hand touches the target: its dwell, the end of its approach, and its distance to the target's surface.

The grasp is the first moment the hand touches the target, the release the
last (see the README). The dwell and the approach's end come from the hand
alone; the surface's crossing from the hand tip's signed distance to the
target's surface: a round target's cross-section fitted to its depth points
(:func:`foa_cli.stages.select.shape.round_shape`), else its depth points with the unseen back mirrored.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import DetectConfig, ShapeConfig
from foa_cli.geometry import Array, min_jerk
from foa_cli.stages.detect.locations import Locations
from foa_cli.stages.select.shape import Shape, round_shape


def median_filter(x: Array, k: int) -> Array:
    if k <= 1 or len(x) < k:
        return x
    pad = k // 2
    padded = np.pad(x, pad, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, k)
    return np.median(windows, axis=1)


def gap_samples(secs: Array, cfg: DetectConfig) -> int:
    """``dwell_gap_s`` in samples of the hand at its median spacing (0 where they have no spacing): rounded, so
    that 0.2 s at 15 Hz is 3 samples, not the 2 that truncating 2.9999... gives."""
    dt = float(np.median(np.diff(secs))) if len(secs) > 1 else 0.0
    return int(round(cfg.dwell_gap_s / dt)) if dt > 0 else 0


def near_run(d: Array, i: int, margin: float, gap: int = 0) -> tuple[int, int]:
    """The run of samples around ``i`` within ``margin`` of d[i], across excursions of at most ``gap`` samples."""
    near = d <= d[i] + margin
    lo, hi = i, i
    while True:
        while lo > 0 and near[lo - 1]:
            lo -= 1
        back = np.flatnonzero(near[max(0, lo - 1 - gap):lo])
        if not gap or lo == 0 or not len(back):
            break
        lo = max(0, lo - 1 - gap) + int(back[-1])
    while True:
        while hi < len(d) - 1 and near[hi + 1]:
            hi += 1
        ahead = np.flatnonzero(near[hi + 1:hi + 2 + gap])
        if not gap or hi == len(d) - 1 or not len(ahead):
            break
        hi = hi + 1 + int(ahead[0])
    return lo, hi


def _reach_end(t: Array, e: Array, lo: int, hi: int, start: bool, cfg: DetectConfig) -> float:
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
    # Smoothed over speed_smooth_s, so one jittery sample does not end the walk (a real tracker's noise is heavy-tailed).
    width = int(round(cfg.speed_smooth_s / float(np.median(np.diff(t))))) // 2 * 2 + 1 if len(t) > 1 else 1
    if 1 < width <= len(speed):
        speed = np.convolve(np.pad(speed, width // 2, mode="edge"), np.ones(width) / width, mode="valid")
    a = lo
    while a > 0 and t[a - 1] >= guess - cfg.max_reach_s and speed[a - 1] >= speed[a] - cfg.speed_tol_mps:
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


def _stillest(secs: Array, tips: Array, i: int, near: tuple[int, int], cfg: DetectConfig) -> int:
    """The sample near ``i`` where the hand moves least, while it stays near the object.

    Eq. 1's closest approach can fall while the hand still travels (a carried
    object's centre passes the voxel's); the dwell it belongs to is the
    stillest moment of the same visit: within ``near`` (the run of samples
    around ``i`` within the distance limit) and ``cfg.still_search_s`` of ``i``.
    Stillness (``cfg.still_by``) is the hand's displacement across the moment,
    between the medians of its tip over ``cfg.still_half_s`` before and after:
    a tracker's jitter, which makes every moment's spread about the same
    where it is large, averages out of the medians, and a hand that travels
    still moves them apart.
    """
    lo = max(near[0], int(np.searchsorted(secs, secs[i] - cfg.still_search_s)))
    hi = min(near[1] + 1, int(np.searchsorted(secs, secs[i] + cfg.still_search_s, side="right")))
    best, best_moved = i, np.inf
    for k in range(lo, hi):
        moved = hand_motion(secs, tips, k, cfg) + 0.002 * abs(secs[k] - secs[i])
        if moved < best_moved:
            best, best_moved = k, moved
    return best


def hand_motion(secs: Array, tips: Array, k: int, cfg: DetectConfig) -> float:
    """How much the hand moves about sample ``k`` (m), as ``cfg.still_by`` measures it."""
    half = cfg.still_half_s
    if cfg.still_by == "spread":
        near = tips[(secs >= secs[k] - half) & (secs <= secs[k] + half)]
        return float(np.median(np.linalg.norm(near - np.median(near, axis=0), axis=1)))
    before = tips[(secs >= secs[k] - half) & (secs <= secs[k])]
    after = tips[(secs >= secs[k]) & (secs <= secs[k] + half)]
    return float(np.linalg.norm(np.median(after, axis=0) - np.median(before, axis=0)))


def dwell(secs: Array, tips: Array, i: int, near: tuple[int, int], cfg: DetectConfig) -> tuple[float, float, int]:
    """The hand's dwell around sample ``i`` (seconds from the first sample).

    Contact is taken from the hand alone (it stays still while it closes on
    or lets go of an object), so the object's size and shape do not bias it:
    the run of samples near the hand's position at ``i``, its ends refined by
    :func:`_reach_end` (``onset: min-jerk``).
    """
    i = _stillest(secs, tips, i, near, cfg)
    lo = int(np.searchsorted(secs, secs[i] - cfg.dwell_seed_s))
    hi = int(np.searchsorted(secs, secs[i] + cfg.dwell_seed_s, side="right")) - 1
    gap = gap_samples(secs, cfg)
    for _ in range(2):  # the dwell's centre, then the dwell around it, twice
        centre = np.median(tips[lo:hi + 1], axis=0)
        e = median_filter(np.linalg.norm(tips - centre, axis=1), cfg.smooth_samples)
        lo, hi = near_run(e, i, max(cfg.contact_margin_m - e[i], 0.0), gap)
    if cfg.onset == "margin":
        start, end = float(secs[lo]), float(secs[hi])
    else:
        start = _reach_end(secs, e, lo, hi, True, cfg)
        end = _reach_end(secs, _from_end(secs, tips, e, hi, cfg), lo, hi, False, cfg)
        # Where the hand left is where it was just before the departure began: a slow start keeps it within the
        # margin for a while, and the dwell's last samples are then already on the way (the departure, measured
        # from them, seemed to begin late). Measured again from before the start found (departure_refits times).
        for _ in range(cfg.departure_refits):
            k = int(np.searchsorted(secs, end, side="right")) - 1
            if not lo < k < hi:
                break
            hi = k
            end = _reach_end(secs, _from_end(secs, tips, e, hi, cfg), lo, hi, False, cfg)
    return min(start, float(secs[i])), max(end, float(secs[i])), i


def _from_end(secs: Array, tips: Array, e: Array, hi: int, cfg: DetectConfig) -> Array:
    """The hand's distance from where it left the dwell ending at ``hi``: the median of its last ``dwell_end_s``;
    ``e`` (from the dwell's middle) where that holds fewer than two samples."""
    if cfg.dwell_end_s <= 0:
        return e
    end = (secs <= secs[hi]) & (secs >= secs[hi] - cfg.dwell_end_s)
    if end.sum() < 2:
        return e
    return median_filter(np.linalg.norm(tips - np.median(tips[end], axis=0), axis=1), cfg.smooth_samples)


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


def surface_crossing(secs: Array, tips: Array, still: int, approach: float, dets: NDArray[np.int64], loc: Locations,
                     grasp: bool, cfg: DetectConfig, shape_cfg: ShapeConfig, level: Optional[Array] = None) -> Optional[tuple[float, Shape]]:
    """When the tip met a round target's surface before the hold at ``still`` (grasp), or left it after (release).

    A tip that rests inside the surface (the fingers closed on past first
    touch) met it where it crossed it (``surface_depth_share`` of its resting
    depth inside, 0 by default: the surface itself; its stay inside lasting across
    excursions out of at most ``dwell_gap_s``); one that rests on or outside it
    (the tracker's hand tip sits off the fingertip) touched it as the hand
    stopped: ``approach``, the approach's end (or the departure's start).
    The crossing is kept on the side of it where contact lies, within
    ``closure_max_s``. Returns the moment and the shape; None when the
    target is not round at the hand's height or its surface is unknown.
    ``level`` takes the environment frame to one whose z is up; the shape is
    fitted, and returned, in that frame.
    """
    keep = np.isin(loc.surf_det, dets)
    if keep.sum() < shape_cfg.min_points or not len(loc.det_cam):
        return None
    points = loc.surf_xyz[keep].astype(np.float64)
    cam = np.median(loc.det_cam[dets], axis=0)
    if level is not None:
        points, cam, tips = points @ level.T, level @ cam, tips @ level.T
    hold = np.abs(secs - secs[still]) <= cfg.hold_s
    shape = round_shape(points, cam, float(np.median(tips[hold, 2])), shape_cfg)
    if shape is None:
        return None
    span = np.flatnonzero(np.abs(secs - secs[still]) <= cfg.surface_window_s)
    s = np.full(len(secs), np.nan)
    s[span] = median_filter(shape.signed_distance(tips[span]), cfg.smooth_samples)
    rest = float(np.nanmedian(s[hold]))
    if rest >= 0:
        return approach, shape
    deep = cfg.surface_depth_share * rest  # 0: the surface itself
    step = -1 if grasp else 1
    k = still if s[still] <= deep else int(np.flatnonzero(hold)[np.nanargmin(s[hold])])
    # Back (on, for the release) through the tip's stay inside, across excursions out of it of at most dwell_gap_s: a
    # tracker's jitter takes a tip that rests just inside the surface out and back in, and that is no crossing.
    gap = gap_samples(secs, cfg)
    while True:
        while 0 <= k + step < len(s) and np.isfinite(s[k + step]) and s[k + step] <= deep:
            k += step
        ahead = k + step * np.arange(1, gap + 2)
        ahead = ahead[(ahead >= 0) & (ahead < len(s))]
        known = np.cumprod(np.isfinite(s[ahead])).astype(bool)  # up to the first unknown tip
        back = ahead[known & (s[ahead] <= deep)]
        if not len(back):
            break
        k = int(back[0])
    j = k + step
    if not (0 <= j < len(s)) or not np.isfinite(s[j]):
        return approach, shape
    crossed = _crossing(secs, s, k, j, deep)
    # Contact begins no later than the hand's rest, and ends no earlier than its departure.
    if grasp:
        return float(np.clip(crossed, approach - cfg.closure_max_s, approach)), shape
    return float(np.clip(crossed, approach, approach + cfg.closure_max_s)), shape


def surface_reach(secs: Array, tips: Array, still: int, dets: NDArray[np.int64], loc: Locations, grasp: bool,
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
    s[span] = median_filter(s[span], cfg.smooth_samples)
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
    return _crossing(secs, s, k, j, level)


def hand_travel(secs: Array, tips: Array, at: float, grasp: bool, cfg: DetectConfig) -> Optional[float]:
    """When the hand was ``closure_m`` from where it came to rest at ``at`` (grasp: before it), or from where it was
    as it began to leave at ``at`` (release: after it): the hand's own travel, for a target whose surface says
    nothing (the tip never leaves its pixels, a hand in front of a door's silhouette; or its surface is unknown).

    Where it rested is the median of its tip over ``hold_s`` on the hold's side of ``at``; the level is
    ``closure_m``, or ``noise_k`` times the jitter there when larger, as for the surface (:func:`surface_reach`).
    None where that side holds fewer than two known tips, or the hand never goes that far.
    """
    known = np.all(np.isfinite(tips), axis=1)
    side = (secs >= at) & (secs <= at + cfg.hold_s) if grasp else (secs <= at) & (secs >= at - cfg.hold_s)
    if (side & known).sum() < 2:
        return None
    rest = np.median(tips[side & known], axis=0)
    e = np.full(len(secs), np.nan)
    e[known] = median_filter(np.linalg.norm(tips[known] - rest, axis=1), cfg.smooth_samples)
    jitter = 1.4826 * float(np.nanmedian(e[side & known]))
    level = max(cfg.closure_m, cfg.noise_k * jitter)
    step = -1 if grasp else 1
    k = int(np.searchsorted(secs, at)) if grasp else int(np.searchsorted(secs, at, side="right")) - 1
    k = min(max(k, 0), len(secs) - 1)
    while 0 <= k + step < len(e) and not e[k + step] > level:  # (an unknown tip does not end the stay)
        k += step
    j = k + step
    if not (0 <= j < len(e)) or not np.isfinite(e[k]):
        return None
    return _crossing(secs, e, k, j, level)


def _crossing(secs: Array, s: Array, k: int, j: int, level: float) -> float:
    """When ``s`` crossed ``level`` between sample ``k`` (within it) and its neighbour ``j`` (beyond it), linearly."""
    a = (s[j] - level) / max(s[j] - s[k], 1e-9)
    return float(secs[j] + a * (secs[k] - secs[j]))
