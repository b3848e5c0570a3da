"""A numpy ray caster: colour and metric depth of a table-top scene.

Rays leave the colour camera through every pixel, undistorted with the same
intrinsics that the recording's CameraInfo states, so the images are
consistent with the camera model a reader applies. Static primitives are
rendered once; moving ones (hands, a carried object, a door) every frame,
only inside their projected bounding box.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np
from numpy.typing import NDArray

from foa_cli.geometry import Array

LIGHT = np.array([-0.4, 0.3, 0.85]) / np.linalg.norm([-0.4, 0.3, 0.85])


@dataclass
class Primitive:
    """A shape in the world frame with an albedo (BGR, 0..255) and an id."""

    kind: str  # "sphere", "box", "cylinder", "plane"
    centre: Array  # sphere/box centre; cylinder base centre; plane point
    size: Array  # sphere (r,); box half extents (3,); cylinder (r, h); plane normal
    albedo: Array
    ident: int = 0
    rot: Optional[Array] = None  # box orientation, world_R_box
    texture: Optional[NDArray[np.uint8]] = None  # box only: a BGR picture of its local +y face seen from outside

    def face_albedo(self, points: Array) -> Array:
        """Albedo at world ``points`` on the box: the texture where they lie on its +y face."""
        out = np.broadcast_to(self.albedo, points.shape).copy()
        if self.texture is None:
            return out
        rot = np.eye(3) if self.rot is None else self.rot
        local = (points - self.centre) @ rot
        hx, hy, hz = self.size
        on = local[:, 1] > hy - 1e-3
        th, tw = self.texture.shape[:2]
        u = np.clip(((hx - local[on, 0]) / (2 * hx) * tw).astype(int), 0, tw - 1)
        v = np.clip(((hz - local[on, 2]) / (2 * hz) * th).astype(int), 0, th - 1)
        out[on] = self.texture[v, u]
        return out

    def bound(self) -> tuple[Array, float]:
        """Bounding sphere (centre, radius)."""
        if self.kind == "sphere":
            return self.centre, float(self.size[0])
        if self.kind == "box":
            return self.centre, float(np.linalg.norm(self.size))
        if self.kind == "cylinder":
            r, h = self.size
            return self.centre + np.array([0, 0, h / 2]), float(np.hypot(r, h / 2))
        return self.centre, np.inf

    def intersect(self, o: Array, d: Array) -> tuple[Array, Array]:
        """Ray distances (inf where missed) and unit normals, for rays o + t d."""
        result: tuple[Array, Array] = getattr(self, f"_hit_{self.kind}")(o, d)
        return result

    def _hit_sphere(self, o: Array, d: Array) -> tuple[Array, Array]:
        oc = o - self.centre
        b = d @ oc
        disc = b * b - (oc @ oc - self.size[0] ** 2)
        t = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
        t = np.where(t > 1e-4, t, np.inf)
        n = (o + t[:, None] * d - self.centre) / self.size[0]
        return t, n

    def _hit_plane(self, o: Array, d: Array) -> tuple[Array, Array]:
        n = self.size
        den = d @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((self.centre - o) @ n) / den
        t = np.where((t > 1e-4) & np.isfinite(t), t, np.inf)
        return t, np.broadcast_to(n, d.shape)

    def _hit_box(self, o: Array, d: Array) -> tuple[Array, Array]:
        rot = np.eye(3) if self.rot is None else self.rot
        lo = (o - self.centre) @ rot
        ld = d @ rot
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / ld
            t1 = (-self.size - lo) * inv
            t2 = (self.size - lo) * inv
        tmin = np.minimum(t1, t2)
        tmax = np.maximum(t1, t2)
        tnear = np.nanmax(tmin, axis=1)
        tfar = np.nanmin(tmax, axis=1)
        hit = (tnear <= tfar) & (tnear > 1e-4)
        t = np.where(hit, tnear, np.inf)
        axis = np.nanargmax(tmin, axis=1)
        nl = np.zeros_like(ld)
        nl[np.arange(len(ld)), axis] = -np.sign(ld[np.arange(len(ld)), axis])
        return t, nl @ rot.T

    def _hit_cylinder(self, o: Array, d: Array) -> tuple[Array, Array]:
        r, h = self.size
        lo = o - self.centre
        a = d[:, 0] ** 2 + d[:, 1] ** 2
        b = 2 * (lo[0] * d[:, 0] + lo[1] * d[:, 1])
        c = lo[0] ** 2 + lo[1] ** 2 - r * r
        disc = b * b - 4 * a * c
        with np.errstate(divide="ignore", invalid="ignore"):
            ts = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
        z = lo[2] + ts * d[:, 2]
        ts = np.where((disc >= 0) & (ts > 1e-4) & (z >= 0) & (z <= h), ts, np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            tc = (h - lo[2]) / d[:, 2]
        px = lo[0] + tc * d[:, 0]
        py = lo[1] + tc * d[:, 1]
        tc = np.where((tc > 1e-4) & (px * px + py * py <= r * r), tc, np.inf)
        t = np.minimum(ts, tc)
        p = lo + np.where(np.isfinite(t), t, 0)[:, None] * d
        side = np.stack([p[:, 0] / r, p[:, 1] / r, np.zeros(len(t))], axis=1)
        top = np.broadcast_to(np.array([0.0, 0.0, 1.0]), side.shape)
        n = np.where((tc <= ts)[:, None], top, side)
        return t, n


class Camera:
    """A pinhole camera with distortion, posed in the world (optical frame)."""

    def __init__(self, width: int, height: int, k: Array, d: Array, world_T_cam: Array) -> None:
        self.width, self.height, self.k, self.d = width, height, k, d
        self.pose = world_T_cam
        u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
        pts = np.stack([u.ravel(), v.ravel()], axis=-1)[:, None, :]
        und = cv2.undistortPoints(pts, k, d)[:, 0, :]
        rays = np.concatenate([und, np.ones((len(und), 1))], axis=1)
        self.z_per_t = (1.0 / np.linalg.norm(rays, axis=1)).reshape(height, width)
        dirs = rays * self.z_per_t.reshape(-1, 1)
        self.dirs = (dirs @ world_T_cam[:3, :3].T).reshape(height, width, 3)
        self.origin = world_T_cam[:3, 3].copy()

    def bbox(self, centre: Array, radius: float) -> Optional[tuple[int, int, int, int]]:
        """Pixel rectangle (x0, y0, x1, y1) that a bounding sphere can cover."""
        if not np.isfinite(radius):
            return 0, 0, self.width, self.height
        cam = (centre - self.origin) @ self.pose[:3, :3]
        if cam[2] <= radius * 0.5:
            return (0, 0, self.width, self.height) if cam[2] > -radius else None
        uv, _ = cv2.projectPoints(cam[None, :], np.zeros(3), np.zeros(3), self.k, self.d)
        cu, cv_ = uv[0, 0]
        rad = 1.4 * self.k[0, 0] * radius / max(cam[2] - radius, 0.05) + 4
        x0, x1 = int(max(cu - rad, 0)), int(min(cu + rad + 1, self.width))
        y0, y1 = int(max(cv_ - rad, 0)), int(min(cv_ + rad + 1, self.height))
        return (x0, y0, x1, y1) if x0 < x1 and y0 < y1 else None


@dataclass
class Buffers:
    """Ray distance, normal, albedo and object id of every pixel."""

    t: Array
    normal: Array
    albedo: Array
    ident: NDArray[np.int32]

    def copy(self) -> Buffers:
        return Buffers(self.t.copy(), self.normal.copy(), self.albedo.copy(), self.ident.copy())


def empty_buffers(cam: Camera) -> Buffers:
    h, w = cam.height, cam.width
    return Buffers(np.full((h, w), np.inf), np.zeros((h, w, 3)), np.zeros((h, w, 3)), np.zeros((h, w), np.int32))


def draw(cam: Camera, buf: Buffers, prim: Primitive) -> None:
    """Z-buffer ``prim`` into ``buf``."""
    box = cam.bbox(*prim.bound())
    if box is None:
        return
    x0, y0, x1, y1 = box
    dirs = cam.dirs[y0:y1, x0:x1].reshape(-1, 3)
    t, n = prim.intersect(cam.origin, dirs)
    t = t.reshape(y1 - y0, x1 - x0)
    closer = t < buf.t[y0:y1, x0:x1]
    if not closer.any():
        return
    buf.t[y0:y1, x0:x1][closer] = t[closer]
    buf.normal[y0:y1, x0:x1][closer] = n.reshape(y1 - y0, x1 - x0, 3)[closer]
    if prim.texture is None:
        buf.albedo[y0:y1, x0:x1][closer] = prim.albedo
    else:
        hits = cam.origin + t[closer][:, None] * cam.dirs[y0:y1, x0:x1][closer]
        buf.albedo[y0:y1, x0:x1][closer] = prim.face_albedo(hits)
    buf.ident[y0:y1, x0:x1][closer] = prim.ident


def shade(cam: Camera, buf: Buffers, rng: np.random.Generator) -> tuple[NDArray[np.uint8], NDArray[np.uint16]]:
    """Colour (BGR uint8) and depth (16UC1 millimetres, 0 = no reading).

    Depth has the holes a time-of-flight camera leaves: at depth edges, on
    dark surfaces, and beyond its range; and noise growing with distance.
    """
    lambert = np.clip(np.einsum("hwc,c->hw", buf.normal, LIGHT), 0, 1)
    light = 0.45 + 0.55 * lambert
    colour = buf.albedo * light[..., None] + rng.normal(0, 2.0, buf.albedo.shape)
    colour = np.clip(colour, 0, 255).astype(np.uint8)
    z = np.where(np.isfinite(buf.t), buf.t * cam.z_per_t, 0.0)
    z = z + rng.normal(0, 1, z.shape) * (0.001 * z)
    hole = (z <= 0.25) | (z > 5.0)
    gy, gx = np.gradient(np.where(z > 0, z, 5.0))
    edge = np.hypot(gx, gy) > 0.03
    hole |= edge & (rng.random(z.shape) < 0.6)
    dark = buf.albedo.mean(axis=2) < 45
    hole |= dark & (rng.random(z.shape) < 0.5)
    depth = np.where(hole, 0, np.round(z * 1000)).astype(np.uint16)
    return colour, depth
