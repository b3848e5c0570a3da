"""Where the target was seen, as the grasp-release FoA reads it: observations, and a sample of its surface."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import DetectConfig
from foa_cli.geometry import Array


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


def locations(arrays: dict[str, NDArray[Any]], target: NDArray[np.bool_], voxel_size_m: float, cfg: DetectConfig) -> Locations:
    """The observations of the detections in ``target`` for Eq. 1, from detections.npz's (or select.npz's) columns.

    ``location: centroid`` (the paper): each detection's mean position and
    its voxel. ``points``: every voxel its depth points occupy with at least
    ``min_voxel_points`` of them.
    """
    rows = np.flatnonzero(target)
    index = np.full(len(target), -1, dtype=np.int64)
    index[rows] = np.arange(len(rows))
    if cfg.location == "centroid":
        voxel = arrays["voxel"] if "voxel" in arrays else np.floor(arrays["xyz"] / voxel_size_m).astype(np.int64)
        obs_det, obs_voxel, obs_centroid = np.arange(len(rows)), voxel[rows], arrays["xyz"][rows]
    else:
        keep = (index[arrays["occ_det"]] >= 0) & (arrays["occ_count"] >= cfg.min_voxel_points)
        obs_det = index[arrays["occ_det"][keep]]
        obs_voxel, obs_centroid = arrays["occ_voxel"][keep], arrays["occ_centroid"][keep]
    return Locations(arrays["stamp_ns"][rows], arrays["extent"][rows], obs_det, obs_voxel, obs_centroid,
                     *surface_of(arrays, index))
