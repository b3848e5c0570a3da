"""The synthesizer's scenes: appliances turned toward the camera, and a drawn fridge that ssd-coco recognises."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from foa_cli.config import ConfigError, load_config
from foa_cli.geometry import rotation_about
from foa_cli.synth import demo, record
from foa_cli.synth.render import Camera, draw, empty_buffers


def test_a_turned_appliance_swings_its_handle_about_the_hinge() -> None:
    half = np.array([0.36, 0.34, 0.88])
    straight = demo.Appliance(1, "refrigerator", np.array([2.0, -1.6, 0.88]), half, 1.4)
    assert straight.hinge == pytest.approx([2.0 - 0.36, -1.6 + 0.34, 0.88])
    turned = dataclasses.replace(straight, yaw=np.deg2rad(30.0))
    radius = np.linalg.norm((turned.handle(0.0) - turned.hinge)[:2])
    for angle in (0.0, 0.5, 1.4):
        assert np.linalg.norm((turned.handle(angle) - turned.hinge)[:2]) == pytest.approx(radius)
        # the handle stands where the straight one does, turned by the yaw about the hinge
        offset = rotation_about(np.array([0, 0, 1.0]), turned.yaw) @ (straight.handle(angle) - straight.hinge)
        assert turned.handle(angle) - turned.hinge == pytest.approx(offset)
    _, _, rot = turned.door(0.0)
    assert rot @ np.array([0, 1.0, 0]) == pytest.approx(turned.rot @ np.array([0, 1.0, 0]))  # the closed door faces as the box


@pytest.mark.parametrize("condition, seed", [("clean", 3), ("spatial", 8), ("moved", 1)])
def test_a_hand_that_opens_a_door_moves_with_its_handle_and_stops_only_when_the_door_does(condition: str, seed: int) -> None:
    # The hand holds the handle through the swing: its tip keeps its distance to the handle, and its speed rises and
    # falls once, as the door's does (keyed at points of the arc, it had stopped eight times on the way).
    d = demo.build("open", condition, seed)
    side = next(s for s, tr in d.hands.items() if any(p is not None for p in tr.paths))
    start, end = d.carry.times[0], d.carry.times[-1]
    ts = np.linspace(start, end, 200)
    tips = np.stack([d.hands[side].at(t) for t in ts])
    gaps = np.array([d.surface_distance(p, t) for p, t in zip(tips, ts)])
    assert np.ptp(gaps) < 1e-6
    speed = np.linalg.norm(np.diff(tips, axis=0), axis=1)
    peak = int(np.argmax(speed))
    assert np.all(np.diff(speed[:peak]) >= -1e-9) and np.all(np.diff(speed[peak:]) <= 1e-9)
    assert d.grasp_t < start < end < d.release_t


@pytest.mark.parametrize("scenario, condition, steps", [("pick-place", "clean", 1), ("open", "spatial", 1),
                                                        ("pick-place", "moved", 2)])
def test_a_hand_that_lets_go_withdraws_in_one_movement(scenario: str, condition: str, steps: int) -> None:
    # After every release the hand goes back toward the body without stopping on the way: its speed rises and falls
    # once before it is next still (keyed through a point 14 cm back and 12 cm up, it had stopped there, 18 cm from
    # what it let go: a dwell beside the object that no real withdrawal has). It leaves the way it came: a hand at
    # rest on the surface is off it as soon as it moves (a straight line to the body went through an open door's
    # handle, and contact lasted 0.2 s into the withdrawal).
    kinds = set()
    for seed in range(6):
        d = demo.build(scenario, condition, seed, steps=steps)
        kinds.add(d.kinematics.contact)
        events = [(d.hand, d.release_t, None)] + [(m.hand, m.release_t, m) for m in d.moves]
        for hand, release, move in events:
            track = d.hands[hand]
            ts = np.arange(release - 0.5, d.duration, 0.005)
            tips = np.stack([track.at(t) for t in ts])
            speed = np.linalg.norm(np.diff(tips, axis=0), axis=1) / 0.005
            after = np.flatnonzero((ts[:-1] >= release) & (speed > 1e-3))
            first = int(np.flatnonzero(speed[:after[0] + 1] <= 1e-3)[-1]) + 1  # the withdrawal's first moving sample
            still = np.flatnonzero(speed[first:] <= 1e-3)
            leg = speed[first:first + (still[0] if len(still) else len(speed) - first)]
            peak = int(np.argmax(leg))
            assert leg[peak] > 0.2
            assert np.all(np.diff(leg[:peak]) >= -1e-9) and np.all(np.diff(leg[peak:]) <= 1e-9)
            assert np.linalg.norm(tips[first + len(leg)] - tips[first]) > 0.2  # at rest beyond Eq. 1's distance
            if d.kinematics.contact == "at-rest":
                assert release - ts[first] < 0.06
            gap = [d.object_distance(move.obj, p, t) if move else d.surface_distance(p, t) for p, t in zip(tips, ts)]
            assert min(g for g, t in zip(gap, ts) if t > release + 0.002) > demo.TOUCH_M  # never touches it again
    assert kinds == {"at-rest", "decelerating"}


def _first_colour(d: demo.Demo, opts: record.SynthOptions) -> np.ndarray:
    r = record.rig(opts.width, opts.height, record.view_of(d.scenario, opts.photos))
    for _, topic, _, msg in record._camera_stream(d, opts, r, 0):
        if topic == "/rgb/image_raw":
            return np.frombuffer(msg["data"], np.uint8).reshape(opts.height, opts.width, 4)[..., :3].copy()
    raise AssertionError("no colour frame")


@pytest.mark.slow
def test_ssd_coco_calls_the_drawn_fridge_a_refrigerator_in_its_coarse_pass() -> None:
    from foa_cli.detectors.ssd import SsdCoco

    d = demo.build("open", "clean", 0, photos=True)
    assert d.appliance is not None and d.appliance.drawn and d.appliance.class_id == "refrigerator"
    image = _first_colour(d, record.SynthOptions(width=960, height=540, photos=True, detections=False))
    cfg = load_config().select
    no_hands = np.zeros((0, 2))
    found = [b.score for b in SsdCoco(cfg.measure.ssd, cfg.foa.weak_score).detect_image(image, no_hands) if b.class_id == "refrigerator"]
    assert found and max(found) >= cfg.foa.weak_score
    native = dataclasses.replace(cfg.measure.ssd, coarse_inputs=())
    assert not [b for b in SsdCoco(native, cfg.foa.weak_score).detect_image(image, no_hands) if b.class_id == "refrigerator"]


def test_a_coarse_input_that_is_not_a_width_and_height_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"select.measure.ssd.coarse_inputs: each entry is \[width, height\]"):
        load_config(overrides=("select.measure.ssd.coarse_inputs=[[534]]",))


@pytest.mark.parametrize("colour", ["white", "blue", "green"])
def test_a_photographed_twin_in_another_colour_is_drawn_in_it(colour: str) -> None:
    """One photograph stands for a class; a twin of another colour (the moved distractor) must not look like it."""
    import cv2

    from foa_cli.stages.select.measure import COLOR_LABELS, pixel_labels

    cfg = load_config().select.measure

    def votes(image: np.ndarray) -> dict[str, int]:
        opaque = image[..., 3] > 128
        labels = pixel_labels(cv2.cvtColor(np.ascontiguousarray(image[..., :3]), cv2.COLOR_BGR2HSV), cfg)[opaque]
        return {name: int((labels == k).sum()) for k, name in enumerate(COLOR_LABELS)}

    own, twin = votes(record._sprite("cup", "red")), votes(record._sprite("cup", colour))
    assert max(own, key=lambda k: own[k]) == "red"
    assert twin[colour] > twin["red"] and twin[colour] > own[colour]


@pytest.mark.parametrize("scenario,condition,seed", [("open", "clean", 50001503), ("open", "temporal", 50001500),
                                                      ("pick-place", "spatial", 50001506)])
def test_where_the_usual_place_is_full_a_thing_is_put_where_the_camera_sees_it(scenario: str, condition: str, seed: int) -> None:
    """Three steps on a crowded table (eval-data/steps-s0): an apple was put behind another thing, an orange and an
    apple behind a microwave's open door. The recorded detector did not see them there, and the steps' releases
    were "not found": recordings that test nothing. Rendered a second after each release, every thing moved shows
    as many pixels as the recorded detector needs (record._detections: 60)."""
    d = demo.build(scenario, condition, seed, steps=3)
    r = record.rig(320, 180)
    cam = Camera(320, 180, r["k"], r["d"], r["world_T_base"] @ r["base_T_rgb"])
    assert d.moves
    for m in d.moves:
        buf = empty_buffers(cam)
        for prim in record.static_scene(d) + record.dynamic_prims(d, m.release_t + 1.0):
            draw(cam, buf, prim)
        assert int((buf.ident == m.obj.ident).sum()) >= 60, (m.obj.class_id, m.carry.points[-1])


@pytest.mark.parametrize("scenario,condition,seed", [("open", "both", 50001507), ("pick-place", "spatial", 50001510),
                                                      ("pick-place", "both", 50101509)])
def test_an_object_a_later_step_takes_is_in_view_before_it_is_taken(scenario: str, condition: str, seed: int) -> None:
    """Three steps (eval-data/steps-s0 and -s1): an orange stood behind a bottle added in front of it, twice, and an
    apple behind the first step's destination; those steps were "not found" (seen in 0 of the frames before they
    were put down). Rendered half a second before each said object's grasp, every one shows as many pixels as the
    recorded detector needs (record._detections: 60)."""
    d = demo.build(scenario, condition, seed, steps=3)
    r = record.rig(320, 180)
    cam = Camera(320, 180, r["k"], r["d"], r["world_T_base"] @ r["base_T_rgb"])
    said = [(m.obj, m.grasp_t) for m in d.moves if m.said] + ([(d.target, d.grasp_t)] if d.target is not None else [])
    assert len(said) == 2 + (d.target is not None)
    for obj, grasp_t in said:
        buf = empty_buffers(cam)
        for prim in record.static_scene(d) + record.dynamic_prims(d, grasp_t - 0.5):
            draw(cam, buf, prim)
        assert int((buf.ident == obj.ident).sum()) >= 60, (obj.class_id, obj.position)


def test_on_a_crowded_table_objects_never_stand_in_one_another_and_every_move_is_one() -> None:
    """Three steps and clutter beside an appliance leave little free table: the synthesizer had then put an added
    object 7.6 cm from another (a bottle against an apple: 3.5 and 4 cm radii) and "moved" a bottle 6 mm, steps that no one could see."""
    d = demo.build("open", "spatial", 50101509, steps=3)
    assert len(d.moves) == 2
    starts = [o.position[:2] for o in d.objects]
    for i, a in enumerate(starts):
        for b in starts[i + 1:]:
            assert np.linalg.norm(a - b) >= 0.1
    for m in d.moves:
        assert np.linalg.norm(m.carry.points[-1][:2] - m.carry.points[0][:2]) >= 0.1
        others = [o.position[:2] for o in d.objects if o is not m.obj]
        assert min(np.linalg.norm(m.carry.points[-1][:2] - p) for p in others) >= 0.1


@pytest.mark.parametrize("seed", [8, 13, 21])
def test_an_appliance_is_boxed_alone_and_every_object_beside_it_has_a_box_of_its_own(seed: int) -> None:
    """The recorded detector boxes each identity's pixels. The appliance shared its identity with the table's first
    object, so in open spatial recordings the fridge's box reached out to a bowl on the table, and the bowl had no
    box: in the image plane its pixels were the fridge's silhouette, and 6 of 24 such recordings had no grasp or release."""
    d = demo.build("open", "spatial", seed)
    assert d.appliance is not None and d.objects
    idents = [o.ident for o in d.objects] + [d.appliance.ident]
    assert len(set(idents)) == len(idents)
    r = record.rig(320, 180, record.view_of(d.scenario, False))
    cam = Camera(320, 180, r["k"], r["d"], r["world_T_base"] @ r["base_T_rgb"])

    def rendered(scene: demo.Demo) -> np.ndarray:
        buf = empty_buffers(cam)
        for prim in record.static_scene(scene) + record.dynamic_prims(scene, 0.0):
            draw(cam, buf, prim)
        return buf

    buf = rendered(d)
    _, alone = np.nonzero(rendered(dataclasses.replace(d, objects=[])).ident == d.appliance.ident)
    msg = record._detections(d, buf, np.random.default_rng(0), 0)
    boxes = [(b["results"][0]["hypothesis"]["class_id"], b["bbox"]) for b in msg["detections"]]
    own = [bb for k, bb in boxes if k == d.appliance.class_id]
    assert own, "the appliance was not boxed"
    for bb in own:  # no wider than the appliance drawn alone (with the recorded detector's 6% and 2% noise)
        assert bb["size_x"] <= 1.1 * (alone.max() + 1 - alone.min())
    for o in d.objects:
        oy, ox = np.nonzero(buf.ident == o.ident)
        if len(ox) >= 60:  # as many pixels as the recorded detector needs: a box of its class about them
            assert any(k == o.class_id and ox.min() <= bb["center"]["position"]["x"] <= ox.max()
                       and oy.min() <= bb["center"]["position"]["y"] <= oy.max() for k, bb in boxes), o.class_id


@pytest.mark.parametrize("scenario, condition, seed, steps", [
    ("pick-place", "spatial", 0, 1),  # carrying the cup through a bottle
    ("pick-place", "spatial", 6, 1),  # withdrawing through a bottle
    ("pick-place", "both", 1, 1),  # the feint stopping in a bottle
    ("open", "both", 10, 1),  # reaching through a bottle
    ("open", "both", 16, 1),  # the door's swing sweeping the hand through a bottle
    ("pick-place", "spatial", 50001505, 3),  # withdrawing from the cup through the bottle that the next step takes
    ("open", "moved", 3, 2), ("pick-place", "temporal", 4, 1),
])
def test_no_hand_goes_through_an_object_it_does_not_hold(scenario: str, condition: str, seed: int, steps: int) -> None:
    # Reaches, carries, feints and withdrawals went straight through a tall object in their way: in 10 of test-s0's 240
    # recordings and 34 of steps-s0's, 5-31 mm deep. In a sequence the object passed through can be a later step's, and
    # the truth's first touch was then the pass-through (the third step's grasp here 1.5 s before its reach ended).
    d = demo.build(scenario, condition, seed, steps=steps)
    spans = {id(d.target): (d.grasp_t, d.release_t)} if d.target is not None else {}
    spans.update({id(m.obj): (m.grasp_t, m.release_t) for m in d.moves})
    ts = np.arange(0.0, d.duration, 0.01)
    for side, track in d.hands.items():
        tips = [track.at(t) for t in ts]
        for obj in d.objects:
            lo, hi = spans.get(id(obj), (np.inf, -np.inf))
            inside = [t for p, t in zip(tips, ts) if d.object_distance(obj, p, t) < 0 and not lo - 0.02 <= t <= hi + 0.02]
            assert not inside, (side, obj.class_id, inside[:3])
    for m in d.moves:  # each step is first touched at the end of the reach that takes it up
        assert m.carry.times[0] - 1.0 < m.grasp_t < m.carry.times[0]  # the reach's deceleration and the pause
