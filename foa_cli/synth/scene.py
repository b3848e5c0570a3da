"""The scene of a demonstration: its objects, appliances and colours, and where they are placed.

Positions are metres in ``world`` (z up); the table top is at TABLE_Z.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from foa_cli.geometry import Array, rotation_about

COLOURS_BGR: dict[str, tuple[int, int, int]] = {
    "red": (40, 40, 200), "yellow": (30, 210, 225), "green": (50, 170, 40),
    "cyan": (210, 200, 40), "blue": (200, 70, 30), "magenta": (190, 50, 190),
    "black": (25, 25, 25), "white": (235, 235, 235),
}


TABLE_Z = 0.75


# class -> (shape, size, colours it comes in, spoken names)
KINDS: dict[str, tuple[str, tuple[float, ...], tuple[str, ...], tuple[str, ...]]] = {
    "cup": ("cylinder", (0.04, 0.10), tuple(COLOURS_BGR), ("cup", "mug")),
    "bowl": ("cylinder", (0.075, 0.06), tuple(COLOURS_BGR), ("bowl",)),
    "bottle": ("cylinder", (0.035, 0.22), ("green", "blue", "white", "red"), ("bottle",)),
    "apple": ("sphere", (0.04,), ("red", "green", "yellow"), ("apple",)),
    "orange": ("sphere", (0.042,), ("orange",), ("orange",)),
}


EXTRA_BGR = {"orange": (20, 130, 240)}


# With --photos, objects are drawn from real photographs (sprites/) that a COCO detector recognises.
PHOTO_KINDS: dict[str, tuple[str, tuple[float, ...], tuple[str, ...], tuple[str, ...]]] = {
    "cup": ("cylinder", (0.06, 0.08), ("red",), ("cup",)),
    "apple": ("sphere", (0.05,), ("red",), ("apple",)),
    "orange": ("sphere", (0.05,), ("orange",), ("orange",)),
}


APPLIANCES = {  # class -> (half extents x, y, z; standing on; spoken name)
    "microwave": ((0.18, 0.25, 0.15), TABLE_Z, "microwave"),
    "refrigerator": ((0.30, 0.30, 0.80), 0.0, "fridge"),  # stands on the floor beside the table
}


# With --photos, the open scenario's fridge has a drawn front (synth/fronts.py) and faces the camera from
# beside the table: class -> (half extents, centre x, y, yaw; spoken name). A drawn microwave front was not
# recognised (SSD-MobileNetV2 COCO: at most 0.33, in no pose reliably), so there is none.
DRAWN_APPLIANCES = {"refrigerator": ((0.36, 0.34, 0.88), (2.0, -1.6, np.deg2rad(22.0)), "fridge")}


WALL = (200, 205, 210)


KITCHEN_WALL = (90, 110, 150)  # a warm wall: against the default grey one SSD scored the fridge 0.3, not 0.84


SHIRTS = ((90, 60, 50), (60, 60, 60), (40, 90, 120), (110, 110, 100))


SKIN = (120, 150, 195)


HANDLE_RADIUS = 0.02  # the appliance's handle, drawn as a sphere


@dataclass
class SceneObject:
    """A rigid object: class, colour, shape, and where it rests at the start."""

    ident: int
    class_id: str
    colour: str
    shape: str
    size: tuple[float, ...]
    position: Array  # base centre (cylinder) or centre (sphere), world

    @property
    def centre(self) -> Array:
        """The object's centre of volume, world."""
        if self.shape == "cylinder":
            result: Array = self.position + np.array([0, 0, self.size[1] / 2])
            return result
        return self.position.copy()

    @property
    def albedo(self) -> Array:
        return np.array(COLOURS_BGR.get(self.colour) or EXTRA_BGR[self.colour], dtype=np.float64)


# The appliance's own identity in the renderer's buffer, never an object's: the recorded detector boxes each
# identity's pixels, so an appliance sharing the table's first object's identity was boxed with that object.
APPLIANCE_ID = 80


@dataclass
class Appliance:
    """A box with a door on its local +y face, hinged at its local -x edge, turned ``yaw`` about z."""

    ident: int
    class_id: str
    centre: Array
    half: Array
    max_angle: float
    yaw: float = 0.0
    drawn: bool = False  # a fridge whose door and inside are pictures (synth/fronts.py)

    @property
    def rot(self) -> Array:
        """world_R_box."""
        return rotation_about(np.array([0, 0, 1.0]), self.yaw)

    @property
    def hinge(self) -> Array:
        result: Array = self.centre + self.rot @ np.array([-self.half[0], self.half[1], 0.0])
        return result

    @property
    def width(self) -> float:
        return float(2 * self.half[0])

    def handle(self, angle: float) -> Array:
        """The handle's position with the door open by ``angle`` radians."""
        a, r = self.yaw + angle, self.width - 0.05
        offset = np.array([np.cos(a) * r - np.sin(a) * 0.04, np.sin(a) * r + np.cos(a) * 0.04, 0.0])
        result: Array = self.hinge + offset + np.array([0, 0, 0.1 * self.half[2]])
        return result

    def hides(self, spot: Array, camera: Array, height: float = 0.06, radius: float = 0.05) -> bool:
        """True when the door, open all the way, hides a thing ``height`` tall and ``radius`` wide at ``spot`` (on the
        table) from ``camera``, in part: the line of sight to its middle, or to either side of it, crosses the door."""
        side = np.array([-(spot[1] - camera[1]), spot[0] - camera[0], 0.0])
        side = side / max(float(np.linalg.norm(side)), 1e-9) * radius
        middle = spot + np.array([0.0, 0.0, height / 2])
        centre, half, rot = self.door(self.max_angle)
        a = rot.T @ (camera - centre)
        return any(_crosses_box(a, rot.T @ (middle + k * side - centre), half) for k in (-1.0, 0.0, 1.0))

    def door(self, angle: float) -> tuple[Array, Array, Array]:
        """Door centre, half extents and world_R_door."""
        rot = rotation_about(np.array([0, 0, 1.0]), self.yaw + angle)
        local = np.array([self.half[0], 0.015, 0.0])
        return self.hinge + rot @ local, np.array([self.half[0], 0.015, self.half[2] * 0.97]), rot


def _crosses_box(a: Array, b: Array, half: Array) -> bool:
    """True when the segment from ``a`` to ``b`` (in a box's frame) crosses the box of ``half`` extents."""
    lo, hi = 0.0, 1.0
    for k in range(3):  # the segment a + s (b - a), s in [0, 1], clipped to the box slab by slab
        step = b[k] - a[k]
        if abs(step) < 1e-12:
            if abs(a[k]) > half[k]:
                return False
            continue
        s0, s1 = sorted(((-half[k] - a[k]) / step, (half[k] - a[k]) / step))
        lo, hi = max(lo, s0), min(hi, s1)
        if lo > hi:
            return False
    return True


def _place_free(rng: np.random.Generator, taken: list[Array], lo: Array, hi: Array, gap: float,
                hides: Optional[Array] = None, camera_x: float = 0.0) -> Array:
    """A random spot at least ``gap`` from every taken one (and, with ``hides``, not in front of it)."""
    for _ in range(400):
        p = rng.uniform(lo, hi)
        if all(np.linalg.norm(p[:2] - q[:2]) >= gap for q in taken) and (hides is None or not _in_front(p, hides, camera_x)):
            return p
    return rng.uniform(lo, hi)


def _in_front(a: Array, b: Array, camera_x: float, width: float = 0.12) -> bool:
    """True when an object at ``a`` stands between the camera and one at ``b`` (seen from above)."""
    da, db = a[0] - camera_x, b[0] - camera_x
    if da >= db:
        return False
    bearing = abs(np.arctan2(a[1], da) - np.arctan2(b[1], db))
    return bool(bearing < width / max(da, 0.1))


ROOM_M = 0.12  # centres this far apart: two of the objects drawn (a bowl's radius is 7.5 cm, a cup's 4) stand apart


def placed_visibly(rng: np.random.Generator, objects: list[SceneObject], lo: Array, hi: Array, gap: float,
                    camera_x: float, taken: Sequence[Array] = (), hiding: bool = True,
                    wider: Optional[tuple[Array, Array]] = None,
                    blocked: Optional[Callable[[Array], bool]] = None) -> Array:
    """A destination at least ``gap`` from every object (and every spot ``taken``) that none of them hides from the
    camera (and, with ``hiding`` False, that hides none of them).

    A recording whose target cannot be seen tests nothing (the paper left such
    recordings out). With ``hiding`` False, a spot in ``wider`` that hides
    nothing comes before one in the usual place that hides another object (a
    later step's object behind it would be seen in none of the frames). On a
    crowded table, without a spot that satisfies both:
    the visible spot farthest from the others, when that leaves ``ROOM_M``
    (objects never stand in one another, and a move is never one of a few
    cm, which is no move); else the same in ``wider`` (more of the table, where
    a demonstrator puts a thing when the usual place is full); else one at the
    gap that another object may hide in part; else the spot farthest from the others.
    ``blocked``: what else hides a spot (an appliance's open door).
    """
    held = [o.position for o in objects] + list(taken)

    def look(lo: Array, hi: Array) -> tuple[Array, Array, NDArray[np.bool_]]:
        spots = rng.uniform(lo, hi, size=(2000, 3))
        clear = np.array([min((np.linalg.norm(p[:2] - q[:2]) for q in held), default=np.inf) for p in spots])
        visible = np.array([not any(_in_front(q, p, camera_x) for q in held) and not (blocked and blocked(p)) for p in spots])
        return spots, clear, visible

    def unhiding(spots: Array, clear: Array, visible: NDArray[np.bool_]) -> Optional[Array]:
        """At the gap, in view, and hiding nothing (asked with ``hiding`` False)."""
        hides = np.array([any(_in_front(p, q, camera_x) for q in held) for p in spots])
        tier = visible & (clear >= gap) & ~hides
        return spots[int(np.flatnonzero(tier)[0])] if tier.any() else None

    def in_view(spots: Array, clear: Array, visible: NDArray[np.bool_]) -> Optional[Array]:
        """At the gap and in view; the farthest in view with room."""
        farthest = float(clear[visible].max()) if visible.any() else -np.inf
        for tier in (visible & (clear >= gap), visible & (clear == farthest) & (farthest >= min(ROOM_M, gap))):
            if tier.any():
                chosen: Array = spots[int(np.flatnonzero(tier)[0])]
                return chosen
        return None

    near = look(lo, hi)
    far = None
    if not hiding:  # a spot that hides nothing, in the usual place or the wider one, before one that hides another
        if (found := unhiding(*near)) is not None:
            return found
        if wider is not None:
            far = look(*wider)
            if (found := unhiding(*far)) is not None:
                return found
    if (found := in_view(*near)) is not None:
        return found
    if wider is not None and (found := in_view(*(far if far is not None else look(*wider)))) is not None:
        return found
    spots, clear, _ = near
    if (clear >= gap).any():  # at the gap, hidden in part
        hidden: Array = spots[int(np.flatnonzero(clear >= gap)[0])]
        return hidden
    best: Array = spots[int(np.argmax(clear))]
    return best


def pick_place_scene(rng: np.random.Generator, spatial: bool, kinds: dict[str, Any],
                      camera_x: float = 0.0) -> tuple[list[SceneObject], SceneObject]:
    klass = str(rng.choice(list(kinds)))
    shape, size, colours, _ = kinds[klass]
    colour = str(rng.choice(colours))
    lo, hi = np.array([0.80, -0.30, TABLE_Z]), np.array([1.10, 0.30, TABLE_Z])
    base = _place_free(rng, [], lo, hi, 0.0)
    if shape == "sphere":
        base = base + np.array([0, 0, size[0]])
    target = SceneObject(1, klass, colour, shape, size, base)
    objects = [target]
    if spatial:
        # The same class in another colour, close to the target: the spatial noise that fools a detector.
        others = [c for c in colours if c != colour] or [c for c in COLOURS_BGR if c != colour]
        taken = [target.position]
        if kinds is PHOTO_KINDS:  # one of each photographed class: they differ by name, not colour
            for ident, k2 in enumerate([k for k in PHOTO_KINDS if k != klass], start=2):
                s2, z2, c2, _ = PHOTO_KINDS[k2]
                p = _place_free(rng, taken, np.array([0.72, -0.35, TABLE_Z]), np.array([1.1, 0.35, TABLE_Z]), 0.2,
                                hides=target.position, camera_x=camera_x)
                taken.append(p)
                objects.append(SceneObject(ident, k2, c2[0], s2, z2, p + (np.array([0, 0, z2[0]]) if s2 == "sphere" else 0)))
            return objects, target
        near_lo = np.array([max(0.72, base[0] - 0.3), base[1] - 0.3, TABLE_Z])
        near_hi = np.array([min(1.18, base[0] + 0.3), base[1] + 0.3, TABLE_Z])
        p = _place_free(rng, taken, near_lo, near_hi, 0.16, hides=target.position, camera_x=camera_x)
        # Only a target whose colour can be said has a twin of its class: the instruction must single it out.
        nameable = colour in COLOURS_BGR
        twin = klass if nameable else str(rng.choice([k for k in kinds if k != klass]))
        t_shape, t_size, t_colours, _ = kinds[twin]
        objects.append(SceneObject(2, twin, str(rng.choice(others if nameable else t_colours)), t_shape, t_size,
                                   p + (np.array([0, 0, t_size[0]]) if t_shape == "sphere" else 0)))
        taken.append(p)
        for ident in range(3, 3 + int(rng.integers(2, 4))):
            k2 = str(rng.choice([k for k in kinds if nameable or k != klass]))
            s2, z2, c2, _ = kinds[k2]
            # Never the target's twin: the instruction must single the target out.
            c2 = tuple(c for c in c2 if (k2, c) != (klass, colour)) or tuple(c for c in COLOURS_BGR if c != colour)
            p = _place_free(rng, taken, np.array([0.72, -0.5, TABLE_Z]), np.array([1.18, 0.5, TABLE_Z]), 0.16,
                            hides=target.position, camera_x=camera_x)
            taken.append(p)
            objects.append(SceneObject(ident, k2, str(rng.choice(c2)), s2, z2,
                                       p + (np.array([0, 0, z2[0]]) if s2 == "sphere" else 0)))
    return objects, target


def spoken_instruction(rng: np.random.Generator, target: SceneObject, kinds: dict[str, Any]) -> list[str]:
    name = str(rng.choice(kinds[target.class_id][3]))
    colour = "" if target.colour not in COLOURS_BGR else f"{target.colour} "
    first = str(rng.choice(["Pick up the {}.", "Now pick up the {}", "Grab the {}", "Okay, so I take the {}"]))
    second = str(rng.choice(["And place it over there.", "and put it on the other side.", "Then put it down here."]))
    return [first.format(colour + name), second]
