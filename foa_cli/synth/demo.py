"""Scripted demonstrations: the scene, the demonstrator's hands and body, the truth.

Times are seconds from the demonstration's start; positions metres in
``world`` (z up). The demonstrator stands across the table from the robot's
camera, facing it, so their right hand appears on the image's left.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from foa_cli.geometry import Array, min_jerk, rotation_about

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
TOUCH_M = 1e-4  # the true fingertip touches a surface within this


@dataclass(frozen=True)
class Kinematics:
    """How this demonstrator's hand meets and leaves the object, drawn per recording (the truth records it).

    - ``at-rest``: the reach ends on the object's surface; contact is where the hand stops (and, at the
      release, where it starts to leave).
    - ``decelerating``: the fingertip meets the surface while the hand still decelerates and goes on
      ``overshoot_m`` past it as the fingers close, and holds it so; at the release the hand starts to
      move that far inside the grip, and contact ends once it is out.
    The object first moves ``grasp_pause_s`` after contact; the hand lets go ``release_pause_s`` after
    the object comes to rest.
    """

    contact: str
    overshoot_m: float
    grasp_pause_s: float
    release_pause_s: float
    skeleton_hz: float
    tip_offset_m: tuple[float, float, float]  # where the tracker's hand-tip joint sits from the true fingertip

    @staticmethod
    def draw(rng: np.random.Generator, skeleton_hz: float = 0.0, cap_m: float = 0.04) -> Kinematics:
        contact = str(rng.choice(["at-rest", "decelerating"]))
        over = float(rng.uniform(0.01, cap_m)) if contact == "decelerating" else 0.0
        pauses = rng.uniform(0.1, 0.6, 2)
        hz = float(skeleton_hz) if skeleton_hz > 0 else float(rng.choice([15.0, 30.0]))
        # A few cm, in any direction: the body tracker's hand tip is not the fingertip.
        direction = rng.normal(0, 1, 3)
        offset = direction / np.linalg.norm(direction) * rng.uniform(0.005, 0.025)
        return Kinematics(contact, over, float(pauses[0]), float(pauses[1]), hz,
                          (float(offset[0]), float(offset[1]), float(offset[2])))


@dataclass
class Track:
    """A piecewise min-jerk path through keyframes (time s, position m).

    A segment may arc: it rises ``arc`` metres at its middle, as a hand that
    reaches over a table does, without stopping on the way.
    """

    times: list[float] = field(default_factory=list)
    points: list[Array] = field(default_factory=list)
    arcs: list[float] = field(default_factory=list)

    def key(self, t: float, p: Array, arc: float = 0.0) -> None:
        self.times.append(float(t))
        self.points.append(np.asarray(p, dtype=np.float64))
        self.arcs.append(float(arc))

    def at(self, t: float) -> Array:
        ts = self.times
        if t <= ts[0]:
            return self.points[0].copy()
        if t >= ts[-1]:
            return self.points[-1].copy()
        i = int(np.searchsorted(ts, t, side="right"))
        s = (t - ts[i - 1]) / max(ts[i] - ts[i - 1], 1e-9)
        a = float(min_jerk(np.array(s)))
        out = (1 - a) * self.points[i - 1] + a * self.points[i]
        if self.arcs[i]:
            out[2] += self.arcs[i] * np.sin(np.pi * a)
        return out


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

    def door(self, angle: float) -> tuple[Array, Array, Array]:
        """Door centre, half extents and world_R_door."""
        rot = rotation_about(np.array([0, 0, 1.0]), self.yaw + angle)
        local = np.array([self.half[0], 0.015, 0.0])
        return self.hinge + rot @ local, np.array([self.half[0], 0.015, self.half[2] * 0.97]), rot


@dataclass
class Demo:
    """A scripted demonstration and its ground truth."""

    scenario: str
    condition: str
    instruction: list[str]
    duration: float
    person: Array  # standing position on the floor
    hands: dict[str, Track]
    objects: list[SceneObject]
    target: Optional[SceneObject]
    appliance: Optional[Appliance]
    hand: str
    grasp_t: float
    release_t: float
    carry: Track  # target centre (pick-place) or door angle in x (open), during contact
    shirt: tuple[int, int, int]
    kinematics: Kinematics
    bystander: Optional[Array] = None
    wall: tuple[int, int, int] = WALL

    def object_centre(self, obj: SceneObject, t: float) -> Array:
        """Where an object's centre is at ``t``: the target moves with the hand."""
        if obj is not self.target or t <= self.carry.times[0]:
            return obj.centre
        return self.carry.at(t)

    def door_angle(self, t: float) -> float:
        if self.appliance is None or t <= self.carry.times[0]:
            return 0.0
        return float(self.carry.at(t)[0])

    def surface_distance(self, p: Array, t: float) -> float:
        """Signed distance (m) of a point from the manipulated surface at ``t``: the target, or the handle."""
        if self.appliance is not None:
            return float(np.linalg.norm(p - self.appliance.handle(self.door_angle(t)))) - HANDLE_RADIUS
        obj = self.target
        assert obj is not None
        c = self.object_centre(obj, t)
        if obj.shape == "sphere":
            return float(np.linalg.norm(p - c)) - obj.size[0]
        radial = float(np.linalg.norm((p - c)[:2])) - obj.size[0]
        vertical = abs(float(p[2] - c[2])) - obj.size[1] / 2
        if radial <= 0 and vertical <= 0:
            return max(radial, vertical)
        return float(np.hypot(max(radial, 0.0), max(vertical, 0.0)))


def _rest(person: Array, side: str) -> Array:
    lateral = 0.24 if side == "right" else -0.24
    result: Array = person + np.array([-0.22, lateral, 0.92])
    return result


def _other(side: str) -> str:
    return "left" if side == "right" else "right"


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


def _placed_visibly(rng: np.random.Generator, objects: list[SceneObject], lo: Array, hi: Array, gap: float,
                    camera_x: float) -> Array:
    """A destination at least ``gap`` from every object that none of them hides from the camera.

    A recording whose target cannot be seen tests nothing (the paper left such
    recordings out); without a spot that satisfies both, the visible spot
    farthest from the others.
    """
    spots = rng.uniform(lo, hi, size=(2000, 3))
    clear = np.array([min((np.linalg.norm(p[:2] - o.position[:2]) for o in objects), default=np.inf) for p in spots])
    visible = np.array([not any(_in_front(o.position, p, camera_x) for o in objects) for p in spots])
    ok = np.flatnonzero(visible & (clear >= gap))
    if len(ok):
        result: Array = spots[ok[0]]
        return result
    pool = np.flatnonzero(visible) if visible.any() else np.arange(len(spots))
    best: Array = spots[pool[int(np.argmax(clear[pool]))]]
    return best


def _pick_place_scene(rng: np.random.Generator, spatial: bool, kinds: dict[str, Any],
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


def _instruction(rng: np.random.Generator, target: SceneObject, kinds: dict[str, Any]) -> list[str]:
    name = str(rng.choice(kinds[target.class_id][3]))
    colour = "" if target.colour not in COLOURS_BGR else f"{target.colour} "
    first = str(rng.choice(["Pick up the {}.", "Now pick up the {}", "Grab the {}", "Okay, so I take the {}"]))
    second = str(rng.choice(["And place it over there.", "and put it on the other side.", "Then put it down here."]))
    return [first.format(colour + name), second]


def build(scenario: str, condition: str, seed: int, photos: bool = False, duration: float = 0.0,
          skeleton_hz: float = 0.0) -> Demo:
    """The scripted demonstration for one scenario, condition and seed.

    With ``duration`` longer than the script, the demonstrator goes on
    gesturing near their body (never near the objects) until then, as in a
    long recording where one manipulation is shown.
    """
    kinds = PHOTO_KINDS if photos else KINDS
    camera_x = 0.45 if photos and scenario == "pick-place" else 0.0  # where record.rig puts the head camera
    stream = [seed, {"pick-place": 1, "open": 2}[scenario], hash_condition(condition)]
    rng = np.random.default_rng(stream)
    kin = Kinematics.draw(np.random.default_rng([*stream, 77]), skeleton_hz, 0.04 if scenario == "pick-place" else 0.035)
    spatial = condition in ("spatial", "both")
    temporal = condition in ("temporal", "both")
    hand = str(rng.choice(["left", "right"]))
    if scenario == "pick-place":
        objects, target = _pick_place_scene(rng, spatial, kinds, camera_x)
        appliance = None
        person = np.array([1.55, float(np.clip(target.position[1], -0.25, 0.25)) - (0.18 if hand == "right" else -0.18), 0.0])
        contact = target.centre
        instruction = _instruction(rng, target, kinds)
    elif photos:
        # The drawn fridge beside the table, its front to the camera, the demonstrator standing at its handle
        # side facing the camera, clear of the door's sweep, arm outstretched; the door swings toward them.
        # Nearer, the demonstrator stood behind the open door, and SSD no longer saw a fridge.
        klass = str(rng.choice(list(DRAWN_APPLIANCES)))
        half, (x, y, yaw), spoken = DRAWN_APPLIANCES[klass]
        centre = np.array([x + rng.uniform(-0.1, 0.1), y + rng.uniform(-0.1, 0.1), half[2]])
        # Opened 50 to 70 degrees: wider, the door swings between the camera and the demonstrator.
        appliance = Appliance(1, klass, centre, np.array(half), float(rng.uniform(0.9, 1.2)),
                              yaw + float(rng.uniform(-0.08, 0.08)), drawn=True)
        target = None
        objects = []
        if spatial:
            objects, _ = _pick_place_scene(rng, True, kinds)
        handle = appliance.handle(0.0)
        person = handle * np.array([1, 1, 0]) + (np.array([-0.14, 0.72, 0]) if hand == "left" else np.array([-0.1, 0.57, 0]))
        contact = handle
        instruction = [str(rng.choice(["Open the {}.", "Could you open the {}?", "Now I open the {}"])).format(spoken)]
    else:
        klass = str(rng.choice(list(APPLIANCES)))
        half, floor, spoken = APPLIANCES[klass]
        centre = np.array([1.0, -0.55 if klass == "microwave" else -1.08, floor + half[2]])
        appliance = Appliance(1, klass, centre, np.array(half), float(rng.uniform(1.2, 1.7)))
        target = None
        objects = []
        if spatial:
            objects, _ = _pick_place_scene(rng, True, kinds)
            objects = [o for o in objects if o.position[1] > -0.1]
        handle = appliance.handle(0.0)
        person = np.array([1.6, handle[1] + (0.45 if hand == "left" else 0.2), 0.0])
        contact = handle
        instruction = [str(rng.choice(["Open the {}.", "Could you open the {}?", "Now I open the {}"])).format(spoken)]
    demo = _script(rng, kin, scenario, condition, instruction, person, hand, objects, target, appliance, contact, temporal, camera_x)
    if appliance is not None and appliance.drawn:
        demo.wall = KITCHEN_WALL
    if duration > demo.duration:
        _idle(rng, demo, duration)
    return demo


def _idle(rng: np.random.Generator, demo: Demo, until: float) -> None:
    """Gestures of both hands near the body from the end of the script to ``until`` seconds."""
    t = demo.duration
    while t < until - 1.0:
        t += float(rng.uniform(1.0, 2.5))
        for side in HANDS_:
            wobble = rng.normal(0, 0.05, 3) + np.array([0.05, 0, float(rng.uniform(0.0, 0.25))])
            demo.hands[side].key(min(t, until), _rest(demo.person, side) + wobble)
    for side in HANDS_:
        demo.hands[side].key(until, _rest(demo.person, side))
    demo.duration = until


HANDS_ = ("left", "right")


def hash_condition(condition: str) -> int:
    return {"clean": 0, "spatial": 1, "temporal": 2, "both": 3}[condition]


def _script(rng: np.random.Generator, kin: Kinematics, scenario: str, condition: str, instruction: list[str], person: Array,
            hand: str, objects: list[SceneObject], target: Optional[SceneObject], appliance: Optional[Appliance],
            centre: Array, temporal: bool, camera_x: float) -> Demo:
    """The hands' tracks. ``centre`` is the target's centre or the handle's; the hand meets its surface."""
    tracks = {side: Track() for side in ("left", "right")}
    for side in tracks:
        tracks[side].key(0.0, _rest(person, side))
    t = float(rng.uniform(0.8, 1.3))
    main = tracks[hand]
    main.key(t, _rest(person, hand))
    # Where the fingertip meets the surface, coming from the demonstrator's side, and where the hand comes to rest.
    u = centre - _rest(person, hand)
    if appliance is None:
        u[2] = 0.0
    u = u / np.linalg.norm(u)
    if appliance is None:
        assert target is not None, "a pick-place demonstration has a target object"
        surface = centre - u * target.size[0]
    else:
        surface = centre - u * HANDLE_RADIUS
    grip = surface + u * kin.overshoot_m
    if temporal:
        # A fake reach toward the target's area, stopping short, then back.
        toward = surface - _rest(person, hand)
        stop = surface - toward / np.linalg.norm(toward) * rng.uniform(0.16, 0.26) + np.array([0, rng.uniform(-0.08, 0.08), 0.08])
        t += rng.uniform(0.8, 1.1)
        main.key(t, stop)
        t += rng.uniform(0.3, 0.6)
        main.key(t, stop + rng.normal(0, 0.02, 3))
        t += rng.uniform(0.7, 1.0)
        main.key(t, _rest(person, hand))
        t += rng.uniform(0.2, 0.5)
        main.key(t, _rest(person, hand))
    reach_from = t
    t += rng.uniform(1.0, 1.4)  # one smooth reach over the table, decelerating into the grip
    main.key(t, grip, arc=float(rng.uniform(0.06, 0.12)))
    t += kin.grasp_pause_s  # the hand closes before the object moves
    main.key(t, grip)
    carry = Track()
    if target is not None:
        start = target.centre
        dest = _placed_visibly(rng, objects, np.array([0.78, -0.45, TABLE_Z]), np.array([1.12, 0.45, TABLE_Z]), 0.32, camera_x)
        dest_centre = dest + target.centre - np.array([target.position[0], target.position[1], TABLE_Z])
        carry.key(t, start)
        lift = float(rng.uniform(0.12, 0.2))
        t += rng.uniform(1.3, 1.9)
        carry.key(t, dest_centre, arc=lift)
        main.key(t, dest_centre + grip - start, arc=lift)
    elif appliance is not None:
        carry.key(t, np.zeros(3))
        t0 = t
        t += rng.uniform(1.4, 2.0)
        carry.key(t, np.array([appliance.max_angle, 0, 0]))
        hold = grip - appliance.handle(0.0)
        for s in np.linspace(0, 1, 9)[1:]:
            ts = t0 + s * (t - t0)
            angle = float(carry.at(ts)[0])
            main.key(ts, appliance.handle(angle) + rotation_about(np.array([0, 0, 1.0]), angle) @ hold)
    rest_t = t
    t += kin.release_pause_s  # the hand opens after the object comes to rest
    main.key(t, main.points[-1])
    away = -u.copy()
    away[2] = 0.0
    away = away / max(float(np.linalg.norm(away)), 1e-9)
    t += rng.uniform(0.4, 0.6)
    main.key(t, main.points[-1] + 0.14 * away + np.array([0, 0, 0.12]))
    t += rng.uniform(0.6, 0.9)
    main.key(t, _rest(person, hand))
    if temporal:
        # Gestures after the release: the manipulating hand waves above the table.
        wave = _rest(person, hand) + np.array([-0.25, 0, 0.35])
        for _ in range(3):
            t += rng.uniform(0.25, 0.4)
            main.key(t, wave + np.array([0, rng.uniform(-0.12, 0.12), rng.uniform(-0.05, 0.05)]))
        t += 0.6
        main.key(t, _rest(person, hand))
        # Unrelated movement of the other hand, during the manipulation.
        other = tracks[_other(hand)]
        t1 = float(rng.uniform(carry.times[0] - 1.0 - kin.grasp_pause_s, rest_t - 1.0))
        head = person + np.array([-0.05, 0.18 if _other(hand) == "right" else -0.18, 1.55])
        other.key(max(t1, 0.2), _rest(person, _other(hand)))
        other.key(max(t1, 0.2) + 0.8, head)
        other.key(max(t1, 0.2) + 1.4, head + np.array([0.02, 0, 0.03]))
        other.key(max(t1, 0.2) + 2.2, _rest(person, _other(hand)))
    t += rng.uniform(0.6, 1.0)
    for side in tracks:
        tracks[side].key(t, tracks[side].points[-1])
    shirt = SHIRTS[int(rng.integers(len(SHIRTS)))]
    bystander = np.array([2.6, float(rng.uniform(-1.0, 1.0)), 0.0]) if temporal else None
    demo = Demo(scenario, condition, instruction, t, person, tracks, objects, target, appliance, hand,
                0.0, 0.0, carry, shirt, kin, bystander)
    demo.grasp_t, demo.release_t = _contact_span(demo, reach_from, rest_t)
    return demo


def _contact_span(d: Demo, reach_from: float, rest_t: float) -> tuple[float, float]:
    """The truth: the first moment the fingertip touches the surface, and the last (on a 1 ms grid).

    The same definition whatever the kinematics: contact is the true
    fingertip within TOUCH_M of the object's (or handle's) surface.
    """
    track = d.hands[d.hand]
    ts = np.arange(reach_from, d.duration, 0.001)
    sd = np.array([d.surface_distance(track.at(t), t) for t in ts])
    touching = sd <= TOUCH_M
    grasp = ts[int(np.argmax(touching))]
    after = np.flatnonzero((ts >= rest_t) & ~touching)
    release = ts[int(after[0]) - 1] if len(after) else ts[-1]
    return float(grasp), float(release)


def body_joints(person: Array, tips: dict[str, Array]) -> Array:
    """32 Kinect joints (world) of a person standing at ``person`` facing -x."""
    fwd, left, up = np.array([-1.0, 0, 0]), np.array([0, -1.0, 0]), np.array([0, 0, 1.0])
    base = person + np.array([-0.08, 0, 0])  # a slight lean over the table
    j = np.zeros((32, 3))

    def at(f: float, side: float, u: float) -> Array:
        result: Array = base + f * fwd + side * left + u * up
        return result

    j[0], j[1], j[2], j[3] = at(0.08, 0, 0.95), at(0.1, 0, 1.12), at(0.12, 0, 1.30), at(0.13, 0, 1.47)
    j[26], j[27] = at(0.15, 0, 1.60), at(0.25, 0, 1.60)
    j[28], j[29], j[30], j[31] = at(0.23, 0.03, 1.64), at(0.16, 0.07, 1.61), at(0.23, -0.03, 1.64), at(0.16, -0.07, 1.61)
    for side, sign, (clav, sh, el, wr, hd, tip, th, hip, kn, an, ft) in (
        ("left", 1.0, (4, 5, 6, 7, 8, 9, 10, 18, 19, 20, 21)),
        ("right", -1.0, (11, 12, 13, 14, 15, 16, 17, 22, 23, 24, 25)),
    ):
        j[clav] = at(0.12, sign * 0.04, 1.43)
        j[sh] = at(0.12, sign * 0.19, 1.40)
        j[hip], j[kn] = at(0.08, sign * 0.1, 0.92), at(0.05, sign * 0.1, 0.5)
        j[an], j[ft] = at(0.0, sign * 0.1, 0.08), at(0.12, sign * 0.1, 0.02)
        tip_p = tips[side]
        to_tip = tip_p - j[sh]
        dist = np.linalg.norm(to_tip)
        direction = to_tip / max(dist, 1e-6)
        j[tip] = tip_p
        j[hd] = tip_p - direction * 0.08
        j[wr] = j[hd] - direction * 0.07
        reach = np.linalg.norm(j[wr] - j[sh])
        upper, fore = 0.29, 0.26
        a = float(np.clip((upper ** 2 - fore ** 2 + reach ** 2) / (2 * max(float(reach), 1e-6)), 0, upper))
        bend = np.sqrt(max(upper ** 2 - a ** 2, 0.0))
        outward = sign * left - direction * float(np.dot(sign * left, direction))
        outward = outward / max(np.linalg.norm(outward), 1e-6)
        down = -up - direction * float(np.dot(-up, direction))
        down = down / max(np.linalg.norm(down), 1e-6)
        elbow_dir = outward * 0.5 + down * 0.87
        j[el] = j[sh] + (j[wr] - j[sh]) / max(reach, 1e-6) * a + elbow_dir / np.linalg.norm(elbow_dir) * bend
        j[th] = j[hd] + sign * left * 0.03 + up * 0.01
    return j
