"""The task-model encoder (paper III-C): task templates filled from the verbal FoA.

A pick-place task's position parameters are the manipulating hand's
trajectory between grasp and release, spatially discretized into waypoints;
a rotate-a-linkage task's are the circle fitted to that trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from foa_cli.geometry import Array


@dataclass(frozen=True)
class Circle:
    """A circle in 3D: centre (m), radius (m), unit axis (right-handed with the motion), angle swept (rad)."""

    centre: Array
    radius: float
    axis: Array
    angle: float
    rms_m: float


def waypoints(path: Array, spacing: float) -> Array:
    """The trajectory discretized: a point each time the hand has moved ``spacing`` (m), ends kept."""
    pts = path[np.all(np.isfinite(path), axis=1)]
    if len(pts) == 0:
        return np.zeros((0, 3))
    kept = [pts[0]]
    for p in pts[1:]:
        if np.linalg.norm(p - kept[-1]) >= spacing - 1e-9:
            kept.append(p)
    if np.linalg.norm(pts[-1] - kept[-1]) > 1e-9:
        kept.append(pts[-1])
    return np.array(kept)


def fit_circle(path: Array) -> Optional[Circle]:
    """Least-squares circle through a 3D trajectory: plane by SVD, then a Kasa fit in it."""
    pts = path[np.all(np.isfinite(path), axis=1)]
    if len(pts) < 3:
        return None
    mean = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - mean)
    e1, e2, normal = vt[0], vt[1], vt[2]
    xy = np.stack([(pts - mean) @ e1, (pts - mean) @ e2], axis=1)
    a = np.column_stack([2 * xy, np.ones(len(xy))])
    b = (xy ** 2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = sol[0], sol[1]
    radius = float(np.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0)))
    # The algebraic (Kasa) fit shrinks a short noisy arc; refine the geometric distance (Gauss-Newton).
    for _ in range(50):
        diff = xy - np.array([cx, cy])
        dist = np.maximum(np.linalg.norm(diff, axis=1), 1e-12)
        jac = np.column_stack([-diff[:, 0] / dist, -diff[:, 1] / dist, -np.ones(len(dist))])
        step, *_ = np.linalg.lstsq(jac, -(dist - radius), rcond=None)
        cx, cy, radius = cx + step[0], cy + step[1], radius + step[2]
        if np.abs(step).max() < 1e-9:
            break
    radius = abs(float(radius))
    centre = mean + cx * e1 + cy * e2
    rel = xy - np.array([cx, cy])
    angles = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    swept = float(angles[-1] - angles[0])
    axis = normal if swept >= 0 else -normal
    rms = float(np.sqrt(np.mean((np.linalg.norm(rel, axis=1) - radius) ** 2)))
    return Circle(centre, radius, axis / np.linalg.norm(axis), abs(swept), rms)


def _r(x: Any, nd: int = 4) -> Any:
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_r(v, nd) for v in x]
    return round(float(x), nd)


def position_parameters(task_type: str, path: Array, spacing: float) -> dict[str, Any]:
    """The task template's position parameters from the hand path between grasp and release."""
    if task_type == "pick-place":
        return {"waypoints": _r(waypoints(path, spacing))}
    if task_type == "rotate-linkage":
        circle = fit_circle(path)
        if circle is None:
            return {"circle": None}
        return {"circle": {"centre": _r(circle.centre), "radius": _r(circle.radius), "axis": _r(circle.axis),
                           "angle": _r(circle.angle), "rms_m": _r(circle.rms_m)}}
    if task_type == "slide":
        pts = path[np.all(np.isfinite(path), axis=1)]
        if len(pts) < 2:
            return {"direction": None, "distance": None}
        delta = pts[-1] - pts[0]
        dist = float(np.linalg.norm(delta))
        return {"direction": _r(delta / dist) if dist > 0 else None, "distance": _r(dist)}
    return {"waypoints": _r(waypoints(path, spacing))}
