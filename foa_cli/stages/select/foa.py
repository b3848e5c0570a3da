"""The target-name and attribute FoA (paper III-B-2, Fig. 3 b): which detections are the target.

They filter the measured detections (detections.py) by the target's class
and its colour, counting weak detections where they continue confident ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Protocol, Union

import numpy as np
from numpy.typing import NDArray

from foa_cli.config import SelectConfig
from foa_cli.geometry import Array
from foa_cli.stages.parse.parser import Target
from foa_cli.stages.select.measure import voxel_of


def class_candidates(target: Target, synonyms: dict[str, str]) -> list[str]:
    """The class names the target may be, in the order tried: the name, its head noun, then its words; each as
    it is, its synonym, and without a plural s."""
    names = [target.name, target.name.split()[-1], *target.name.split()[:-1]]
    return [c for n in names for c in (n, synonyms.get(n), n[:-1] if n.endswith("s") else None) if c]


def match_class(target: Target, classes: list[str], synonyms: dict[str, str]) -> Optional[str]:
    """The detector class the target-name FoA means: the first candidate that the detector has."""
    return next((c for c in class_candidates(target, synonyms) if c in classes), None)


def target_classes(target: Target, cfg: SelectConfig) -> frozenset[str]:
    """Every class the target may turn out to be, and those the detector mistakes them for: the detections
    whose 3D the target-name FoA can use."""
    names = set(class_candidates(target, cfg.foa.synonyms)) | set(stand_ins(target, cfg))
    return frozenset(names | {c for klass in names | {target.name} for c in cfg.foa.confusions.get(klass, ())})


def stand_ins(target: Target, cfg: SelectConfig) -> list[str]:
    """More classes that are the target as its class is (``select.foa.stand_ins`` of its name or head noun)."""
    return list(cfg.foa.stand_ins.get(target.name) or cfg.foa.stand_ins.get(target.name.split()[-1]) or ())


def confused_with(target: Target, target_class: str, cfg: SelectConfig) -> list[str]:
    """The classes the detector mistakes the target for: its class's confusions, and its own name's (an object
    the detector has no class for, as COCO has no can, is named by a synonym and confused with more)."""
    keys = (target_class, target.name, target.name.split()[-1])
    return sorted({c for key in keys for c in cfg.foa.confusions.get(key, ())})


def color_mask(colors: NDArray[np.str_], wanted: Union[str, list[str], tuple[str, ...], None]) -> NDArray[np.bool_]:
    """The attribute FoA: detections whose colour is the one said (any of a list)."""
    if not wanted:
        return np.ones(len(colors), bool)
    allowed = [wanted] if isinstance(wanted, str) else list(wanted)
    return np.isin(colors, allowed)


class DetectionLike(Protocol):
    """The columns of measure.DetectionTable that the FoA reads."""

    stamp_ns: NDArray[np.int64]
    class_id: NDArray[np.str_]
    score: NDArray[np.float64]
    color: NDArray[np.str_]
    xyz: Array
    extent: NDArray[np.float64]


@dataclass(frozen=True)
class Selection:
    """The target-object-location FoA: which detections are the target, and their voxels."""

    target_class: str
    name_mask: NDArray[np.bool_]  # the target's class when confident, and every detection counted by hysteresis
    color_mask: NDArray[np.bool_]
    target_mask: NDArray[np.bool_]
    kept: NDArray[np.bool_]  # confident detections of every class, and the target's counted weak ones
    voxel: NDArray[np.int64]  # N x 3, of each detection's mean position


def hysteresis(stamp_ns: NDArray[np.int64], xyz: Array, strong: NDArray[np.bool_], weak: NDArray[np.bool_],
               radius: float | Array, gap_ns: int) -> NDArray[np.bool_]:
    """Strong detections, and the weak ones that continue them (as ByteTrack keeps low-score boxes on a track).

    A weak detection counts when it lies within ``radius`` (one for all, or
    each detection's own) of a counted one at most ``gap_ns`` away in time;
    counting is chained forwards and backwards in time until nothing changes,
    so a weak run that touches a strong detection at either end counts whole.
    """
    radii = np.broadcast_to(np.asarray(radius, dtype=np.float64), strong.shape)
    counted = strong.copy()
    if not (weak & ~strong).any() or not strong.any():
        return counted
    idx = np.flatnonzero(strong | weak)
    order = idx[np.argsort(stamp_ns[idx], kind="stable")]
    changed = True
    while changed:
        changed = False
        for seq in (order, order[::-1]):
            recent: list[int] = []  # counted detections within gap_ns of the current one, oldest first
            for i in seq:
                recent = [j for j in recent if abs(int(stamp_ns[i]) - int(stamp_ns[j])) <= gap_ns]
                if not counted[i] and recent and float(np.min(np.linalg.norm(xyz[recent] - xyz[i], axis=1))) <= radii[i]:
                    counted[i] = changed = True
                if counted[i]:
                    recent.append(int(i))
    return counted


def select_target(table: DetectionLike, target: Target, target_class: str, cfg: SelectConfig) -> Selection:
    """Filter by the target-name FoA, then the attribute FoA (paper Fig. 3 b).

    Detections of the target's class scoring at least ``cfg.foa.min_score`` are
    confident. The target's weaker detections (down to ``cfg.foa.weak_score``), and
    those of the classes the detector mistakes it for (``cfg.foa.confusions``, at
    any score from ``cfg.foa.weak_score``), count by hysteresis: only where they
    continue the confident ones: within ``cfg.foa.weak_radius_m`` of them, or
    ``cfg.foa.weak_radius_extent`` of the object's extent when that is larger (a
    fridge's mean position moves farther than a cup's as its door swings and
    its box changes).
    """
    has_3d = np.all(np.isfinite(table.xyz), axis=1)
    confident = table.score >= cfg.foa.min_score
    names = np.isin(table.class_id, [target_class, *stand_ins(target, cfg)])
    confused = np.isin(table.class_id, confused_with(target, target_class, cfg))
    colours = color_mask(table.color, target.attributes.get("color"))
    candidate = colours & has_3d & (table.score >= cfg.foa.weak_score)
    weak = candidate & ((names & ~confident) | confused)
    radius = np.maximum(cfg.foa.weak_radius_m, cfg.foa.weak_radius_extent * np.nan_to_num(table.extent))
    target_mask = hysteresis(table.stamp_ns, table.xyz, candidate & names & confident, weak,
                             radius, int(round(cfg.foa.weak_gap_s * 1e9)))
    return Selection(target_class, (names & confident) | target_mask, colours, target_mask,
                     confident | target_mask, voxel_of(table.xyz, cfg.measure.voxel_size_m))
