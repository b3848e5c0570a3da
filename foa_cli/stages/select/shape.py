"""A round target's shape, fitted to its depth points: a vertical cylinder or a sphere.

Cups, bottles and bowls are cylinders, fruit spheres. The camera sees only
an object's front; the shape fitted to it closes the back (what a hand that
reaches from the demonstrator's side touches) and gives the object's centre
(where a task model should place it), where the mean of the seen points lies
a good part of its radius nearer the camera.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import ShapeConfig
from foa_cli.geometry import Array

MAX_POINTS = 3000  # points a shape is fitted to, evenly subsampled
_JUDGED = 500  # of them, those each RANSAC sample is judged on


@dataclass(frozen=True)
class Shape:
    """A round target's surface near the hand: a vertical cylinder (a circle in xy, over its points' height span) or a sphere."""

    centre: Array  # xy (cylinder) or xyz (sphere)
    radius: float
    z_range: tuple[float, float]

    @property
    def centre_3d(self) -> tuple[float, float, float]:
        """The object's centre: the sphere's, or the cylinder's axis at the middle of its wall's height."""
        c = self.centre
        z = float(c[2]) if len(c) == 3 else 0.5 * (self.z_range[0] + self.z_range[1])
        return float(c[0]), float(c[1]), z

    @property
    def kind(self) -> str:
        return "sphere" if len(self.centre) == 3 else "cylinder"

    def signed_distance(self, tips: Array) -> Array:
        """Each tip's distance to the target's surface (m), negative inside it; NaN where the tip is unknown."""
        if len(self.centre) == 3:
            result: Array = np.linalg.norm(tips - self.centre, axis=1) - self.radius
            return result
        radial = np.linalg.norm(tips[:, :2] - self.centre, axis=1) - self.radius
        dz = np.maximum(np.maximum(self.z_range[0] - tips[:, 2], tips[:, 2] - self.z_range[1]), 0.0)
        inside = (radial <= 0) & (dz <= 0)
        outside: Array = np.hypot(np.maximum(radial, 0.0), dz)
        return np.where(inside, radial, outside)


def fit_sphere(points: Array) -> tuple[Array, float, float]:
    """The least-squares circle (2D points) or sphere (3D) by Kasa's algebraic fit: centre, radius, RMS residual (m)."""
    a = np.column_stack([2 * points, np.ones(len(points))])
    sol = np.linalg.lstsq(a, (points * points).sum(axis=1), rcond=None)[0]
    centre = sol[:-1]
    radius = float(np.sqrt(max(float(sol[-1] + centre @ centre), 0.0)))
    residual = float(np.sqrt(np.mean((np.linalg.norm(points - centre, axis=1) - radius) ** 2)))
    return centre, radius, residual


def fit_robust(points: Array, cfg: ShapeConfig) -> Optional[tuple[Array, float, float, NDArray[np.bool_]]]:
    """A circle (2D points) or sphere (3D) fitted by RANSAC, then by least squares to its inliers; or None.

    A detector's box holds more than its object (the table, what stands
    behind), so the shape is the one that the most points lie on within
    ``tolerance_m``, of a radius from 1 cm to ``max_radius_m``,
    tried on ``iterations`` minimal samples drawn with a fixed seed (the
    same points give the same shape). Returns centre, radius, the inliers'
    RMS residual and the inliers, or None when fewer than ``min_inliers``
    of the points lie on any shape.
    """
    rng = np.random.default_rng(0)
    n, dim = points.shape
    if n < dim + 1:
        return None
    # Every minimal sample's exact circle or sphere at once: |p|^2 = 2 p.c + (r^2 - |c|^2), solved for each.
    picks = rng.integers(0, n, (cfg.iterations, dim + 1))  # a sample that repeats a point is singular, and skipped
    sample = points[picks]  # iterations x (dim+1) x dim
    a = np.concatenate([2 * sample, np.ones((*sample.shape[:2], 1))], axis=2)
    ok = np.abs(np.linalg.det(a)) > 1e-12
    sol = np.linalg.solve(np.where(ok[:, None, None], a, np.eye(dim + 1)), (sample * sample).sum(axis=2)[..., None])[..., 0]
    centres = sol[:, :dim]
    radii = np.sqrt(np.maximum(sol[:, dim] + (centres * centres).sum(axis=1), 0.0))
    ok &= (radii >= 0.01) & (radii <= cfg.max_radius_m)
    if not ok.any():
        return None
    tried = np.flatnonzero(ok)
    judge = points[::max(1, n // _JUDGED)]  # the samples are ranked on an even share of the points
    off = np.abs(np.sqrt(((judge[None, :, :] - centres[tried, None, :]) ** 2).sum(axis=2)) - radii[tried, None])
    k = int(tried[np.argmax((off <= cfg.tolerance_m).sum(axis=1))])
    inliers = np.abs(np.linalg.norm(points - centres[k], axis=1) - radii[k]) <= cfg.tolerance_m
    if inliers.sum() < max(dim + 1, cfg.min_inliers * n):
        return None
    for _ in range(3):  # least squares to the inliers, and the inliers of that, till it settles
        centre, radius, residual = fit_sphere(points[inliers])
        inliers = np.abs(np.linalg.norm(points - centre, axis=1) - radius) <= cfg.tolerance_m
        if inliers.sum() < dim + 1:
            return None
    return centre, radius, residual, inliers


def round_shape(points: Array, cam: Array, height: float, cfg: ShapeConfig) -> Optional[Shape]:
    """The target's surface where the hand holds it, as a vertical cylinder or a sphere, when it is round; else None.

    Cups, bottles and bowls are cylinders, fruit spheres: what a hand grasps
    is round in a horizontal slice. The camera sees the front; the shape
    fitted to it closes the back that the hand touches. Two shapes are
    fitted (:func:`fit_robust`), and the one that more of the points lie on
    is kept: a circle to the points within ``slice_half_m`` of ``height`` (the
    hand's), the top ``slice_top_m`` left out (a rim or lid seen from above),
    and a sphere to all of them. The shape is round when its centre lies
    behind its points, and it is at most ``max_ratio`` times the seen
    points' half-width: a flat face (a door) fits a far wider one.
    """
    points = points[np.linspace(0, len(points) - 1, min(len(points), MAX_POINTS)).astype(np.int64)]
    body = points[points[:, 2] < float(points[:, 2].max()) - cfg.slice_top_m]  # a rim or lid seen from above left out
    band = body[np.abs(body[:, 2] - height) <= cfg.slice_half_m]
    best: Optional[tuple[int, float, Shape]] = None
    for seen, dims in ((band, 2), (body, 3)):
        if len(seen) < cfg.min_points or _wide(seen, cam, cfg) or (fit := fit_robust(seen[:, :dims], cfg)) is None:
            continue
        centre, radius, residual, _ = fit
        # The points on the shape, of all of them: a cylinder's wall at every height, a sphere's surface.
        on = body[np.abs(np.linalg.norm(body[:, :dims] - centre, axis=1) - radius) <= cfg.tolerance_m]
        if len(on) < dims + 1 or not _round(centre, radius, on, cam, cfg):
            continue
        top = float(on[:, 2].max())
        if dims == 2:  # a cylinder's top: its rim or lid, the highest of the points over its disk
            disk = points[np.linalg.norm(points[:, :2] - centre, axis=1) <= radius + cfg.tolerance_m]
            top = float(np.percentile(disk[:, 2], 99))
        shape = Shape(centre, radius, (float(on[:, 2].min()), top))
        if best is None or (len(on), -residual) > best[:2]:
            best = (len(on), -residual, shape)
    return best[2] if best is not None else None


def _across(points: Array, towards: Array, cam: Array) -> Optional[Array]:
    """Each point's horizontal offset across the camera's line of sight to ``towards`` (m); None when that is the camera."""
    view = towards[:2] - cam[:2]
    dist = float(np.linalg.norm(view))
    if dist < 1e-6:
        return None
    result: Array = points[:, :2] @ (np.array([-view[1], view[0]]) / dist)
    return result


def _wide(seen: Array, cam: Array, cfg: ShapeConfig) -> bool:
    """Whether the points are seen wider across than a round object that one hand grasps can be (``max_radius_m``
    either side of its axis): a microwave's front at the hand's height, its handle's bump fitting a small circle."""
    across = _across(seen, np.median(seen[:, :2], axis=0), cam)
    if across is None:
        return False
    lo, hi = np.percentile(across, [2, 98])  # a few stray points at a box's edge do not widen it
    return float(hi - lo) > 2 * cfg.max_radius_m


def _round(centre: Array, radius: float, on: Array, cam: Array, cfg: ShapeConfig) -> bool:
    """Whether a fitted shape is the round object the camera sees: behind its points, and not much wider than they are."""
    across = _across(on, centre, cam)
    if across is None:
        return False
    view = centre[:2] - cam[:2]
    dist = float(np.linalg.norm(view))
    half = float(np.ptp(across)) / 2
    behind = float(np.median((on[:, :2] - cam[:2]) @ (view / dist))) < dist
    return behind and radius <= cfg.max_ratio * half
