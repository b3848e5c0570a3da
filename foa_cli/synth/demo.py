"""Scripted demonstrations: the scene (scene.py), the demonstrator's hands and body (motion.py), the truth.

Times are seconds from the demonstration's start; positions metres in
``world`` (z up). The demonstrator stands across the table from the robot's
camera, facing it, so their right hand appears on the image's left.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from foa_cli.geometry import Array, min_jerk, rotation_about
from foa_cli.synth.motion import Kinematics, Track, body_joints
from foa_cli.synth.scene import (
    APPLIANCE_ID,
    APPLIANCES,
    COLOURS_BGR,
    DRAWN_APPLIANCES,
    HANDLE_RADIUS,
    KINDS,
    KITCHEN_WALL,
    PHOTO_KINDS,
    SHIRTS,
    SKIN,
    TABLE_Z,
    WALL,
    Appliance,
    SceneObject,
    pick_place_scene,
    placed_visibly,
    spoken_instruction,
)

__all__ = ["KINDS", "PHOTO_KINDS", "SKIN", "TABLE_Z", "Appliance", "Demo", "Kinematics", "SceneObject", "Track", "body_joints",
           "build"]

TOUCH_M = 1e-4  # the true fingertip touches a surface within this


@dataclass(frozen=True)
class Area:
    """Where moved and added objects are put (z: the table's top); ``wider``: more of the table, tried when this
    has no free spot in view (scene.placed_visibly)."""

    lo: Array
    hi: Array
    wider: Optional[tuple[Array, Array]] = None
    blocked: Optional[Callable[[Array], bool]] = None  # what else hides a spot from the camera (an open door)


TABLE_CAMERA = np.array([0.0, 0.0, 1.5])  # the head camera of record.VIEWS["table"]

# On the table: in view; then to its near and far edges and its sides. Beside an appliance: in view and clear
# of the open door's sweep; then on to the table's edges on that side.
ON_TABLE = Area(np.array([0.78, -0.45, TABLE_Z]), np.array([1.12, 0.45, TABLE_Z]),
                (np.array([0.64, -0.6, TABLE_Z]), np.array([1.24, 0.6, TABLE_Z])))
BESIDE_APPLIANCE = Area(np.array([0.74, 0.08, TABLE_Z]), np.array([1.16, 0.5, TABLE_Z]),
                        (np.array([0.64, 0.08, TABLE_Z]), np.array([1.24, 0.62, TABLE_Z])))


@dataclass
class Move:
    """An object the demonstrator takes up and puts elsewhere besides the first step's: a later step of the
    instruction (``said``), or a distractor that it does not name, moved before the first step."""

    obj: SceneObject
    carry: Track  # the object's centre during contact
    hand: str
    said: bool
    grasp_t: float = 0.0
    release_t: float = 0.0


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
    moves: list[Move] = field(default_factory=list)  # the later steps and the moved distractors, in time order
    message_times: Optional[list[float]] = None  # when each message of the instruction is said (None: 0.3 s, then before the grasp)

    def object_centre(self, obj: SceneObject, t: float) -> Array:
        """Where an object's centre is at ``t``: the target, and every object moved, move with the hand."""
        if obj is self.target:
            return obj.centre if t <= self.carry.times[0] else self.carry.at(t)
        for m in self.moves:
            if obj is m.obj:
                return obj.centre if t <= m.carry.times[0] else m.carry.at(t)
        return obj.centre

    def moved(self, obj: SceneObject) -> bool:
        """Whether the object moves in the demonstration (the target, a later step's, a distractor)."""
        return obj is self.target or any(obj is m.obj for m in self.moves)

    def door_angle(self, t: float) -> float:
        if self.appliance is None or t <= self.carry.times[0]:
            return 0.0
        return float(self.carry.at(t)[0])

    def surface_distance(self, p: Array, t: float) -> float:
        """Signed distance (m) of a point from the manipulated surface at ``t``: the target, or the handle."""
        if self.appliance is not None:
            return float(np.linalg.norm(p - self.appliance.handle(self.door_angle(t)))) - HANDLE_RADIUS
        assert self.target is not None
        return self.object_distance(self.target, p, t)

    def object_distance(self, obj: SceneObject, p: Array, t: float) -> float:
        """Signed distance (m) of a point from an object's surface at ``t``."""
        return _gap(obj, p, self.object_centre(obj, t))


def _rest(person: Array, side: str) -> Array:
    lateral = 0.24 if side == "right" else -0.24
    result: Array = person + np.array([-0.22, lateral, 0.92])
    return result


def _other(side: str) -> str:
    return "left" if side == "right" else "right"


def build(scenario: str, condition: str, seed: int, photos: bool = False, duration: float = 0.0,
          skeleton_hz: float = 0.0, steps: int = 1) -> Demo:
    """The scripted demonstration for one scenario, condition and seed.

    With ``duration`` longer than the script, the demonstrator goes on
    gesturing near their body (never near the objects) until then, as in a
    long recording where one manipulation is shown. With ``steps`` > 1 the
    scenario's manipulation is followed by pick-places of other objects, each
    said in the instruction; in the ``moved`` condition (and ``both``) the
    demonstrator first moves an object that the instruction does not name.
    """
    kinds = PHOTO_KINDS if photos else KINDS
    camera_x = 0.45 if photos and scenario == "pick-place" else 0.0  # where record.rig puts the head camera
    stream = [seed, {"pick-place": 1, "open": 2}[scenario], hash_condition(condition)]
    rng = np.random.default_rng(stream)
    kin = Kinematics.draw(np.random.default_rng([*stream, 77]), skeleton_hz, 0.04 if scenario == "pick-place" else 0.035)
    spatial = condition in ("spatial", "both")
    temporal = condition in ("temporal", "both")
    moved = condition in ("moved", "both")
    hand = str(rng.choice(["left", "right"]))
    if scenario == "pick-place":
        objects, target = pick_place_scene(rng, spatial, kinds, camera_x)
        appliance = None
        person = np.array([1.55, float(np.clip(target.position[1], -0.25, 0.25)) - (0.18 if hand == "right" else -0.18), 0.0])
        contact = target.centre
        instruction = spoken_instruction(rng, target, kinds)
    elif photos:
        # The drawn fridge beside the table, its front to the camera, the demonstrator standing at its handle
        # side facing the camera, clear of the door's sweep, arm outstretched; the door swings toward them.
        # Nearer, the demonstrator stood behind the open door, and SSD no longer saw a fridge.
        klass = str(rng.choice(list(DRAWN_APPLIANCES)))
        half, (x, y, yaw), spoken = DRAWN_APPLIANCES[klass]
        centre = np.array([x + rng.uniform(-0.1, 0.1), y + rng.uniform(-0.1, 0.1), half[2]])
        # Opened 50 to 70 degrees: wider, the door swings between the camera and the demonstrator.
        appliance = Appliance(APPLIANCE_ID, klass, centre, np.array(half), float(rng.uniform(0.9, 1.2)),
                              yaw + float(rng.uniform(-0.08, 0.08)), drawn=True)
        target = None
        objects = []
        if spatial:
            objects, _ = pick_place_scene(rng, True, kinds)
        handle = appliance.handle(0.0)
        person = handle * np.array([1, 1, 0]) + (np.array([-0.14, 0.72, 0]) if hand == "left" else np.array([-0.1, 0.57, 0]))
        contact = handle
        instruction = [str(rng.choice(["Open the {}.", "Could you open the {}?", "Now I open the {}"])).format(spoken)]
    else:
        klass = str(rng.choice(list(APPLIANCES)))
        half, floor, spoken = APPLIANCES[klass]
        centre = np.array([1.0, -0.55 if klass == "microwave" else -1.08, floor + half[2]])
        appliance = Appliance(APPLIANCE_ID, klass, centre, np.array(half), float(rng.uniform(1.2, 1.7)))
        target = None
        objects = []
        if spatial:
            objects, _ = pick_place_scene(rng, True, kinds)
            objects = [o for o in objects if o.position[1] > -0.1]
        handle = appliance.handle(0.0)
        person = np.array([1.6, handle[1] + (0.45 if hand == "left" else 0.2), 0.0])
        contact = handle
        instruction = [str(rng.choice(["Open the {}.", "Could you open the {}?", "Now I open the {}"])).format(spoken)]
    # Drawn from a stream of their own, so a recording without them is the same as before they were.
    mrng = np.random.default_rng([*stream, steps, 99])
    # Where moved and added objects stand: in view (the main target's destinations' area), clear of an open door.
    area = ON_TABLE if appliance is None else BESIDE_APPLIANCE
    if photos:  # the nearer camera sees less of the table than the usual place
        area = Area(area.lo, area.hi)
    elif appliance is not None:  # a microwave's open door hides the table's far corner beside it
        door = appliance
        area = Area(area.lo, area.hi, area.wider, lambda p: door.hides(p, TABLE_CAMERA))
    distractor = _distractor(mrng, objects, target, kinds, area, camera_x) if moved else None
    later = [_another(mrng, objects, kinds, area, camera_x) for _ in range(steps - 1)]
    demo = _script(rng, kin, scenario, condition, instruction, person, hand, objects, target, appliance, contact, temporal, camera_x,
                   mrng, distractor, later, area)
    if later:
        _say_steps(mrng, demo, kinds)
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
    return {"clean": 0, "spatial": 1, "temporal": 2, "both": 3, "moved": 4}[condition]


def _script(rng: np.random.Generator, kin: Kinematics, scenario: str, condition: str, instruction: list[str], person: Array,
            hand: str, objects: list[SceneObject], target: Optional[SceneObject], appliance: Optional[Appliance],
            centre: Array, temporal: bool, camera_x: float, mrng: Optional[np.random.Generator] = None,
            distractor: Optional[SceneObject] = None, later: Optional[list[SceneObject]] = None,
            area: Optional[Area] = None) -> Demo:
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
        t_stop = t
        t += rng.uniform(0.3, 0.6)
        stops = [stop, stop + rng.normal(0, 0.02, 3)]
        while any(_gap(o, q) < CLEARANCE_M for o in objects for q in stops):  # it stops over what stands there
            stops = [q + np.array([0, 0, 0.01]) for q in stops]
        main.key(t_stop, stops[0])
        main.key(t, stops[1])
        t += rng.uniform(0.7, 1.0)
        main.key(t, _rest(person, hand))
        t += rng.uniform(0.2, 0.5)
        main.key(t, _rest(person, hand))
    moves: list[Move] = []
    taken: list[Array] = []  # where moved objects were put
    if distractor is not None and mrng is not None and area is not None:
        # First the demonstrator moves an object the instruction does not name (the blue cup set aside).
        t, m = _move_object(mrng, kin, main, t, person, hand, distractor, objects, area, camera_x, False, taken)
        moves.append(m)
    reach_from = t
    t += rng.uniform(1.0, 1.4)  # one smooth reach over the table, decelerating into the grip
    main.key(t, grip, arc=float(rng.uniform(0.06, 0.12)))
    t += kin.grasp_pause_s  # the hand closes before the object moves
    main.key(t, grip)
    carry = Track()
    if target is not None:
        start = target.centre
        # (clear of where a moved distractor was put, too)
        table = area or ON_TABLE  # a pick-place's area is the table's (with --photos, without its edges)
        # Hiding none of the objects that later steps take up (one behind the target would be seen in no frame).
        dest = placed_visibly(rng, objects, table.lo, table.hi, 0.32, camera_x, taken, hiding=not later, wider=table.wider)
        dest_centre = dest + target.centre - np.array([target.position[0], target.position[1], TABLE_Z])
        carry.key(t, start)
        lift = float(rng.uniform(0.12, 0.2))
        t += rng.uniform(1.3, 1.9)
        carry.key(t, dest_centre, arc=lift)
        main.key(t, dest_centre + grip - start, arc=lift)
    elif appliance is not None:
        carry.key(t, np.zeros(3))
        t += rng.uniform(1.4, 2.0)
        carry.key(t, np.array([appliance.max_angle, 0, 0]))
        hold = grip - appliance.handle(0.0)

        def held(ts: float, door: Appliance = appliance, swing: Track = carry, grip_at: Array = hold) -> Array:
            """The hand on the handle as the door swings: it moves with the handle, never stopping on the way."""
            angle = float(swing.at(ts)[0])
            at: Array = door.handle(angle) + rotation_about(np.array([0, 0, 1.0]), angle) @ grip_at
            return at

        main.key(t, held(t), path=held)
    rest_t = t
    t += kin.release_pause_s  # the hand opens after the object comes to rest
    main.key(t, main.points[-1])
    out = -u.copy()  # the grip's outward direction, turned with the door for a handle
    if appliance is not None:
        out = rotation_about(np.array([0, 0, 1.0]), appliance.max_angle) @ out
    out[2] = 0.0
    t = _retract(rng, kin, main, t, _rest(person, hand), out / max(float(np.linalg.norm(out)), 1e-9))
    if target is not None:
        taken.append(carry.points[-1] * np.array([1, 1, 0]) + np.array([0, 0, TABLE_Z]))
    for obj in later or ():
        assert mrng is not None and area is not None
        t += float(mrng.uniform(0.2, 0.6))
        main.key(t, _rest(person, hand))
        t, m = _move_object(mrng, kin, main, t, person, hand, obj, objects, area, camera_x, True, taken)
        moves.append(m)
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
                0.0, 0.0, carry, shirt, kin, bystander, moves=moves)
    clear_paths(demo)
    demo.grasp_t, demo.release_t = _contact_span(demo, reach_from, rest_t)
    for m in moves:
        m.grasp_t, m.release_t = _contact_span(demo, m.carry.times[0] - 2.2, m.carry.times[-1], m)
    return demo


CLEARANCE_M = 0.03  # how far the fingertip passes from what it does not touch, at the least
TOUCH_AT_M = 0.015  # a segment that begins or ends this near an object begins or ends at it


def _gap(obj: SceneObject, p: Array, centre: Optional[Array] = None) -> float:
    """Signed distance (m) of a point from an object's surface, the object's centre at ``centre`` (else where it stands)."""
    d = p - (obj.centre if centre is None else centre)
    if obj.shape == "sphere":
        return float(np.linalg.norm(d)) - obj.size[0]
    radial, vertical = float(np.linalg.norm(d[:2])) - obj.size[0], abs(float(d[2])) - obj.size[1] / 2
    if radial <= 0 and vertical <= 0:
        return max(radial, vertical)
    return float(np.hypot(max(radial, 0.0), max(vertical, 0.0)))


def clear_paths(demo: Demo) -> None:
    """Lift every movement of a hand over the objects in its way, so that no hand goes through what it does not
    touch; drop an object that a door's swing sweeps the hand through.

    A reach, a withdrawal or a gesture rises at its middle (its arc) until the fingertip passes CLEARANCE_M from
    every object that it neither leaves nor reaches; a carry rises with the object carried, which clears them by
    as much. The segment's ends stay where they are, so where and when the hand touches what it manipulates is
    as scripted. Nothing is drawn: a recording whose hands were clear before is the same.
    """
    def touching(p: Array, t: float) -> set[int]:
        """The identities of what the fingertip is at (the appliance's: its handle)."""
        near = {o.ident for o in demo.objects if demo.object_distance(o, p, t) < TOUCH_AT_M}
        if demo.appliance is not None and demo.surface_distance(p, t) < TOUCH_AT_M:
            near.add(APPLIANCE_ID)
        return near

    carries = [(demo.target, demo.carry)] if demo.target is not None else []
    carries += [(m.obj, m.carry) for m in demo.moves]
    for track in demo.hands.values():
        for i in range(1, len(track.times)):
            t0, t1 = track.times[i - 1], track.times[i]
            if t1 - t0 < 1e-6:
                continue
            first, last = touching(track.at(t0), t0), touching(track.at(t1), t1)
            ends, both = first | last, first & last
            ts = t0 + (t1 - t0) * np.linspace(0.025, 0.975, 39)
            if APPLIANCE_ID in both:  # the hand on the door's handle: what its swing sweeps the hand through goes
                demo.objects = [o for o in demo.objects if demo.moved(o) or
                                min(demo.object_distance(o, track.at(t), t) for t in ts) >= CLEARANCE_M]
                continue
            carried = [(o, c) for o, c in carries if o.ident in both and np.linalg.norm(c.at(t1) - c.at(t0)) > 1e-6]
            if both and not carried:
                continue  # a pause at what it holds
            others = [o for o in demo.objects if o.ident not in ends]
            if _clearance(demo, track, ts, others, carried) >= CLEARANCE_M:
                continue
            # The hand's segment and each carried object's over the same times: they rise together.
            risen = [(track, i)] + [(c, c.times.index(t1)) for _, c in carried]
            arcs = [tr.arcs[j] for tr, j in risen]
            for k in [*range(1, 41), 0]:  # up to 40 cm higher; else (one that no arc clears) as it was
                for (tr, j), arc in zip(risen, arcs):
                    tr.arcs[j] = arc + 0.01 * k
                if k and _clearance(demo, track, ts, others, carried) >= CLEARANCE_M:
                    break


def _clearance(demo: Demo, track: Track, ts: Array, others: list[SceneObject],
               carried: list[tuple[SceneObject, Track]]) -> float:
    """How near (m) the fingertip on ``track``, and the objects ``carried``, pass to ``others`` at the times ``ts``."""
    near = min((demo.object_distance(o, track.at(t), t) for o in others for t in ts), default=np.inf)
    for obj, carry in carried:  # the object carried: its bottom and its side, too
        below = np.array([0, 0, obj.size[1] / 2 if obj.shape == "cylinder" else obj.size[0]])
        for t in ts:
            at = carry.at(t)
            for o in others:
                near = min(near, demo.object_distance(o, at - below, t), demo.object_distance(o, at, t) - obj.size[0])
    return float(near)


def _retract(rng: np.random.Generator, kin: Kinematics, track: Track, t: float, rest: Array, out: Array) -> float:
    """The hand, having let go, goes back to ``rest`` in one movement (``kin.withdrawal_s``, within 20%); the time after.

    It first leaves the object the way it came, along ``out`` (the grip's outward direction, level) and up,
    and does not stop on the way: the path bends through a point 14 cm out and 12 cm up (a quadratic curve, so it
    starts toward that point and ends at ``rest``), and the distance along it is one minimum-jerk movement, its
    speed one bell. A real hand that withdraws passes through the points it withdraws by; key-framed there, it
    had stopped 18 cm from what it let go.
    """
    lead, back = float(rng.uniform(0.4, 0.6)), float(rng.uniform(0.6, 0.9))  # 1.0-1.5 s, 1.25 on average
    start, end = t, t + kin.withdrawal_s * (lead + back) / 1.25
    ends = np.stack([track.points[-1], track.points[-1] + 0.14 * out + np.array([0, 0, 0.12]), np.asarray(rest, float)])
    grid = np.linspace(0.0, 1.0, 401)
    curve = ((1 - grid) ** 2)[:, None] * ends[0] + (2 * grid * (1 - grid))[:, None] * ends[1] + (grid * grid)[:, None] * ends[2]
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])

    def withdrawing(ts: float) -> Array:
        gone = float(min_jerk(np.array(np.clip((ts - start) / (end - start), 0.0, 1.0)))) * along[-1]
        at: Array = np.array([np.interp(gone, along, curve[:, k]) for k in range(3)])
        return at

    track.key(end, rest, path=withdrawing)
    return end


def _move_object(rng: np.random.Generator, kin: Kinematics, track: Track, t: float, person: Array, hand: str,
                 obj: SceneObject, objects: list[SceneObject], area: Area, camera_x: float,
                 said: bool, taken: list[Array]) -> tuple[float, Move]:
    """The hand reaches ``obj``, carries it to a free spot in ``area`` and goes back to rest; the time after."""
    rest = _rest(person, hand)
    u = obj.centre - rest
    u[2] = 0.0
    u = u / np.linalg.norm(u)
    grip = obj.centre - u * obj.size[0] + u * kin.overshoot_m
    t += rng.uniform(1.0, 1.4)
    track.key(t, grip, arc=float(rng.uniform(0.06, 0.12)))
    t += float(rng.uniform(0.1, 0.6))
    track.key(t, grip)
    carry = Track()
    carry.key(t, obj.centre)
    # Away from every object, where it stood included (a move of a few cm is no move), and from where others were put.
    dest = placed_visibly(rng, objects, area.lo, area.hi, 0.2, camera_x, taken, hiding=False, wider=area.wider,
                          blocked=area.blocked)
    dest_centre = dest + obj.centre - np.array([obj.position[0], obj.position[1], TABLE_Z])
    lift = float(rng.uniform(0.12, 0.2))
    t += rng.uniform(1.3, 1.9)
    carry.key(t, dest_centre, arc=lift)
    track.key(t, dest_centre + grip - obj.centre, arc=lift)
    t += float(rng.uniform(0.1, 0.6))
    track.key(t, track.points[-1])
    t = _retract(rng, kin, track, t, rest, -u)
    taken.append(dest)  # where it now stands: a later object is not put there
    return float(t), Move(obj, carry, hand, said)


def _new_object(rng: np.random.Generator, objects: list[SceneObject], klass: str, colour: str,
                kinds: dict[str, Any], area: Area, camera_x: float) -> SceneObject:
    """An object of ``klass`` and ``colour`` added to the scene in ``area``, seen and hiding nothing where it can."""
    shape, size, _, _ = kinds[klass]
    p = placed_visibly(rng, objects, area.lo, area.hi, 0.16, camera_x, hiding=False, wider=area.wider,
                       blocked=area.blocked)  # hiding nothing, hidden by nothing
    obj = SceneObject(max((o.ident for o in objects), default=1) + 1, klass, colour, shape, size,
                      p + (np.array([0, 0, size[0]]) if shape == "sphere" else 0))
    objects.append(obj)
    return obj


def _another(rng: np.random.Generator, objects: list[SceneObject], kinds: dict[str, Any],
             area: Area, camera_x: float) -> SceneObject:
    """A later step's object: of a class that nothing else in the scene is, so that its name singles it out (else
    in a colour of its class that nothing else has, and says)."""
    present = {o.class_id for o in objects}
    free = [k for k in kinds if k not in present]
    if free:
        klass = str(rng.choice(free))
        colour = str(rng.choice(kinds[klass][2]))
    else:
        klass = str(rng.choice([k for k in kinds if set(kinds[k][2]) & set(COLOURS_BGR)]))
        taken = {o.colour for o in objects if o.class_id == klass}
        colour = str(rng.choice([c for c in kinds[klass][2] if c in COLOURS_BGR and c not in taken] or
                                [c for c in COLOURS_BGR if c not in taken]))
    return _new_object(rng, objects, klass, colour, kinds, area, camera_x)


def _distractor(rng: np.random.Generator, objects: list[SceneObject], target: Optional[SceneObject], kinds: dict[str, Any],
                area: Area, camera_x: float) -> SceneObject:
    """The object moved but never named: the target's twin (its class, another colour) where the scene has one or
    the target's colour can be said; else another class."""
    if target is not None:
        twin = next((o for o in objects if o is not target and o.class_id == target.class_id), None)
        if twin is not None:
            return twin
        if target.colour in COLOURS_BGR:
            colours = [c for c in kinds[target.class_id][2] if c != target.colour] or [c for c in COLOURS_BGR if c != target.colour]
            return _new_object(rng, objects, target.class_id, str(rng.choice(colours)), kinds, area, camera_x)
    others = [k for k in kinds if target is None or k != target.class_id]
    klass = str(rng.choice(others))
    return _new_object(rng, objects, klass, str(rng.choice(kinds[klass][2])), kinds, area, camera_x)


def _say_steps(rng: np.random.Generator, demo: Demo, kinds: dict[str, Any]) -> None:
    """The later steps' words: each as its own messages said as the step begins, or the whole instruction as one
    message at the start (drawn)."""
    messages = list(demo.instruction)
    times = [0.3, max(demo.grasp_t - 0.2, 0.6)][:len(messages)]
    for m in (m for m in demo.moves if m.said):
        name = str(rng.choice(kinds[m.obj.class_id][3]))
        colour = f"{m.obj.colour} " if m.obj.colour in COLOURS_BGR else ""
        first = str(rng.choice(["Then pick up the {}", "Next, grab the {}.", "After that I take the {}"]))
        second = str(rng.choice(["and put it over there.", "Put it down here.", "And place it on the other side."]))
        messages += [first.format(colour + name), second]
        times += [max(m.grasp_t - 1.2, times[-1] + 0.1), max(m.grasp_t - 0.2, times[-1] + 0.2)]
    if rng.random() < 0.5:
        # One message: a sentence that the next one (capitalised) follows ends with a full stop.
        ends = [m if m[-1] in ".!?" or not nxt[:1].isupper() else m + "." for m, nxt in zip(messages, messages[1:] + [""])]
        demo.instruction, demo.message_times = [" ".join(ends)], [0.3]
    else:
        demo.instruction, demo.message_times = messages, times


def _contact_span(d: Demo, reach_from: float, rest_t: float, move: Optional[Move] = None) -> tuple[float, float]:
    """The truth: the first moment the fingertip touches the surface, and the last (on a 1 ms grid); of the
    first step's object, or of a ``move``'s.

    The same definition whatever the kinematics: contact is the true
    fingertip within TOUCH_M of the object's (or handle's) surface.
    """
    track = d.hands[move.hand if move is not None else d.hand]
    ts = np.arange(reach_from, d.duration, 0.001)
    if move is not None:
        sd = np.array([d.object_distance(move.obj, track.at(t), t) for t in ts])
    else:
        sd = np.array([d.surface_distance(track.at(t), t) for t in ts])
    touching = sd <= TOUCH_M
    grasp = ts[int(np.argmax(touching))]
    after = np.flatnonzero((ts >= rest_t) & ~touching)
    release = ts[int(after[0]) - 1] if len(after) else ts[-1]
    return float(grasp), float(release)


