"""Measuring one detection (paper III-B-2), whatever the instruction.

Its dominant colour in HSV, and its 3D points from the depth inside its box
through the intrinsics and TF, summarised as a mean position, an extent, the
voxels it occupies and a sample of its surface.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Optional

import cv2
import numpy as np
from numpy.typing import NDArray

from foa_cli.config import MeasureConfig
from foa_cli.geometry import Array, apply
from foa_cli.stages.select import COLOR_LABELS

_GREY = 8
_MAX_POINTS = 6000  # points kept per detection; a larger box is subsampled evenly
SURFACE_POINTS = 64  # points kept in detections.npz per detection, for contact by surface distance


@dataclass(frozen=True)
class Measurement:
    """What one detection shows: colour name, mean position (env, m), its points' voxels."""

    color: str
    xyz: Array  # NaN when the box holds too few depth points
    n_points: int
    extent: float  # 90th percentile distance of the points from their mean, m
    voxels: NDArray[np.int64]  # K x 3 voxels the points occupy
    voxel_counts: NDArray[np.int64]  # K
    voxel_centroids: Array  # K x 3
    surface: Array  # S x 3: at most SURFACE_POINTS of its points, evenly spread (for the hand's distance to its surface)


# OpenCV's 8-bit hue is 0..179 (2 degrees a step): red..magenta in 60-degree sectors, red centred on 0.
_HUE_LABEL = (((np.arange(256) + 15) // 30) % 6).astype(np.uint8)
_HUE_BIN = ((np.arange(256) // 5) * 16).astype(np.uint16)


def pixel_labels(hsv: NDArray[np.uint8], cfg: MeasureConfig) -> NDArray[np.uint8]:
    """Colour label of each pixel: 0..5 hues (red..magenta), 6 black, 7 white, 8 grey."""
    s, v = hsv[..., 1], hsv[..., 2]
    labels = _HUE_LABEL[hsv[..., 0]]
    unsaturated = s < cfg.color_min_saturation * 255.0
    labels[unsaturated] = np.where(v[unsaturated] > cfg.color_white_value * 255.0, 7, _GREY)
    labels[v < cfg.color_black_value * 255.0] = 6
    return labels


def _fine_bins(hsv: NDArray[np.uint8]) -> NDArray[np.uint16]:
    """A fine HSV bin per pixel (10 degrees of hue, 4 saturation and 4 value levels)."""
    result: NDArray[np.uint16] = _HUE_BIN[hsv[..., 0]] + ((hsv[..., 1] >> 6) << 2) + (hsv[..., 2] >> 6)
    return result


def box_bounds(box: Array, width: int, height: int, margin: int = 0) -> tuple[int, int, int, int]:
    """Integer pixel bounds (x0, y0, x1, y1) of a (cx, cy, w, h) box, clipped, grown by ``margin``."""
    cx, cy, w, h = box
    x0 = int(np.clip(np.floor(cx - w / 2) - margin, 0, width - 1))
    y0 = int(np.clip(np.floor(cy - h / 2) - margin, 0, height - 1))
    x1 = int(np.clip(np.ceil(cx + w / 2) + margin, x0 + 1, width))
    y1 = int(np.clip(np.ceil(cy + h / 2) + margin, y0 + 1, height))
    return x0, y0, x1, y1


def _background(hsv: NDArray[np.uint8], inner: tuple[int, int, int, int], outer: tuple[int, int, int, int],
                object_first: bool = False) -> NDArray[np.bool_]:
    """Fine bins that the ring between ``inner`` and ``outer`` is made of (>= 2% of it).

    With ``object_first``, a bin more common inside the box than in the ring is
    the object's, not background: a large object's box can cut it, so that the
    ring holds the object's own colours.
    """
    x0, y0, x1, y1 = outer
    ring = np.ones((y1 - y0, x1 - x0), bool)
    ix0, iy0, ix1, iy1 = inner
    ring[iy0 - y0:iy1 - y0, ix0 - x0:ix1 - x0] = False
    region = hsv[y0:y1, x0:x1]
    bins = _fine_bins(region[ring])
    counts = np.bincount(bins, minlength=36 * 16)
    out = counts >= max(2, 0.02 * max(len(bins), 1))
    if object_first:
        inside = np.bincount(_fine_bins(region[~ring]), minlength=36 * 16)
        out &= inside / max(int((~ring).sum()), 1) <= counts / max(len(bins), 1)
    return out


def measure(colour: NDArray[np.uint8], depth: Optional[NDArray[np.float32]], rays: Array, box: Array,
            env_T_cam: Array, fx: float, cfg: MeasureConfig, body: Optional[Array] = None,
            holes: Optional[Array] = None, up: Optional[Array] = None, overlaps: Optional[Array] = None) -> Measurement:
    """Colour and 3D of one detection (paper III-B-2), robust to background and occluders.

    Pixels of the background's colours (taken from a ring around the box) are
    left out; depth keeps the points within a band around the object's depth
    (the median of the box's centre), which rejects both the background behind
    and a hand in front. Points within ``cfg.body_radius_m`` of the
    demonstrator's body (``body``: points along the skeleton's bones, env
    frame) are the demonstrator, not the object; the pixels of other objects' boxes inside this one (``holes``:
    K x 4, cx, cy, w, h) are those objects', unless too few pixels are left without them. In a large box, with
    ``up`` (env frame) known, the points of a support surface are left out (:func:`off_support`). The pixels of
    other boxes overlapping this one (``overlaps``: K x 4) do not seed the object's depth band where they are in
    front (:func:`in_front`): a bottle set before a bowl hides its middle, and the band is then the bowl's, not the
    bottle's, so the bottle's pixels nearer than the band are neither its points nor its colour.
    """
    hgt, wid = colour.shape[:2]
    inner = box_bounds(box, wid, hgt)
    outer = box_bounds(box, wid, hgt, cfg.background_ring_px)
    x0, y0, x1, y1 = inner
    hsv = np.asarray(cv2.cvtColor(colour[outer[1]:outer[3], outer[0]:outer[2]], cv2.COLOR_BGR2HSV), dtype=np.uint8)
    shifted = (x0 - outer[0], y0 - outer[1], x1 - outer[0], y1 - outer[1])
    seed, band = np.nan, 0.0
    large = False
    if depth is not None:
        d = depth[y0:y1, x0:x1]
        valid = np.isfinite(d)
        if valid.sum() >= cfg.min_points:
            h, w = d.shape
            # The object's depth is that of the pixels no nearer detection covers (a bottle set before a bowl).
            hidden = in_front(d, valid, [_region(b, inner, wid, hgt) for b in overlaps], cfg) \
                if overlaps is not None and len(overlaps) else np.zeros(d.shape, bool)
            seen = np.where(hidden, np.nan, d) if (valid & ~hidden).sum() >= cfg.min_points else d
            centre = seen[h // 4: h - h // 4 or h, w // 4: w - w // 4 or w]
            seed = float(np.nanmedian(centre)) if np.isfinite(centre).any() else float(np.nanmedian(seen))
            size_m = max(w, h) / fx * seed
            band = max(cfg.depth_band_m, 0.5 * size_m)
            large = size_m >= cfg.large_object_m
    bg = _background(hsv, shifted, (0, 0, hsv.shape[1], hsv.shape[0]), large)
    box_hsv = hsv[shifted[1]:shifted[3], shifted[0]:shifted[2]]
    fg = ~bg[_fine_bins(box_hsv)]
    others = np.zeros(fg.shape, bool)
    if holes is not None and len(holes):
        for b in holes:
            others |= _region(b, inner, wid, hgt)
        if (~others).sum() < cfg.min_points:
            others[:] = False
        fg &= ~others
    labels = pixel_labels(box_hsv, cfg)
    in_band = np.zeros(fg.shape, bool)
    points = np.zeros((0, 3))
    if np.isfinite(seed):  # depth with enough valid pixels
        in_band = valid & (np.abs(np.where(valid, d, 0) - seed) <= band)
    if np.isfinite(seed):
        pick = in_band & fg
        if pick.sum() < cfg.min_points:
            pick = in_band & ~others
        if pick.sum() > _MAX_POINTS:  # a fridge's box: every k-th pixel describes it as well
            k = int(np.ceil(np.sqrt(pick.sum() / _MAX_POINTS)))
            sparse = np.zeros_like(pick)
            sparse[::k, ::k] = True
            pick &= sparse
        if pick.sum() >= cfg.min_points:
            z = d[pick].astype(np.float64)
            r = rays[y0:y1, x0:x1][pick]
            points = apply(env_T_cam, np.stack([r[:, 0] * z, r[:, 1] * z, z], axis=1))
            if body is not None and len(body) and len(points):
                points = points[_away_from(points, body, cfg.body_radius_m)]
            if large and up is not None and len(points):
                points = points[off_support(points @ up, cfg.support_share, cfg.support_band_m, cfg.min_points)]
    # Colour: foreground pixels vote, those with depth only when in the band.
    voters = fg & (in_band | ~np.isfinite(depth[y0:y1, x0:x1]) if depth is not None else fg)
    color = _vote(labels[voters]) or _vote(labels.ravel())
    return _summarise(color, points, cfg.voxel_size_m)


def _region(box: Array, inner: tuple[int, int, int, int], width: int, height: int) -> NDArray[np.bool_]:
    """The pixels of the box ``inner`` (x0, y0, x1, y1) that the (cx, cy, w, h) ``box`` covers."""
    x0, y0, x1, y1 = inner
    ix0, iy0, ix1, iy1 = box_bounds(box, width, height)
    out = np.zeros((y1 - y0, x1 - x0), bool)
    out[max(iy0 - y0, 0):max(iy1 - y0, 0), max(ix0 - x0, 0):max(ix1 - x0, 0)] = True
    return out


def in_front(d: NDArray[np.floating[Any]], valid: NDArray[np.bool_], regions: list[NDArray[np.bool_]], cfg: MeasureConfig) -> NDArray[np.bool_]:
    """The pixels of a box (its depth ``d``, m) covered by another detection that stands in front of it: of each
    region another box covers, whether its depths' median is nearer by more than ``depth_band_m`` than that of the
    box's pixels it does not cover (each side with at least ``min_points`` depths). A box that covers this one
    whole (a table's, a fridge's) is never judged: nothing of this one is seen beside it."""
    out = np.zeros(d.shape, bool)
    for region in regions:
        inside, beside = valid & region, valid & ~region
        if inside.sum() >= cfg.min_points and beside.sum() >= cfg.min_points \
                and float(np.median(d[inside])) < float(np.median(d[beside])) - cfg.depth_band_m:
            out |= region
    return out


def off_support(height: Array, share: float, band: float, min_points: int) -> NDArray[np.bool_]:
    """Points off the support surfaces seen through a large box: each horizontal slab (``band`` either side of the
    median height of its points) that holds at least ``share`` of them, the fullest first (a table top, then the
    floor), while at least ``min_points`` are left. ``height``: each point's height along up (m)."""
    keep = np.ones(len(height), bool)
    if share <= 0 or band <= 0:
        return keep
    for _ in range(2):
        h = height[keep]
        if len(h) < min_points:
            break
        cells = np.floor(h / band).astype(np.int64)
        uniq, counts = np.unique(cells, return_counts=True)
        k = int(np.argmax(counts))
        level = float(np.median(h[cells == uniq[k]]))
        slab = keep & (np.abs(height - level) <= band)
        if slab.sum() < share * len(h) or keep.sum() - slab.sum() < min_points:
            break
        keep &= ~slab
    return keep


def _away_from(points: Array, body: Array, radius: float) -> NDArray[np.bool_]:
    """Points farther than ``radius`` from every body point."""
    near_points = np.all((body >= points.min(axis=0) - radius) & (body <= points.max(axis=0) + radius), axis=1)
    body = body[near_points]  # the hand and forearm, at most, are near an object
    if not len(body):
        return np.ones(len(points), bool)
    lo, hi = body.min(axis=0) - radius, body.max(axis=0) + radius
    keep = ~np.all((points >= lo) & (points <= hi), axis=1)  # most points are nowhere near the body
    near = np.flatnonzero(~keep)
    if len(near):
        p = points[near]
        d2 = (p * p).sum(axis=1)[:, None] + (body * body).sum(axis=1)[None, :] - 2.0 * p @ body.T
        keep[near] = d2.min(axis=1) > radius * radius
    result: NDArray[np.bool_] = keep
    return result


# Skeleton bones (Azure Kinect joint indices) whose surroundings are the demonstrator.
BONES = ((0, 1), (1, 2), (2, 3), (3, 26), (2, 4), (4, 5), (5, 6), (6, 7), (7, 8), (8, 9), (8, 10),
         (2, 11), (11, 12), (12, 13), (13, 14), (14, 15), (15, 16), (15, 17))


_BONE_A, _BONE_B = (np.array(ends) for ends in zip(*BONES))


def body_points(joints: Array, step: float = 0.03) -> Array:
    """Points every ``step`` m along the upper body's bones (env frame); bones with a NaN end are skipped."""
    pa, pb = joints[_BONE_A], joints[_BONE_B]
    ok = np.all(np.isfinite(pa), axis=1) & np.all(np.isfinite(pb), axis=1)
    if not ok.any():
        return np.zeros((0, 3))
    pa, pb = pa[ok], pb[ok]
    n = np.maximum(2, (np.linalg.norm(pb - pa, axis=1) / step).astype(np.int64) + 1)
    bone = np.repeat(np.arange(len(n)), n)
    first = np.repeat(np.cumsum(n) - n, n)
    s = (np.arange(len(bone)) - first) / (n[bone] - 1)  # 0..1 along each bone, as np.linspace(0, 1, n)
    result: Array = pa[bone] + s[:, None] * (pb[bone] - pa[bone])
    return result


def _vote(labels: NDArray[np.uint8]) -> str:
    counts = np.bincount(labels[labels != _GREY], minlength=8)
    return COLOR_LABELS[int(np.argmax(counts))] if counts.sum() else ""


def _summarise(color: str, points: Array, voxel: float) -> Measurement:
    if len(points) == 0:
        nan = np.full(3, np.nan)
        return Measurement(color, nan, 0, float("nan"), np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.zeros((0, 3)),
                           np.zeros((0, 3)))
    mean = points.mean(axis=0)
    extent = float(np.percentile(np.linalg.norm(points - mean, axis=1), 90))
    vox = np.floor(points / voxel).astype(np.int64)
    # One int64 key per voxel (21 bits an axis): a 1-D unique is far faster than unique(axis=0).
    keys = ((vox[:, 0] + 2**20) << 42) | ((vox[:, 1] + 2**20) << 21) | (vox[:, 2] + 2**20)
    uniq, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    sums = np.stack([np.bincount(inverse, weights=points[:, k], minlength=len(uniq)) for k in range(3)], axis=1)
    cells = np.stack([(uniq >> 42) - 2**20, ((uniq >> 21) & (2**21 - 1)) - 2**20, (uniq & (2**21 - 1)) - 2**20], axis=1)
    surface = points[np.linspace(0, len(points) - 1, min(len(points), SURFACE_POINTS)).astype(np.int64)]
    return Measurement(color, mean, len(points), extent, cells, counts, sums / counts[:, None], surface)


def silhouette_sides(m: Measurement, min_points: int) -> Measurement:
    """In the image plane: the cells a detection occupies are its silhouette's sides, the leftmost and rightmost
    of the cells its pixels cover (with at least ``min_points`` of them) in each row of cells. Without depth an
    opened door's pixels cover the cells where the door was (the body and its inside are there too, not behind
    it), so the cells its pixels cover never empty when the door swings; the silhouette's free side does move,
    away from where the hand took the handle. An object carried whole moves them all. The silhouette is the
    box's foreground pixels (the background's colours left out), so a loose box does not move it."""
    ok = np.flatnonzero(m.voxel_counts >= min_points)
    if not len(ok):
        return m
    cells = m.voxels[ok]
    keep: list[int] = []
    for row in np.unique(cells[:, 1]):
        at = np.flatnonzero(cells[:, 1] == row)
        keep += sorted({int(at[np.argmin(cells[at, 0])]), int(at[np.argmax(cells[at, 0])])})
    pick = ok[np.array(keep, dtype=np.int64)]
    return replace(m, voxels=m.voxels[pick], voxel_counts=m.voxel_counts[pick], voxel_centroids=m.voxel_centroids[pick])


# A detection of a class the target cannot be (select.measure.points_for: target): no colour, no 3D.
UNMEASURED = _summarise("", np.zeros((0, 3)), 1.0)


def voxel_of(xyz: Array, size: float) -> NDArray[np.int64]:
    """Voxel indices floor(position / size) (paper III-B-2), -2**31 where unknown."""
    out = np.full(np.shape(xyz), -(2**31), dtype=np.int64)
    ok = np.all(np.isfinite(xyz), axis=-1)
    out[ok] = np.floor(np.asarray(xyz)[ok] / size).astype(np.int64)
    return out
